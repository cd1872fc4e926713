// `mobman sweep` and `mobman merge`: see sweep.h and docs/sweeps.md.
#include "sweep.h"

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

std::string StudyFlag(const std::string& study) {
  return study == "navigate" ? "--scenario" : "--config";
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

// Writes value at the dotted key of root (creating maps on the way).
void SetDotted(YAML::Node root, const std::string& key, const YAML::Node& value) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
  std::vector<YAML::Node> chain{root};
  for (size_t i = 0; i + 1 < parts.size(); ++i) chain.push_back(chain.back()[parts[i]]);
  chain.back()[parts.back()] = value;
}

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

// A cell as written: numbers and booleans as they are, text quoted.
std::string CsvText(const std::string& s) {
  if (s == "true" || s == "false") return s;
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  if (!s.empty() && end == s.c_str() + s.size()) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c == '\n' ? ' ' : c;
  }
  return out + "\"";
}

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    if (c == '\n') {
      out += ' ';
      continue;
    }
    out += c;
  }
  return out + "\"";
}

// summary.json's value at a dotted key, as a CSV cell ("" if absent).
std::string Cell(const nlohmann::json& summary, const std::string& key) {
  const nlohmann::json* j = &summary;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) {
    if (!j->is_object() || !j->contains(p)) return "";
    j = &(*j)[p];
  }
  if (j->is_string()) return Quote(j->get<std::string>());
  if (j->is_boolean()) return j->get<bool>() ? "true" : "false";
  if (j->is_number_integer()) return std::to_string(j->get<long long>());
  if (j->is_number()) return FormatNumber(j->get<double>(), 17);
  if (j->is_null()) return "nan";
  return Quote(j->dump());
}

}  // namespace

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

