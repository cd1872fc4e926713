// `mobman sweep`'s sweep files: reading and resolving one into its points,
// each point's configuration, the random navigation worlds. sweep.h,
// docs/sweeps.md.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "accuracy.h"
#include "commands.h"
#include "mobman/model/data_directory.h"
#include "mobman/model/errors.h"
#include "mobman/model/format.h"
#include "mobman/model/input_limits.h"
#include "output.h"
#include "scenario.h"
#include "sweep.h"
#include "uub.h"
#include "yaml_config.h"

extern char** environ;

namespace mobman {

namespace fs = std::filesystem;

namespace {

// Input limits (docs/sweeps.md): a sweep larger than this is refused
// before anything runs, not left to exhaust the disk or the queue.
constexpr size_t kMaxPoints = limits::kMaxSweepPoints;

std::string Line(const YAML::Node& n) { return "line " + std::to_string(n.Mark().line + 1); }

std::string ReadText(const std::string& path, const std::string& who) {
  return ReadInputFile(path, who + ": base");
}

std::string Scalar(const YAML::Node& n) {
  YAML::Emitter e;
  e << n;
  return e.c_str();
}

std::string DefaultBase(const std::string& study) {
  if (study == "navigate") return DefaultNavigationScenarioPath();
  return DataDirectory() + "/configs/" + study + ".yaml";
}

std::vector<std::string> DefaultMetrics(const std::string& study) {
  if (study == "navigate") {
    return {"status",        "reached_goal",         "collisions", "time_to_goal",  "path_length",
            "min_clearance", "min_stability_margin", "replans",    "time_simulated"};
  }
  if (study == "accuracy") return {"complete", "runs", "failed_runs"};
  return {"complete",
          "trials",
          "passed",
          "failed",
          "numerical_failures",
          "worst_ultimate_error_over_bound",
          "theorem.verdict",
          "subsystems.arm_fixed_base.verdict",
          "negative_controls_detected"};
}

// Each part of a key "a.b+c.d" (a tied axis: its value goes into each).
std::vector<std::string> TiedKeys(const std::string& key) {
  std::vector<std::string> keys;
  for (size_t from = 0; from <= key.size();) {
    const size_t plus = std::min(key.find('+', from), key.size());
    keys.push_back(key.substr(from, plus - from));
    from = plus + 1;
  }
  return keys;
}

// Writes value at the dotted key of root (creating maps on the way).
void SetDotted(YAML::Node root, const std::string& key, const YAML::Node& value) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
  std::vector<YAML::Node> chain{root};
  for (size_t i = 0; i + 1 < parts.size(); ++i) chain.push_back(chain.back()[parts[i]]);
  // A clone: assigning the sweep file's own node merges that document's
  // whole node memory into root's, and every point's into it again (a
  // 100 x 100 grid took 0.12 s a point and growing; quadratic).
  chain.back()[parts.back()] = YAML::Clone(value);
}

}  // namespace

std::string Fnv1a(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  std::ostringstream os;
  os << std::hex << std::setw(16) << std::setfill('0') << h;
  return os.str();
}

std::pair<int, int> ParseShard(const std::string& text) {
  int k = 0, n = 0;
  char slash = 0, extra = 0;
  std::istringstream in(text);
  if (!(in >> k >> slash >> n) || slash != '/' || (in >> extra) || n < 1 || k < 1 || k > n) {
    throw InputError("--shard '" + text + "': expected K/N with 1 <= K <= N, e.g. 2/8");
  }
  return {k, n};
}

static SweepSpec LoadSweepUnguarded(const std::string& path);

SweepSpec LoadSweep(const std::string& path) {
  return YamlConfig::Guarded("sweep file '" + path + "'", [&] { return LoadSweepUnguarded(path); });
}

