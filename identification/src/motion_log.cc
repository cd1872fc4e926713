#include "mobman/identification/motion_log.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "mobman/model/errors.h"
#include "mobman/model/format.h"
#include "mobman/model/input_limits.h"

namespace mobman {

namespace {

std::string Trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream is(line);
  while (std::getline(is, field, ',')) out.push_back(Trim(field));
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

// One biquad section of a Butterworth low-pass (bilinear transform with the
// cut-off prewarped; Bristow-Johnson's cookbook form), direct form II
// transposed.
struct Biquad {
  double b0, b1, b2, a1, a2;
  Eigen::VectorXd Run(const Eigen::VectorXd& x) const {
    Eigen::VectorXd y(x.size());
    double z1 = 0.0, z2 = 0.0;
    for (int i = 0; i < x.size(); ++i) {
      const double out = b0 * x[i] + z1;
      z1 = b1 * x[i] - a1 * out + z2;
      z2 = b2 * x[i] - a2 * out;
      y[i] = out;
    }
    return y;
  }
};

std::vector<Biquad> Butterworth(int order, double cutoff_over_rate) {
  std::vector<Biquad> sections;
  const double w0 = 2.0 * M_PI * cutoff_over_rate;
  for (int k = 1; k <= order / 2; ++k) {
    // Pole pair k of the analog prototype: Q = 1 / (2 cos((2k - 1) pi / (2N))).
    const double q = 1.0 / (2.0 * std::cos((2.0 * k - 1.0) * M_PI / (2.0 * order)));
    const double alpha = std::sin(w0) / (2.0 * q);
    const double c = std::cos(w0);
    const double a0 = 1.0 + alpha;
    sections.push_back({(1.0 - c) / 2.0 / a0, (1.0 - c) / a0, (1.0 - c) / 2.0 / a0, -2.0 * c / a0,
                        (1.0 - alpha) / a0});
  }
  return sections;
}

// Forward-backward filtering with odd reflection at both ends (as scipy's
// filtfilt), each pass started from the first sample so a constant passes
// without a transient.
Eigen::VectorXd FiltFilt(const std::vector<Biquad>& f, const Eigen::VectorXd& x, int pad) {
  const int n = static_cast<int>(x.size());
  pad = std::min(pad, n - 1);
  Eigen::VectorXd ext(n + 2 * pad);
  for (int i = 0; i < pad; ++i) {
    ext[i] = 2.0 * x[0] - x[pad - i];
    ext[n + pad + i] = 2.0 * x[n - 1] - x[n - 2 - i];
  }
  ext.segment(pad, n) = x;
  auto pass = [&](Eigen::VectorXd v) {
    const double v0 = v[0];
    v.array() -= v0;
    for (const Biquad& b : f) v = b.Run(v);
    v.array() += v0;
    return v;
  };
  Eigen::VectorXd y = pass(ext);
  y.reverseInPlace();
  y = pass(y);
  y.reverseInPlace();
  return y.segment(pad, n);
}

// Linear interpolation of (tx, x) at the times tq (both increasing).
Eigen::VectorXd Interpolate(const Eigen::VectorXd& tx, const Eigen::VectorXd& x,
                            const Eigen::VectorXd& tq) {
  Eigen::VectorXd out(tq.size());
  int j = 0;
  for (int i = 0; i < tq.size(); ++i) {
    while (j + 2 < tx.size() && tx[j + 1] < tq[i]) ++j;
    const double w = std::clamp((tq[i] - tx[j]) / (tx[j + 1] - tx[j]), 0.0, 1.0);
    out[i] = (1.0 - w) * x[j] + w * x[j + 1];
  }
  return out;
}

}  // namespace

void LogOptions::Validate() const {
  if (!(derivative_cutoff_hz > 0) || !std::isfinite(derivative_cutoff_hz)) {
    throw InputError("Invalid option: log.derivative_cutoff_hz = " +
                     FormatNumber(derivative_cutoff_hz) + ", must be > 0");
  }
  if (filter_order < 2 || filter_order > 8 || filter_order % 2 != 0) {
    throw InputError("Invalid option: log.filter_order = " + std::to_string(filter_order) +
                     ", must be even and in 2..8");
  }
}

namespace {

// x resampled to the median step and filtered: the uniform times, the
// filtered samples and the step.
struct Uniform {
  Eigen::VectorXd t, x;
  double h = 0.0;
};

Uniform FilterUniform(const Eigen::VectorXd& t, const Eigen::VectorXd& x, const LogOptions& o,
                      const char* what) {
  o.Validate();
  const int n = static_cast<int>(t.size());
  if (n < 5 || x.size() != n) {
    throw InputError(std::string(what) + ": needs t and x of equal size >= 5, got " +
                     std::to_string(t.size()) + " and " + std::to_string(x.size()));
  }
  std::vector<double> steps(n - 1);
  for (int i = 0; i + 1 < n; ++i) steps[i] = t[i + 1] - t[i];
  std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
  Uniform u;
  u.h = steps[steps.size() / 2];
  // The uniform grid spans the log at its median step: one long gap, or
  // times in microseconds read as seconds, would make it enormous.
  if (!(u.h >= 1e-6)) {
    throw InputError("the median time step " + FormatNumber(u.h) +
                     " s is below 1e-6 s (a sampling rate above 1 MHz); are the times in seconds?");
  }
  const double grid = (t[n - 1] - t[0]) / u.h + 1.0;
  if (!(grid <= double(limits::kMaxLogSamples))) {
    throw InputError("t spans " + FormatNumber(t[n - 1] - t[0]) + " s, " + FormatNumber(grid) +
                     " samples at the median step of " + FormatNumber(u.h) +
                     " s, more than the limit of " + std::to_string(limits::kMaxLogSamples) +
                     " (docs/reliability.md#input-limits); is there a gap in the time column?");
  }
  // The grid interpolates across gaps: one much larger than the log itself
  // is made-up data (and a 9000 s gap in a 1 MB log took 114 s, 426 MiB).
  if (grid > limits::kMaxResampleFactor * double(n) + 1000.0) {
    int at = 0;
    for (int i = 1; i + 1 < n; ++i) {
      if (t[i + 1] - t[i] > t[at + 1] - t[at]) at = i;
    }
    throw InputError("the time column jumps by " + FormatNumber(t[at + 1] - t[at]) +
                     " s after t = " + FormatNumber(t[at]) +
                     " s: the uniform grid for the "
                     "derived speeds would have " +
                     FormatNumber(grid) + " samples for the " + std::to_string(n) +
                     " measured, more than " + FormatNumber(limits::kMaxResampleFactor) +
                     " times as many (docs/reliability.md#input-limits); split the log at the "
                     "gap, or give dq_<joint> and ddq_<joint>");
  }
  const double rate = 1.0 / u.h;
  if (!(o.derivative_cutoff_hz < 0.5 * rate)) {
    throw InputError("log.derivative_cutoff_hz = " + FormatNumber(o.derivative_cutoff_hz) +
                     " Hz is not below half the sampling rate (" + FormatNumber(0.5 * rate) +
                     " Hz)");
  }
  const int m = static_cast<int>(std::floor((t[n - 1] - t[0]) / u.h + 1e-9)) + 1;
  u.t = Eigen::VectorXd::LinSpaced(m, t[0], t[0] + (m - 1) * u.h);
  const Eigen::VectorXd xu = Interpolate(t, x, u.t);
  // Pad by three periods of the cut-off, as filtfilt pads by several time
  // constants of the filter.
  const double pad_samples = std::ceil(3.0 * rate / o.derivative_cutoff_hz);
  if (!(pad_samples <= double(limits::kMaxLogSamples))) {
    throw InputError("log.derivative_cutoff_hz = " + FormatNumber(o.derivative_cutoff_hz) +
                     " Hz needs a filter padding of " + FormatNumber(pad_samples) +
                     " samples, more than the limit of " + std::to_string(limits::kMaxLogSamples));
  }
  const int pad = static_cast<int>(pad_samples);
  u.x = FiltFilt(Butterworth(o.filter_order, o.derivative_cutoff_hz / rate), xu, pad);
  return u;
}

}  // namespace

Eigen::VectorXd FilteredDerivative(const Eigen::VectorXd& t, const Eigen::VectorXd& x,
                                   const LogOptions& o) {
  const Uniform u = FilterUniform(t, x, o, "FilteredDerivative");
  const int m = static_cast<int>(u.t.size());
  Eigen::VectorXd d(m);
  for (int i = 1; i + 1 < m; ++i) d[i] = (u.x[i + 1] - u.x[i - 1]) / (2 * u.h);
  d[0] = (u.x[1] - u.x[0]) / u.h;
  d[m - 1] = (u.x[m - 1] - u.x[m - 2]) / u.h;
  return Interpolate(u.t, d, t);
}

Eigen::VectorXd ZeroPhaseLowPass(const Eigen::VectorXd& t, const Eigen::VectorXd& x,
                                 const LogOptions& o) {
  const Uniform u = FilterUniform(t, x, o, "ZeroPhaseLowPass");
  return Interpolate(u.t, u.x, t);
}

namespace {

// std::getline with the limits of docs/reliability.md: a line longer than
// kMaxLogLineBytes (a file without line breaks, a binary file) and a file
// longer than kMaxLogBytes are refused before they fill the memory.
class LimitedLines {
 public:
  LimitedLines(std::istream& in, const std::string& where) : in_(in), where_(where) {}
  bool next(std::string* line) {
    line->clear();
    std::streambuf* sb = in_.rdbuf();
    for (;;) {
      int c = 0;
      try {
        c = sb->sbumpc();
      } catch (const std::ios_base::failure& e) {  // a read error (EIO: /proc/self/mem)
        throw InputError(where_ + ": cannot be read (" + std::strerror(errno) + ")");
      }
      if (c == std::char_traits<char>::eof()) return !line->empty();
      if (++bytes_ > limits::kMaxLogBytes) {
        throw InputError(where_ + ": larger than the limit of " +
                         FormatBytes(limits::kMaxLogBytes) + " (docs/reliability.md#input-limits)");
      }
      if (c == '\n') return true;
      if (line->size() >= limits::kMaxLogLineBytes) {
        throw InputError(where_ + ", line " + std::to_string(lineno_ + 1) +
                         ": longer than the limit of " + FormatBytes(limits::kMaxLogLineBytes) +
                         " (is this a CSV file?)");
      }
      line->push_back(static_cast<char>(c));
    }
  }
  void counted() { ++lineno_; }

