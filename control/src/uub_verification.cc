#include "mobman/control/uub_verification.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "mobman/model/errors.h"
#include "mobman/model/format.h"

namespace mobman {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Fits the output weights of the pilots' network by least squares to the
// sampled g: the best W for the (random) V_0 shows what accuracy the
// network can reach on the set the pilots visited. Sets the fit's numbers
// of `est`; returns sup ||a|| and the inertia condition of the pilots.
std::pair<double, double> FitPilotWeights(const std::vector<UubRunMeasures>& pilots,
                                          const std::vector<Eigen::MatrixXd>& initial_v, int nh,
                                          int n, UubConstantsEstimate* est) {
  Eigen::MatrixXd StS = Eigen::MatrixXd::Zero(nh + 1, nh + 1);
  Eigen::MatrixXd StG = Eigen::MatrixXd::Zero(nh + 1, n);
  double a_max = 0.0, kappa = 1.0;
  Eigen::MatrixXd v0;
  for (size_t k = 0; k < pilots.size(); ++k) {
    const UubRunMeasures& p = pilots[k];
    if (!p.ok) {
      est->pilot_failures.push_back("failed: " + p.failure);
      continue;
    }
    a_max = std::max(a_max, p.a_max);
    kappa = std::max(kappa, p.inertia_condition);
    if (v0.size() == 0 && k < initial_v.size()) v0 = initial_v[k];
    for (size_t i = 0; i < p.fit_sigma.size(); ++i) {
      StS += p.fit_sigma[i] * p.fit_sigma[i].transpose();
      StG += p.fit_sigma[i] * p.fit_target[i].transpose();
      ++est->fit_samples;
    }
  }
  if (est->fit_samples == 0) {
    throw InputError(
        "uub: every pilot trial failed (" +
        (est->pilot_failures.empty() ? std::string("no samples") : est->pilot_failures.front()) +
        "); the bound constants cannot be estimated");
  }
  // A ridge of 1e-8 of the mean diagonal keeps the normal equations regular.
  const double ridge = 1e-8 * StS.trace() / (nh + 1);
  const Eigen::MatrixXd W =
      (StS + ridge * Eigen::MatrixXd::Identity(nh + 1, nh + 1)).ldlt().solve(StG);
  double sum2 = 0.0;
  for (const UubRunMeasures& p : pilots) {
    for (size_t i = 0; i < p.fit_sigma.size(); ++i) {
      const double r = (p.fit_target[i] - W.transpose() * p.fit_sigma[i]).norm();
      est->fit_residual_max = std::max(est->fit_residual_max, r);
      sum2 += r * r;
    }
  }
  est->fit_rms = std::sqrt(sum2 / est->fit_samples);
  est->z_fit = std::sqrt(W.squaredNorm() + v0.squaredNorm());
  return {a_max, kappa};
}

}  // namespace

UubConstantsEstimate EstimateUubConstants(const std::vector<UubRunMeasures>& pilots,
                                          const std::vector<Eigen::MatrixXd>& initial_v,
                                          const NominalArmModel& nominal,
                                          const UubEstimateOptions& o) {
  UubConstantsEstimate est;
  UubConstants& k = est.constants;
  const int nh = o.hidden;
  const int n = nominal.n();
  k.hidden = nh;
  k.tau_dm = o.disturbance * std::sqrt(static_cast<double>(n));
  k.q_m = o.reference_bound;
  // ||x_1 - x_1,ref|| <= ||e|| + ||edot|| <= (1 / lambda + 2) ||a|| in the
  // steady state of the filter a = edot + Lambda e (Lewis et al. 1996).
  k.c_x = 1.0 / o.lambda + 2.0;
  const double eta_m = std::sqrt(o.current_eps2 / o.current_kp);
  k.current_loop_torque = nominal.torquePerAmpere().norm() * eta_m;
  const auto [a_max, kappa] = FitPilotWeights(pilots, initial_v, nh, n, &est);
  k.inertia_condition = kappa;
  k.estimated.push_back("inertia_condition");
  if (o.epsilon_n) {
    k.epsilon_n = *o.epsilon_n;
  } else {
    k.epsilon_n = o.margin * est.fit_residual_max;
    k.estimated.push_back("epsilon_n");
  }
  if (o.z_m) {
    k.z_m = *o.z_m;
  } else {
    k.z_m = o.margin * est.z_fit;
    k.estimated.push_back("z_m");
  }
  if (o.r_x) {
    k.r_x = *o.r_x;
  } else {
    // The ball the pilots validated: ||x_1|| <= q_M + c_x max ||a||.
    k.r_x = k.q_m + k.c_x * a_max;
    k.estimated.push_back("r_x");
  }
  return est;
}

