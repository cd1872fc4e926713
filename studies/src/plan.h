// `mobman plan`: a scenario's roadmap query, its smoothed Reeds-Shepp path
// and, with --simulate, the route driven on a kinematic platform by the
// scenario's local planner. docs/planning.md.
#ifndef MOBMAN_STUDIES_PLAN_H_
#define MOBMAN_STUDIES_PLAN_H_

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "mobman/planning/geometry.h"
#include "mobman/planning/local_planner.h"
#include "mobman/planning/navigator.h"
#include "mobman/planning/roadmap.h"
#include "scenario.h"

namespace mobman {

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

/// Writes nodes.csv, path.csv, with a run trajectory.csv and events.csv,
/// and scene.json into `dir` (the summary is the caller's: it waits for
/// the figures, which read these). Throws OutputError.
void WritePlan(const PlanResult& result, const Scenario& s, const Polygon& footprint,
               const Roadmap& map, const std::string& dir);

}  // namespace mobman

#endif  // MOBMAN_STUDIES_PLAN_H_
