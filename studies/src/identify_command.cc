// `mobman identify` on the command line: the log in, IdentifyLog, the
// model file and the validation's table and figure out, the report.
#include <filesystem>
#include <iostream>

#include "commands.h"
#include "identify.h"
#include "identify_report.h"
#include "mobman/model/input_limits.h"
#include "output.h"

namespace mobman {

IdentifyResult IdentifyToFile(const RobotDescription& robot, const std::string& log_path,
                              const std::string& validate_path, const IdentifyOptions& options,
                              const std::string& out, std::ostream& report) {
  return IdentifyToFiles(
      robot, {log_path},
      validate_path.empty() ? std::vector<std::string>() : std::vector<std::string>{validate_path},
      options, out, report);
}

IdentifyResult IdentifyToFiles(const RobotDescription& robot, const std::vector<std::string>& logs,
                               const std::vector<std::string>& validate,
                               const IdentifyOptions& options, const std::string& out,
                               std::ostream& report) {
  const std::vector<std::string> joints = BuildArmStructure(robot).joint_names;
  const auto sources = [&](const std::vector<std::string>& paths) {
    std::vector<LogSource> s;
    for (const std::string& path : paths) {
      s.push_back({path, [path, joints](const LogOptions& lo, int min_rows) {
                     return ReadMotionLog(path, joints, lo, min_rows);
                   }});
    }
    return s;
  };
  const IdentifyResult result = IdentifyLogs(robot, sources(logs), sources(validate), options);
  report << IdentifyReportText(result);
  AtomicFile file(out);
  file.stream() << IdentifiedModelText(result);
  file.commit();
  report << "\n" << out << std::endl;
  return result;
}

namespace {

struct IdentifyArgs {
  RobotFiles files;
  std::vector<std::string> log, validate;
  std::string out;
  IdentifyOptions options;
  std::vector<double> window;
  bool force = false;
};

// Measured against predicted torque per joint (the validation's table).
void WriteValidationTable(const IdentifyResult& r, const std::string& csv) {
  const int n = static_cast<int>(r.validation_torque_rms.size());
  AtomicFile f(csv);
  f.stream().precision(9);
  f.stream() << "sample";
  for (const std::string& j : r.joints) {
    f.stream() << ',' << CsvField("measured_" + j) << ',' << CsvField("predicted_" + j);
  }
  f.stream() << "\n";
  const int samples = static_cast<int>(r.validation_measured.size()) / std::max(1, n);
  for (int k = 0; k < samples; ++k) {
    f.stream() << k;
    for (int j = 0; j < n; ++j)
      f.stream() << "," << r.validation_measured[k * n + j] << ","
                 << r.validation_predicted[k * n + j];
    f.stream() << "\n";
  }
  f.commit();
}

// The validation's figure from its table; a figure that cannot be drawn is
// a warning.
void PlotValidation(const std::string& csv, const std::string& png) {
  std::string error;
  const int rc = RunProgram(
      {"/usr/bin/python3", DataDirectory() + "/scripts/plot_identify.py", csv, png}, "", &error);
  if (rc != 0) {
    std::cerr << "mobman: warning: " << png << " not drawn: "
              << (rc < 0 ? error : "plot_identify.py exited with status " + std::to_string(rc))
              << "\n";
  } else {
    std::cout << png << std::endl;
  }
}

void RunIdentify(const IdentifyArgs& a) {
  a.options.Validate();
  if (const std::string problem = ExistingOutputProblem(a.out, a.force, "--force");
      !problem.empty()) {
    throw InputError("--out " + problem);
  }
  const std::string stem = std::filesystem::path(a.out).replace_extension("").string();
  const std::string csv = stem + ".validation.csv", png = stem + ".validation.png";
  const bool validating = !a.validate.empty() || a.options.hasWindow();
  if (validating && !a.force) {
    for (const std::string& f : {csv, png}) {
      if (std::filesystem::exists(f))
        throw InputError("'" + f + "' exists; pass --force to overwrite it");
    }
  }
  const RobotDescription robot = LoadRobotDescription(a.files.urdfPath(), a.files.actuationPath());
  const IdentifyResult r = IdentifyToFiles(robot, a.log, a.validate, a.options, a.out, std::cout);
  if (validating) {
    WriteValidationTable(r, csv);
    PlotValidation(csv, png);
  }
  std::cout << "peak memory " << FormatNumber(PeakRssMib(), 3) << " MiB" << std::endl;
}

}  // namespace

void RegisterIdentify(CLI::App& app) {
  auto a = std::make_shared<IdentifyArgs>();
  CLI::App* cmd = app.add_subcommand("identify",
                                     "Base parameters of the arm from a motion log (Ceres, "
                                     "robust; OLS and WLS alongside; docs/identification.md), "
                                     "written as an identified model file.");
  a->files.add(*cmd);
  cmd->add_option("--log", a->log,
                  "motion log (CSV, docs/log-format.md); several --log: one fit of them all, "
                  "each filtered on its own")
      ->required();
  cmd->add_option("--out", a->out, "identified model file to write (YAML)")->required();
  cmd->add_option("--validate", a->validate,
                  "another log: torque prediction RMS per joint (several: predicted together)");
  cmd->add_option("--method", a->options.method,
                  "auto (default: the one of ols, wls and ceres that predicts best in blocked "
                  "cross-validation), ceres, wls or ols: the estimate written as the model");
  cmd->add_flag("--free-friction-sign", a->options.free_friction_sign,
                "viscous and Coulomb friction of either sign (default: >= 0, physical)");
  cmd->add_option("--folds", a->options.folds,
                  "blocks of time of the cross-validation (auto), default 5");
  cmd->add_option("--loss", a->options.loss, "Ceres' robust loss: huber (default), cauchy or none");
  cmd->add_option("--loss-scale", a->options.loss_scale,
                  "the loss scale in units of each joint's noise, default 1.345");
  cmd->add_flag("--consistent", a->options.consistent,
                "physically consistent estimate (log-Cholesky links; masses and inertias "
                "physical, friction and rotor inertias >= 0)");
  cmd->add_option("--torque-constant", a->options.torque_constant,
                  "current logs: nominal (the actuation file's K_T, default) or back-emf "
                  "(K_T = the identified K_e; needs u_<joint> columns)");
  cmd->add_option("--prior-weight", a->options.prior_weight,
                  "consistent mode: pull towards the description's parameters, default 1e-6")
      ->check(FinitePositive());
  cmd->add_option("--cutoff", a->options.cutoff_hz, "derivative filter cut-off [Hz], default 20");
  cmd->add_option("--skip", a->options.skip_s,
                  "seconds left out at each end (default 0.2 when derivatives are derived, else 0)")
      ->check(FiniteNonNegative());
  cmd->add_option("--friction", a->options.friction,
                  "friction model per joint: auto (default: coulomb or coulomb+offset per joint, "
                  "by cross-validation) or [JOINT=]MODEL,... with MODEL coulomb, asymmetric or "
                  "sigmoid, each optionally +offset (docs/identification.md)");
  cmd->add_option("--decimate", a->options.decimate,
                  "keep every K-th sample after low-passing the torques (0: auto, "
                  "rate / (2 cut-off); 1: all)")
      ->check(Count(0, limits::kMaxLogSamples));
  cmd->add_option("--validate-window", a->window,
                  "T0 T1: hold out this window of the log [s] and validate on it")
      ->expected(2);
  cmd->add_flag("--force", a->force, "overwrite an existing --out file (and its validation files)");
  cmd->callback([a] {
    if (a->window.size() == 2) {
      a->options.window_t0 = a->window[0];
      a->options.window_t1 = a->window[1];
      if (!(a->window[0] >= 0 && a->window[1] > a->window[0])) {
        throw InputError("--validate-window " + FormatNumber(a->window[0]) + " " +
                         FormatNumber(a->window[1]) + ": expected 0 <= T0 < T1 [s]");
      }
    }
    RunIdentify(*a);
  });
}

}  // namespace mobman
