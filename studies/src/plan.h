// `mobman plan`: a scenario's roadmap query, its smoothed Reeds-Shepp path
// and, with --simulate, the route driven on a kinematic platform by the
// scenario's local planner. docs/planning.md.
#ifndef MOBMAN_STUDIES_PLAN_H_
#define MOBMAN_STUDIES_PLAN_H_

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "commands.h"
#include "mobman/model/robot_description.h"
#include "mobman/planning/geometry.h"
#include "mobman/planning/local_planner.h"
#include "mobman/planning/navigation_supervisor.h"
#include "mobman/planning/navigator.h"
#include "mobman/planning/roadmap.h"
#include "output.h"
#include "scenario.h"

namespace mobman {

/// The command line of `mobman plan`.
struct PlanArgs {
  RobotFiles files;               ///< --robot, --actuation
  std::string scenario;           ///< empty: the shipped doorway scenario
  std::string out = "runs/plan";  ///< the run directory (--out)
  bool out_given = false;         ///< --out given: no runs/plan-N numbering
  bool force = false;             ///< write into a non-empty run directory
  std::string roadmap;            ///< load instead of learning
  bool no_plots = false;          ///< skip plan.png
  bool simulate = false;          ///< drive the route (--simulate)
  std::string planner;            ///< overrides run.planner
  int nodes = -1;                 ///< >= 0: overrides roadmap.nodes
  long seed = -1;                 ///< >= 0: overrides roadmap.seed
};

/// What a plan runs, resolved from its arguments and checked before
/// anything runs or is written.
struct PreparedPlan {
  Scenario scenario;                      ///< with the arguments' overrides
  RobotDescription robot;                 ///< the robot files' description
  Polygon footprint;                      ///< the platform's, grown by footprint_margin
  std::unique_ptr<LocalPlanner> planner;  ///< the scenario's (its rule file read)
};

/// Loads the scenario and the robot, applies the overrides, checks the
/// query and builds the local planner. Throws InputError.
PreparedPlan PreparePlan(const PlanArgs& args);

/// How RunPlan runs.
struct PlanOptions {
  bool simulate = false;  ///< drive the route with the local planner (if the query is solved)
  /// Where the roadmap came from ("learned" or its file): summary.json's
  /// roadmap.source.
  std::string roadmap_source = "learned";
  /// The learning's summary if learned: roadmap.components, complete, message.
  std::optional<LearnSummary> learn;
};

/// What one plan produced, without files.
struct PlanResult {
  RoadmapQuery query;                ///< the query via the scenario's labelled nodes
  std::vector<PathSample> path;      ///< the smoothed path, every 0.05 m (path.csv)
  std::optional<KinematicRun> run;   ///< the simulation, if asked and the query solved
  std::vector<RoadmapQuery> routes;  ///< the routes driven (the query's without a run)
  double t_end = 0.0;                ///< the scene's time span [s] (the run's, if any)
  /// summary.json but its plots entry: the query's status, lengths and
  /// expansions, roadmap and, with a run, simulation.
  nlohmann::ordered_json summary;
  /// query_ms and, with a run, simulation_wall_s and simulation_realtime_factor.
  nlohmann::ordered_json timings;
};

/// Answers the scenario's query on `map` (which the query and the run
/// change: blocked edges) and, if asked, drives the route with `planner`.
/// No file is read or written. A goal without a route is a result
/// (summary status), not an error.
PlanResult RunPlan(const Scenario& s, Roadmap* map, LocalPlanner* planner,
                   const PlanOptions& options = {});

/// The plan's tables: nodes.csv's, path.csv's and, with a run,
/// trajectory.csv's (empty without).
struct PlanTables {
  CsvTable nodes;       ///< the route's nodes: node, label, x, y, theta
  CsvTable path;        ///< the smoothed path: s, x, y, theta, direction
  CsvTable trajectory;  ///< the kinematic run: pose, speeds, clearance, the fuzzy signals
};

/// The tables of a result (`map` names the nodes' labels).
PlanTables MakePlanTables(const PlanResult& result, const Roadmap& map);

/// Writes nodes.csv, path.csv, with a run trajectory.csv and events.csv,
/// and scene.json into `dir` (the summary is the caller's: it waits for
/// the figures, which read these). Throws OutputError.
void WritePlan(const PlanResult& result, const Scenario& s, const Polygon& footprint,
               const Roadmap& map, const std::string& dir);

}  // namespace mobman

#endif  // MOBMAN_STUDIES_PLAN_H_
