#include "mobman/identification/excitation.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <random>

#include "mobman/model/robot_description.h"

namespace mobman {

void FourierTrajectory::Evaluate(double t, Eigen::VectorXd* q, Eigen::VectorXd* qd,
                                 Eigen::VectorXd* qdd) const {
  const double wf = 2.0 * M_PI * base_frequency;
  *q = q0;
  *qd = Eigen::VectorXd::Zero(n());
  *qdd = Eigen::VectorXd::Zero(n());
  for (int l = 1; l <= harmonics(); ++l) {
    const double w = wf * l, s = std::sin(w * t), c = std::cos(w * t);
    for (int i = 0; i < n(); ++i) {
      const double ai = a(i, l - 1), bi = b(i, l - 1);
      (*q)[i] += ai / w * s - bi / w * c;
      (*qd)[i] += ai * c + bi * s;
      (*qdd)[i] += -ai * w * s + bi * w * c;
    }
  }
}

void ExcitationOptions::Validate(int n) const {
  auto sized = [n](const Eigen::VectorXd& v, const char* name) {
    if (v.size() != n) {
      throw InputError(std::string("excitation ") + name + " has " + std::to_string(v.size()) +
                       " entries, expected " + std::to_string(n) + " (one per joint)");
    }
  };
  if (harmonics < 1)
    throw InputError("excitation harmonics " + std::to_string(harmonics) + ": expected >= 1");
  if (!(base_frequency > 0.0) || !std::isfinite(base_frequency))
    throw InputError("excitation base_frequency " + FormatNumber(base_frequency) +
                     ": expected a positive frequency [Hz]");
  if (samples < 2)
    throw InputError("excitation samples " + std::to_string(samples) + ": expected >= 2");
  if (evaluations < 1)
    throw InputError("excitation evaluations " + std::to_string(evaluations) + ": expected >= 1");
  sized(lower, "lower");
  sized(upper, "upper");
  sized(speed_limit, "speed_limit");
  sized(acceleration_limit, "acceleration_limit");
  for (int i = 0; i < n; ++i) {
    if (!(lower[i] < upper[i]))
      throw InputError("excitation range of joint " + std::to_string(i + 1) + ": lower " +
                       FormatNumber(lower[i]) + " >= upper " + FormatNumber(upper[i]));
    if (!(speed_limit[i] > 0) || !(acceleration_limit[i] > 0))
      throw InputError("excitation limits of joint " + std::to_string(i + 1) +
                       ": speed and acceleration limits must be positive");
  }
}

double ExcitationConditionNumber(const ArmStructure& arm, const BaseParameters& base,
                                 const FourierTrajectory& trajectory, int samples) {
  const int p = base.rank;
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(p, p);
  const double period = 1.0 / trajectory.base_frequency;
  Eigen::VectorXd q, qd, qdd;
  for (int k = 0; k < samples; ++k) {
    trajectory.Evaluate(period * k / samples, &q, &qd, &qdd);
    const Eigen::MatrixXd Y = base.Reduce(Regressor<double>(arm, q, qd, qdd));
    G.selfadjointView<Eigen::Lower>().rankUpdate(Y.transpose());
  }
  G = G.selfadjointView<Eigen::Lower>();
  // Column scaling: cond(Y D) with D = diag(G)^-1/2 from the Gram matrix.
  const Eigen::VectorXd d = G.diagonal().cwiseMax(0.0).cwiseSqrt();
  if ((d.array() <= 0.0).any()) return std::numeric_limits<double>::infinity();
  const Eigen::MatrixXd S = d.cwiseInverse().asDiagonal() * G * d.cwiseInverse().asDiagonal();
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(S).eigenvalues();
  if (!(ev[0] > 1e-14 * ev[p - 1])) return std::numeric_limits<double>::infinity();
  return std::sqrt(ev[p - 1] / ev[0]);
}

namespace {

// Fits direction coefficients c (per joint: a_1..a_L, b_1..b_L) to the
// limits: scaled to the tightest one (2 % margin) and centred in the range.
class Fitter {
 public:
  Fitter(const ExcitationOptions& o, int n) : o_(o), n_(n), L_(o.harmonics) {
    grid_ = 40 * L_;
    const double wf = 2.0 * M_PI * o.base_frequency;
    sin_.resize(grid_, L_);
    cos_.resize(grid_, L_);
    for (int g = 0; g < grid_; ++g)
      for (int l = 1; l <= L_; ++l) {
        const double t = g / (o.base_frequency * grid_);
        sin_(g, l - 1) = std::sin(wf * l * t);
        cos_(g, l - 1) = std::cos(wf * l * t);
      }
  }
  FourierTrajectory Fit(const Eigen::VectorXd& c) const {
    FourierTrajectory tr;
    tr.base_frequency = o_.base_frequency;
    tr.q0.resize(n_);
    tr.a.resize(n_, L_);
    tr.b.resize(n_, L_);
    const double wf = 2.0 * M_PI * o_.base_frequency;
    for (int i = 0; i < n_; ++i) {
      const Eigen::VectorXd a = c.segment(2 * L_ * i, L_), b = c.segment(2 * L_ * i + L_, L_);
      double pmin = INFINITY, pmax = -INFINITY, vmax = 0.0, amax = 0.0;
      for (int g = 0; g < grid_; ++g) {
        double p = 0, v = 0, acc = 0;
        for (int l = 1; l <= L_; ++l) {
          const double w = wf * l, s = sin_(g, l - 1), co = cos_(g, l - 1);
          p += a[l - 1] / w * s - b[l - 1] / w * co;
          v += a[l - 1] * co + b[l - 1] * s;
          acc += -a[l - 1] * w * s + b[l - 1] * w * co;
        }
        pmin = std::min(pmin, p);
        pmax = std::max(pmax, p);
        vmax = std::max(vmax, std::abs(v));
        amax = std::max(amax, std::abs(acc));
      }
      const double range = o_.upper[i] - o_.lower[i];
      double s = 0.98 * std::min({range / std::max(pmax - pmin, 1e-300),
                                  o_.speed_limit[i] / std::max(vmax, 1e-300),
                                  o_.acceleration_limit[i] / std::max(amax, 1e-300)});
      if (!std::isfinite(s)) s = 0.0;
      tr.a.row(i) = s * a.transpose();
      tr.b.row(i) = s * b.transpose();
      tr.q0[i] = 0.5 * (o_.lower[i] + o_.upper[i]) - s * 0.5 * (pmax + pmin);
    }
    return tr;
  }