namespace {

using Grid = std::vector<std::pair<std::string, std::vector<YAML::Node>>>;

// A random draw: a key from its distribution.
struct Draw {
  std::string key, kind;
  double lo = 0, hi = 0;
  std::vector<YAML::Node> choices;
};

// study, base, args and metrics.
void ReadHeader(const YamlConfig& f, const YAML::Node& r, const std::string& where, SweepSpec* s) {
  if (!r["study"]) throw InputError(where + ": 'study' is missing (navigate, accuracy or uub)");
  f.Read(r, "study", &s->study, "");
  if (s->study != "navigate" && s->study != "accuracy" && s->study != "uub") {
    throw InputError(where + ", " + Line(r["study"]) + ": study '" + s->study +
                     "' is not one of navigate, accuracy, uub");
  }
  s->base = DefaultBase(s->study);
  if (r["base"]) {
    f.Read(r, "base", &s->base, "");
    if (fs::path(s->base).is_relative())
      s->base = (fs::path(s->source).parent_path() / s->base).string();
  }
  if (r["args"]) f.Read(r, "args", &s->args, "");
  s->metrics = DefaultMetrics(s->study);
  if (r["metrics"]) f.Read(r, "metrics", &s->metrics, "");
  // The options the sweep gives every run itself, in either of CLI11's
  // spellings ("--out x" and "--out=x"): given twice, every run would fail.
  for (const std::string& a : s->args) {
    for (const std::string reserved :
         {"--out", "--force", "--scenario", "--config", "--no-plots", "--quiet"}) {
      if (a == reserved || a.rfind(reserved + "=", 0) == 0) {
        throw InputError(where + ": args must not contain " + reserved +
                         " (the sweep sets it for every run)");
      }
    }
  }
}

// A swept key: dotted names (a.b.c), or several joined by '+' (a tied axis:
// one value written into each); no empty name.
void CheckKey(const std::string& key, const std::string& name, const std::string& where) {
  bool empty = key.empty() || key.back() == '.' || key.back() == '+';
  for (size_t i = 0; i < key.size(); ++i) {
    const bool sep = key[i] == '.' || key[i] == '+';
    if (sep && (i == 0 || key[i - 1] == '.' || key[i - 1] == '+')) empty = true;
  }
  if (empty) {
    throw InputError(where + ": " + name + " '" + key +
                     "' is not a key (expected dotted names such as closed_loop.rtol, or several "
                     "joined by '+' such as sonar.seed+closed_loop.seed)");
  }
}

// The grid: key -> list of values, the product in file order (last key fastest).
Grid ReadGrid(const YAML::Node& r, const std::string& where, SweepSpec* s) {
  Grid grid;
  const YAML::Node g = r["grid"];
  if (!g) return grid;
  if (!g.IsMap()) throw InputError(where + ", " + Line(g) + ": grid must map keys to lists");
  for (const auto& kv : g) {
    const std::string key = kv.first.as<std::string>();
    CheckKey(key, "grid key", where + ", " + Line(kv.first));
    if (!kv.second.IsSequence() || kv.second.size() == 0) {
      throw InputError(where + ", " + Line(kv.second) + ": grid." + key +
                       " must be a non-empty list of values");
    }
    std::vector<YAML::Node> values;
    for (const auto& v : kv.second) {
      if (!v.IsScalar()) {
        throw InputError(where + ", " + Line(v) + ": grid." + key +
                         " values must be numbers, strings or booleans");
      }
      values.push_back(v);
    }
    grid.emplace_back(key, values);
    s->grid_keys.push_back(key);
  }
  return grid;
}

// One random key: a choice from a list, or a range [low, high].
Draw ReadDraw(const std::string& key, const std::string& kind, const YAML::Node& range_node,
              const std::string& where) {
  Draw dr;
  dr.key = key;
  dr.kind = kind;
  CheckKey(key, "random." + kind + " key", where + ", " + Line(range_node));
  const std::string name = "random." + kind + "." + dr.key;
  if (dr.kind == "choice") {
    if (!range_node.IsSequence() || range_node.size() == 0)
      throw InputError(where + ", " + Line(range_node) + ": " + name + " must be a non-empty list");
    for (const auto& v : range_node) dr.choices.push_back(v);
    return dr;
  }
  std::vector<double> range;
  try {
    range = range_node.as<std::vector<double>>();
  } catch (const YAML::Exception&) {
  }
  if (range.size() != 2 || !(range[0] <= range[1]) || !std::isfinite(range[0]) ||
      !std::isfinite(range[1]) || (dr.kind == "log_uniform" && !(range[0] > 0))) {
    throw InputError(where + ", " + Line(range_node) + ": " + name +
                     " must be [low, high] with low <= high" +
                     (dr.kind == "log_uniform" ? " and low > 0" : ""));
  }
  dr.lo = range[0];
  dr.hi = range[1];
  return dr;
}

// Random draws: count points, each key from its distribution.
std::vector<Draw> ReadDraws(const YamlConfig& f, const YAML::Node& r, const std::string& where,
                            SweepSpec* s, int* count, std::uint64_t* seed) {
  std::vector<Draw> draws;
  const YAML::Node rn = r["random"];
  if (!rn) return draws;
  f.CheckKeys(rn, "random", {"count", "seed", "uniform", "log_uniform", "integer", "choice"});
  if (!rn["count"]) throw InputError(where + ", " + Line(rn) + ": random.count is missing");
  f.Read(rn, "count", count, "random");
  if (*count < 1)
    throw InputError(where + ": random.count = " + std::to_string(*count) + ", must be >= 1");
  f.Read(rn, "seed", seed, "random");
  for (const char* kind : {"uniform", "log_uniform", "integer", "choice"}) {
    const YAML::Node d = rn[kind];
    if (!d) continue;
    if (!d.IsMap())
      throw InputError(where + ", " + Line(d) + ": random." + kind + " must map keys to ranges");
    for (const auto& kv : d) {
      draws.push_back(ReadDraw(kv.first.as<std::string>(), kind, kv.second, where));
      s->random_keys.push_back(draws.back().key);
    }
  }
  return draws;
}

// worlds: random navigation worlds, and no key swept twice.
void ReadWorlds(const YamlConfig& f, const YAML::Node& r, const std::string& where, SweepSpec* s) {
  if (const YAML::Node w = r["worlds"]) {
    f.CheckKeys(w, "worlds", {"count", "seed"});
    if (s->study != "navigate") throw InputError(where + ": worlds: needs study: navigate");
    f.Read(w, "count", &s->worlds, "worlds");
    f.Read(w, "seed", &s->world_seed, "worlds");
    if (s->worlds < 1) throw InputError(where + ": worlds.count must be >= 1");
  }
  std::set<std::string> seen;
  for (const auto& k : s->grid_keys) {
    if (!seen.insert(k).second) throw InputError(where + ": key '" + k + "' is swept twice");
  }
  for (const auto& k : s->random_keys) {
    if (!seen.insert(k).second) throw InputError(where + ": key '" + k + "' is swept twice");
  }
}

// A random key's value for a point, from the point's generator.
SweepValue DrawValue(const Draw& d, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  YAML::Node v;
  if (d.kind == "uniform") {
    v = d.lo + (d.hi - d.lo) * unit(rng);
  } else if (d.kind == "log_uniform") {
    v = std::exp(std::log(d.lo) + (std::log(d.hi) - std::log(d.lo)) * unit(rng));
  } else if (d.kind == "integer") {
    v = long(std::floor(d.lo + (d.hi - d.lo + 1) * unit(rng)));
  } else {
    v = d.choices[std::min(d.choices.size() - 1, size_t(d.choices.size() * unit(rng)))];
  }
  std::string text = Scalar(v);
  if (d.kind == "uniform" || d.kind == "log_uniform") text = FormatNumber(v.as<double>(), 17);
  return {d.key, YAML::Load(text), text};
}

// Points: worlds (outermost) x grid x random draws.
void MakePoints(const Grid& grid, const std::vector<Draw>& draws, int count, std::uint64_t seed,
                const std::string& where, SweepSpec* s) {
  size_t n_grid = 1;
  for (const auto& g : grid) {
    n_grid *= g.second.size();
    if (n_grid > kMaxPoints) break;
  }
  const size_t per_world = n_grid * size_t(std::max(1, count));
  const size_t total = size_t(std::max(1, s->worlds)) * per_world;
  if (n_grid > kMaxPoints || total > kMaxPoints) {
    throw InputError(where + ": the sweep has more than " + std::to_string(kMaxPoints) +
                     " points (the limit; split it into several sweep files)");
  }
  // Each grid value's text once (emitting it for each of 100 000 points
  // took a second).
  std::vector<std::vector<std::string>> texts(grid.size());
  for (size_t i = 0; i < grid.size(); ++i) {
    for (const YAML::Node& v : grid[i].second) texts[i].push_back(Scalar(v));
  }
  for (size_t p = 0; p < total; ++p) {
    SweepPoint pt;
    pt.index = int(p);
    size_t rest = p;
    if (s->worlds > 0) pt.world = int(rest / per_world);
    rest %= per_world;
    size_t g = rest / size_t(std::max(1, count));
    std::vector<size_t> digit(grid.size());
    for (size_t i = grid.size(); i-- > 0;) {
      digit[i] = g % grid[i].second.size();
      g /= grid[i].second.size();
    }
    for (size_t i = 0; i < grid.size(); ++i) {
      const YAML::Node& v = grid[i].second[digit[i]];
      pt.values.push_back({grid[i].first, v, texts[i][digit[i]]});
    }
    // Each point draws from its own generator: (seed, point index).
    std::seed_seq seq{std::uint32_t(seed), std::uint32_t(seed >> 32), std::uint32_t(p)};
    std::mt19937_64 rng(seq);
    for (const Draw& d : draws) pt.values.push_back(DrawValue(d, rng));
    s->points.push_back(pt);
  }
}

// The fingerprint: everything that determines the points' results.
std::string Fingerprint(const SweepSpec& s, const std::string& base_text) {
  std::string all = s.study + "\n" + s.base + "\n" + base_text;
  for (const auto& a : s.args) all += a + "\n";
  for (const auto& m : s.metrics) all += m + "\n";
  all += std::to_string(s.worlds) + " " + std::to_string(s.world_seed) + "\n";
  for (const auto& pt : s.points) {
    all += std::to_string(pt.index) + " " + std::to_string(pt.world);
    for (const auto& v : pt.values) all += " " + v.key + "=" + v.text;
    all += "\n";
  }
  return Fnv1a(all);
}

}  // namespace

