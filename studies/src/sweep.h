// `mobman sweep` and `mobman merge`: many runs of a study (navigate,
// accuracy, uub) over a grid and random draws of its configuration's
// values, from one sweep file; local parallelism (--jobs) and disjoint
// shards (--shard K/N) for clusters, merged back into one table. See
// docs/sweeps.md.
#ifndef MOBMAN_STUDIES_SWEEP_H_
#define MOBMAN_STUDIES_SWEEP_H_

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace mobman {

/// One value of a swept key, as YAML (a number, a string or a boolean).
struct SweepValue {
  std::string key;   ///< dotted path in the study's configuration, e.g. closed_loop.rtol
  YAML::Node value;  ///< written into the configuration as is
  std::string text;  ///< as it appears in results.csv
};

/// One run of the sweep.
struct SweepPoint {
  int index = 0;                   ///< 0-based, stable: the same file gives the same points
  std::vector<SweepValue> values;  ///< the grid's, then the random draws'
  int world = -1;                  ///< random world number (worlds: only), else -1
};

/// The sweep file, resolved.
struct SweepSpec {
  std::string source;                ///< the sweep file
  std::string study;                 ///< navigate | accuracy | uub
  std::string base;                  ///< the study's configuration the values are written into
  std::vector<std::string> args;     ///< extra arguments of every run
  std::vector<std::string> metrics;  ///< summary.json keys (dotted) in results.csv
  std::vector<std::string> grid_keys, random_keys;
  int worlds = 0;  ///< random navigation worlds (navigate only), 0: none
  std::uint64_t world_seed = 1;
  std::vector<SweepPoint> points;
  /// The base configuration, parsed once (null with worlds:); points copy it.
  YAML::Node base_root;
  /// A hash of the resolved points and settings: the parts of one sweep
  /// agree on it, parts of different sweeps do not.
  std::string fingerprint;
};

/// FNV-1a 64 of the text, as 16 hexadecimal digits.
std::string Fnv1a(const std::string& text);

/// Reads and resolves a sweep file (grid x random draws, every random
/// value drawn from (seed, point index) so that shards and --jobs do not
/// change them). Throws InputError naming the file, the line and the key.
SweepSpec LoadSweep(const std::string& path);

/// The configuration file of one point: the base with the point's values
/// written in (or a random world for worlds:), as YAML text.
std::string PointConfiguration(const SweepSpec& spec, const SweepPoint& point);
/// The same configuration as nodes (a copy: the spec is not changed).
YAML::Node PointNode(const SweepSpec& spec, const SweepPoint& point);
/// A configuration's YAML text, numbers with 17 significant digits.
std::string EmitConfiguration(const YAML::Node& root);

/// Every point's configuration of one sweep, fast: the configuration as
/// nodes is a working copy of the base whose swept keys each point
/// overwrites (every point sets the same keys), and its text is the base
/// emitted once with a marker at each swept key, each marker replaced by the
/// point's value (each distinct value emitted once, in flow style). Both are
/// the same configuration as PointNode's (tests/studies/sweep_test.cc); a
/// 100 000-point sweep spent 1 ms a point copying, emitting and parsing.
/// Not thread-safe: one object per thread.
class PointConfigurations {
 public:
  /// Parses nothing: copies spec's base and emits its template once. spec
  /// must outlive the object.
  explicit PointConfigurations(const SweepSpec& spec);
  /// The point's configuration, valid until the next call.
  const YAML::Node& node(const SweepPoint& point);
  /// Its YAML text.
  std::string text(const SweepPoint& point);

 private:
  const SweepSpec& spec_;
  YAML::Node work_;
  struct Slot {
    size_t value;        ///< index in SweepPoint::values
    std::string marker;  ///< its place in the template
  };
  std::vector<Slot> slots_;
  std::vector<std::string> pieces_;          ///< template text between the markers
  std::map<std::string, std::string> flow_;  ///< a value's text -> its flow YAML
};

/// A random navigation world (seeded): two rooms joined by a doorway of
/// random position and width, boxes that make narrow passages, discs that
/// cross the right room at random times; start on the left, goal on the
/// right. YAML text of a scenario file.
std::string RandomWorldScenario(std::uint64_t seed, int world);

/// The platform's circumscribed radius in the random worlds (the default
/// RV-M1 platform's footprint, 0.345 m, and 5 cm to spare) [m].
inline constexpr double kRandomWorldRobotRadius = 0.4;

/// True if a disc of `radius` can move from start to goal in the width x
/// height world with these axis-aligned rectangles {x0, y0, x1, y1} (a
/// differential drive that turns on the spot needs no more): a flood fill
/// on a 2.5 cm grid. RandomWorldScenario keeps only solvable worlds.
bool WorldSolvable(double width, double height, const std::vector<std::array<double, 4>>& rects,
                   const Eigen::Vector2d& start, const Eigen::Vector2d& goal, double radius);

/// "K/N" with 1 <= K <= N; throws InputError naming --shard otherwise.
std::pair<int, int> ParseShard(const std::string& text);

/// The cells of one CSV row (each already a CSV field) joined by commas.
std::string JoinCsvRow(const std::vector<std::string>& cells);
/// Writes aggregate.csv of a sweep's rows (results.csv's cells): per
/// combination of the grid's values, the runs, the run errors and per
/// metric its rate or mean, min, max and count (docs/sweeps.md).
void WriteSweepAggregate(const std::string& path, const SweepSpec& s,
                         const std::vector<std::vector<std::string>>& rows);
/// sweep.json's all_runs: the same statistics over every run of the sweep.
nlohmann::ordered_json SweepAllRunsJson(const SweepSpec& s,
                                        const std::vector<std::vector<std::string>>& rows);

}  // namespace mobman

#endif  // MOBMAN_STUDIES_SWEEP_H_
