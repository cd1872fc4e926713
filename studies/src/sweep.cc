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
#include "parallel.h"
#include "provenance.h"
#include "scenario.h"
#include "uub.h"
#include "yaml_config.h"

extern char** environ;

namespace mobman {

namespace fs = std::filesystem;

namespace {

std::string StudyFlag(const std::string& study) {
  return study == "navigate" ? "--scenario" : "--config";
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

// summary.json's value at a dotted key, as a CSV cell ("" if absent); a
// part of digits indexes an array (envelope.all.force.1).
std::string Cell(const nlohmann::json& summary, const std::string& key) {
  const nlohmann::json* j = &summary;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) {
    const bool index =
        !p.empty() && p.size() < 10 && p.find_first_not_of("0123456789") == std::string::npos;
    if (j->is_array() && index && std::stoul(p) < j->size()) {
      j = &(*j)[std::stoul(p)];
      continue;
    }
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

// Writes results.csv, aggregate.csv and sweep.json; returns sweep.json's
// content (written again with the figure's outcome).
nlohmann::ordered_json WriteResults(const std::string& dir, const SweepSpec& s,
                                    const std::vector<std::vector<std::string>>& rows,
                                    const std::string& shard, nlohmann::ordered_json extra) {
  AtomicFile f(dir + "/results.csv");
  f.stream() << JoinCsvRow(Header(s)) << "\n";
  for (const auto& r : rows) f.stream() << JoinCsvRow(r) << "\n";
  f.commit();
  WriteSweepAggregate(dir + "/aggregate.csv", s, rows);
  nlohmann::ordered_json j = {{"sweep", s.source},
                              {"fingerprint", s.fingerprint},
                              {"study", s.study},
                              {"base", s.worlds > 0 ? "random worlds" : s.base},
                              {"points_in_sweep", s.points.size()},
                              {"shard", shard},
                              {"grid_keys", s.grid_keys},
                              {"random_keys", s.random_keys},
                              {"metrics", s.metrics},
                              {"rows", rows.size()},
                              {"all_runs", SweepAllRunsJson(s, rows)}};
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

// The study's own reader and validation of one configuration.
void ValidateConfiguration(const std::string& study, const YamlConfig& file) {
  if (study == "navigate") {
    LoadScenarioFrom(file);
  } else if (study == "accuracy") {
    LoadAccuracyConfigFrom(file).Validate();
  } else {
    LoadUubConfigFrom(file).Validate();
  }
}

// One point's configuration file, written (synced later by the caller) and
// checked by the study's own reader. The reader checks the nodes the file
// was written from (parsing 100 000 files again cost 0.5 ms each); a point
// it refuses is read back from its file, so that the message names the
// file's own lines.
void WriteConfiguration(const SweepSpec& s, PointConfigurations& c, const SweepPoint& p,
                        const std::string& file) {
  {
    AtomicFile f(file);
    f.stream() << c.text(p);
    f.commit(AtomicFile::Sync::kCaller);
  }
  const std::string kind = s.study == "navigate" ? "scenario" : s.study + " configuration";
  try {
    try {
      ValidateConfiguration(s.study, YamlConfig(kind, file, c.node(p)));
    } catch (const InputError&) {
      ValidateConfiguration(s.study, YamlConfig(kind, file));
      throw;
    }
  } catch (const InputError& e) {
    std::string values;
    for (const auto& v : p.values) values += " " + v.key + "=" + v.text;
    throw InputError("sweep file '" + s.source + "', point " + std::to_string(p.index) + " (" +
                     (values.empty() ? std::string(" base") : values) + " ): " + e.what());
  }
}

// Every point's configuration, written and checked before anything runs: a
// bad key or value stops the sweep here. The points are shared among the
// machine's cores (the first refused point is the one reported, for any
// number of them), each thread with its own PointConfigurations; the files
// are synced to the disk once, at the end (an fsync each cost 0.3 ms).
std::vector<std::string> WriteConfigurations(const SweepSpec& s,
                                             const std::vector<const SweepPoint*>& mine,
                                             const std::string& dir) {
  fs::create_directories(dir + "/configs");
  std::vector<std::string> files(mine.size());
  const int threads = int(std::clamp(std::thread::hardware_concurrency(), 1u, 8u));
  std::mutex pool_mutex;
  std::vector<std::unique_ptr<PointConfigurations>> pool;
  ParallelFor(mine.size(), threads, [&](size_t i) {
    std::unique_ptr<PointConfigurations> c;
    {
      std::lock_guard<std::mutex> lock(pool_mutex);
      if (!pool.empty()) {
        c = std::move(pool.back());
        pool.pop_back();
      }
    }
    if (!c) c = std::make_unique<PointConfigurations>(s);
    files[i] = dir + "/configs/" + std::to_string(mine[i]->index) + ".yaml";
    WriteConfiguration(s, *c, *mine[i], files[i]);
    std::lock_guard<std::mutex> lock(pool_mutex);
    pool.push_back(std::move(c));
  });
  SyncFileSystem(dir + "/configs");
  return files;
}

// What a point's result depends on: its configuration file, the study, the
// sweep's extra arguments and the program that runs it. A finished point
// records it (points/N/sweep_point.json); a rerun with --force takes the
// point's results only if it matches.
std::string PointHash(const SweepSpec& s, const std::string& file) {
  std::string all = std::string(MobmanCommit()) + '\0' + s.study + '\0' +
                    ReadInputFile(file, "sweep point configuration");
  for (const std::string& arg : s.args) all += '\0' + arg;
  return Fnv1a(all);
}

// The exit status of the point's earlier run if it finished (0 or 1) with
// this hash and its summary is there; -1 otherwise.
int FinishedExit(const std::string& out, const std::string& hash) {
  try {
    if (!fs::exists(out + "/sweep_point.json") || !fs::exists(out + "/summary.json")) return -1;
    const auto j = nlohmann::json::parse(ReadInputFile(out + "/sweep_point.json", "sweep point"));
    const nlohmann::json& exit = j.at("exit");
    if (j.at("hash").get<std::string>() != hash) return -1;
    return exit == nlohmann::json(0) ? 0 : exit == nlohmann::json(1) ? 1 : -1;
  } catch (const std::exception&) {  // damaged: run it again
    return -1;
  }
}

// One point: the study run as its own process, and its results.csv row
// from its summary.json (the machine's measurements, wall times and peak
// memory, are looked up in resources.json). With `force` (the sweep's
// --force) a point that an earlier run of the same sweep finished with the
// same hash is resumed (its results taken, not run again: *resumed), any
// other is removed and run afresh, so that no earlier run's number is left;
// a run that did not complete (exit >= 2) has no metrics.
std::vector<std::string> RunPoint(const SweepSpec& s, const SweepPoint& p, const std::string& file,
                                  const std::string& dir, bool force, double* wall_s,
                                  bool* resumed) {
  const std::string out = dir + "/points/" + std::to_string(p.index);
  const std::string hash = PointHash(s, file);
  int exit = force ? FinishedExit(out, hash) : -1;
  *resumed = exit >= 0;
  *wall_s = 0.0;
  if (!*resumed) {
    std::error_code ec;
    fs::remove_all(out, ec);
    if (ec) throw OutputError("sweep: '" + out + "' cannot be removed: " + ec.message());
    std::vector<std::string> argv = {SelfPath(), s.study, StudyFlag(s.study), file,
                                     "--out",    out,     "--no-plots",       "--quiet"};
    argv.insert(argv.end(), s.args.begin(), s.args.end());
    const auto ts = std::chrono::steady_clock::now();
    exit = RunProgram(argv, dir + "/logs/" + std::to_string(p.index) + ".log");
    *wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count();
    if ((exit == 0 || exit == 1) && fs::exists(out + "/summary.json")) {
      WriteJson(out + "/sweep_point.json", {{"hash", hash}, {"exit", exit}});
    }
  }
  nlohmann::json summary = nlohmann::json::object();
  for (const char* name : {"/resources.json", "/summary.json"}) {
    if (exit >= 2) break;
    try {
      std::ifstream in(out + name);
      if (in) summary.update(nlohmann::json::parse(in));
    } catch (const nlohmann::json::exception&) {
    }
  }
  std::vector<std::string> row = {std::to_string(p.index)};
  if (s.worlds > 0) row.push_back(std::to_string(p.world));
  for (const auto& v : p.values) row.push_back(CsvText(v.text));
  row.push_back(std::to_string(exit));
  for (const auto& m : s.metrics) row.push_back(Cell(summary, m));
  return row;
}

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
  const std::string dir = PrepareRunDirectory(a.out, a.out_given, a.force);
  const std::vector<std::string> files = WriteConfigurations(s, mine, dir);
  if (a.dry_run) {
    std::cout << "sweep (dry run): " << s.points.size() << " points in the sweep, " << mine.size()
              << " in shard " << k << "/" << n << ", every configuration valid; written to " << dir
              << "/configs" << std::endl;
    return;
  }
  fs::create_directories(dir + "/points");
  fs::create_directories(dir + "/logs");
  std::vector<std::vector<std::string>> rows(mine.size());
  std::vector<double> walls(mine.size(), 0.0);
  std::vector<char> resumed(mine.size(), 0);
  std::mutex print;
  size_t done = 0;
  ParallelFor(mine.size(), std::min<int>(a.jobs, std::max<int>(1, int(mine.size()))),
              [&](size_t i) {
                bool r = false;
                rows[i] = RunPoint(s, *mine[i], files[i], dir, a.force, &walls[i], &r);
                resumed[i] = r;
                std::lock_guard<std::mutex> lock(print);
                ++done;
                if (!a.quiet) {
                  std::cout << "[" << done << "/" << mine.size() << "] point " << mine[i]->index
                            << ": exit " << rows[i][Header(s).size() - s.metrics.size() - 1] << ", "
                            << (r ? std::string("resumed (finished by an earlier run)")
                                  : FormatNumber(walls[i], 3) + " s")
                            << std::endl;
                }
              });
  const long resumed_points = std::count(resumed.begin(), resumed.end(), 1);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double busy = 0;
  for (double w : walls) busy += w;
  // Exit 0 or 1 is a result (1: the study's checks failed, the goal not
  // reached); 2 and above is a run that did not complete (bad input, a crash).
  int failed = 0;
  for (const auto& r : rows)
    failed += std::atoi(r[Header(s).size() - s.metrics.size() - 1].c_str()) >= 2;
  const nlohmann::ordered_json sweep_json =
      WriteResults(dir, s, rows, std::to_string(k) + "/" + std::to_string(n),
                   {{"run_errors", failed}, {"resumed_points", resumed_points}});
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

// A part's results.csv, each row checked against its sweep.json: as many
// rows as it says it wrote, every row with the header's fields and a point
// of this shard (index % n == k - 1, below points_in_sweep), into `rows`.
void ReadPartRows(const std::string& part, const nlohmann::json& j, int k, int n,
                  std::string* header, std::map<int, std::string>* rows) {
  const std::string where = "merge: '" + part + "/results.csv'";
  long points = 0, expected_rows = 0;
  try {
    // Whole numbers within the sweep limit, before any conversion (a float
    // beyond long's range would be undefined behaviour).
    for (const char* key : {"points_in_sweep", "rows"}) {
      const nlohmann::json& v = j.at(key);
      if (!v.is_number_integer() || v.get<double>() < 0 ||
          v.get<double>() > double(limits::kMaxSweepPoints)) {
        throw InputError("merge: '" + part + "/sweep.json': " + key + " = " + v.dump() +
                         ", expected a whole number from 0 to " +
                         std::to_string(limits::kMaxSweepPoints));
      }
    }
    points = j.at("points_in_sweep").get<long>();
    expected_rows = j.at("rows").get<long>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError("merge: '" + part + "/sweep.json' is not a sweep part's: " + e.what());
  }
  InputFile file(part + "/results.csv", "merge: sweep part's results");
  std::istream& in = file.stream();
  std::string h;
  std::getline(in, h);
  if (header->empty()) *header = h;
  if (h != *header) throw InputError(where + " has other columns");
  const size_t fields = SplitCsv(h).size();
  long count = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    ++count;
    const std::vector<std::string> cells = SplitCsv(line);
    const std::string cell = cells[0];
    char* end = nullptr;
    const long idx = std::strtol(cell.c_str(), &end, 10);
    if (cell.empty() || *end != '\0' || idx < 0 || idx >= points || idx % n != k - 1) {
      throw InputError(where + ": a row's point '" + cell + "' is not a point of shard " +
                       std::to_string(k) + "/" + std::to_string(n) + " of a sweep of " +
                       std::to_string(points) + " points");
    }
    if (cells.size() != fields) {
      throw InputError(where + ": the row of point " + cell + " has " +
                       std::to_string(cells.size()) + " fields, the header " +
                       std::to_string(fields) + " (a file cut short?)");
    }
    if (!rows->emplace(int(idx), line).second) {
      throw InputError("merge: point " + std::to_string(idx) + " appears in two parts");
    }
  }
  if (count != expected_rows) {
    throw InputError(where + " has " + std::to_string(count) + " rows, its sweep.json says " +
                     std::to_string(expected_rows) + " (a file cut short or edited?)");
  }
}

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
    ReadPartRows(part, j, k, n, &header, &rows);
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
  for (const SweepPoint& p : s.points) {
    if (!rows.count(p.index)) {
      throw InputError("merge: point " + std::to_string(p.index) +
                       " of the sweep is in no part's "
                       "results.csv; the merged table would be incomplete");
    }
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