 private:
  std::istream& in_;
  const std::string& where_;
  std::size_t bytes_ = 0;
  long lineno_ = 0;
};

}  // namespace

MotionLog ReadMotionLog(const std::string& path, const std::vector<std::string>& joints,
                        const LogOptions& options, int min_rows) {
  options.Validate();
  const std::string where = "log '" + path + "'";
  InputFile file(path, "log");
  return ReadMotionLog(file.stream(), path, joints, options, min_rows);
}

MotionLog ReadMotionLog(std::istream& in, const std::string& path,
                        const std::vector<std::string>& joints, const LogOptions& options,
                        int min_rows) {
  options.Validate();
  const std::string where = "log '" + path + "'";
  LimitedLines lines(in, where);
  std::string line;
  if (!lines.next(&line)) throw InputError(where + ": is empty, expected a header row");
  lines.counted();
  // A UTF-8 byte order mark (spreadsheets write one) is not part of the
  // first column's name.
  if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
  const std::vector<std::string> header = Split(line);
  // Column index of every known name.
  std::map<std::string, int> col;
  const std::vector<std::string> prefixes = {"q_", "dq_", "ddq_", "tau_", "i_", "u_"};
  for (size_t c = 0; c < header.size(); ++c) {
    const std::string& name = header[c];
    const std::string at = "line 1, column " + std::to_string(c + 1) + " '" + name + "'";
    if (col.count(name)) throw InputError(where + ", " + at + ": duplicate column");
    if (name != "t") {
      std::string joint;
      for (const std::string& p : prefixes)
        if (joint.empty() && name.rfind(p, 0) == 0) joint = name.substr(p.size());
      if (joint.empty()) {
        throw InputError(where + ", " + at +
                         ": unknown column; expected t, q_<joint>, dq_<joint>, ddq_<joint>, "
                         "tau_<joint>, i_<joint> or u_<joint>");
      }
      if (std::find(joints.begin(), joints.end(), joint) == joints.end()) {
        std::string list;
        for (const std::string& j : joints) list += (list.empty() ? "" : ", ") + j;
        throw InputError(where + ", " + at + ": joint '" + joint +
                         "' is not in the robot (its joints: " + list + ")");
      }
    }
    col[name] = static_cast<int>(c);
  }
  auto has = [&](const std::string& n) { return col.count(n) > 0; };
  if (!has("t")) throw InputError(where + ", line 1: missing column 't'");
  const int nj = static_cast<int>(joints.size());
  MotionLog log;
  log.path = path;
  log.joints = joints;
  bool all_dq = true, all_ddq = true, all_tau = true, all_i = true, any_u = false;
  for (const std::string& j : joints) {
    if (!has("q_" + j)) throw InputError(where + ", line 1: missing column 'q_" + j + "'");
    all_dq &= has("dq_" + j);
    all_ddq &= has("ddq_" + j);
    all_tau &= has("tau_" + j);
    all_i &= has("i_" + j);
    any_u |= has("u_" + j);
  }
  auto partial = [&](const std::string& p, bool all) {
    if (all) return;
    for (const std::string& j : joints) {
      if (has(p + j)) {
        throw InputError(where + ", line 1: column '" + p + j +
                         "' is given but not for every joint" + " (give " + p +
                         "<joint> for all of them or for none)");
      }
    }
  };
  partial("dq_", all_dq);
  partial("ddq_", all_ddq);
  if (!all_tau && !all_i) {
    throw InputError(where +
                     ", line 1: needs tau_<joint> (joint torque) or i_<joint> (armature "
                     "current) for every joint");
  }
  if (all_tau && all_i) {
    throw InputError(where + ", line 1: has both tau_<joint> and i_<joint>; give one effort");
  }
  log.effort = all_tau ? EffortKind::kTorque : EffortKind::kCurrent;
  partial(all_tau ? "i_" : "tau_", false);  // the other effort, for some joints only
  bool all_u = any_u;
  for (const std::string& j : joints) all_u &= has("u_" + j);
  if (any_u && !all_u) partial("u_", false);

  std::vector<std::vector<double>> rows;
  for (int lineno = 2; lines.next(&line); ++lineno) {
    lines.counted();
    if (Trim(line).empty()) continue;
    if (long(rows.size()) >= limits::kMaxLogRows) {
      throw InputError(where + ", line " + std::to_string(lineno) + ": more than the limit of " +
                       std::to_string(limits::kMaxLogRows) +
                       " samples (docs/reliability.md#input-limits); downsample the log");
    }
    const std::vector<std::string> f = Split(line);
    if (f.size() != header.size()) {
      throw InputError(where + ", line " + std::to_string(lineno) + ": " +
                       std::to_string(f.size()) + " fields, the header has " +
                       std::to_string(header.size()));
    }
    std::vector<double> v(f.size());
    for (size_t c = 0; c < f.size(); ++c) {
      char* end = nullptr;
      v[c] = std::strtod(f[c].c_str(), &end);
      const std::string at =
          where + ", line " + std::to_string(lineno) + ", column '" + header[c] + "'";
      if (f[c].empty() || end != f[c].c_str() + f[c].size())
        throw InputError(at + ": '" + f[c] + "' is not a number");
      if (!std::isfinite(v[c])) throw InputError(at + ": " + f[c] + " is not finite");
    }
    if (!rows.empty() && !(v[col["t"]] > rows.back()[col["t"]])) {
      throw InputError(where + ", line " + std::to_string(lineno) + ": t = " + f[col["t"]] +
                       " is not after the previous t = " + FormatNumber(rows.back()[col["t"]]) +
                       " (time must increase strictly)");
    }
    rows.push_back(std::move(v));
  }
  const int n = static_cast<int>(rows.size());
  const int need = std::max({min_rows, 2, (all_dq && all_ddq) ? 2 : 5});
  if (n < need) {
    throw InputError(where + ": " + std::to_string(n) + " samples, at least " +
                     std::to_string(need) + " are needed");
  }
  log.t.resize(n);
  log.q.resize(n, nj);
  log.dq.resize(n, nj);
  log.ddq.resize(n, nj);
  Eigen::MatrixXd& effort = all_tau ? log.tau : log.current;
  effort.resize(n, nj);
  if (all_u) log.voltage.resize(n, nj);
  for (int r = 0; r < n; ++r) {
    log.t[r] = rows[r][col["t"]];
    for (int j = 0; j < nj; ++j) {
      const std::string& name = joints[j];
      log.q(r, j) = rows[r][col["q_" + name]];
      if (all_dq) log.dq(r, j) = rows[r][col["dq_" + name]];
      if (all_ddq) log.ddq(r, j) = rows[r][col["ddq_" + name]];
      effort(r, j) = rows[r][col[(all_tau ? "tau_" : "i_") + name]];
      if (all_u) log.voltage(r, j) = rows[r][col["u_" + name]];
    }
  }
  try {
    if (!all_dq) {
      log.dq_derived = true;
      for (int j = 0; j < nj; ++j) log.dq.col(j) = FilteredDerivative(log.t, log.q.col(j), options);
    }
    if (!all_ddq) {
      log.ddq_derived = true;
      for (int j = 0; j < nj; ++j)
        log.ddq.col(j) = FilteredDerivative(log.t, log.dq.col(j), options);
    }
  } catch (const InputError& e) {
    throw InputError(where + ": " + e.what());
  }
  return log;
}

}  // namespace mobman
