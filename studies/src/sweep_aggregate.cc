// A sweep's tables over its runs: aggregate.csv and sweep.json's all_runs
// (sweep.h, docs/sweeps.md).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>

#include "mobman/model/atomic_file.h"
#include "mobman/model/format.h"
#include "output.h"
#include "sweep.h"

namespace mobman {

namespace {

// What aggregate.csv and sweep.json's all_runs say of one metric over a
// group of runs: numbers (non-finite values left out) or true/false cells.
struct MetricStats {
  double sum = 0, lo = INFINITY, hi = -INFINITY;
  int n = 0, n_bool = 0, n_true = 0;
};

bool NumberCell(const std::string& c, double* v) {
  char* end = nullptr;
  *v = std::strtod(c.c_str(), &end);
  return !c.empty() && end == c.c_str() + c.size();
}

MetricStats StatsOf(const std::vector<const std::vector<std::string>*>& members, size_t column) {
  MetricStats st;
  for (const auto* r : members) {
    const std::string& c = (*r)[column];
    double v = 0;
    if (c == "true" || c == "false") {
      ++st.n_bool;
      st.n_true += c == "true";
    } else if (NumberCell(c, &v) && std::isfinite(v)) {
      st.sum += v;
      st.lo = std::min(st.lo, v);
      st.hi = std::max(st.hi, v);
      ++st.n;
    }
  }
  return st;
}

// Each metric's kind from the cells: all true/false: a rate; else, if any
// is a number: mean, min and max; text only: left out.
enum class MetricKind { kNone, kRate, kNumber };
std::vector<MetricKind> MetricKinds(const SweepSpec& s,
                                    const std::vector<std::vector<std::string>>& rows,
                                    size_t first_metric) {
  std::vector<MetricKind> kind(s.metrics.size(), MetricKind::kNone);
  for (size_t m = 0; m < s.metrics.size(); ++m) {
    bool all_bool = true, any = false, any_number = false;
    for (const auto& r : rows) {
      const std::string& c = r[first_metric + m];
      if (c.empty()) continue;
      any = true;
      double v;
      if (c != "true" && c != "false") all_bool = false;
      if (NumberCell(c, &v)) any_number = true;
    }
    kind[m] = !any         ? MetricKind::kNone
              : all_bool   ? MetricKind::kRate
              : any_number ? MetricKind::kNumber
                           : MetricKind::kNone;
  }
  return kind;
}

size_t FirstMetricColumn(const SweepSpec& s) {
  return (s.worlds > 0 ? 2 : 1) + s.grid_keys.size() + s.random_keys.size() + 1;
}

}  // namespace

std::string JoinCsvRow(const std::vector<std::string>& cells) {
  std::string out;
  for (size_t i = 0; i < cells.size(); ++i) out += (i ? "," : "") + cells[i];
  return out;
}

// aggregate.csv: per combination of the grid's values, over the worlds and
// random draws: the number of runs, then per metric its mean, min and max
// (numbers; non-finite values left out) or its rate (true/false).
void WriteSweepAggregate(const std::string& path, const SweepSpec& s,
                         const std::vector<std::vector<std::string>>& rows) {
  const size_t first_grid = s.worlds > 0 ? 2 : 1;
  const size_t first_metric = FirstMetricColumn(s);
  std::map<std::vector<std::string>, std::vector<const std::vector<std::string>*>> groups;
  for (const auto& r : rows) {
    std::vector<std::string> key(r.begin() + long(first_grid),
                                 r.begin() + long(first_grid + s.grid_keys.size()));
    groups[key].push_back(&r);
  }
  const std::vector<MetricKind> kind = MetricKinds(s, rows, first_metric);
  std::vector<std::string> header;
  for (const auto& k : s.grid_keys) header.push_back(CsvField(k));
  header.push_back("runs");
  header.push_back("run_errors");
  for (size_t m = 0; m < s.metrics.size(); ++m) {
    if (kind[m] == MetricKind::kRate) header.push_back(CsvField(s.metrics[m] + "_rate"));
    if (kind[m] == MetricKind::kNumber) {
      for (const char* stat : {"_mean", "_min", "_max", "_count"}) {
        header.push_back(CsvField(s.metrics[m] + stat));
      }
    }
  }
  AtomicFile f(path);
  f.stream() << JoinCsvRow(header) << "\n";
  for (const auto& [key, members] : groups) {
    std::vector<std::string> out(key);
    out.push_back(std::to_string(members.size()));
    int errors = 0;
    for (const auto* r : members) errors += std::atoi((*r)[first_metric - 1].c_str()) >= 2;
    out.push_back(std::to_string(errors));
    for (size_t m = 0; m < s.metrics.size(); ++m) {
      const MetricStats st = StatsOf(members, first_metric + m);
      if (kind[m] == MetricKind::kRate)
        out.push_back(st.n_bool ? FormatNumber(double(st.n_true) / st.n_bool, 17) : "");
      if (kind[m] == MetricKind::kNumber) {
        out.push_back(st.n ? FormatNumber(st.sum / st.n, 17) : "");
        out.push_back(st.n ? FormatNumber(st.lo, 17) : "");
        out.push_back(st.n ? FormatNumber(st.hi, 17) : "");
        out.push_back(std::to_string(st.n));
      }
    }
    f.stream() << JoinCsvRow(out) << "\n";
  }
  f.commit();
}

// sweep.json's all_runs: every metric over every run of the sweep (the
// sweep-wide extremes, e.g. the largest envelope any run used).
nlohmann::ordered_json SweepAllRunsJson(const SweepSpec& s,
                                        const std::vector<std::vector<std::string>>& rows) {
  const size_t first_metric = FirstMetricColumn(s);
  std::vector<const std::vector<std::string>*> all;
  for (const auto& r : rows) all.push_back(&r);
  const std::vector<MetricKind> kind = MetricKinds(s, rows, first_metric);
  nlohmann::ordered_json metrics = nlohmann::ordered_json::object();
  for (size_t m = 0; m < s.metrics.size(); ++m) {
    const MetricStats st = StatsOf(all, first_metric + m);
    if (kind[m] == MetricKind::kRate && st.n_bool)
      metrics[s.metrics[m]] = {{"rate", double(st.n_true) / st.n_bool}};
    if (kind[m] == MetricKind::kNumber && st.n) {
      metrics[s.metrics[m]] = {
          {"mean", st.sum / st.n}, {"min", st.lo}, {"max", st.hi}, {"count", st.n}};
    }
  }
  int errors = 0;
  for (const auto& r : rows) errors += std::atoi(r[first_metric - 1].c_str()) >= 2;
  return {{"runs", rows.size()}, {"run_errors", errors}, {"metrics", metrics}};
}

}  // namespace mobman
