// `mobman navigate`: the paper's navigation experiment end to end (one run
// directory with trajectory, events, scene, configuration, summary with the
// paper's checks, and figures). See docs/navigation.md.
#ifndef MOBMAN_STUDIES_NAVIGATE_H_
#define MOBMAN_STUDIES_NAVIGATE_H_

#include <nlohmann/json.hpp>
#include <string>

#include "commands.h"

namespace mobman {

/// The command line of `mobman navigate`.
struct NavigateArgs {
  RobotFiles files;
  std::string scenario;  ///< empty: the shipped Section 5 scenario
  std::string out = "runs/navigate";
  bool out_given = false;
  bool force = false;
  std::string roadmap;  ///< load instead of learning
  std::string planner;  ///< overrides run.planner
  long seed = -1;       ///< >= 0: overrides sonar.seed and closed_loop.seed
  double t_max = -1;    ///< > 0: overrides run.t_max [s]
  bool no_plots = false;
  bool quiet = false;
  /// After the run, one run per paper check of a variant designed to break
  /// it (summary.json negative_controls; docs/navigation.md).
  bool negative_controls = false;
};

/// Where `mobman navigate` wrote its run and its summary.
struct NavigateOutcome {
  std::string dir;
  nlohmann::ordered_json summary;
  nlohmann::ordered_json resources;  ///< as in resources.json
};

/// Runs one navigation study and writes its run directory. Throws
/// InputError for bad input before anything runs.
NavigateOutcome RunNavigate(const NavigateArgs& args);

}  // namespace mobman

#endif  // MOBMAN_STUDIES_NAVIGATE_H_