 private:
  const ExcitationOptions& o_;
  int n_, L_, grid_;
  Eigen::MatrixXd sin_, cos_;
};

}  // namespace

ExcitationDesign DesignExcitation(const ArmStructure& arm, const BaseParameters& base,
                                  const ExcitationOptions& options) {
  const int n = arm.n(), L = options.harmonics, dim = 2 * L * n;
  options.Validate(n);
  const Fitter fitter(options, n);
  std::mt19937_64 rng(options.seed);
  std::normal_distribution<double> normal;
  // Higher harmonics get smaller coefficients: smoother candidates.
  auto draw = [&](double scale) {
    Eigen::VectorXd c(dim);
    for (int k = 0; k < dim; ++k) c[k] = scale * normal(rng) / (1 + k % L);
    return c;
  };
  int used = 0;
  auto cost = [&](const Eigen::VectorXd& c) {
    ++used;
    return std::log(ExcitationConditionNumber(arm, base, fitter.Fit(c), options.samples));
  };
  const int starts = std::min(20, options.evaluations);
  Eigen::VectorXd best = draw(1.0);
  double f_best = cost(best);
  for (int k = 1; k < starts; ++k) {
    const Eigen::VectorXd c = draw(1.0);
    const double f = cost(c);
    if (f < f_best) {
      best = c;
      f_best = f;
    }
  }
  ExcitationDesign d;
  d.initial_condition_number = std::exp(f_best);
  // (1+1)-ES, 1/5 success rule: sigma * 1.5 on success, / 1.5^(1/4) on failure.
  double sigma = 0.3;
  while (used < options.evaluations) {
    const Eigen::VectorXd c = best + draw(sigma);
    const double f = cost(c);
    if (f < f_best) {
      best = c;
      f_best = f;
      sigma *= 1.5;
    } else {
      sigma /= std::pow(1.5, 0.25);
    }
    sigma = std::clamp(sigma, 1e-4, 3.0);
  }
  d.trajectory = fitter.Fit(best);
  d.condition_number = std::exp(f_best);
  d.evaluations = used;
  // Use of each limit on a grid 10 times finer than the fitter's.
  const int fine = 400 * L;
  Eigen::VectorXd q, qd, qdd;
  for (int g = 0; g < fine; ++g) {
    d.trajectory.Evaluate(g / (options.base_frequency * fine), &q, &qd, &qdd);
    for (int i = 0; i < n; ++i) {
      const double mid = 0.5 * (options.lower[i] + options.upper[i]);
      const double half = 0.5 * (options.upper[i] - options.lower[i]);
      d.range_use = std::max(d.range_use, std::abs(q[i] - mid) / half);
      d.speed_use = std::max(d.speed_use, std::abs(qd[i]) / options.speed_limit[i]);
      d.acceleration_use =
          std::max(d.acceleration_use, std::abs(qdd[i]) / options.acceleration_limit[i]);
    }
  }
  return d;
}

}  // namespace mobman