static SweepSpec LoadSweepUnguarded(const std::string& path) {
  YamlConfig f("sweep file", path);
  const YAML::Node& r = f.root();
  f.CheckKeys(r, "", {"study", "base", "args", "metrics", "grid", "random", "worlds"});
  SweepSpec s;
  s.source = path;
  const std::string where = "sweep file '" + path + "'";
  if (!r["study"]) throw InputError(where + ": 'study' is missing (navigate, accuracy or uub)");
  f.Read(r, "study", &s.study, "");
  if (s.study != "navigate" && s.study != "accuracy" && s.study != "uub") {
    throw InputError(where + ", " + Line(r["study"]) + ": study '" + s.study +
                     "' is not one of navigate, accuracy, uub");
  }
  s.base = DefaultBase(s.study);
  if (r["base"]) {
    f.Read(r, "base", &s.base, "");
    if (fs::path(s.base).is_relative()) s.base = (fs::path(path).parent_path() / s.base).string();
  }
  if (r["args"]) f.Read(r, "args", &s.args, "");
  s.metrics = DefaultMetrics(s.study);
  if (r["metrics"]) f.Read(r, "metrics", &s.metrics, "");
  // The options the sweep gives every run itself, in either of CLI11's
  // spellings ("--out x" and "--out=x"): given twice, every run would fail.
  for (const std::string& a : s.args) {
    for (const std::string reserved :
         {"--out", "--force", "--scenario", "--config", "--no-plots", "--quiet"}) {
      if (a == reserved || a.rfind(reserved + "=", 0) == 0) {
        throw InputError(where + ": args must not contain " + reserved +
                         " (the sweep sets it for every run)");
      }
    }
  }
  // The grid: key -> list of values, the product in file order (last key fastest).
  std::vector<std::pair<std::string, std::vector<YAML::Node>>> grid;
  if (const YAML::Node g = r["grid"]) {
    if (!g.IsMap()) throw InputError(where + ", " + Line(g) + ": grid must map keys to lists");
    for (const auto& kv : g) {
      const std::string key = kv.first.as<std::string>();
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
      s.grid_keys.push_back(key);
    }
  }
  // Random draws: count points, each key from its distribution.
  struct Draw {
    std::string key, kind;
    double lo = 0, hi = 0;
    std::vector<YAML::Node> choices;
  };
  std::vector<Draw> draws;
  int count = 0;
  std::uint64_t seed = 1;
  if (const YAML::Node rn = r["random"]) {
    f.CheckKeys(rn, "random", {"count", "seed", "uniform", "log_uniform", "integer", "choice"});
    if (!rn["count"]) throw InputError(where + ", " + Line(rn) + ": random.count is missing");
    f.Read(rn, "count", &count, "random");
    if (count < 1)
      throw InputError(where + ": random.count = " + std::to_string(count) + ", must be >= 1");
    f.Read(rn, "seed", &seed, "random");
    for (const char* kind : {"uniform", "log_uniform", "integer", "choice"}) {
      const YAML::Node d = rn[kind];
      if (!d) continue;
      if (!d.IsMap())
        throw InputError(where + ", " + Line(d) + ": random." + kind + " must map keys to ranges");
      for (const auto& kv : d) {
        Draw dr;
        dr.key = kv.first.as<std::string>();
        dr.kind = kind;
        const std::string name = std::string("random.") + kind + "." + dr.key;
        if (dr.kind == "choice") {
          if (!kv.second.IsSequence() || kv.second.size() == 0) {
            throw InputError(where + ", " + Line(kv.second) + ": " + name +
                             " must be a non-empty list");
          }
          for (const auto& v : kv.second) dr.choices.push_back(v);
        } else {
          std::vector<double> range;
          try {
            range = kv.second.as<std::vector<double>>();
          } catch (const YAML::Exception&) {
          }
          if (range.size() != 2 || !(range[0] <= range[1]) || !std::isfinite(range[0]) ||
              !std::isfinite(range[1]) || (dr.kind == "log_uniform" && !(range[0] > 0))) {
            throw InputError(where + ", " + Line(kv.second) + ": " + name +
                             " must be [low, high] with low <= high" +
                             (dr.kind == "log_uniform" ? " and low > 0" : ""));
          }
          dr.lo = range[0];
          dr.hi = range[1];
        }
        draws.push_back(dr);
        s.random_keys.push_back(dr.key);
      }
    }
  }
  if (const YAML::Node w = r["worlds"]) {
    f.CheckKeys(w, "worlds", {"count", "seed"});
    if (s.study != "navigate") throw InputError(where + ": worlds: needs study: navigate");
    f.Read(w, "count", &s.worlds, "worlds");
    f.Read(w, "seed", &s.world_seed, "worlds");
    if (s.worlds < 1) throw InputError(where + ": worlds.count must be >= 1");
  }
  std::set<std::string> seen;
  for (const auto& k : s.grid_keys) {
    if (!seen.insert(k).second) throw InputError(where + ": key '" + k + "' is swept twice");
  }
  for (const auto& k : s.random_keys) {
    if (!seen.insert(k).second) throw InputError(where + ": key '" + k + "' is swept twice");
  }
  // Points: worlds (outermost) x grid x random draws.
  size_t n_grid = 1;
  for (const auto& g : grid) {
    n_grid *= g.second.size();
    if (n_grid > kMaxPoints) break;
  }
  const size_t total = size_t(std::max(1, s.worlds)) * n_grid * size_t(std::max(1, count));
  if (n_grid > kMaxPoints || total > kMaxPoints) {
    throw InputError(where + ": the sweep has more than " + std::to_string(kMaxPoints) +
                     " points (the limit; split it into several sweep files)");
  }
  for (size_t p = 0; p < total; ++p) {
    SweepPoint pt;
    pt.index = int(p);
    size_t rest = p;
    const size_t per_world = n_grid * size_t(std::max(1, count));
    if (s.worlds > 0) pt.world = int(rest / per_world);
    rest %= per_world;
    size_t g = rest / size_t(std::max(1, count));
    std::vector<size_t> digit(grid.size());
    for (size_t i = grid.size(); i-- > 0;) {
      digit[i] = g % grid[i].second.size();
      g /= grid[i].second.size();
    }
    for (size_t i = 0; i < grid.size(); ++i) {
      const YAML::Node& v = grid[i].second[digit[i]];
      pt.values.push_back({grid[i].first, v, Scalar(v)});
    }
    // Each point draws from its own generator: (seed, point index).
    std::seed_seq seq{std::uint32_t(seed), std::uint32_t(seed >> 32), std::uint32_t(p)};
    std::mt19937_64 rng(seq);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (const Draw& d : draws) {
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
      YAML::Node exact = YAML::Load(text);
      pt.values.push_back({d.key, exact, text});
    }
    s.points.push_back(pt);
  }
  // The fingerprint: everything that determines the points' results.
  std::string all = s.study + "\n" + s.base + "\n" + ReadText(s.base, where);
  for (const auto& a : s.args) all += a + "\n";
  for (const auto& m : s.metrics) all += m + "\n";
  all += std::to_string(s.worlds) + " " + std::to_string(s.world_seed) + "\n";
  for (const auto& pt : s.points) {
    all += std::to_string(pt.index) + " " + std::to_string(pt.world);
    for (const auto& v : pt.values) all += " " + v.key + "=" + v.text;
    all += "\n";
  }
  s.fingerprint = Fnv1a(all);
  return s;
}

