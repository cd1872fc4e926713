// The identification library's bindings: the excitation experiment and the
// identification of a log.
#include <sstream>

#include "bindings.h"
#include "excite.h"
#include "identify.h"

namespace mobman::python {

void DefineIdentification(py::module_& m) {
  m.def(
      "run_excitation",
      [](std::optional<std::string> config, long seed, double duration,
         std::optional<std::string> robot, std::optional<std::string> actuation,
         std::optional<std::string> log_path) {
        const ExciteConfig c = ResolveExciteConfig(config.value_or(""), seed, duration);
        const RobotDescription rd = LoadRobot(robot, actuation);
        ExcitationRun run;
        {
          ReleasedGil release;
          run = RunExcitation(c, rd);
        }
        if (log_path) WriteCurrentLog(run.log, *log_path);
        py::dict d;
        d["ok"] = run.ok;
        d["message"] = run.message;
        d["joints"] = run.log.joints;
        d["t"] = run.log.t;
        d["q"] = run.log.q;
        d["current"] = run.log.current;
        d["voltage"] = run.log.voltage;
        d["condition_number"] = run.design.condition_number;
        d["summary"] = ToPython(run.summary);
        d["log_path"] = log_path ? py::object(py::str(*log_path)) : py::object(py::none());
        return d;
      },
      py::arg("config") = py::none(), py::arg("seed") = -1, py::arg("duration") = -1.0,
      py::arg("robot") = py::none(), py::arg("actuation") = py::none(),
      py::arg("log_path") = py::none(),
      "The excitation experiment of `mobman excite` (the optimised Fourier trajectory run on "
      "the plant, measured by quantised encoders and noisy current sensors): the log as numpy "
      "arrays, written in the log format to log_path if given (identify reads it).");

  m.def(
      "identify",
      [](const std::string& log, const std::string& out, std::optional<std::string> validate,
         std::optional<std::string> robot, std::optional<std::string> actuation,
         const std::string& method, const std::string& friction, bool consistent, bool force) {
        if (const std::string problem = ExistingOutputProblem(out, force, "force=True");
            !problem.empty()) {
          throw OutputError("identify: " + problem);
        }
        IdentifyOptions o;
        o.method = method;
        o.friction = friction;
        o.consistent = consistent;
        o.Validate();
        const RobotDescription rd = LoadRobot(robot, actuation);
        std::ostringstream report;
        IdentifyResult r;
        {
          ReleasedGil release;
          r = IdentifyToFile(rd, log, validate.value_or(""), o, out, report);
        }
        py::dict d;
        d["model"] = out;
        d["parameters"] = r.base.names;
        d["theta"] = r.theta;
        d["std_dev"] = r.std_dev;
        d["residual_rms"] = r.residual_rms;
        d["validation_rms"] = r.validation_rms;
        d["condition_number"] = r.condition_number;
        d["warnings"] = r.warnings;
        d["report"] = report.str();
        return d;
      },
      py::arg("log"), py::arg("out"), py::arg("validate") = py::none(),
      py::arg("robot") = py::none(), py::arg("actuation") = py::none(), py::arg("method") = "auto",
      py::arg("friction") = "auto", py::arg("consistent") = false, py::arg("force") = false,
      "Identifies the arm from a motion log (docs/log-format.md) and writes the identified model "
      "file `out`, as `mobman identify` does; returns the estimate. An existing `out` is "
      "refused (OutputError) unless force=True, and one that is not a regular file (a device, "
      "a directory) always.");
}

}  // namespace mobman::python
