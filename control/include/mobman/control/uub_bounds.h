// Bounds of the UUB theorem of Section 4.1 of the paper (Mbede et al., see
// menn.h): the disturbance bound of the Lemma (eq. 35), the admissible
// initial-error ball (eq. 36), K_D,min (eq. 37) and the ultimate bounds on
// ||a|| and ||Z_tilde||_F. The derivation, with the paper's typos resolved,
// is in docs/control.md; the symbols follow it.
#ifndef MOBMAN_CONTROL_UUB_BOUNDS_H_
#define MOBMAN_CONTROL_UUB_BOUNDS_H_

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "mobman/model/robot_description.h"

namespace mobman {

/// The constants the bounds need. Each is declared or estimated from the
/// plant by the procedure of docs/control.md; estimated lists which.
struct UubConstants {
  double epsilon_n =
      0.0;              ///< eps_N: MENN approximation error on the ball ||x_1|| <= r_x [N m], >= 0
  double tau_dm = 0.0;  ///< tau_dM: bound on the disturbance torque [N m], >= 0
  double z_m = 0.0;     ///< Z_M: bound on the ideal weights ||Z||_F, > 0
  double q_m = 0.0;     ///< q_M: bound on the reference part of ||x_1||, > 0
  double c_x = 0.0;     ///< c_0 + c_2 of eq. (36): ||x_1|| <= q_M + c_x ||a||, > 0
  double r_x = 0.0;     ///< radius of the ball where the approximation holds, > 0
  int hidden = 0;       ///< n_h, > 0 (c_3 = sqrt(n_h))
  /// ||K_1|| eta_M: torque error of the current loop, eta_M = sqrt(eps_2 / K_P) [N m], >= 0.
  double current_loop_torque = 0.0;
  /// sqrt(lambda_max / lambda_min) of M_a0 over the ball (the paper's ball
  /// omits it), >= 1.
  double inertia_condition = 1.0;
  std::vector<std::string> estimated;  ///< names of the constants estimated from the plant
};

/// The constants and the ultimate bound of the UUB theorem (eqs. 35-37).
struct UubBounds {
  double c0 = 0.0, c1 = 0.0, c2 = 0.0;  ///< C_0, C_1, C_2 of eq. (35)
  double kd_min = 0.0;                  ///< eq. (37) [N m s/rad]
  double initial_ball = 0.0;            ///< eq. (36): ||a(0)|| < (r_x - q_M) / c_x (<= 0: empty)
  double initial_ball_corrected = 0.0;  ///< the same divided by the inertia condition
  double bound_a = 0.0;                 ///< ultimate bound on ||a|| at the given K_D (inf: none)
  double bound_z = 0.0;                 ///< ultimate bound on ||Z_tilde||_F (inf: none)
  bool kd_sufficient = false;           ///< K_D >= K_D,min
  bool kz_sufficient = false;           ///< K_z >= C_2 (eq. 38)
  std::vector<std::string> warnings;    ///< where the theorem does not apply, and why
};

/// Bounds for the gains K_D = kd I, K_z = kz and the e-modification k.
/// Throws InputError naming the constant if one is out of range.
UubBounds ComputeUubBounds(const UubConstants& c, double kd, double kz, double k);

/// One premise of the theorem: `actual` must be at least `required`
/// (at_least), or at most it. A premise with a non-finite number cannot be
/// evaluated and does not hold.
struct UubPremise {
  std::string name;         ///< "kd", "kz", "z_max", "rho2", "x1_ball", "initial_ball"
  std::string description;  ///< what it states, with the equation
  double required = 0.0;
  double actual = 0.0;
  bool at_least = true;
  bool evaluable() const;
  bool holds() const;
};

/// The theorem's verdict on a set of trials:
/// - kHolds: every premise holds and every trial ended inside the bound;
/// - kViolated: every premise holds and a trial ended outside the bound;
/// - kNotApplicable: a premise fails (or cannot be evaluated): the theorem
///   guarantees nothing, and no trial is counted as passed or failed;
/// - kInconclusive: every premise holds, no trial left the bound, but a
///   trial did not complete (a numerical failure) or there was no trial.
enum class UubVerdict { kHolds, kViolated, kNotApplicable, kInconclusive };
const char* ToString(UubVerdict v);

/// What a trial ended with, for the verdict.
struct UubTrialOutcome {
  bool completed = false;        ///< the run reached its duration
  double ultimate_error = 0.0;   ///< sup ||a(t)|| after the transient
  double ultimate_weight = 0.0;  ///< sup ||Z_hat||_F after the transient
  /// The trial's own bound on ultimate_error (a bound that depends on the
  /// trial's measurements); NaN: the common bound_a.
  double bound = std::numeric_limits<double>::quiet_NaN();
};

/// The UUB theorem applied to measured numbers: each premise checked, then the verdict
/// (not_applicable when a premise fails).
struct UubTheoremResult {
  UubVerdict verdict = UubVerdict::kNotApplicable;
  std::vector<UubPremise> premises;
  std::vector<std::string> failed_premises;  ///< "name: required R, actual A"
  int trials = 0, inside = 0, outside = 0, incomplete = 0;
};

/// The verdict of the premises and the trials against the bounds on ||a||
/// and on the weights (a non-finite weight bound is not checked).
UubTheoremResult EvaluateUubTheorem(std::vector<UubPremise> premises,
                                    const std::vector<UubTrialOutcome>& trials, double bound_a,
                                    double weight_bound);

/// A trial inside both bounds (its own bound, if it has one, replaces bound_a).
bool InsideUubBounds(const UubTrialOutcome& t, double bound_a, double weight_bound);

/// The tight ultimate bound of docs/control.md, Section 4b, on the energy
/// norm nu = ||x||_M of a controlled error x with M x' = -(K + C) x + w,
/// dM/dt - 2C skew, x^T K x >= rate * nu^2, and ||w||_{M^-1} <= disturbance
/// from the start time t_w on:
///   sup_{t >= t_w + elapsed} nu(t) <= nu_start e^{-rate elapsed} + disturbance / rate   [D13]
/// where nu_start = nu(t_w). Infinite for rate <= 0; throws InputError for a
/// negative or non-finite disturbance, nu_start or elapsed.
double TightUltimateBound(double rate, double disturbance, double nu_start, double elapsed);

// --- What a closed-loop run measures for the bounds (the uub study's) -----

/// f2 - f2_hat of eq. (20) without the derivative filter's part, per motor:
/// (r - r_0) I + (L - L_0) dI_ad/dt + (N K_e - N_0 K_e0) qdot, from the true
/// and the nominal motors [V]; its norm is what rho_2 of eq. (41) bounds.
Eigen::VectorXd CurrentLoopMismatch(const std::vector<Motor>& true_motors,
                                    const std::vector<Motor>& nominal_motors,
                                    const Eigen::VectorXd& current,
                                    const Eigen::VectorXd& current_desired_rate,
                                    const Eigen::VectorXd& joint_speed);

/// The arm's lumped disturbance w of the error dynamics M_a0 adot = -(k_d I +
/// C_a10) a + w (docs/control.md [D5]): w = M_a0 adot + C_a10 a + k_d a, with
/// c0a = C_a10(q, qdot) a and `damping` the design's k_d(t) [N m].
Eigen::VectorXd ArmLumpedDisturbance(const Eigen::MatrixXd& M0, const Eigen::VectorXd& adot,
                                     const Eigen::VectorXd& c0a, double damping,
                                     const Eigen::VectorXd& a);

/// The function the MENN approximates, sampled: g = f1 + tau_dist - f1_0 with
/// f1 = M_a0 adot + C_a10 a + K_1,0 I (eq. 10 written with the nominal K_1),
/// the joint disturbance tau_dist and the nominal feedforward f1_0 (empty:
/// none) [N m].
Eigen::VectorXd MennTarget(const Eigen::MatrixXd& M0, const Eigen::VectorXd& adot,
                           const Eigen::VectorXd& c0a, const Eigen::VectorXd& k1,
                           const Eigen::VectorXd& current, const Eigen::VectorXd& tau_dist,
                           const Eigen::VectorXd& f1_nominal);

/// The platform's lumped disturbance of eqs. (49), (50), (58) with the
/// design's damping: M_v0 de_v/dt = -K e_v + w_v, so w_v = M_v0 de_v/dt + K e_v
/// (K the diagonal gains) [N, N m].
Eigen::Vector2d PlatformLumpedDisturbance(const Eigen::Matrix2d& Mv0, const Eigen::Vector2d& ev_dot,
                                          const Eigen::Vector2d& K, const Eigen::Vector2d& e_v);

}  // namespace mobman

#endif  // MOBMAN_CONTROL_UUB_BOUNDS_H_
