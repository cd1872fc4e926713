// The Python module's shared parts (not installed): the helpers every
// library's bindings use, and each library's Define function, which
// module.cc calls (pydrake's and pinocchio's shape: one file per library).
// docs/python.md.
#ifndef MOBMAN_PYTHON_BINDINGS_H_
#define MOBMAN_PYTHON_BINDINGS_H_

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "commands.h"
#include "mobman/integrators/integrator.h"
#include "mobman/model/interrupt.h"
#include "mobman/model/plant.h"
#include "mobman/model/robot_description.h"
#include "mobman/planning/navigator.h"
#include "output.h"

namespace mobman::python {

namespace py = pybind11;

/// JSON as Python objects, built directly from the tree (no JSON text):
/// objects as dicts in their order, arrays as lists, integers as int,
/// finite numbers as float, NaN and infinities as None (as summary.json
/// writes them: null), strings, booleans, null as None.
py::object ToPython(const nlohmann::ordered_json& j);

/// A table as a dict: "columns" (the names in order) and each column, the
/// text ones as lists of str, the numeric ones as numpy arrays (NaN where
/// the CSV has nan).
py::dict TableDict(const CsvTable& t);

/// The robot files of the optional arguments robot= and actuation=.
RobotFiles Files(const std::optional<std::string>& robot,
                 const std::optional<std::string>& actuation);
/// The robot of the optional arguments (the shipped RV-M1 platform by default).
RobotDescription LoadRobot(const std::optional<std::string>& robot,
                           const std::optional<std::string>& actuation);

/// The plant with the description it was built from (the Python object owns both).
struct PyPlant {
  std::unique_ptr<Plant> plant;
  PyPlant(const RobotDescription& robot, bool fixed_base, std::optional<double> payload,
          bool friction, bool joint_stops);
};

/// Throws InputError naming `what` unless the state was made by `system`
/// (its subsystems and their numbers of q, u and z are the system's: a fixed-base plant's state
/// given to a mobile plant is refused, where Simbody would abort).
void CheckStateOf(const SimTK::System& system, const SimTK::State& state, const std::string& what);
/// CheckStateOf the plant's system.
void CheckState(const PyPlant& plant, const SimTK::State& state, const std::string& what);

/// An integrator of one plant, which knows whether it was initialised (a step
/// before initialize() is refused, where it would dereference nothing).
struct PyIntegrator {
  const SimTK::System* system = nullptr;
  std::unique_ptr<Integrator> integrator;
  bool initialized = false;
};

/// The GIL released around a long computation, whose interruption starts
/// cleared: Ctrl-C during it raises KeyboardInterrupt within about 0.1 s of
/// simulated work (the module's check, mobman/model/interrupt.h).
struct ReleasedGil {
  ReleasedGil() { ClearInterrupt(); }
  py::gil_scoped_release release;
};

/// An integrator's counters as a dict.
py::dict StatisticsDict(const IntegratorStatistics& s);
/// A pose as {x, y, theta}.
py::dict PoseDict(const Pose2& p);
/// [x, y, theta] as a pose; throws InputError naming `what` otherwise.
Pose2 ToPose(const std::vector<double>& v, const char* what);
/// events.csv's rows as dicts: t, kind, node, detail.
py::list EventList(const std::vector<NavigationEvent>& events);

/// The bindings of each library, in the order module.cc calls them.
void DefineModel(py::module_& m);           ///< Robot, State, Plant, model_inspect
void DefineIntegrators(py::module_& m);     ///< Integrator, integrator_names
void DefineControl(py::module_& m);         ///< the controllers, run_closed_loop
void DefinePlanning(py::module_& m);        ///< Roadmap
void DefineIdentification(py::module_& m);  ///< run_excitation, identify
void DefineStudies(py::module_& m);         ///< run_accuracy ... run_navigation

}  // namespace mobman::python

#endif  // MOBMAN_PYTHON_BINDINGS_H_
