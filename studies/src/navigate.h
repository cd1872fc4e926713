// `mobman navigate`: the paper's navigation experiment end to end (one run
// directory with trajectory, events, scene, configuration, summary with the
// paper's checks, and figures). See docs/navigation.md.
#ifndef MOBMAN_STUDIES_NAVIGATE_H_
#define MOBMAN_STUDIES_NAVIGATE_H_

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "commands.h"
#include "mobman/model/robot_description.h"
#include "mobman/planning/geometry.h"
#include "mobman/planning/roadmap.h"
#include "navigation.h"
#include "paper_checks.h"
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
  double t_max = -1;                  ///< overrides run.t_max [s] unless -1
  bool no_plots = false;              ///< skip the figures
  bool quiet = false;                 ///< no progress bar
  int jobs = 0;                       ///< negative controls in parallel; 0: one per core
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

/// One paper check's negative control (`navigate --negative-controls`): its
/// variant, the variant's run and the checks on it.
struct NavigateNegativeControl {
  PaperCheckVariant variant;  ///< the scenario (and rules, if any) that must break the check
  NavigationResult run;       ///< the variant's navigation
  PaperChecksResult checks;   ///< the paper's checks on the variant's run
  bool detected = false;      ///< its check failed on the variant, as it must
};

/// How RunNavigate runs, and what it reports while it runs.
struct NavigateRunOptions {
  /// After the run, one run per paper check of its variant (PaperCheckVariants).
  bool negative_controls = false;
  int jobs = 1;  ///< the negative controls' runs in parallel (threads), >= 1
  /// Where the roadmap came from ("learned" or its file): summary.json's
  /// roadmap.source.
  std::string roadmap_source = "learned";
  /// The learning's summary if learned: roadmap.complete and message.
  std::optional<LearnSummary> learn;
  /// The main run's trajectory columns when known (the program opens
  /// trajectory.csv with them); also kept in the result.
  std::function<void(const std::vector<std::string>&)> columns;
  /// Each sample of the main run as it is produced (the program streams
  /// it to trajectory.csv); also kept in the result.
  std::function<void(const NavigationSample&)> sample;
  std::function<void(double t)> progress;       ///< the main run's simulated time
  std::function<void(const std::string&)> log;  ///< one line per negative control started
};

/// What one navigation study produced, without files (navigate_report.h
/// makes its summary).
struct NavigateResult {
  NavigationResult run;                   ///< the main run: status, events, routes, counts
  std::vector<std::string> columns;       ///< trajectory.csv's header
  std::vector<NavigationSample> samples;  ///< trajectory.csv's rows (TrajectoryRow)
  PaperChecksResult checks;               ///< the paper's checks on the main run
  bool negative_controls_run = false;     ///< the negative controls were asked for
  std::vector<NavigateNegativeControl> negative_controls;  ///< in paper_checks' order
  /// The roadmap: where it came from ("learned" or its file), the learning's
  /// summary if learned, its size after the run.
  std::string roadmap_source = "learned";
  std::optional<LearnSummary> learn;  ///< the learning's summary (a learned roadmap)
  size_t roadmap_nodes = 0;           ///< nodes after the run
  size_t roadmap_edges = 0;           ///< edges after the run
  /// A negative control that its check passed, the run outside the
  /// certified envelope (or that envelope not applicable): printed, not failures.
  std::vector<std::string> warnings;
  double closed_loop_wall_s = 0.0;        ///< the main run's wall time [s]
  double negative_controls_wall_s = 0.0;  ///< the negative controls' wall time [s]
  /// Why the study is not a success (exit status 1), one line each: the
  /// goal not reached, anything touched (the platform or the arm), a paper
  /// check failed, a negative control its check passed. Empty: a success.
  std::vector<std::string> failures() const;
};

/// Runs the navigation study on a prepared scenario and robot and the
/// roadmap `map` (which the run's replanning changes: blocked edges): the
/// main run, the paper's checks on it and, if asked, the negative controls
/// (each on a copy of `map` as it was given). No file is read or written
/// but by the options' callbacks. Throws what RunNavigation throws.
NavigateResult RunNavigate(const PreparedNavigation& prepared, Roadmap* map,
                           const NavigateRunOptions& options = {});

/// `mobman navigate`: prepares, learns or loads the roadmap, runs the study
/// and writes its run directory. Throws InputError for bad input before
/// anything runs.
NavigateOutcome RunNavigateCommand(const NavigateArgs& args);

}  // namespace mobman

#endif  // MOBMAN_STUDIES_NAVIGATE_H_
