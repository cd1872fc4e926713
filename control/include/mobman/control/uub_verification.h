// The UUB verification's procedures on measured runs (docs/control.md,
// docs/uub.md): the bound constants of the theorem of Section 4.1 of the
// paper (Mbede et al., see menn.h) estimated from pilot runs, and the tight
// bound of Section 4b evaluated on a set of trials, premises first.
#ifndef MOBMAN_CONTROL_UUB_VERIFICATION_H_
#define MOBMAN_CONTROL_UUB_VERIFICATION_H_

#include <Eigen/Core>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "mobman/control/uub_bounds.h"
#include "mobman/control/uub_monitor.h"
#include "mobman/model/nominal_model.h"

namespace mobman {

/// What the estimate of the bound constants takes besides the pilots.
struct UubEstimateOptions {
  double disturbance = 0.0;      ///< the joints' disturbance amplitude bound [N m], >= 0
  int hidden = 0;                ///< n_h of the MENN, > 0
  double lambda = 1.0;           ///< Lambda of a = edot + Lambda e, > 0
  double current_kp = 1.0;       ///< K_P of the current loop (eq. 41), > 0
  double current_eps2 = 0.0;     ///< eps_2 of the current loop's robust term, >= 0
  double margin = 1.0;           ///< safety factor on the estimated constants, >= 1
  double reference_bound = 0.0;  ///< q_M (ArmReferenceBound), > 0
  /// Declared constants (nullopt: estimated).
  std::optional<double> epsilon_n;
  std::optional<double> z_m;  ///< declared Z_M (nullopt: estimated)
  std::optional<double> r_x;  ///< declared r_x (nullopt: estimated)
};

/// The bound constants and how they were estimated.
struct UubConstantsEstimate {
  UubConstants constants;                   ///< the constants, declared or estimated
  double fit_residual_max = 0.0;            ///< largest residual of the pilots' weight fit [N m]
  double fit_rms = 0.0;                     ///< its RMS [N m]
  double z_fit = 0.0;                       ///< ||[W; V_0]||_F of the fitted ideal weights
  long fit_samples = 0;                     ///< samples the fit used
  std::vector<std::string> pilot_failures;  ///< "failed: <why>" of each failed pilot
};

/// The constants of eqs. (35)-(37) (docs/control.md, "Estimating the
/// constants"): tau_dM = disturbance sqrt(n), q_M, c_x = 1 / lambda + 2,
/// ||K_1|| eta_M, and from the pilots (runs with UubMonitorOptions::pilot_fit):
/// the inertia condition, eps_N = margin times the largest residual of the
/// output weights fitted by least squares to the sampled g for the pilots'
/// (random) V_0 (initial_v: each pilot's V_0, the first completed one's used),
/// Z_M = margin ||[W; V_0]||_F and r_x = q_M + c_x sup ||a||. Throws
/// InputError if no pilot completed with a sample.
UubConstantsEstimate EstimateUubConstants(const std::vector<UubRunMeasures>& pilots,
                                          const std::vector<Eigen::MatrixXd>& initial_v,
                                          const NominalArmModel& nominal,
                                          const UubEstimateOptions& options);

/// One subsystem's tight bound on a set of trials, premises and verdict.
struct TightBoundEvaluation {
  std::string name;  ///< the subsystem (or negative control) judged
  /// W_bar = margin * the pilots' sup ||w||_{M^-1} (NaN: no pilot completed).
  double disturbance_bound = std::numeric_limits<double>::quiet_NaN();
  int pilots_completed = 0;  ///< pilots that reached their end
  /// Per trial (NaN where the trial is incomplete): the damping rate, the
  /// bound [D13], the measured sup nu after the transient, their ratio.
  std::vector<double> rate;
  std::vector<double> bound;         ///< per trial: the bound [D13]
  std::vector<double> error;         ///< per trial: the measured sup nu after the transient
  std::vector<double> tightness;     ///< per trial: error / bound
  UubTheoremResult result;           ///< premises, verdict and counts
  int passed = 0;                    ///< trials inside (0 when not applicable)
  int beyond_disturbance_bound = 0;  ///< trials whose sup ||w|| exceeded W_bar
  /// The median error / bound of the trials.
  double tightness_median = std::numeric_limits<double>::quiet_NaN();
  double tightness_min = std::numeric_limits<double>::quiet_NaN();  ///< smallest error / bound
  double tightness_max = std::numeric_limits<double>::quiet_NaN();  ///< largest error / bound
};

/// The tight bound of docs/control.md, Section 4b, on `trials`, with the
/// disturbance bound from `pilots`: the arm's rate is (arm_damping - the
/// trial's skew residual) / sup lambda_max(M_a0) of the trial, the
/// platform's (platform = true) the trial's platform_rate; the bound holds
/// from t_w = transient / 2 over the elapsed transient / 2. Premises: a pilot
/// completed, a positive damping rate, M positive definite and (the arm)
/// the skew residual at most 1 % of arm_damping. arm_damping = K_D + K_z z_max.
TightBoundEvaluation EvaluateTightBound(const std::string& name,
                                        const std::vector<UubRunMeasures>& pilots,
                                        const std::vector<UubRunMeasures>& trials, double margin,
                                        double transient, double arm_damping, bool platform);

/// The median of the finite values (NaN: none).
double FiniteMedian(std::vector<double> values);

/// The damping verdict of docs/uub.md, "The damping verdict" on one subsystem's
/// (or one negative control's) runs: the part of the design's damping the
/// loop delivers, measured with the probe (UubDampingMeasure), pooled over
/// the completed runs; a paired evaluation divides it by the design's on
/// the same plants, which cancels what each plant adds of its own (its
/// friction's damping, its inertia's error). Its standard error is the
/// delete-one-block jackknife's over every run's blocks (UubDampingBlocks);
/// the verdict holds when delivered - 2 se >= 1 - tolerance, is violated
/// when delivered + 2 se < 1 - tolerance, and inconclusive in between.
struct DampingEvaluation {
  std::string name;  ///< the subsystem (or negative control) judged
  /// Per run: its delivered fraction (NaN: incomplete, or no probe response).
  std::vector<double> fraction;
  /// Paired: per run the design's fraction on the same plant (else empty).
  std::vector<double> design_fraction;
  /// The pooled delivered fraction; paired, relative to the design's.
  double delivered = std::numeric_limits<double>::quiet_NaN();
  /// The delete-one-block jackknife's standard error of `delivered`.
  double standard_error = std::numeric_limits<double>::quiet_NaN();
  double tolerance = 0.0;  ///< the required fraction is 1 - tolerance
  int runs = 0;            ///< runs judged
  int completed = 0;       ///< of them (and their design pairs) completed
  /// holds, violated, inconclusive (the noise straddles the requirement)
  /// or not_applicable (no probe, no completed run).
  UubVerdict verdict = UubVerdict::kNotApplicable;
  std::string reason;  ///< why not applicable or inconclusive (empty otherwise)
};

/// The damping verdict on `runs` (the arm's measures, or the platform's
/// with platform = true); with `design` (the same size), paired with the
/// design's runs on the same plants.
DampingEvaluation EvaluateDamping(const std::string& name, const std::vector<UubRunMeasures>& runs,
                                  bool platform, double tolerance,
                                  const std::vector<UubRunMeasures>* design = nullptr);

}  // namespace mobman

#endif  // MOBMAN_CONTROL_UUB_VERIFICATION_H_
