// The observations of Section 5 of the paper, checked on a navigation run:
// each as measured numbers, what the paper reports, and pass or fail
// (summary.json's paper_checks; docs/navigation.md).
#ifndef MOBMAN_STUDIES_PAPER_CHECKS_H_
#define MOBMAN_STUDIES_PAPER_CHECKS_H_

#include <nlohmann/json.hpp>
#include <vector>

#include "navigation.h"
#include "scenario.h"

namespace mobman {

/// slows_in_doorway, steady_speed_after_doorway, only_waist_and_shoulder_move,
/// returns_to_node_e_and_replans, goal_without_collision_stable.
nlohmann::ordered_json PaperChecks(const Scenario& s, const NavigationResult& r,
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