std::string PointConfiguration(const SweepSpec& spec, const SweepPoint& point) {
  YAML::Node root = point.world >= 0
                        ? YAML::Load(RandomWorldScenario(spec.world_seed, point.world))
                        : LoadYaml(ReadText(spec.base, "sweep"), "sweep base '" + spec.base + "'");
  for (const SweepValue& v : point.values) SetDotted(root, v.key, v.value);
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

namespace {

struct PointOutcome {
  int exit = -1;
  double wall_s = 0.0;
  std::string row;
};

std::string SelfPath() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw InputError("cannot find the mobman program (/proc/self/exe): " + ec.message());
  return p.string();
}

// The header of results.csv: names as RFC 4180 fields (a metric's name may
// hold a comma or a quote).
std::vector<std::string> Header(const SweepSpec& s) {
  std::vector<std::string> h = {"point"};
  if (s.worlds > 0) h.push_back("world");
  for (const auto& k : s.grid_keys) h.push_back(CsvField(k));
  for (const auto& k : s.random_keys) h.push_back(CsvField(k));
  h.push_back("exit_status");
  for (const auto& m : s.metrics) h.push_back(CsvField(m));
  return h;
}

std::string Join(const std::vector<std::string>& cells) {
  std::string out;
  for (size_t i = 0; i < cells.size(); ++i) out += (i ? "," : "") + cells[i];
  return out;
}

// Splits a results.csv line (quoted cells may hold commas).
std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::string cur;
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cur += "\"\"";
        ++i;
      } else {
        if (c == '"') quoted = false;
        cur += c;
      }
    } else if (c == ',') {
      cells.push_back(cur);
      cur.clear();
    } else {
      if (c == '"') quoted = true;
      cur += c;
    }
  }
  cells.push_back(cur);
  return cells;
}

