// `mobman navigate`: the paper's navigation experiment end to end (one run
// directory with trajectory, events, scene, configuration, summary with the
// paper's checks, and figures). See docs/navigation.md.
#ifndef MOBMAN_STUDIES_NAVIGATE_H_
#define MOBMAN_STUDIES_NAVIGATE_H_

#include <nlohmann/json.hpp>
#include <string>

#include "commands.h"
#include "mobman/model/robot_description.h"
#include "mobman/planning/geometry.h"
#include "scenario.h"

namespace mobman {

/// The command line of `mobman navigate`.
struct NavigateArgs {
  RobotFiles files;                   ///< --robot, --actuation
  std::string scenario;               ///< empty: the shipped Section 5 scenario
  std::string out = "runs/navigate";  ///< the run directory (--out)
  bool out_given = false;             ///< --out given: no runs/navigate-N numbering
  bool force = false;                 ///< write into a non-empty run directory
  std::string roadmap;                ///< load instead of learning
  std::string planner;                ///< overrides run.planner
  long seed = -1;                     ///< >= 0: overrides sonar.seed and closed_loop.seed
  double t_max = -1;                  ///< > 0: overrides run.t_max [s]
  bool no_plots = false;              ///< skip the figures
  bool quiet = false;                 ///< no progress bar
  /// After the run, one run per paper check of a variant designed to break
  /// it (summary.json negative_controls; docs/navigation.md).
  bool negative_controls = false;
};

/// Where `mobman navigate` wrote its run and its summary.
struct NavigateOutcome {
  std::string dir;                   ///< the run directory
  nlohmann::ordered_json summary;    ///< as in summary.json
  nlohmann::ordered_json resources;  ///< as in resources.json
};

/// What a navigation study runs, resolved from its arguments and checked
/// before anything runs or is written.
struct PreparedNavigation {
  Scenario scenario;       ///< with the arguments' seed, t_max and planner, the task goal resolved
  RobotDescription robot;  ///< the robot files' description
  Polygon footprint;       ///< the platform's, grown by the scenario's footprint_margin
};

/// Loads the scenario and the robot, applies the arguments' overrides and
/// checks the query and the options against the robot. Throws InputError.
PreparedNavigation PrepareNavigation(const NavigateArgs& args);

/// Runs one navigation study and writes its run directory. Throws
/// InputError for bad input before anything runs.
NavigateOutcome RunNavigate(const NavigateArgs& args);

}  // namespace mobman

#endif  // MOBMAN_STUDIES_NAVIGATE_H_
