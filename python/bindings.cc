// The helpers the bindings share (bindings.h).
#include "bindings.h"

#include <cmath>

namespace mobman::python {

py::object ToPython(const nlohmann::ordered_json& j) {
  switch (j.type()) {
    case nlohmann::ordered_json::value_t::object: {
      py::dict d;
      for (const auto& [key, value] : j.items()) d[py::str(key)] = ToPython(value);
      return std::move(d);
    }
    case nlohmann::ordered_json::value_t::array: {
      py::list l;
      for (const auto& value : j) l.append(ToPython(value));
      return std::move(l);
    }
    case nlohmann::ordered_json::value_t::string:
      return py::str(j.get<std::string>());
    case nlohmann::ordered_json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case nlohmann::ordered_json::value_t::number_integer:
      return py::int_(j.get<std::int64_t>());
    case nlohmann::ordered_json::value_t::number_unsigned:
      return py::int_(j.get<std::uint64_t>());
    case nlohmann::ordered_json::value_t::number_float: {
      const double v = j.get<double>();
      if (!std::isfinite(v)) return py::none();
      return py::float_(v);
    }
    default:
      return py::none();
  }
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

PyPlant::PyPlant(const RobotDescription& robot, bool fixed_base, std::optional<double> payload,
                 bool friction, bool joint_stops) {
  PlantOptions o;
  o.fixed_base = fixed_base;
  o.payload_mass = payload.value_or(-1.0);
  o.enable_friction = friction;
  o.enable_joint_stops = joint_stops;
  plant = std::make_unique<Plant>(robot, o);
}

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

void CheckStateOf(const SimTK::System& system, const SimTK::State& s, const std::string& what) {
  const SimTK::State& d = system.getDefaultState();
  // The numbers of q, u and z are allocated at Stage::Model, which every
  // state a plant or an integrator hands out has reached.
  bool same =
      s.getSystemStage() >= SimTK::Stage::Model && s.getNumSubsystems() == d.getNumSubsystems();
  for (int k = 0; same && k < d.getNumSubsystems(); ++k) {
    const SimTK::SubsystemIndex i(k);
    same = s.getSubsystemName(i) == d.getSubsystemName(i) && s.getNQ(i) == d.getNQ(i) &&
           s.getNU(i) == d.getNU(i) && s.getNZ(i) == d.getNZ(i);
  }
  if (!same) {
    throw InputError(what + ": the state was made by another plant (" + std::to_string(s.getNQ()) +
                     " q, " + std::to_string(s.getNU()) + " u, " + std::to_string(s.getNZ()) +
                     " z; this plant's states have " + std::to_string(d.getNQ()) + ", " +
                     std::to_string(d.getNU()) + ", " + std::to_string(d.getNZ()) +
                     "): use this plant's default_state() or an integrator's state of it");
  }
}

void CheckState(const PyPlant& plant, const SimTK::State& state, const std::string& what) {
  CheckStateOf(plant.plant->system(), state, what);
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
  const Pose2 p{v[0], v[1], v[2]};
  if (const std::string problem = PoseProblem(p); !problem.empty()) {
    throw InputError(std::string(what) + ": " + problem);
  }
  return p;
}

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

}  // namespace mobman::python
