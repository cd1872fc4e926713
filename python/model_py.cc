// The model library's bindings: robots, states, the plant and its queries,
// `mobman model inspect`.
#include "bindings.h"
#include "mobman/model/data_directory.h"
#include "model_inspect.h"

namespace mobman::python {

namespace {

py::dict ZmpDict(const ZmpReport& z) {
  py::dict d;
  d["zmp"] = Eigen::Vector2d(z.zmp);
  d["plane_height"] = z.plane_height;
  d["stability_margin"] = z.stability_margin;
  return d;
}

}  // namespace

namespace {

// Robot, load_robot and State.
void DefineRobot(py::module_& m) {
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
}

// Plant: the state's setters and the plant's queries.
void DefinePlant(py::module_& m) {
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
            CheckState(p, s, "Plant.set_configuration");
            CheckValueCount("q", q.size(), p.plant->coordinateNames());
            p.plant->setConfiguration(s, q);
          },
          py::arg("state"), py::arg("q"))
      .def(
          "set_speeds",
          [](const PyPlant& p, SimTK::State& s, const Eigen::VectorXd& nu) {
            CheckState(p, s, "Plant.set_speeds");
            CheckValueCount("qdot", nu.size(), p.plant->speedNames());
            p.plant->setSpeeds(s, nu);
          },
          py::arg("state"), py::arg("qdot"))
      .def(
          "set_currents",
          [](const PyPlant& p, SimTK::State& s, const Eigen::VectorXd& i) {
            CheckState(p, s, "Plant.set_currents");
            CheckValueCount("currents", i.size(), p.plant->motorNames());
            p.plant->setCurrents(s, i);
          },
          py::arg("state"), py::arg("currents"))
      .def(
          "set_voltages",
          [](const PyPlant& p, SimTK::State& s, const Eigen::VectorXd& u) {
            CheckState(p, s, "Plant.set_voltages");
            CheckValueCount("voltages", u.size(), p.plant->motorNames());
            p.plant->setHeldVoltages(s, u);
          },
          py::arg("state"), py::arg("voltages"), "The held motor voltages [V] (zero-order hold).")
      .def("configuration",
           [](const PyPlant& p, const SimTK::State& s) {
             CheckState(p, s, "Plant.configuration");
             return p.plant->configuration(s);
           })
      .def("speeds",
           [](const PyPlant& p, const SimTK::State& s) {
             CheckState(p, s, "Plant.speeds");
             return p.plant->speeds(s);
           })
      .def("currents",
           [](const PyPlant& p, const SimTK::State& s) {
             CheckState(p, s, "Plant.currents");
             return p.plant->currents(s);
           })
      .def("applied_voltages",
           [](const PyPlant& p, const SimTK::State& s) {
             CheckState(p, s, "Plant.applied_voltages");
             return p.plant->appliedVoltages(s);
           })
      .def("mass_matrix",
           [](const PyPlant& p, const SimTK::State& s) {
             CheckState(p, s, "Plant.mass_matrix");
             return p.plant->massMatrix(s);
           })
      .def("bias_forces",
           [](const PyPlant& p, const SimTK::State& s) {
             CheckState(p, s, "Plant.bias_forces");
             return p.plant->biasForces(s);
           })
      .def("gravity_forces",
           [](const PyPlant& p, const SimTK::State& s) {
             CheckState(p, s, "Plant.gravity_forces");
             return p.plant->gravityForces(s);
           })
      .def("forward_dynamics",
           [](const PyPlant& p, const SimTK::State& s) {
             CheckState(p, s, "Plant.forward_dynamics");
             return p.plant->forwardDynamics(s);
           })
      .def(
          "zmp",
          [](const PyPlant& p, const SimTK::State& s, std::optional<Eigen::VectorXd> nudot) {
            CheckState(p, s, "Plant.zmp");
            if (!nudot) return ZmpDict(p.plant->zmp(s));
            CheckValueCount("nudot", nudot->size(), p.plant->speedNames());
            return ZmpDict(p.plant->zmp(s, *nudot));
          },
          py::arg("state"), py::arg("nudot") = py::none(),
          "The ZMP with the state's accelerations, or with the given nudot (zero: quasi-static).")
      .def("energy",
           [](const PyPlant& p, const SimTK::State& s) {
             CheckState(p, s, "Plant.energy");
             const EnergyReport e = p.plant->energy(s);
             py::dict d;
             d["kinetic"] = e.kinetic;
             d["potential"] = e.potential;
             d["magnetic"] = e.magnetic;
             d["total"] = e.total();
             return d;
           })
      .def("constraint_error", [](const PyPlant& p, const SimTK::State& s) {
        CheckState(p, s, "Plant.constraint_error");
        return p.plant->constraintError(s);
      });
}

// model_inspect: `mobman model inspect --json`.
void DefineInspect(py::module_& m) {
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
}

}  // namespace

void DefineModel(py::module_& m) {
  m.def("data_directory", &DataDirectory,
        "The directory of the shipped robots, rules, scenarios and configurations.");

  DefineRobot(m);
  DefinePlant(m);
  DefineInspect(m);
}

}  // namespace mobman::python
