// The largest inputs mobman reads (docs/reliability.md#input-limits). A file
// beyond a limit is refused with one message naming it and the limit, before
// its size can exhaust the machine's memory; every reader reads at most its
// limit plus one byte, so a pipe or a device (/dev/zero) cannot hang it.
#ifndef MOBMAN_MODEL_INPUT_LIMITS_H_
#define MOBMAN_MODEL_INPUT_LIMITS_H_

#include <cstddef>
#include <ext/stdio_filebuf.h>
#include <istream>
#include <memory>
#include <string>

namespace YAML {
class Node;
}

namespace mobman::limits {

/// URDF, actuation, study configurations, scenarios, rule files, sweep
/// files, identified models: hand-written text, 16 MiB is far beyond any.
constexpr std::size_t kMaxTextFileBytes = std::size_t(16) << 20;
/// Motion logs (CSV).
constexpr std::size_t kMaxLogBytes = std::size_t(1) << 30;
constexpr long kMaxLogRows = 1000000;
constexpr std::size_t kMaxLogLineBytes = std::size_t(1) << 20;
/// Samples an identification uses: its memory grows by about 15 KiB per
/// sample (measured: docs/reliability.md), so 250000 samples take ~4 GiB.
constexpr long kMaxIdentificationSamples = 250000;
/// Saved roadmaps (JSON, ~0.4 KiB per node): the parsed document takes
/// about ten times the file's size.
constexpr std::size_t kMaxRoadmapBytes = std::size_t(512) << 20;
constexpr long kMaxRoadmapNodes = 1000000;
/// Points of one sweep.
constexpr long kMaxSweepPoints = 100000;
/// Recorded instants of one navigation run (run.t_max / record_interval):
/// every instant is kept for the paper checks (about 3 KiB each, so the
/// limit is about 1.5 GiB).
constexpr long kMaxNavigationRecords = 500000;
/// Sizes a configuration or an option sets directly
/// (`docs/reliability.md#input-limits`): each bounds memory or work that grows
/// with it, far above any real use.
constexpr long kMaxSonarRays = 1024;     ///< sonar.count
constexpr long kMaxHiddenUnits = 10000;  ///< hidden units (and inputs) of one MENN
constexpr long kMaxTrials = 100000;      ///< Monte Carlo trials of one study
constexpr long kMaxJobs = 64;            ///< threads or processes of one study
/// Samples per second of a controller or an excitation [Hz].
constexpr double kMaxSampleRate = 100000.0;
/// Samples of a log's uniform grid (its speeds and accelerations derived).
constexpr long kMaxLogSamples = 10000000;
/// ... and at most this many times the log's own samples (plus 1000): the
/// grid interpolates across a gap in the time column.
constexpr double kMaxResampleFactor = 4.0;
/// Simulated time of one run [s].
constexpr double kMaxSimulatedSeconds = 1e5;
/// Recorded instants or steps of one run (duration / interval).
constexpr long kMaxRecordedSamples = 1000000;
/// Mass of one link or of the payload [kg]: far beyond any robot a mobile
/// manipulator study models, small enough that Simbody computes with it
/// (1e300 kg makes its mass matrix overflow).
constexpr double kMaxMass = 1e5;
/// Links (and joints) of one robot file: a mobile manipulator has tens; the
/// plant's construction walks the tree recursively, so its depth is bounded
/// too.
constexpr long kMaxRobotLinks = 1000;
/// Obstacles of one world: every collision query, sonar ray and planner
/// check visits each, so a roadmap's learning grows with their number
/// (1000 boxes: `plan` 7.6 s; 5000: 41 s on the development machine).
constexpr long kMaxStaticObstacles = 1000;
constexpr long kMaxMovingObstacles = 100;
constexpr long kMaxArmObstacles = 1000;
/// Neighbours a roadmap node connects to (roadmap.neighbours): each is a
/// Reeds-Shepp path checked for collision, so learning grows with them
/// (the shipped scenario's 600 nodes: 10 neighbours 1.3 s, 100 5.0 s, 200
/// 10.3 s, 1000 22.6 s; 1e8 ran 57 s in OMPL's nearest-neighbour search).
constexpr long kMaxRoadmapNeighbours = 100;
/// Speed of a moving obstacle given by its velocity [m/s].
constexpr double kMaxObstacleSpeed = 100.0;
/// |coordinate| of a scenario's world [m].
constexpr double kMaxWorldExtent = 1e4;
/// |heading| of a pose a user gives (a scenario's start, goal and labels, a
/// roadmap file's nodes, Python's poses) [rad]: an angle is one of (-pi, pi]
/// plus whole turns, and 1000 rad keeps it to 1e-13 rad; OMPL's Reeds-Shepp
/// paths fail an assertion from about 1e10 rad.
constexpr double kMaxHeading = 1000.0;
/// Turning radius of the Reeds-Shepp paths (roadmap.turning_radius,
/// platform.turning_radius) [m]. A roadmap checks its edges in steps of
/// resolution / (1 + r_footprint / rho), and its paths are about 2 pi rho long
/// when the headings differ: outside this range one edge takes ~1e5 checks or
/// more (a radius of 1e-6 m or 1e6 m ran past a minute), and OMPL's path
/// computation fails an assertion at 1e-12 m.
constexpr double kMinTurningRadius = 0.01;
constexpr double kMaxTurningRadius = 100.0;

}  // namespace mobman::limits

namespace mobman {

/// An input file opened for reading: a regular file only (a directory, a
/// FIFO, a device or a socket is refused; a FIFO without a writer can no
/// longer block the open). Throws InputError naming `what` and the path.
class InputFile {
 public:
  InputFile(const std::string& path, const std::string& what);
  ~InputFile();
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;
  /// The file's bytes.
  std::istream& stream() { return in_; }

 private:
  std::unique_ptr<__gnu_cxx::stdio_filebuf<char>> buf_;
  std::istream in_{nullptr};
};

/// Reads the whole file `path` (`what` names it in messages: "scenario").
/// Throws InputError naming the file if it cannot be opened, cannot be read
/// or is larger than max_bytes.
std::string ReadInputFile(const std::string& path, const std::string& what,
                          std::size_t max_bytes = limits::kMaxTextFileBytes);

/// Parses YAML text (`where` names the file in messages: "scenario 'x.yaml'").
/// Throws InputError naming the file and the line for invalid YAML and for
/// a key given twice in one mapping (yaml-cpp silently keeps the first).
YAML::Node LoadYaml(const std::string& text, const std::string& where);

/// "16 MiB", "1 GiB", "512 KiB" or "N bytes", for messages.
std::string FormatBytes(std::size_t bytes);

}  // namespace mobman

#endif  // MOBMAN_MODEL_INPUT_LIMITS_H_
