// The observations of Section 5 of the paper, checked on a navigation run:
// each as measured numbers, what the paper reports, and pass or fail
// (summary.json's paper_checks; docs/navigation.md).
#ifndef MOBMAN_STUDIES_PAPER_CHECKS_H_
#define MOBMAN_STUDIES_PAPER_CHECKS_H_

#include <cmath>
#include <string>
#include <vector>

#include "navigation.h"
#include "scenario.h"

namespace mobman {

/// Fig. 14: the platform slows down in the doorway (the longest stretch
/// driven in the narrow-passage mode before the band was first cut).
struct DoorwayCheck {
  double from = NAN;                 ///< the narrow passage's start [s]
  double to = NAN;                   ///< its end [s]
  double mean_speed = NAN;           ///< in it [m/s]
  double approach_mean_speed = NAN;  ///< over the 10 s before it [m/s]
  /// The median |v| while driving (|v| > 0.02 m/s) from the start to the
  /// doorway [m/s].
  double cruise_speed = NAN;
  double after_mean_speed = NAN;  ///< over the steady stretch after it [m/s]
  bool pass = false;              ///< mean_speed < 0.8 cruise_speed
  std::string note;               ///< where it differs from the paper (empty: nowhere)
};

/// Fig. 14: constant speed after the doorway.
struct SteadySpeedCheck {
  double from = NAN;        ///< 2 s after the doorway [s]
  double to = NAN;          ///< the band's cut (or the run's end) [s]
  double mean_speed = NAN;  ///< of |v| over it [m/s]
  double sd_speed = NAN;    ///< its standard deviation [m/s]
  double cv = NAN;          ///< sd / mean
  bool pass = false;        ///< at least 3 s long and cv < 0.15
  std::string note;         ///< where it differs from the paper (empty: nowhere)
};

/// Fig. 15: only the waist and the shoulder move while the platform drives.
struct ArmJointsCheck {
  long driving_samples = 0;              ///< recorded instants driving (|v| >= 0.02 m/s)
  double waist_shoulder_range = 0.0;     ///< the larger range of the two [rad]
  double other_joints_max_motion = 0.0;  ///< the other joints' largest |q - travel pose| [rad]
  int worst_other_joint = -1;            ///< its index (-1: none)
  bool pass = false;  ///< others within 0.02 rad, waist or shoulder through 0.05 rad
};

/// Section 5: meets the moving obstacle, returns to node E (the node it passed
/// last: E on the paper's route), replans.
struct ReturnCheck {
  double band_cut_at = NAN;   ///< the first band_separated event [s]
  std::string returned_to;    ///< the node of the first return after it
  double return_at = NAN;     ///< when it returned [s]
  double replanned_at = NAN;  ///< when it replanned [s]
  int replans = 0;            ///< replannings of the run
  bool pass = false;          ///< a cut, a return to the node passed last, a replanning
  std::string note;           ///< a return to another node, or to one that is not E
};

/// Figs. 16-19: reaches the goal without collision, stable throughout.
struct GoalCheck {
  bool reached_goal = false;                ///< the navigator arrived
  double time_to_goal = NAN;                ///< [s]
  int collisions = 0;                       ///< recorded instants in contact
  int arm_collisions = 0;                   ///< recorded instants with an arm link inside
  double min_clearance = NAN;               ///< the footprint's [m]
  double min_stability_margin = NAN;        ///< the ZMP's [m]
  double rest_stability_margin = NAN;       ///< the ZMP margin of the first sample [m]
  double stability_margin_over_rest = NAN;  ///< min / rest
  bool pass = false;  ///< reached, no collision of the platform or the arm, ratio >= 0.5
};

/// The observations of Section 5, each with its measured numbers and verdict.
struct PaperChecksResult {
  DoorwayCheck slows_in_doorway;                ///< Fig. 14
  SteadySpeedCheck steady_speed_after_doorway;  ///< Fig. 14
  ArmJointsCheck only_waist_and_shoulder_move;  ///< Fig. 15
  ReturnCheck returns_to_node_e_and_replans;    ///< Section 5
  GoalCheck goal_without_collision_stable;      ///< Figs. 16-19
  /// The checks' names in summary.json's order.
  static const std::vector<std::string>& Names();
  /// The verdict of the check `name` (one of Names(); throws InputError otherwise).
  bool pass(const std::string& name) const;
  int passed() const;  ///< how many pass
};

/// The paper's observations checked on a run and its recorded samples.
/// `footprint`: the platform's (the doorway is where it overlaps the
/// scenario's paper_checks.doorway).
PaperChecksResult EvaluatePaperChecks(const Scenario& s, const Polygon& footprint,
                                      const NavigationResult& r,
                                      const std::vector<NavigationSample>& samples);

/// A variant of a scenario designed to break one paper check (its negative
/// control, `navigate --negative-controls`).
struct PaperCheckVariant {
  std::string check;        ///< the key of paper_checks it must break
  std::string variant;      ///< its name
  std::string description;  ///< what it changes, and why that breaks the check
  Scenario scenario;        ///< the base scenario with the change
  /// Non-empty: the variant's platform rules (FLL); the caller writes them
  /// to a file and points scenario.band.rules at it.
  std::string rules_text;
};

/// One variant per paper check, in paper_checks' order. A variant's run
/// stops once its check is decided (run.t_max capped at 60 s for the
/// doorway, 50 s for the arm's joints, 70 s for the return, 30 s for the
/// stability margin).
std::vector<PaperCheckVariant> PaperCheckVariants(const Scenario& base);

/// The platform rule base `fll` with every speed of F_v the same (0.5 of
/// the maximum; the stop term stays 0): the fuzzy speed rule replaced by a
/// constant speed, the steering rules unchanged. Throws InputError if `fll`
/// has no F_v output.
std::string ConstantSpeedRules(const std::string& fll);

}  // namespace mobman

#endif  // MOBMAN_STUDIES_PAPER_CHECKS_H_