// aggregate.csv: per combination of the grid's values, over the worlds and
// random draws: the number of runs, then per metric its mean, min and max
// (numbers; non-finite values left out) or its rate (true/false).
void WriteAggregate(const std::string& path, const SweepSpec& s,
                    const std::vector<std::vector<std::string>>& rows) {
  const size_t first_grid = s.worlds > 0 ? 2 : 1;
  const size_t first_metric = first_grid + s.grid_keys.size() + s.random_keys.size() + 1;
  std::map<std::vector<std::string>, std::vector<const std::vector<std::string>*>> groups;
  for (const auto& r : rows) {
    std::vector<std::string> key(r.begin() + long(first_grid),
                                 r.begin() + long(first_grid + s.grid_keys.size()));
    groups[key].push_back(&r);
  }
  // Each metric's kind from the cells: all true/false: a rate; else, if
  // any is a number: mean, min and max; text only: left out.
  enum Kind { kNone, kRate, kNumber };
  auto number = [](const std::string& c, double* v) {
    char* end = nullptr;
    *v = std::strtod(c.c_str(), &end);
    return !c.empty() && end == c.c_str() + c.size();
  };
  std::vector<Kind> kind(s.metrics.size(), kNone);
  for (size_t m = 0; m < s.metrics.size(); ++m) {
    bool all_bool = true, any = false, any_number = false;
    for (const auto& r : rows) {
      const std::string& c = r[first_metric + m];
      if (c.empty()) continue;
      any = true;
      double v;
      if (c != "true" && c != "false") all_bool = false;
      if (number(c, &v)) any_number = true;
    }
    kind[m] = !any ? kNone : all_bool ? kRate : any_number ? kNumber : kNone;
  }
  std::vector<std::string> header;
  for (const auto& k : s.grid_keys) header.push_back(CsvField(k));
  header.push_back("runs");
  header.push_back("run_errors");
  for (size_t m = 0; m < s.metrics.size(); ++m) {
    if (kind[m] == kRate) header.push_back(CsvField(s.metrics[m] + "_rate"));
    if (kind[m] == kNumber) {
      for (const char* stat : {"_mean", "_min", "_max", "_count"}) {
        header.push_back(CsvField(s.metrics[m] + stat));
      }
    }
  }
  AtomicFile f(path);
  f.stream() << Join(header) << "\n";
  for (const auto& [key, members] : groups) {
    std::vector<std::string> out(key);
    out.push_back(std::to_string(members.size()));
    int errors = 0;
    for (const auto* r : members) errors += std::atoi((*r)[first_metric - 1].c_str()) >= 2;
    out.push_back(std::to_string(errors));
    for (size_t m = 0; m < s.metrics.size(); ++m) {
      double sum = 0, lo = INFINITY, hi = -INFINITY;
      int n = 0, n_bool = 0, n_true = 0;
      for (const auto* r : members) {
        const std::string& c = (*r)[first_metric + m];
        double v = 0;
        if (c == "true" || c == "false") {
          ++n_bool;
          n_true += c == "true";
        } else if (number(c, &v) && std::isfinite(v)) {
          sum += v;
          lo = std::min(lo, v);
          hi = std::max(hi, v);
          ++n;
        }
      }
      if (kind[m] == kRate) out.push_back(n_bool ? FormatNumber(double(n_true) / n_bool, 17) : "");
      if (kind[m] == kNumber) {
        out.push_back(n ? FormatNumber(sum / n, 17) : "");
        out.push_back(n ? FormatNumber(lo, 17) : "");
        out.push_back(n ? FormatNumber(hi, 17) : "");
        out.push_back(std::to_string(n));
      }
    }
    f.stream() << Join(out) << "\n";
  }
  f.commit();
}

// Writes results.csv, aggregate.csv and sweep.json; returns sweep.json's
// content (written again with the figure's outcome).
nlohmann::ordered_json WriteResults(const std::string& dir, const SweepSpec& s,
                                    const std::vector<std::vector<std::string>>& rows,
                                    const std::string& shard, nlohmann::ordered_json extra) {
  AtomicFile f(dir + "/results.csv");
  f.stream() << Join(Header(s)) << "\n";
  for (const auto& r : rows) f.stream() << Join(r) << "\n";
  f.commit();
  WriteAggregate(dir + "/aggregate.csv", s, rows);
  nlohmann::ordered_json j = {{"sweep", s.source},
                              {"fingerprint", s.fingerprint},
                              {"study", s.study},
                              {"base", s.worlds > 0 ? "random worlds" : s.base},
                              {"points_in_sweep", s.points.size()},
                              {"shard", shard},
                              {"grid_keys", s.grid_keys},
                              {"random_keys", s.random_keys},
                              {"metrics", s.metrics},
                              {"rows", rows.size()}};
  for (auto& [k, v] : extra.items()) j[k] = v;
  j["plots"] = "pending";
  j = WithProvenance(j);
  WriteJson(dir + "/sweep.json", j);
  return j;
}

