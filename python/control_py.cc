// The control library's bindings: the arm and platform controllers and the
// closed loop with the plant.
#include <cstdint>

#include "bindings.h"
#include "mobman/control/arm_controller.h"
#include "mobman/control/closed_loop.h"
#include "mobman/control/platform_controller.h"
#include "mobman/model/nominal_model.h"
#include "mobman/model/parametric_model.h"

namespace mobman::python {

namespace {

// A closed-loop run of the plant under an arm controller, recorded every
// record_interval: the arrays a user plots.
py::dict RunClosedLoopPy(Plant& plant, const ArmController& arm, const PlatformController* platform,
                         const SimTK::State& start, double duration, std::uint64_t seed,
                         double rtol, double record_interval) {
  ClosedLoopOptions lo;
  lo.integrator.rtol = rtol;
  lo.record_interval = record_interval;
  lo.Validate();
  if (!(duration > 0) || !std::isfinite(duration)) {
    throw InputError("duration = " + std::to_string(duration) + " s, must be > 0");
  }
  SimTK::State s = start;
  plant.system().realize(s, SimTK::Stage::Velocity);
  if (!plant.fixedBase()) {
    // As navigate and uub (docs/navigation.md): the wheels' and rotors'
    // tolerances scaled by how much faster they turn, an A-stable BDF order.
    lo.integrator.atol_scale = plant.toleranceScales(s);
    lo.integrator.max_order = 2;
  }
  ClosedLoop loop(plant, &arm, platform, lo);
  std::vector<double> t, weight;
  std::vector<Eigen::VectorXd> q, nu, current, voltage, error, speed, speed_d;
  ClosedLoopSummary summary;
  {
    ReleasedGil release;
    const Eigen::VectorXd x0 = loop.restingStart(s, seed);
    summary = loop.Run(s, x0, duration, [&](const ClosedLoopSample& smp) {
      t.push_back(smp.t);
      q.push_back(smp.q);
      nu.push_back(smp.nu);
      current.push_back(smp.currents);
      voltage.push_back(smp.voltages);
      error.push_back(smp.arm.e);
      weight.push_back(smp.arm.weight_norm);
      if (platform) {
        speed_d.push_back(smp.platform.v_d);
        speed.push_back(smp.platform.v_d - smp.platform.e_v);
      }
      return true;
    });
  }
  auto rows = [](const std::vector<Eigen::VectorXd>& v) {
    const Eigen::Index cols = v.empty() ? 0 : v.front().size();
    Eigen::MatrixXd m(static_cast<Eigen::Index>(v.size()), cols);
    for (size_t i = 0; i < v.size(); ++i) m.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
    return m;
  };
  py::dict d;
  d["ok"] = summary.ok;
  d["message"] = summary.message;
  d["t_end"] = summary.t_end;
  d["t"] = Eigen::VectorXd(
      Eigen::Map<const Eigen::VectorXd>(t.data(), static_cast<Eigen::Index>(t.size())));
  d["q"] = rows(q);
  d["qdot"] = rows(nu);
  d["currents"] = rows(current);
  d["voltages"] = rows(voltage);
  d["error"] = rows(error);
  d["weight_norm"] = Eigen::VectorXd(
      Eigen::Map<const Eigen::VectorXd>(weight.data(), static_cast<Eigen::Index>(weight.size())));
  if (platform) {
    d["v"] = rows(speed);      // [v, omega] of the platform
    d["v_d"] = rows(speed_d);  // its reference
  }
  d["steps"] = summary.statistics.steps;
  d["rhs_evals"] = summary.statistics.rhs_evals;
  return d;
}

}  // namespace

namespace {

// ArmController.
void DefineArmController(py::module_& m) {
  py::class_<ArmController>(m, "ArmController",
                            "The robust MENN arm controller of Section 4.1 with its current loop "
                            "(eqs. 15, 18, 38-41), or one of the baselines.")
      .def(py::init([](const RobotDescription& robot, const std::string& law,
                       const Eigen::VectorXd& start, const Eigen::VectorXd& goal, double move_time,
                       double kd, double lambda, double kz, double z_max, bool nominal_feedforward,
                       double kp, double rho2, double eps2, int hidden,
                       std::optional<double> nominal_payload, bool on_platform) {
             ArmControllerOptions o;
             o.law = ParseArmLaw(law);
             o.kd = kd;
             o.lambda = lambda;
             o.kz = kz;
             o.z_max = z_max;
             o.nominal_feedforward = nominal_feedforward;
             o.current.kp = kp;
             o.current.rho2 = rho2;
             o.current.eps2 = eps2;
             o.menn.hidden = hidden;
             o.Validate();
             ArmReference ref;
             ref.start = start;
             ref.goal = goal;
             ref.move_time = move_time;
             const NominalArmModel nominal =
                 MakeNominalArmModel(robot, nominal_payload.value_or(-1));
             return std::make_unique<ArmController>(nominal, o, ref, on_platform);
           }),
           py::arg("robot"), py::arg("law") = "menn", py::arg("start"), py::arg("goal"),
           py::arg("move_time") = 2.0, py::arg("kd") = 10.0, py::arg("lambda_") = 5.0,
           py::arg("kz") = 0.05, py::arg("z_max") = 20.0, py::arg("nominal_feedforward") = true,
           py::arg("kp") = 20.0, py::arg("rho2") = 2.0, py::arg("eps2") = 0.05,
           py::arg("hidden") = 8, py::arg("nominal_payload") = py::none(),
           py::arg("on_platform") = false,
           "A controller of the arm (the nominal model from the robot's files, no payload "
           "unless nominal_payload): law menn, pd_gravity or computed_torque; the reference is "
           "a minimum-jerk move from start to goal over move_time [s]. on_platform: the arm of "
           "the mobile plant (its MENN also sees the platform's motion), for run_closed_loop "
           "with a PlatformController.")
      .def_property_readonly("law", [](const ArmController& a) { return ArmLawName(a.law()); })
      .def_property_readonly("n", &ArmController::n);
}

// PlatformController.
void DefinePlatformController(py::module_& m) {
  py::class_<PlatformController>(
      m, "PlatformController",
      "The robust neuro-fuzzy velocity controller of the platform, Section 4.2 (eqs. 46-60), "
      "with its wheels' current loops.")
      .def(py::init([](const RobotDescription& robot, const std::vector<double>& times,
                       const std::vector<double>& v, const std::vector<double>& omega,
                       double ramp_time, std::optional<Eigen::VectorXd> q, double k_v,
                       double k_omega, double kz, double z_max, bool nominal_feedforward) {
             if (!robot.has_platform) RequirePlatform(robot, "PlatformController");
             if (times.empty() || times.size() != v.size() || times.size() != omega.size())
               throw InputError(
                   "PlatformController: times, v and omega must be non-empty lists of equal "
                   "length");
             PlatformControllerOptions o;
             o.k_v = k_v;
             o.k_omega = k_omega;
             o.kz = kz;
             o.z_max = z_max;
             o.nominal_feedforward = nominal_feedforward;
             o.Validate();
             VelocityReference ref;
             ref.times = times;
             for (size_t i = 0; i < times.size(); ++i) ref.values.emplace_back(v[i], omega[i]);
             ref.ramp_time = ramp_time;
             ref.Validate("PlatformController: ");
             const ArmStructure arm = BuildArmStructure(robot);
             Plant probe(robot, PlantOptions{});
             const Eigen::VectorXd q0 =
                 q ? *q : Eigen::VectorXd(Eigen::VectorXd::Zero(probe.numCoordinates()));
             CheckValueCount("q", q0.size(), probe.coordinateNames());
             return std::make_unique<PlatformController>(MakeNominalPlatformModel(robot, q0), o,
                                                         ref, arm.n());
           }),
           py::arg("robot"), py::arg("times"), py::arg("v"), py::arg("omega"),
           py::arg("ramp_time") = 1.0, py::arg("q") = py::none(), py::arg("k_v") = 1500.0,
           py::arg("k_omega") = 150.0, py::arg("kz") = 0.05, py::arg("z_max") = 20.0,
           py::arg("nominal_feedforward") = true,
           "The velocity reference holds [v[i], omega[i]] from times[i] (minimum-jerk ramps of "
           "ramp_time [s]); the nominal model is the robot's files' at the configuration q "
           "(default zeros).");
}

// run_closed_loop.
void DefineClosedLoop(py::module_& m) {
  m.def(
      "run_closed_loop",
      [](PyPlant& plant, const ArmController& arm, const SimTK::State& state, double duration,
         std::uint64_t seed, double rtol, double record_interval,
         const PlatformController* platform) {
        if (!platform && !plant.plant->fixedBase()) {
          throw InputError(
              "run_closed_loop: the mobile plant needs a PlatformController (platform=...); "
              "without one the plant must have a fixed base (Plant(robot, fixed_base=True))");
        }
        if (platform && plant.plant->fixedBase()) {
          throw InputError("run_closed_loop: a PlatformController needs the mobile plant");
        }
        if (arm.n() != plant.plant->numArmJoints()) {
          throw InputError("run_closed_loop: the controller has " + std::to_string(arm.n()) +
                           " joints, the plant " + std::to_string(plant.plant->numArmJoints()));
        }
        CheckState(plant, state, "run_closed_loop");
        return RunClosedLoopPy(*plant.plant, arm, platform, state, duration, seed, rtol,
                               record_interval);
      },
      py::arg("plant"), py::arg("controller"), py::arg("state"), py::arg("duration"),
      py::arg("seed") = 1, py::arg("rtol") = 1e-4, py::arg("record_interval") = 0.01,
      py::arg("platform") = nullptr,
      "The plant under the arm controller (and, on the mobile plant, the platform "
      "controller) from `state` (held at rest under control first: the currents at the "
      "controllers' first desired currents) for duration [s], with CVODE on [plant; "
      "controller states]: t, q, qdot, currents, voltages, error (q_d - q), weight_norm "
      "(||Z_hat||_F), with a platform controller v and v_d ([v, omega] and its reference), "
      "ok, message and the solver's counters.");
}

}  // namespace

void DefineControl(py::module_& m) {
  DefineArmController(m);
  DefinePlatformController(m);
  DefineClosedLoop(m);
}

}  // namespace mobman::python