static SweepSpec LoadSweepUnguarded(const std::string& path) {
  YamlConfig f("sweep file", path);
  const YAML::Node& r = f.root();
  f.CheckKeys(r, "", {"study", "base", "args", "metrics", "grid", "random", "worlds"});
  SweepSpec s;
  s.source = path;
  const std::string where = "sweep file '" + path + "'";
  ReadHeader(f, r, where, &s);
  const Grid grid = ReadGrid(r, where, &s);
  int count = 0;
  std::uint64_t seed = 1;
  const std::vector<Draw> draws = ReadDraws(f, r, where, &s, &count, &seed);
  ReadWorlds(f, r, where, &s);
  MakePoints(grid, draws, count, seed, where, &s);
  // The base is read and parsed once: every point's configuration is a
  // copy of these nodes (100 000 points parsed it 100 000 times).
  const std::string base_text = ReadText(s.base, where);
  if (s.worlds == 0) s.base_root = LoadYaml(base_text, "sweep base '" + s.base + "'");
  s.fingerprint = Fingerprint(s, base_text);
  return s;
}

YAML::Node PointNode(const SweepSpec& spec, const SweepPoint& point) {
  YAML::Node root = point.world >= 0 ? YAML::Load(RandomWorldScenario(spec.world_seed, point.world))
                                     : YAML::Clone(spec.base_root);
  for (const SweepValue& v : point.values) {
    for (const std::string& key : TiedKeys(v.key)) SetDotted(root, key, v.value);
  }
  return root;
}

