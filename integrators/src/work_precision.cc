#include "mobman/integrators/work_precision.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>

namespace mobman {

LinearisedStiffness Stiffness(const SimTK::System& sys, SimTK::State s) {
  sys.realize(s, SimTK::Stage::Acceleration);
  const SimTK::Vector y0 = s.getY();
  const int n = y0.size();
  Eigen::MatrixXd J(n, n);
  for (int j = 0; j < n; ++j) {
    const double h =
        std::cbrt(std::numeric_limits<double>::epsilon()) * std::max(1.0, std::abs(y0[j]));
    SimTK::Vector yp = y0, ym = y0;
    yp[j] += h;
    ym[j] -= h;
    s.updY() = yp;
    sys.realize(s, SimTK::Stage::Acceleration);
    const SimTK::Vector fp = s.getYDot();
    s.updY() = ym;
    sys.realize(s, SimTK::Stage::Acceleration);
    const SimTK::Vector fm = s.getYDot();
    for (int i = 0; i < n; ++i) J(i, j) = (fp[i] - fm[i]) / (2 * h);
  }
  Eigen::EigenSolver<Eigen::MatrixXd> es(J, false);
  LinearisedStiffness out;
  out.time = s.getTime();
  for (int i = 0; i < n; ++i) {
    const std::complex<double> l = es.eigenvalues()[i];
    out.eigenvalues.push_back(l);
    if (l.real() < -1e-3) {
      out.fastest_decay_rate = std::max(out.fastest_decay_rate, -l.real());
      out.slowest_decay_rate = std::min(out.slowest_decay_rate, -l.real());
    }
  }
  return out;
}

std::pair<double, double> CostAtError(const std::vector<WorkPrecisionPoint>& sweep, double target) {
  std::vector<std::tuple<double, double, double>> pts;  // error, rhs, wall
  for (const WorkPrecisionPoint& p : sweep) {
    if (p.complete && std::isfinite(p.error) && p.error > 0)
      pts.emplace_back(p.error, p.rhs_evals, p.wall_s);
  }
  std::sort(pts.begin(), pts.end());
  for (size_t k = 0; k + 1 < pts.size(); ++k) {
    const auto [e0, r0, w0] = pts[k];
    const auto [e1, r1, w1] = pts[k + 1];
    if (e0 <= target && target <= e1) {
      const double a = e1 > e0 ? std::log(target / e0) / std::log(e1 / e0) : 0.0;
      return {std::exp(std::log(r0) + a * (std::log(r1) - std::log(r0))),
              std::exp(std::log(w0) + a * (std::log(w1) - std::log(w0)))};
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  return {nan, nan};
}

ProportionalityVerdict EvaluateProportionality(const std::vector<WorkPrecisionPoint>& sweep,
                                               const std::vector<double>& tolerances,
                                               double constant) {
  ProportionalityVerdict v;
  const size_t n = std::min(sweep.size(), tolerances.size());
  if (n < 2) {
    v.reason = "fewer than two tolerances";
    return v;
  }
  std::vector<size_t> order(n);
  for (size_t k = 0; k < n; ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return tolerances[a] > tolerances[b]; });
  const auto fmt = [](double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", x);
    return std::string(buf);
  };
  v.verdict = "holds";
  double previous = std::numeric_limits<double>::infinity();
  for (size_t k : order) {
    const WorkPrecisionPoint& p = sweep[k];
    const double tol = tolerances[k];
    std::string why;
    if (!p.complete || !std::isfinite(p.error)) {
      why = "the run did not complete";
    } else {
      const double ratio = p.error / tol;
      v.worst_ratio = std::isnan(v.worst_ratio) ? ratio : std::max(v.worst_ratio, ratio);
      if (!(p.error < previous))
        why = "error " + fmt(p.error) + " not below the looser tolerance's " + fmt(previous);
      else if (ratio > constant)
        why = "error " + fmt(p.error) + " is " + fmt(ratio) + " times the tolerance (at most " +
              fmt(constant) + ")";
      previous = p.error;
    }
    if (!why.empty() && v.verdict == "holds") {
      v.verdict = "violated";
      v.breaks_at = tol;
      v.reason = "at rtol " + fmt(tol) + ": " + why;
    }
  }
  return v;
}

std::pair<std::string, double> JudgeErrorEstimates(const std::vector<double>& truth,
                                                   const std::vector<double>& estimate,
                                                   double within) {
  double worst = 1.0;
  int judged = 0;
  for (size_t k = 0; k < std::min(truth.size(), estimate.size()); ++k) {
    const double t = truth[k], e = estimate[k];
    if (!(std::isfinite(e) && std::isfinite(t) && t > 0)) continue;
    ++judged;
    worst =
        std::max(worst, e > 0 ? std::max(e / t, t / e) : std::numeric_limits<double>::infinity());
  }
  if (judged == 0) return {"not_applicable", std::numeric_limits<double>::quiet_NaN()};
  return {worst <= within ? "holds" : "violated", worst};
}

}  // namespace mobman
