// `mobman navigate`'s result as its files: summary.json with the paper's
// checks and negative controls, events.csv and scene.json (docs/navigation.md,
// "Outputs"). The program and the Python module use it.
#ifndef MOBMAN_STUDIES_NAVIGATE_REPORT_H_
#define MOBMAN_STUDIES_NAVIGATE_REPORT_H_

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "navigate.h"
#include "navigation.h"
#include "paper_checks.h"

namespace mobman {

/// summary.json's keys of a run (without paper_checks and wall times).
nlohmann::ordered_json NavigationSummaryJson(const NavigationResult& r);

/// summary.json's paper_checks: each check's numbers, the paper's words,
/// pass, its criterion and a note where it differs from the paper.
nlohmann::ordered_json PaperChecksJson(const PaperChecksResult& checks);

/// summary.json's negative_controls[check] of one control: variant,
/// description, pass, status, time_simulated and the check's numbers.
nlohmann::ordered_json NegativeControlJson(const NavigateNegativeControl& control);

/// summary.json but its plots entry: the run's summary, paper_checks,
/// negative_controls and negative_controls_detected (if run), roadmap.
nlohmann::ordered_json NavigateSummaryJson(const NavigateResult& result);

/// events.csv: t,kind,node,detail.
void WriteEvents(const std::string& path, const std::vector<NavigationEvent>& events);

/// scene.json: the resolved world of the run (the scenario's obstacles, the
/// moving obstacles' poses every 0.5 s up to t_end, the platform's
/// footprint, the labelled roadmap nodes and every node and edge the routes
/// used, with their blocked flags).
nlohmann::ordered_json SceneJson(const Scenario& s, const Polygon& footprint, const Roadmap& map,
                                 const std::vector<RoadmapQuery>& routes, double t_end);

/// Writes what the run produced but the trajectory (streamed by the caller)
/// and the figures into `dir`: events.csv, scene.json (with the routes and
/// `map`), negative_controls/VARIANT.fll for a variant with its own rules,
/// and summary.json (last; its plots entry `plots`). Throws OutputError.
void WriteNavigate(const NavigateResult& result, const PreparedNavigation& prepared,
                   const Roadmap& map, const std::string& dir, const std::string& plots);

}  // namespace mobman

#endif  // MOBMAN_STUDIES_NAVIGATE_REPORT_H_