std::string PointConfiguration(const SweepSpec& spec, const SweepPoint& point) {
  return EmitConfiguration(PointNode(spec, point));
}

namespace {

// A value as flow YAML that can stand where a plain scalar stood, in a
// block or a flow mapping: emitted as the element of a flow sequence (so
// that a comma or a bracket in it is quoted) without the brackets.
std::string FlowText(const YAML::Node& value) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << YAML::Flow << YAML::BeginSeq << value << YAML::EndSeq;
  const std::string seq = e.c_str();
  if (!e.good() || seq.size() < 2 || seq.front() != '[' || seq.back() != ']' ||
      seq.find('\n') != std::string::npos) {
    throw std::logic_error("sweep: a value cannot be written in flow style: " + seq);
  }
  return seq.substr(1, seq.size() - 2);
}

}  // namespace

PointConfigurations::PointConfigurations(const SweepSpec& spec) : spec_(spec) {
  if (spec.worlds > 0) return;  // each world is its own base: PointNode
  work_ = YAML::Clone(spec.base_root);
  // The template: the base with a marker at every swept key, emitted once.
  YAML::Node marked = YAML::Clone(spec.base_root);
  const std::string tag = "mobman-sweep-value-" + spec.fingerprint + "-";
  const std::vector<SweepValue>& first = spec.points.front().values;
  for (size_t v = 0; v < first.size(); ++v) {
    for (const std::string& key : TiedKeys(first[v].key)) {
      // Ended by a dash: marker 1 is not the start of marker 10.
      slots_.push_back({v, tag + std::to_string(slots_.size()) + "-"});
      SetDotted(marked, key, YAML::Node(slots_.back().marker));
    }
  }
  const std::string text = EmitConfiguration(marked);
  std::vector<std::pair<size_t, Slot>> at;
  for (const Slot& s : slots_) {
    const size_t pos = text.find(s.marker);
    // A marker is a plain scalar of its own: it stands once in the text.
    if (pos == std::string::npos || text.find(s.marker, pos + 1) != std::string::npos) {
      throw std::logic_error("sweep: the configuration template lost marker " + s.marker);
    }
    at.push_back({pos, s});
  }
  std::sort(at.begin(), at.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  slots_.clear();
  size_t from = 0;
  for (const auto& [pos, s] : at) {
    pieces_.push_back(text.substr(from, pos - from));
    slots_.push_back(s);
    from = pos + s.marker.size();
  }
  pieces_.push_back(text.substr(from));
}

const YAML::Node& PointConfigurations::node(const SweepPoint& point) {
  if (spec_.worlds > 0) {
    work_ = PointNode(spec_, point);
    return work_;
  }
  // Every point sets the same keys: each overwrites the last one's values.
  for (const SweepValue& v : point.values) {
    for (const std::string& key : TiedKeys(v.key)) SetDotted(work_, key, v.value);
  }
  return work_;
}

std::string PointConfigurations::text(const SweepPoint& point) {
  if (spec_.worlds > 0) return PointConfiguration(spec_, point);
  std::string out = pieces_[0];
  for (size_t i = 0; i < slots_.size(); ++i) {
    const SweepValue& v = point.values[slots_[i].value];
    auto it = flow_.find(v.text);
    if (it == flow_.end()) it = flow_.emplace(v.text, FlowText(v.value)).first;
    out += it->second;
    out += pieces_[i + 1];
  }
  return out;
}

std::string EmitConfiguration(const YAML::Node& root) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << root;
  return std::string(e.c_str()) + "\n";
}