// Draws sweep.png and records the outcome in sweep.json.
void PlotSweep(const std::string& dir, bool no_plots, nlohmann::ordered_json sweep_json) {
  sweep_json["plots"] = no_plots ? "skipped (--no-plots)" : RunPlotScript("plot_sweep.py", dir);
  WriteJson(dir + "/sweep.json", sweep_json);
}

struct SweepArgs {
  std::string file, out = "runs/sweep", shard = "1/1";
  bool out_given = false, force = false, quiet = false, dry_run = false, no_plots = false;
  int jobs = 1;
};

void RunSweep(const SweepArgs& a) {
  const ResourceMeter meter;
  const auto t0 = std::chrono::steady_clock::now();
  const SweepSpec s = LoadSweep(a.file);
  const auto [k, n] = ParseShard(a.shard);
  if (a.jobs < 1) throw InputError("--jobs = " + std::to_string(a.jobs) + ", must be >= 1");
  std::vector<const SweepPoint*> mine;
  for (const auto& p : s.points) {
    if (p.index % n == k - 1) mine.push_back(&p);
  }
  // Every point's configuration is written and read back by the study's own
  // reader before anything runs: a bad key or value stops the sweep here.
  const std::string dir = PrepareRunDirectory(a.out, a.out_given, a.force);
  fs::create_directories(dir + "/configs");
  std::vector<std::string> files;
  for (const SweepPoint* p : mine) {
    const std::string file = dir + "/configs/" + std::to_string(p->index) + ".yaml";
    {
      AtomicFile f(file);
      f.stream() << PointConfiguration(s, *p);
      f.commit();
    }
    try {
      if (s.study == "navigate") {
        LoadScenario(file);
      } else if (s.study == "accuracy") {
        LoadAccuracyConfig(file).Validate();
      } else {
        LoadUubConfig(file).Validate();
      }
    } catch (const InputError& e) {
      std::string values;
      for (const auto& v : p->values) values += " " + v.key + "=" + v.text;
      throw InputError("sweep file '" + s.source + "', point " + std::to_string(p->index) + " (" +
                       (values.empty() ? std::string(" base") : values) + " ): " + e.what());
    }
    files.push_back(file);
  }
  if (a.dry_run) {
    std::cout << "sweep (dry run): " << s.points.size() << " points in the sweep, " << mine.size()
              << " in shard " << k << "/" << n << ", every configuration valid; written to " << dir
              << "/configs" << std::endl;
    return;
  }
  fs::create_directories(dir + "/points");
  fs::create_directories(dir + "/logs");
  const std::string self = SelfPath();
  std::vector<std::vector<std::string>> rows(mine.size());
  std::vector<double> walls(mine.size(), 0.0);
  std::atomic<size_t> next{0};
  std::mutex print;
  size_t done = 0;
  auto worker = [&] {
    for (size_t i = next++; i < mine.size(); i = next++) {
      const SweepPoint& p = *mine[i];
      const std::string out = dir + "/points/" + std::to_string(p.index);
      std::vector<std::string> argv = {self,    s.study, StudyFlag(s.study), files[i],
                                       "--out", out,     "--no-plots",       "--quiet"};
      argv.insert(argv.end(), s.args.begin(), s.args.end());
      const auto ts = std::chrono::steady_clock::now();
      const int exit = RunProgram(argv, dir + "/logs/" + std::to_string(p.index) + ".log");
      walls[i] = std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count();
      // Metrics are summary.json keys; the machine's measurements (wall
      // times, peak memory) are looked up in resources.json.
      nlohmann::json summary = nlohmann::json::object();
      for (const char* file : {"/resources.json", "/summary.json"}) {
        try {
          std::ifstream in(out + file);
          if (in) summary.update(nlohmann::json::parse(in));
        } catch (const nlohmann::json::exception&) {
        }
      }
      std::vector<std::string> row = {std::to_string(p.index)};
      if (s.worlds > 0) row.push_back(std::to_string(p.world));
      for (const auto& v : p.values) row.push_back(CsvText(v.text));
      row.push_back(std::to_string(exit));
      for (const auto& m : s.metrics) row.push_back(Cell(summary, m));
      rows[i] = row;
      std::lock_guard<std::mutex> lock(print);
      ++done;
      if (!a.quiet) {
        std::cout << "[" << done << "/" << mine.size() << "] point " << p.index << ": exit " << exit
                  << ", " << FormatNumber(walls[i], 3) << " s" << std::endl;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int j = 0; j < std::min<int>(a.jobs, int(mine.size())); ++j) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double busy = 0;
  for (double w : walls) busy += w;
  // Exit 0 or 1 is a result (1: the study's checks failed, the goal not
  // reached); 2 and above is a run that did not complete (bad input, a crash).
  int failed = 0;
  for (const auto& r : rows)
    failed += std::atoi(r[Header(s).size() - s.metrics.size() - 1].c_str()) >= 2;
  const nlohmann::ordered_json sweep_json = WriteResults(
      dir, s, rows, std::to_string(k) + "/" + std::to_string(n), {{"run_errors", failed}});
  nlohmann::ordered_json point_walls = nlohmann::ordered_json::object();
  for (size_t i = 0; i < mine.size(); ++i) point_walls[std::to_string(mine[i]->index)] = walls[i];
  WriteResources(dir, meter,
                 {{"jobs", a.jobs},
                  {"runs_wall_s_sum", busy},
                  {"parallel_speedup", wall > 0 ? busy / wall : NAN},
                  {"point_wall_s", point_walls}});
  PlotSweep(dir, a.no_plots, sweep_json);
  std::cout << "sweep: " << rows.size() << " runs (shard " << k << "/" << n << "), " << failed
            << " did not complete (exit status >= 2, see logs/); largest run's peak memory "
            << FormatNumber(meter.json()["children_peak_rss_mib"].get<double>(), 3)
            << " MiB; results in " << dir << "/results.csv" << std::endl;
  if (failed > 0) CommandStatus() = 1;
}

struct MergeArgs {
  std::vector<std::string> parts;
  std::string out = "runs/sweep-merged";
  bool out_given = false, force = false, no_plots = false;
};

void RunMerge(const MergeArgs& a) {
  if (a.parts.empty()) throw InputError("merge: give the part directories of one sweep");
  std::string fingerprint, sweep_file;
  int shards = -1;
  std::set<int> seen;
  std::map<int, std::string> rows;  // point index -> line
  std::string header;
  for (const std::string& part : a.parts) {
    nlohmann::json j;
    std::string fp, shard;
    try {
      if (!fs::exists(part + "/sweep.json"))
        throw InputError("merge: '" + part +
                         "/sweep.json' cannot be opened (not a sweep part, or not finished)");
      j = nlohmann::json::parse(ReadInputFile(part + "/sweep.json", "merge: sweep part"));
      fp = j.value("fingerprint", "");
      shard = j.value("shard", "");
      if (fingerprint.empty()) sweep_file = j.value("sweep", "");
    } catch (const nlohmann::json::exception& e) {
      throw InputError("merge: '" + part + "/sweep.json' is not a sweep part's: " + e.what());
    }
    const auto [k, n] = ParseShard(shard);
    if (fingerprint.empty()) {
      fingerprint = fp;
      shards = n;
    } else if (fp != fingerprint) {
      throw InputError("merge: '" + part + "' is a part of another sweep (fingerprint " + fp +
                       ", the first part's is " + fingerprint + ")");
    } else if (n != shards) {
      throw InputError("merge: '" + part + "' is shard " + std::to_string(k) + " of " +
                       std::to_string(n) + ", the first part's sweep has " +
                       std::to_string(shards) + " shards");
    }
    if (!seen.insert(k).second) {
      throw InputError("merge: shard " + std::to_string(k) + " is given twice ('" + part + "')");
    }
    std::ifstream in(part + "/results.csv");
    if (!in) throw InputError("merge: '" + part + "/results.csv' cannot be opened");
    std::string h;
    std::getline(in, h);
    if (header.empty()) header = h;
    if (h != header) throw InputError("merge: '" + part + "/results.csv' has other columns");
    for (std::string line; std::getline(in, line);) {
      if (line.empty()) continue;
      const std::string cell = SplitCsv(line)[0];
      char* end = nullptr;
      const long idx = std::strtol(cell.c_str(), &end, 10);
      if (cell.empty() || *end != '\0' || idx < 0 || idx > long(kMaxPoints)) {
        throw InputError("merge: '" + part + "/results.csv': a row's point '" + cell +
                         "' is not a point index");
      }
      if (!rows.emplace(idx, line).second) {
        throw InputError("merge: point " + std::to_string(idx) + " appears in two parts");
      }
    }
  }
  std::string missing;
  for (int k = 1; k <= shards; ++k) {
    if (!seen.count(k)) missing += (missing.empty() ? "" : ", ") + std::to_string(k);
  }
  if (!missing.empty()) {
    throw InputError("merge: shards " + missing + " of " + std::to_string(shards) +
                     " are missing; the merged table would be incomplete");
  }
  const SweepSpec s = LoadSweep(sweep_file);
  if (s.fingerprint != fingerprint) {
    throw InputError("merge: the sweep file '" + sweep_file +
                     "' has changed since the parts were run (fingerprint " + s.fingerprint +
                     ", the parts' " + fingerprint + ")");
  }
  const std::string dir = PrepareRunDirectory(a.out, a.out_given, a.force);
  std::vector<std::vector<std::string>> table;
  for (const auto& [idx, line] : rows) table.push_back(SplitCsv(line));
  PlotSweep(dir, a.no_plots, WriteResults(dir, s, table, "1/1", {{"merged_from", a.parts}}));
  std::cout << "merge: " << table.size() << " runs from " << a.parts.size() << " parts; results in "
            << dir << "/results.csv" << std::endl;
}

}  // namespace

void RegisterSweep(CLI::App& app) {
  auto a = std::make_shared<SweepArgs>();
  CLI::App* cmd = app.add_subcommand(
      "sweep",
      "Many runs of a study (navigate, accuracy, uub) over a grid and random draws of its "
      "configuration, from one sweep file; --jobs runs them in parallel, --shard K/N runs the "
      "K-th of N disjoint parts (merge them with mobman merge).");
  cmd->add_option("file", a->file, "sweep file (YAML; docs/sweeps.md)")->required();
  cmd->add_option("--out", a->out,
                  "sweep directory (default: runs/sweep, or the next free runs/sweep-N)");
  cmd->add_option("--jobs", a->jobs, "runs at a time (processes), default 1")
      ->check(Count(1, limits::kMaxJobs));
  cmd->add_option("--shard", a->shard, "run only part K of N (points with index % N == K - 1)");
  cmd->add_flag("--force", a->force, "write into an existing non-empty --out directory");
  cmd->add_flag("--quiet", a->quiet, "no progress lines");
  cmd->add_flag("--no-plots", a->no_plots, "do not draw sweep.png");
  cmd->add_flag("--dry-run", a->dry_run,
                "write and check every point's configuration, run nothing");
  cmd->callback([a, cmd] {
    SweepArgs args = *a;
    args.out_given = cmd->count("--out") > 0;
    RunSweep(args);
  });
  auto m = std::make_shared<MergeArgs>();
  CLI::App* mc = app.add_subcommand(
      "merge", "Combine the parts of a sharded sweep (their --out directories) into one table.");
  mc->add_option("parts", m->parts, "the parts' directories")->required();
  mc->add_option("--out", m->out, "merged directory (default: runs/sweep-merged)");
  mc->add_flag("--force", m->force, "write into an existing non-empty --out directory");
  mc->add_flag("--no-plots", m->no_plots, "do not draw sweep.png");
  mc->callback([m, mc] {
    MergeArgs args = *m;
    args.out_given = mc->count("--out") > 0;
    RunMerge(args);
  });
}

}  // namespace mobman
