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

}  // namespace mobman

#endif  // MOBMAN_STUDIES_PAPER_CHECKS_H_