bool WorldSolvable(double width, double height, const std::vector<std::array<double, 4>>& rects,
                   const Eigen::Vector2d& start, const Eigen::Vector2d& goal, double radius) {
  // Free cells: centres at least `radius` from every rectangle and the
  // bounds, on a 2.5 cm grid; a 4-connected flood fill from the start.
  const double h = 0.025;
  const int nx = int(std::ceil(width / h)), ny = int(std::ceil(height / h));
  auto free_at = [&](int i, int j) {
    const double x = (i + 0.5) * h, y = (j + 0.5) * h;
    if (x < radius || y < radius || x > width - radius || y > height - radius) return false;
    for (const auto& r : rects) {
      const double dx = std::max({r[0] - x, 0.0, x - r[2]});
      const double dy = std::max({r[1] - y, 0.0, y - r[3]});
      if (dx * dx + dy * dy < radius * radius) return false;
    }
    return true;
  };
  auto cell = [&](const Eigen::Vector2d& p) {
    return std::make_pair(std::clamp(int(p.x() / h), 0, nx - 1),
                          std::clamp(int(p.y() / h), 0, ny - 1));
  };
  const auto [si, sj] = cell(start);
  const auto [gi, gj] = cell(goal);
  if (!free_at(si, sj) || !free_at(gi, gj)) return false;
  std::vector<char> seen(size_t(nx) * ny, 0);
  std::vector<std::pair<int, int>> queue{{si, sj}};
  seen[size_t(sj) * nx + si] = 1;
  for (size_t k = 0; k < queue.size(); ++k) {
    const auto [i, j] = queue[k];
    if (i == gi && j == gj) return true;
    const int di[] = {1, -1, 0, 0}, dj[] = {0, 0, 1, -1};
    for (int d = 0; d < 4; ++d) {
      const int a = i + di[d], b = j + dj[d];
      if (a < 0 || b < 0 || a >= nx || b >= ny || seen[size_t(b) * nx + a]) continue;
      seen[size_t(b) * nx + a] = 1;
      if (free_at(a, b)) queue.push_back({a, b});
    }
  }
  return false;
}

