// The Python module `mobman` (pybind11): the plant built from URDF and
// actuation files with its state and queries as numpy arrays, the
// integrators, the arm controllers in closed loop, `mobman model inspect`,
// identification (a log in, a model out), roadmap queries and the
// navigation study. docs/python.md.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "accuracy.h"
#include "accuracy_report.h"
#include "excite.h"
#include "identify.h"
#include "idloop.h"
#include "mobman/control/arm_controller.h"
#include "mobman/control/closed_loop.h"
#include "mobman/control/platform_controller.h"
#include "mobman/integrators/integrator.h"
#include "mobman/model/input_limits.h"
#include "mobman/model/nominal_model.h"
#include "mobman/model/parametric_model.h"
#include "mobman/model/plant.h"
#include "mobman/model/robot_description.h"
#include "mobman/planning/roadmap.h"
#include "model_inspect.h"
#include "navigate.h"
#include "navigate_report.h"
#include "navigation.h"
#include "output.h"
#include "paper_checks.h"
#include "plan.h"
#include "plant_demo.h"
#include "provenance.h"
#include "scenario.h"
#include "uub.h"
#include "uub_report.h"

namespace py = pybind11;

namespace mobman {
namespace {

// JSON as Python objects, through the json module: the same keys, order and
// values (nlohmann writes doubles that read back to the same bits).
py::object ToPython(const nlohmann::ordered_json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

// A table as a dict: "columns" (the names in order) and each column, the
// text ones as lists of str, the numeric ones as numpy arrays (NaN where
// the CSV has nan).
py::dict TableDict(const CsvTable& t) {
  py::dict d;
  d["columns"] = t.columns;
  const size_t n_text = t.rows() ? t.text[0].size() : 0;
  for (size_t k = 0; k < t.columns.size(); ++k) {
    if (k < n_text) {
      std::vector<std::string> cells;
      for (const auto& row : t.text) cells.push_back(row[k]);
      d[py::str(t.columns[k])] = cells;
    } else {
      py::array_t<double> cells(static_cast<py::ssize_t>(t.rows()));
      auto w = cells.mutable_unchecked<1>();
      for (size_t i = 0; i < t.rows(); ++i) w(i) = t.values[i][k - n_text];
      d[py::str(t.columns[k])] = cells;
    }
  }
  return d;
}

RobotFiles Files(const std::optional<std::string>& robot,
                 const std::optional<std::string>& actuation) {
  RobotFiles f;
  f.urdf = robot.value_or("");
  f.actuation = actuation.value_or("");
  return f;
}

RobotDescription LoadRobot(const std::optional<std::string>& robot,
                           const std::optional<std::string>& actuation) {
  const RobotFiles f = Files(robot, actuation);
  return LoadRobotDescription(f.urdfPath(), f.actuationPath());
}

// The plant with the description it was built from (the Python object owns both).
struct PyPlant {
  std::unique_ptr<Plant> plant;
  PyPlant(const RobotDescription& robot, bool fixed_base, std::optional<double> payload,
          bool friction, bool joint_stops) {
    PlantOptions o;
    o.fixed_base = fixed_base;
    o.payload_mass = payload.value_or(-1.0);
    o.enable_friction = friction;
    o.enable_joint_stops = joint_stops;
    plant = std::make_unique<Plant>(robot, o);
  }
};

py::dict StatisticsDict(const IntegratorStatistics& s) {
  py::dict d;
  d["steps"] = s.steps;
  d["rhs_evals"] = s.rhs_evals;
  d["jacobian_evals"] = s.jacobian_evals;
  d["newton_iterations"] = s.newton_iterations;
  d["newton_failures"] = s.newton_failures;
  d["error_test_failures"] = s.error_test_failures;
  d["projections"] = s.projections;
  d["last_step"] = s.last_step;
  d["last_order"] = s.last_order;
  return d;
}

py::dict ZmpDict(const ZmpReport& z) {
  py::dict d;
  d["zmp"] = Eigen::Vector2d(z.zmp);
  d["plane_height"] = z.plane_height;
  d["stability_margin"] = z.stability_margin;
  return d;
}

py::dict PoseDict(const Pose2& p) {
  py::dict d;
  d["x"] = p.x;
  d["y"] = p.y;
  d["theta"] = p.theta;
  return d;
}

Pose2 ToPose(const std::vector<double>& v, const char* what) {
  if (v.size() != 3) {
    throw InputError(std::string(what) + ": expected 3 values (x, y, theta), got " +
                     std::to_string(v.size()));
  }
  return {v[0], v[1], v[2]};
}

// A roadmap learnt in a scenario's known map, with the scene it belongs to.
struct PyRoadmap {
  Scenario scenario;
  std::unique_ptr<Roadmap> map;
  LearnSummary learn;
};

// events.csv's rows as dicts: t, kind, node, detail.
py::list EventList(const std::vector<NavigationEvent>& events) {
  py::list out;
  for (const NavigationEvent& e : events) {
    py::dict d;
    d["t"] = e.t;
    d["kind"] = e.kind;
    d["node"] = e.node;
    d["detail"] = e.detail;
    out.append(d);
  }
  return out;
}

// The navigation study without files: `mobman navigate`'s summary (with the
// paper's checks), events and trajectory.
py::dict RunNavigationPy(const NavigateArgs& args) {
  PreparedNavigation p = PrepareNavigation(args);
  NavigateResult r;
  {
    py::gil_scoped_release release;
    LearnSummary learn;
    Roadmap map = Roadmap::Learn(p.scenario.scene, p.footprint, p.scenario.roadmap,
                                 p.scenario.labels, &learn);
    CheckGoalReachable(p.scenario, &map);
    NavigateRunOptions o;
    o.negative_controls = args.negative_controls;
    o.jobs = std::max(1, args.jobs);
    o.learn = learn;
    r = RunNavigate(p, &map, o);
  }
  py::array_t<double> trajectory(
      {static_cast<py::ssize_t>(r.samples.size()), static_cast<py::ssize_t>(r.columns.size())});
  auto t = trajectory.mutable_unchecked<2>();
  for (size_t i = 0; i < r.samples.size(); ++i) {
    const std::vector<double> row = TrajectoryRow(r.samples[i]);
    for (size_t c = 0; c < row.size() && c < r.columns.size(); ++c) t(i, c) = row[c];
  }
  py::dict out;
  out["summary"] = ToPython(NavigateSummaryJson(r));
  out["columns"] = r.columns;
  out["trajectory"] = trajectory;
  out["events"] = EventList(r.run.events);
  out["warnings"] = r.warnings;
  out["scenario"] = ToPython(ScenarioJson(p.scenario));
  return out;
}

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
    py::gil_scoped_release release;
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
}  // namespace mobman

PYBIND11_MODULE(mobman, m) {
  using namespace mobman;
  m.doc() =
      "mobman: high-fidelity simulation studies of a mobile manipulator (Mbede et al.): the "
      "Simbody plant with its motors' electrics, CVODE, the controllers, identification, the "
      "roadmap and the navigation study. Units SI.";
  m.attr("__version__") = MobmanVersion();
  m.attr("commit") = MobmanCommit();
  // The program's error taxonomy (its exit statuses 2, 4 and 1): bad input,
  // a result that could not be written, a numerical failure.
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<OutputError>(m, "OutputError", PyExc_OSError);
  py::register_exception<NumericalError>(m, "NumericalError", PyExc_ArithmeticError);

  m.def("data_directory", &DataDirectory,
        "The directory of the shipped robots, rules, scenarios and configurations.");

  py::class_<RobotDescription>(m, "Robot", "A robot read from its URDF and actuation files.")
      .def_readonly("name", &RobotDescription::name)
      .def_readonly("urdf_path", &RobotDescription::urdf_path)
      .def_readonly("actuation_path", &RobotDescription::actuation_path)
      .def_readonly("has_platform", &RobotDescription::has_platform)
      .def_property_readonly(
          "rotor_model", [](const RobotDescription& r) { return RotorModelName(r.rotor_model); },
          "the actuation file's rotor_model: 'bodies' or 'armature' (docs/model.md#rotor-models)");
  m.def("load_robot", &LoadRobot, py::arg("robot") = py::none(), py::arg("actuation") = py::none(),
        "Reads a robot: the shipped RV-M1 platform by default; a URDF given without an actuation "
        "file is a fixed-base arm without motors (as the command line's --robot).");

  py::class_<SimTK::State>(m, "State", "A state of a plant (positions, speeds, currents, time).")
      .def_property_readonly("time", [](const SimTK::State& s) { return s.getTime(); })
      .def("copy", [](const SimTK::State& s) { return SimTK::State(s); });

  py::class_<PyPlant>(m, "Plant",
                      "The high-fidelity plant: the arm on its nonholonomic platform (eqs. 1-5) "
                      "with the motors' armature currents (eq. 4) as states.")
      .def(py::init<const RobotDescription&, bool, std::optional<double>, bool, bool>(),
           py::arg("robot"), py::arg("fixed_base") = false, py::arg("payload") = py::none(),
           py::arg("friction") = true, py::arg("joint_stops") = true)
      .def_property_readonly("coordinate_names",
                             [](const PyPlant& p) { return p.plant->coordinateNames(); })
      .def_property_readonly("speed_names", [](const PyPlant& p) { return p.plant->speedNames(); })
      .def_property_readonly("arm_joint_names",
                             [](const PyPlant& p) { return p.plant->armJointNames(); })
      .def_property_readonly("motor_names", [](const PyPlant& p) { return p.plant->motorNames(); })
      .def_property_readonly("fixed_base", [](const PyPlant& p) { return p.plant->fixedBase(); })
      .def(
          "default_state", [](const PyPlant& p) { return p.plant->defaultState(); },
          "q = 0 (arm straight up), speeds and currents 0, time 0.")
      .def(
          "set_configuration",
          [](const PyPlant& p, SimTK::State& s, const Eigen::VectorXd& q) {
            CheckValueCount("q", q.size(), p.plant->coordinateNames());
            p.plant->setConfiguration(s, q);
          },
          py::arg("state"), py::arg("q"))
      .def(
          "set_speeds",
          [](const PyPlant& p, SimTK::State& s, const Eigen::VectorXd& nu) {
            CheckValueCount("qdot", nu.size(), p.plant->speedNames());
            p.plant->setSpeeds(s, nu);
          },
          py::arg("state"), py::arg("qdot"))
      .def(
          "set_currents",
          [](const PyPlant& p, SimTK::State& s, const Eigen::VectorXd& i) {
            CheckValueCount("currents", i.size(), p.plant->motorNames());
            p.plant->setCurrents(s, i);
          },
          py::arg("state"), py::arg("currents"))
      .def(
          "set_voltages",
          [](const PyPlant& p, SimTK::State& s, const Eigen::VectorXd& u) {
            CheckValueCount("voltages", u.size(), p.plant->motorNames());
            p.plant->setHeldVoltages(s, u);
          },
          py::arg("state"), py::arg("voltages"), "The held motor voltages [V] (zero-order hold).")
      .def("configuration",
           [](const PyPlant& p, const SimTK::State& s) { return p.plant->configuration(s); })
      .def("speeds", [](const PyPlant& p, const SimTK::State& s) { return p.plant->speeds(s); })
      .def("currents", [](const PyPlant& p, const SimTK::State& s) { return p.plant->currents(s); })
      .def("applied_voltages",
           [](const PyPlant& p, const SimTK::State& s) { return p.plant->appliedVoltages(s); })
      .def("mass_matrix",
           [](const PyPlant& p, const SimTK::State& s) { return p.plant->massMatrix(s); })
      .def("bias_forces",
           [](const PyPlant& p, const SimTK::State& s) { return p.plant->biasForces(s); })
      .def("gravity_forces",
           [](const PyPlant& p, const SimTK::State& s) { return p.plant->gravityForces(s); })
      .def("forward_dynamics",
           [](const PyPlant& p, const SimTK::State& s) { return p.plant->forwardDynamics(s); })
      .def(
          "zmp",
          [](const PyPlant& p, const SimTK::State& s, std::optional<Eigen::VectorXd> nudot) {
            if (!nudot) return ZmpDict(p.plant->zmp(s));
            CheckValueCount("nudot", nudot->size(), p.plant->speedNames());
            return ZmpDict(p.plant->zmp(s, *nudot));
          },
          py::arg("state"), py::arg("nudot") = py::none(),
          "The ZMP with the state's accelerations, or with the given nudot (zero: quasi-static).")
      .def("energy",
           [](const PyPlant& p, const SimTK::State& s) {
             const EnergyReport e = p.plant->energy(s);
             py::dict d;
             d["kinetic"] = e.kinetic;
             d["potential"] = e.potential;
             d["magnetic"] = e.magnetic;
             d["total"] = e.total();
             return d;
           })
      .def("constraint_error",
           [](const PyPlant& p, const SimTK::State& s) { return p.plant->constraintError(s); });

  py::class_<Integrator>(m, "Integrator", "An integrator of a plant, picked by name.")
      .def(py::init([](const PyPlant& plant, const std::string& method, double rtol, double atol_q,
                       double atol_u, double atol_z, double step, double max_step) {
             IntegratorOptions o;
             o.method = method;
             o.rtol = rtol;
             o.atol_q = atol_q;
             o.atol_u = atol_u;
             o.atol_z = atol_z;
             o.step = step;
             o.max_step = max_step;
             return MakeIntegrator(plant.plant->system(), o);
           }),
           py::arg("plant"), py::arg("method") = "cvode", py::arg("rtol") = 1e-6,
           py::arg("atol_q") = 1e-8, py::arg("atol_u") = 1e-6, py::arg("atol_z") = 1e-6,
           py::arg("step") = 0.0, py::arg("max_step") = 0.0, py::keep_alive<1, 2>())
      .def_property_readonly("name", &Integrator::name)
      .def("initialize", &Integrator::initialize, py::arg("state"))
      .def(
          "step_to",
          [](Integrator& i, double t) {
            StepResult r;
            {
              py::gil_scoped_release release;
              r = i.stepTo(t);
            }
            if (!r.ok) throw NumericalError(r.message);
            return SimTK::State(i.state());
          },
          py::arg("t"), "Advances to t [s]; returns a copy of the state there.")
      .def("state", [](const Integrator& i) { return SimTK::State(i.state()); })
      .def("statistics", [](const Integrator& i) { return StatisticsDict(i.statistics()); });
  m.def("integrator_names", &IntegratorNames);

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

  m.def(
      "model_inspect",
      [](const std::vector<double>& q, std::optional<std::vector<double>> qdot, bool fixed_base,
         std::optional<std::string> robot, std::optional<std::string> actuation,
         std::optional<double> payload) {
        InspectRequest r;
        r.files = Files(robot, actuation);
        r.fixed_base = fixed_base;
        r.q = q;
        if (qdot) r.qdot = *qdot;
        r.payload = payload.value_or(-1.0);
        return ToPython(InspectionJson(InspectModel(r)));
      },
      py::arg("q"), py::arg("qdot") = py::none(), py::arg("fixed_base") = false,
      py::arg("robot") = py::none(), py::arg("actuation") = py::none(),
      py::arg("payload") = py::none(), "The keys and values of `mobman model inspect --json`.");

  m.def(
      "run_excitation",
      [](std::optional<std::string> config, long seed, double duration,
         std::optional<std::string> robot, std::optional<std::string> actuation,
         std::optional<std::string> log_path) {
        const ExciteConfig c = ResolveExciteConfig(config.value_or(""), seed, duration);
        const RobotDescription rd = LoadRobot(robot, actuation);
        ExcitationRun run;
        {
          py::gil_scoped_release release;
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
         const std::string& method, const std::string& friction, bool consistent) {
        IdentifyOptions o;
        o.method = method;
        o.friction = friction;
        o.consistent = consistent;
        o.Validate();
        const RobotDescription rd = LoadRobot(robot, actuation);
        std::ostringstream report;
        IdentifyResult r;
        {
          py::gil_scoped_release release;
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
      py::arg("robot") = py::none(), py::arg("actuation") = py::none(), py::arg("method") = "ceres",
      py::arg("friction") = "coulomb", py::arg("consistent") = false,
      "Identifies the arm from a motion log (docs/log-format.md) and writes the identified model "
      "file `out`, as `mobman identify` does; returns the estimate.");

  py::class_<PyRoadmap>(m, "Roadmap", "The probabilistic roadmap in the Reeds-Shepp metric.")
      .def(py::init([](std::optional<std::string> scenario, std::optional<std::string> robot,
                       std::optional<std::string> actuation) {
             auto r = std::make_unique<PyRoadmap>();
             r->scenario = LoadScenario(scenario.value_or(DefaultNavigationScenarioPath()));
             const RobotDescription rd = LoadRobot(robot, actuation);
             RequirePlatform(rd, "roadmap");
             const Polygon footprint = PlatformFootprint(rd, r->scenario.footprint_margin);
             py::gil_scoped_release release;
             r->map = std::make_unique<Roadmap>(Roadmap::Learn(
                 r->scenario.scene, footprint, r->scenario.roadmap, r->scenario.labels, &r->learn));
             return r;
           }),
           py::arg("scenario") = py::none(), py::arg("robot") = py::none(),
           py::arg("actuation") = py::none(),
           "Learns the roadmap in a scenario's known map (default: the shipped Section 5 one).")
      .def_property_readonly("nodes", [](const PyRoadmap& r) { return r.map->nodes().size(); })
      .def_property_readonly("edges", [](const PyRoadmap& r) { return r.map->edges().size(); })
      .def_property_readonly("labels",
                             [](const PyRoadmap& r) {
                               std::vector<std::string> l;
                               for (const auto& [name, pose] : r.scenario.labels) l.push_back(name);
                               return l;
                             })
      .def(
          "label_pose",
          [](const PyRoadmap& r, const std::string& label) {
            for (const auto& [name, pose] : r.scenario.labels) {
              if (name == label) return PoseDict(pose);
            }
            throw InputError("label '" + label + "': not a labelled node of scenario '" +
                             r.scenario.source + "'");
          },
          py::arg("label"))
      .def(
          "query",
          [](PyRoadmap& r, const std::vector<double>& start, const std::vector<double>& goal) {
            const RoadmapQuery q =
                r.map->query(r.scenario.scene, ToPose(start, "start"), ToPose(goal, "goal"));
            py::dict d;
            d["status"] = ToString(q.status);
            d["message"] = q.message;
            d["length"] = q.length;
            d["nodes"] = q.nodes;
            py::list w;
            for (const Pose2& p : q.waypoints) w.append(PoseDict(p));
            d["waypoints"] = w;
            return d;
          },
          py::arg("start"), py::arg("goal"),
          "The shortest route from start to goal through the roadmap ([x, y, theta] each).");

  m.def(
      "run_accuracy",
      [](std::optional<std::string> config, int jobs, std::optional<std::string> robot,
         std::optional<std::string> actuation) {
        const AccuracyConfig c = config ? LoadAccuracyConfig(*config) : AccuracyConfig{};
        const RobotDescription rd = LoadRobot(robot, actuation);
        AccuracyRunOptions o;
        o.jobs = jobs;
        AccuracyResult r;
        {
          py::gil_scoped_release release;
          r = RunAccuracy(c, rd, o);
        }
        const AccuracyReport report = MakeAccuracyReport(r);
        py::dict d;
        d["complete"] = r.complete;
        d["failure"] = r.failure;
        d["summary"] = ToPython(report.summary);
        d["work_precision"] = TableDict(report.work_precision);
        d["inductance_sweep"] = TableDict(report.inductance_sweep);
        d["timing"] = ToPython(report.timing);
        d["config"] = ToPython(AccuracyConfigJson(c));
        return d;
      },
      py::arg("config") = py::none(), py::arg("jobs") = 1, py::arg("robot") = py::none(),
      py::arg("actuation") = py::none(),
      "The accuracy study of `mobman accuracy` without files: complete (the reference reached "
      "the end), summary (summary.json's keys but plots), the tables work_precision and "
      "inductance_sweep, timing (what the machine measured: resources.json's study part) and "
      "the resolved config.");

  m.def(
      "run_idloop",
      [](std::optional<std::string> config, std::optional<std::string> robot,
         std::optional<std::string> actuation) {
        const IdloopConfig c = config ? LoadIdloopConfig(*config) : IdloopConfig{};
        const RobotDescription rd = LoadRobot(robot, actuation);
        IdloopResult r;
        {
          py::gil_scoped_release release;
          r = RunIdloop(c, rd);
        }
        py::dict d;
        d["summary"] = ToPython(r.summary);
        d["trials"] = TableDict(r.trials);
        d["identified_model"] = r.identified_model;
        d["truth_model"] = r.truth_model;
        d["identify_report"] = r.identify_report;
        d["log"] = r.log;
        d["config"] = ToPython(IdloopConfigJson(c));
        return d;
      },
      py::arg("config") = py::none(), py::arg("robot") = py::none(),
      py::arg("actuation") = py::none(),
      "The identification loop of `mobman idloop` without files: summary (summary.json), the "
      "tracking table trials, the texts of the identified and the true model files, of the "
      "identification's report and of the excitation log (as excitation_log.csv and "
      "identified_model.yaml name them), and the resolved config.");

  m.def(
      "run_uub",
      [](std::optional<std::string> config, int trials, int jobs, std::optional<std::string> robot,
         std::optional<std::string> actuation) {
        UubConfig c = config ? LoadUubConfig(*config) : UubConfig{};
        if (trials >= 0) c.trials = trials;
        c.Validate();
        const RobotDescription rd = LoadRobot(robot, actuation);
        const NominalArmModel nominal = LoadUubNominalModel(c, rd);
        UubRunOptions o;
        o.jobs = jobs;
        UubResult r;
        {
          py::gil_scoped_release release;
          r = RunUub(c, rd, nominal, o);
        }
        const UubReport report = MakeUubReport(r);
        py::dict d;
        d["verdict"] = ToString(r.theorem.verdict);
        d["failed"] = r.failed();
        d["summary"] = ToPython(report.summary);
        d["bounds"] = ToPython(report.bounds);
        d["trials"] = TableDict(report.trials);
        d["negative_controls"] = TableDict(report.negative_controls);
        d["series"] = TableDict(report.series);
        d["kd_sweep"] = TableDict(report.kd_sweep);
        d["config"] = ToPython(UubConfigJson(c));
        return d;
      },
      py::arg("config") = py::none(), py::arg("trials") = -1, py::arg("jobs") = 1,
      py::arg("robot") = py::none(), py::arg("actuation") = py::none(),
      "The UUB study of `mobman uub` without files: verdict (the theorem's, from its premises), "
      "failed (the program's exit status 1), summary (summary.json's keys but plots), bounds "
      "(bounds.json), the tables trials, negative_controls, series and kd_sweep (each column "
      "a list of str or a numpy array) and the resolved config.");

  m.def(
      "run_plan",
      [](std::optional<std::string> scenario, int nodes, long seed,
         std::optional<std::string> planner, bool simulate, std::optional<std::string> robot,
         std::optional<std::string> actuation) {
        PlanArgs a;
        a.files = Files(robot, actuation);
        a.scenario = scenario.value_or("");
        a.nodes = nodes;
        a.seed = seed;
        a.planner = planner.value_or("");
        a.simulate = simulate;
        PreparedPlan p = PreparePlan(a);
        PlanResult r;
        PlanTables t;
        {
          py::gil_scoped_release release;
          LearnSummary learn;
          Roadmap map = Roadmap::Learn(p.scenario.scene, p.footprint, p.scenario.roadmap,
                                       p.scenario.labels, &learn);
          PlanOptions o;
          o.simulate = simulate;
          o.learn = learn;
          r = RunPlan(p.scenario, &map, p.planner.get(), o);
          t = MakePlanTables(r, map);
        }
        py::dict d;
        d["summary"] = ToPython(r.summary);
        d["nodes"] = TableDict(t.nodes);
        d["path"] = TableDict(t.path);
        if (r.run) {
          d["trajectory"] = TableDict(t.trajectory);
          d["events"] = EventList(r.run->events);
        }
        d["scenario"] = ToPython(ScenarioJson(p.scenario));
        return d;
      },
      py::arg("scenario") = py::none(), py::arg("nodes") = -1, py::arg("seed") = -1,
      py::arg("planner") = py::none(), py::arg("simulate") = false, py::arg("robot") = py::none(),
      py::arg("actuation") = py::none(),
      "The roadmap query of `mobman plan` without files (the roadmap learned): summary "
      "(summary.json's keys but plots), the tables nodes and path and, with simulate=True and a "
      "route, trajectory and events of the kinematic run; the resolved scenario.");

  m.def(
      "run_plant_demo",
      [](double accuracy, double fall_duration, double step_duration, double step_arm_volts,
         double step_wheel_volts, std::optional<std::string> robot,
         std::optional<std::string> actuation) {
        PlantDemoConfig c;
        c.accuracy = accuracy;
        c.fall_duration = fall_duration;
        c.step_duration = step_duration;
        c.step_arm_volts = step_arm_volts;
        c.step_wheel_volts = step_wheel_volts;
        c.Validate();
        const RobotDescription rd = LoadRobot(robot, actuation);
        PlantDemoResult r;
        {
          py::gil_scoped_release release;
          const Plant plant(rd);
          r = RunPlantDemo(c, plant);
        }
        py::dict d;
        d["summary"] = ToPython(r.summary);
        d["fall"] = TableDict(r.fall.samples);
        d["step"] = TableDict(r.step.samples);
        d["config"] = ToPython(PlantDemoConfigJson(c));
        return d;
      },
      py::arg("accuracy") = 1e-6, py::arg("fall_duration") = 2.0, py::arg("step_duration") = 1.0,
      py::arg("step_arm_volts") = 3.0, py::arg("step_wheel_volts") = 6.0,
      py::arg("robot") = py::none(), py::arg("actuation") = py::none(),
      "The plant demonstration of `mobman plant-demo` without files: summary (summary.json's "
      "keys but plot), the tables fall and step (fall.csv's, step.csv's) and the settings.");

  m.def(
      "run_navigation",
      [](std::optional<std::string> scenario, long seed, double t_max,
         std::optional<std::string> planner, std::optional<std::string> robot,
         std::optional<std::string> actuation, bool negative_controls, int jobs) {
        NavigateArgs a;
        a.files = Files(robot, actuation);
        a.scenario = scenario.value_or("");
        a.seed = seed;
        a.t_max = t_max;
        a.planner = planner.value_or("");
        a.negative_controls = negative_controls;
        if (jobs < 1 || jobs > limits::kMaxJobs) {
          throw InputError("jobs = " + std::to_string(jobs) + ", expected 1 to " +
                           std::to_string(limits::kMaxJobs));
        }
        a.jobs = jobs;
        return RunNavigationPy(a);
      },
      py::arg("scenario") = py::none(), py::arg("seed") = -1, py::arg("t_max") = -1.0,
      py::arg("planner") = py::none(), py::arg("robot") = py::none(),
      py::arg("actuation") = py::none(), py::arg("negative_controls") = false, py::arg("jobs") = 1,
      "Runs the navigation study as `mobman navigate` does, without writing files: returns "
      "summary (summary.json's keys but plots: the paper's checks, with negative_controls=True "
      "their negative controls, run on `jobs` threads), columns and trajectory "
      "(trajectory.csv's), events, warnings and the resolved scenario.");
}
