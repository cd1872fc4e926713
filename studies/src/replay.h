// replay.html: a navigate run in 3-D in any browser, from the file system
// (docs/navigation.md, "Replay in a browser"). `mobman navigate` writes it
// beside its figures; `mobman view RUN_DIR` writes it for an existing run.
#ifndef MOBMAN_STUDIES_REPLAY_H_
#define MOBMAN_STUDIES_REPLAY_H_

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mobman/model/robot_description.h"

namespace mobman {

/// What the page shows of a run: read from its directory by
/// LoadReplayInputs, turned into the page by ReplayHtml.
struct ReplayInputs {
  std::string title;                 ///< the run directory's name
  RobotDescription robot;            ///< the run's robot (config.json's files, or the given ones)
  double link_radius = 0.06;         ///< the arm's capsules (the scenario's arm_link_radius) [m]
  std::vector<std::string> columns;  ///< of `records`: t, x, y, theta, ... (trajectory.csv's names)
  std::vector<std::vector<double>> records;  ///< every record of trajectory.csv, those columns
  nlohmann::json scene;                      ///< scene.json
  nlohmann::json summary;                    ///< summary.json
  /// events.csv's rows: t and its kind, node and detail.
  std::vector<std::pair<double, std::vector<std::string>>> events;
};

/// The page's data (the JSON embedded in it): the robot's links, joints and
/// wheels, the records, the scene, the summary, the events, and which
/// columns the side panel shows.
std::string ReplayDataJson(const ReplayInputs& in);

/// The self-contained page: kReplayPage with three.js and its OrbitControls
/// (their source text) and ReplayDataJson inlined.
std::string ReplayHtml(const ReplayInputs& in, const std::string& three_js,
                       const std::string& orbit_controls_js);

/// Reads a navigate run directory (trajectory.csv, scene.json,
/// summary.json, events.csv, config.json; the robot from config.json's
/// `robot` and `actuation`, or from `urdf` and `actuation` if given).
/// Throws InputError naming the file and what is wrong.
ReplayInputs LoadReplayInputs(const std::string& run_dir, const std::string& urdf = "",
                              const std::string& actuation = "");

/// events.csv's rows (t, kind, node, detail; RFC 4180 quoting), rows
/// without a finite t left out; none if the file is absent. Throws
/// InputError naming the file (unreadable, above the limits of a log).
std::vector<std::pair<double, std::vector<std::string>>> ReadReplayEvents(const std::string& path);

/// Where three.js and its OrbitControls are (Debian's libjs-three; the
/// environment's MOBMAN_THREE_JS_DIR overrides the directory).
std::string ThreeJsDirectory();

/// Writes `out` (default run_dir/replay.html) atomically from the run
/// directory. Throws InputError (a run directory or libjs-three missing, a
/// bad file) or OutputError (the disk refused it).
void WriteReplay(const std::string& run_dir, const std::string& out = "",
                 const std::string& urdf = "", const std::string& actuation = "");

/// WriteReplay(run_dir) for a run just made: "written", or "failed: <why>"
/// for its summary (and a warning on stderr); a viewer that cannot be
/// written never fails the run.
std::string WriteReplayOutcome(const std::string& run_dir);

/// The page's template (replay_page.cc).
extern const char* const kReplayPage;

}  // namespace mobman

#endif  // MOBMAN_STUDIES_REPLAY_H_
