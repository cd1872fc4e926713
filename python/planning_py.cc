// The planning library's bindings: the probabilistic roadmap of a scenario.
#include "bindings.h"
#include "mobman/planning/roadmap.h"
#include "scenario.h"

namespace mobman::python {

namespace {

// A roadmap learnt in a scenario's known map, with the scene it belongs to.
struct PyRoadmap {
  Scenario scenario;
  std::unique_ptr<Roadmap> map;
  LearnSummary learn;
};

}  // namespace

void DefinePlanning(py::module_& m) {
  py::class_<PyRoadmap>(m, "Roadmap", "The probabilistic roadmap in the Reeds-Shepp metric.")
      .def(py::init([](std::optional<std::string> scenario, std::optional<std::string> robot,
                       std::optional<std::string> actuation) {
             auto r = std::make_unique<PyRoadmap>();
             r->scenario = LoadScenario(scenario.value_or(DefaultNavigationScenarioPath()));
             const RobotDescription rd = LoadRobot(robot, actuation);
             RequirePlatform(rd, "roadmap");
             const Polygon footprint = PlatformFootprint(rd, r->scenario.footprint_margin);
             ReleasedGil release;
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
}

}  // namespace mobman::python