double FiniteMedian(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

namespace {

// The premises of the tight bound (docs/control.md, Section 4b).
std::vector<UubPremise> TightPremises(const TightBoundEvaluation& t, double rate_min,
                                      double lambda_min, double skew_max, double arm_damping,
                                      bool platform, bool no_trials) {
  std::vector<UubPremise> premises = {
      {"pilots", "pilot runs completed, for the disturbance bound W_bar", 1.0,
       double(t.pilots_completed), true},
      {"damping", "the design's damping rate in the energy metric (> 0) [1/s]", 1e-12, rate_min,
       true},
      {"inertia", "M positive definite along the trials (smallest eigenvalue)", 1e-12, lambda_min,
       true}};
  if (!platform) {
    premises.push_back({"skew_symmetry",
                        "dM_a0/dt - 2 C_a10 skew-symmetric along the trials: the largest "
                        "|a^T (dM/dt / 2 - C) a| / ||a||^2 at most 1 % of the damping "
                        "K_D + K_z z_max [N m s/rad]",
                        0.01 * arm_damping, skew_max, false});
  }
  if (no_trials) premises[1].actual = premises[2].actual = kNaN;
  return premises;
}

}  // namespace

TightBoundEvaluation EvaluateTightBound(const std::string& name,
                                        const std::vector<UubRunMeasures>& pilots,
                                        const std::vector<UubRunMeasures>& trials, double margin,
                                        double transient, double arm_damping, bool platform) {
  TightBoundEvaluation t;
  t.name = name;
  const auto measure = [&](const UubRunMeasures& r) -> const UubTightMeasure& {
    return platform ? r.platform_tight : r.arm_tight;
  };
  double w_pilots = 0.0;
  for (const UubRunMeasures& p : pilots) {
    if (!p.ok) continue;
    ++t.pilots_completed;
    w_pilots = std::max(w_pilots, measure(p).w_sup);
  }
  if (t.pilots_completed > 0) t.disturbance_bound = margin * w_pilots;
  const double elapsed = transient - 0.5 * transient;
  double rate_min = kInf, lambda_min = kInf, skew_max = 0.0;
  std::vector<UubTrialOutcome> outcomes;
  for (const UubRunMeasures& r : trials) {
    const UubTightMeasure& m = measure(r);
    const bool ok = r.ok && std::isfinite(m.nu_tw);
    double rate = kNaN, bound = kNaN, error = kNaN;
    if (ok) {
      // A skew residual s ||a||^2 takes s from the damping ([D13]).
      rate = platform ? r.platform_rate : (arm_damping - m.skew_residual) / m.lambda_max_sup;
      rate_min = std::min(rate_min, rate);
      lambda_min = std::min(lambda_min, m.lambda_min_inf);
      skew_max = std::max(skew_max, m.skew_residual);
      error = m.nu_ultimate;
      t.beyond_disturbance_bound += m.w_sup > t.disturbance_bound;
      if (std::isfinite(t.disturbance_bound))
        bound = TightUltimateBound(rate, t.disturbance_bound, m.nu_tw, elapsed);
    }
    t.rate.push_back(rate);
    t.bound.push_back(bound);
    t.error.push_back(error);
    t.tightness.push_back(error / bound);
    outcomes.push_back({ok, error, 0.0, std::isfinite(bound) ? bound : kInf});
  }
  t.result = EvaluateUubTheorem(
      TightPremises(t, rate_min, lambda_min, skew_max, arm_damping, platform, trials.empty()),
      outcomes, kInf, kInf);
  t.passed = t.result.verdict == UubVerdict::kNotApplicable ? 0 : t.result.inside;
  t.tightness_median = FiniteMedian(t.tightness);
  for (double v : t.tightness) {
    if (!std::isfinite(v)) continue;
    t.tightness_min = std::isnan(t.tightness_min) ? v : std::min(t.tightness_min, v);
    t.tightness_max = std::isnan(t.tightness_max) ? v : std::max(t.tightness_max, v);
  }
  return t;
}

namespace {

// The pooled fraction of the blocks (paired: over the design's blocks'),
// leaving out block `skip` (none: -1).
double PooledFraction(const std::vector<const UubDampingMeasure*>& blocks,
                      const std::vector<const UubDampingMeasure*>& design, int skip) {
  UubDampingMeasure pooled, pooled_design;
  for (size_t j = 0; j < blocks.size(); ++j) {
    if (static_cast<int>(j) == skip) continue;
    pooled.Merge(*blocks[j]);
    if (!design.empty()) pooled_design.Merge(*design[j]);
  }
  if (design.empty()) return pooled.fraction();
  const double f_design = pooled_design.fraction();
  return f_design > 0 ? pooled.fraction() / f_design : kNaN;
}

// The delete-one-block jackknife's standard error of PooledFraction.
double JackknifeError(const std::vector<const UubDampingMeasure*>& blocks,
                      const std::vector<const UubDampingMeasure*>& design) {
  const size_t J = blocks.size();
  if (J < 2) return kNaN;
  std::vector<double> leave_one(J);
  double mean = 0.0;
  for (size_t j = 0; j < J; ++j) mean += (leave_one[j] = PooledFraction(blocks, design, int(j)));
  mean /= J;
  double sum = 0.0;
  for (double v : leave_one) sum += (v - mean) * (v - mean);
  return std::sqrt((J - 1.0) / J * sum);
}

}  // namespace

DampingEvaluation EvaluateDamping(const std::string& name, const std::vector<UubRunMeasures>& runs,
                                  bool platform, double tolerance,
                                  const std::vector<UubRunMeasures>* design) {
  if (design && design->size() != runs.size())
    throw InputError("EvaluateDamping: " + std::to_string(runs.size()) + " runs but " +
                     std::to_string(design->size()) + " design runs to pair them with");
  DampingEvaluation d;
  d.name = name;
  d.tolerance = tolerance;
  d.runs = static_cast<int>(runs.size());
  const auto measure = [platform](const UubRunMeasures& m) -> const UubDampingBlocks& {
    return platform ? m.platform_damping : m.arm_damping;
  };
  const auto usable = [&](const UubRunMeasures& m) {
    return m.ok && std::isfinite(measure(m).fraction());
  };
  std::vector<const UubDampingMeasure*> blocks, design_blocks;
  bool probed = false;
  for (size_t i = 0; i < runs.size(); ++i) {
    const UubDampingBlocks& m = measure(runs[i]);
    probed = probed || !m.blocks.empty();
    const bool ok = usable(runs[i]);
    d.fraction.push_back(ok ? m.fraction() : kNaN);
    if (design) {
      const UubDampingBlocks& md = measure((*design)[i]);
      const bool ok_design = usable((*design)[i]);
      d.design_fraction.push_back(ok_design ? md.fraction() : kNaN);
      // Pairs of blocks of the same time; runs of the same length have the same blocks.
      if (!(ok && ok_design) || md.blocks.size() != m.blocks.size()) continue;
      for (const UubDampingMeasure& b : md.blocks) design_blocks.push_back(&b);
    } else if (!ok) {
      continue;
    }
    for (const UubDampingMeasure& b : m.blocks) blocks.push_back(&b);
    ++d.completed;
  }
  if (!probed) {
    d.reason = "no probe (plant.probe = 0): nothing measures the damping";
    return d;
  }
  if (d.completed == 0) {
    d.reason = design ? "no run completed with its design pair" : "no run completed";
    return d;
  }
  d.delivered = PooledFraction(blocks, design_blocks, -1);
  if (!std::isfinite(d.delivered)) {
    d.delivered = kNaN;
    d.reason = "the probe drove no measurable response";
    return d;
  }
  d.standard_error = JackknifeError(blocks, design_blocks);
  const double required = 1.0 - tolerance, se = d.standard_error;
  if (std::isfinite(se) && d.delivered - 2 * se >= required) {
    d.verdict = UubVerdict::kHolds;
  } else if (std::isfinite(se) && d.delivered + 2 * se < required) {
    d.verdict = UubVerdict::kViolated;
  } else {
    d.verdict = UubVerdict::kInconclusive;
    d.reason = "delivered " + FormatNumber(d.delivered, 3) + " +- 2 x " + FormatNumber(se, 2) +
               " straddles the required " + FormatNumber(required, 3) +
               ": more trials or a longer window would decide";
  }
  return d;
}

}  // namespace mobman
