// A planning scenario file (YAML): the world (static, moving and arm
// obstacles), the roadmap and its labelled nodes, the query, the sensors and
// the local planners' options. Read by `mobman plan` (and the navigation
// studies); every key maps onto an options struct of planning/, and an
// unknown key is an error naming the file, the line and the key.
#ifndef MOBMAN_STUDIES_SCENARIO_H_
#define MOBMAN_STUDIES_SCENARIO_H_

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "mobman/model/robot_description.h"
#include "mobman/planning/local_planner.h"
#include "mobman/planning/navigator.h"
#include "mobman/planning/roadmap.h"

namespace mobman {

struct Scenario {
  std::string source;  ///< the file it was read from ("built in" for the default)
  Scene scene;
  double footprint_margin = 0.0;  ///< grows the platform's box outline [m], >= 0
  RoadmapOptions roadmap;
  std::vector<std::pair<std::string, Pose2>> labels;  ///< labelled roadmap nodes, in file order
  Pose2 start, goal;
  UltrasonicOptions sonar;
  PlatformLimits platform;
  FuzzyBandOptions band;
  DwaOptions dwa;
  NavigatorOptions navigator;
  KinematicRunOptions run;
  std::string planner = "fuzzy-band";  ///< local planner: fuzzy-band | dwa
  /// Throws InputError naming the field (scene, options, start and goal finite).
  void validate() const;
};

/// Reads a scenario file. Throws InputError naming the file, line and key.
Scenario LoadScenario(const std::string& path);
/// The scenario shipped with mobman (studies/scenarios/doorway.yaml).
std::string DefaultScenarioPath();
/// The resolved scenario, every value, for config.json.
nlohmann::ordered_json ScenarioJson(const Scenario& s);
/// The platform's footprint from the robot description (the root link's
/// collision box), grown by the scenario's margin.
Polygon PlatformFootprint(const RobotDescription& robot, double margin);

}  // namespace mobman

#endif  // MOBMAN_STUDIES_SCENARIO_H_