std::string RandomWorldScenario(std::uint64_t seed, int world) {
  std::seed_seq seq{std::uint32_t(seed), std::uint32_t(seed >> 32), std::uint32_t(world), 0x77u};
  std::mt19937_64 rng(seq);
  auto U = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  const double W = 12.0, H = 6.0, wall = 5.0;
  const double door_y = U(1.4, 4.6), door_w = U(0.9, 1.3);
  const double start_y = U(1.0, 5.0), goal_y = U(1.0, 5.0);
  std::ostringstream y;
  y.precision(6);
  y << "# random navigation world " << world << " of seed " << seed << " (mobman sweep worlds:)\n";
  y << "world:\n  bounds: [0, 0, " << W << ", " << H << "]\n  obstacles:\n";
  y << "    - name: wall_south\n      polygon: [[" << wall - 0.1 << ", 0], [" << wall + 0.1
    << ", 0], [" << wall + 0.1 << ", " << door_y - door_w / 2 << "], [" << wall - 0.1 << ", "
    << door_y - door_w / 2 << "]]\n";
  y << "    - name: wall_north\n      polygon: [[" << wall - 0.1 << ", " << door_y + door_w / 2
    << "], [" << wall + 0.1 << ", " << door_y + door_w / 2 << "], [" << wall + 0.1 << ", " << H
    << "], [" << wall - 0.1 << ", " << H << "]]\n";
  // Boxes that make narrow passages, kept off the start, the goal and the
  // doorway's mouths (1.2 m around each).
  const std::vector<Eigen::Vector2d> keep = {
      {1.0, start_y}, {W - 1.0, goal_y}, {wall - 0.8, door_y}, {wall + 0.8, door_y}};
  // A world is kept only if it is solvable: the start and the goal joined
  // by free space for the platform turning on the spot (WorldSolvable);
  // otherwise its boxes are drawn again (the same seed, the same worlds).
  struct Box {
    double cx, cy, sx, sy;
  };
  std::vector<Box> boxes;
  for (int draw = 0; draw < 50; ++draw) {
    boxes.clear();
    for (int attempt = 0; attempt < 60 && boxes.size() < 4; ++attempt) {
      const bool right = attempt % 3 != 0;
      const double cx = right ? U(6.5, 10.0) : U(1.8, 3.8), cy = U(0.8, 5.2);
      const double sx = U(0.4, 1.2), sy = U(0.4, 1.6);
      bool ok = true;
      for (const auto& k : keep) {
        ok = ok && (std::abs(k.x() - cx) > sx / 2 + 1.2 || std::abs(k.y() - cy) > sy / 2 + 1.2);
      }
      if (ok) boxes.push_back({cx, cy, sx, sy});
    }
    std::vector<std::array<double, 4>> rects = {{wall - 0.1, 0.0, wall + 0.1, door_y - door_w / 2},
                                                {wall - 0.1, door_y + door_w / 2, wall + 0.1, H}};
    for (const Box& b : boxes) {
      rects.push_back({b.cx - b.sx / 2, b.cy - b.sy / 2, b.cx + b.sx / 2, b.cy + b.sy / 2});
    }
    if (WorldSolvable(W, H, rects, {1.0, start_y}, {W - 1.0, goal_y}, kRandomWorldRobotRadius)) {
      break;
    }
  }
  for (size_t b = 0; b < boxes.size(); ++b) {
    const Box& x = boxes[b];
    y << "    - name: box" << b << "\n      polygon: [[" << x.cx - x.sx / 2 << ", "
      << x.cy - x.sy / 2 << "], [" << x.cx + x.sx / 2 << ", " << x.cy - x.sy / 2 << "], ["
      << x.cx + x.sx / 2 << ", " << x.cy + x.sy / 2 << "], [" << x.cx - x.sx / 2 << ", "
      << x.cy + x.sy / 2 << "]]\n";
  }
  // Discs crossing the right room from south to north (or back) at random
  // times and speeds.
  y << "  moving:\n";
  const int movers = 1 + int(U(0.0, 2.0));
  for (int m = 0; m < movers; ++m) {
    const double x = U(6.5, 10.5), t0 = U(5.0, 60.0), speed = U(0.1, 0.3);
    const bool north = U(0.0, 1.0) < 0.5;
    const double y0 = north ? -0.5 : H + 0.5, y1 = north ? H + 0.5 : -0.5;
    y << "    - name: crossing" << m << "\n      radius: " << U(0.2, 0.35)
      << "\n      waypoints: [[0, " << x << ", " << y0 << ", 0], [" << t0 << ", " << x << ", " << y0
      << ", 0], [" << t0 + (H + 1.0) / speed << ", " << x << ", " << y1 << ", 0]]\n";
  }
  y << "roadmap:\n  nodes: 500\n  seed: " << (seed * 1000 + std::uint64_t(world)) % 100000 + 1
    << "\n";
  y << "query:\n  start: [1.0, " << start_y << ", 0.0]\n  goal: [" << W - 1.0 << ", " << goal_y
    << ", 0.0]\n";
  y << "sonar:\n  count: 16\n  beam_width: 0.26\n  max_range: 3.0\n  noise_sd: 0.01\n  rate: "
       "10\n  seed: "
    << world + 1 << "\n";
  y << "platform:\n  max_speed: 0.3\n";
  y << "navigator:\n  memory_radius: 0.4\n";
  y << "run:\n  dt: 0.05\n  t_max: 300\n";
  return y.str();
}

}  // namespace mobman
