// Robust neuro-fuzzy arm controller of Section 4.1 of the paper (Mbede et
// al., see menn.h) with its inner armature-current loop, and the two
// baselines of the UUB study that share its current loop.
//
// Outer loop (eqs. 8-17, 29, 38), with the filtered error of
// docs/control.md (a = -qdot of eq. 8 is the case of a goal at rest and
// lambda = 0):
//   e = q_d - q,  a = (qdot_d - qdot) + Lambda e,
//   tau_d = f1_hat + K_D a + F_art - gamma_1,   I_ad = K_1^{-1} tau_d,
//   gamma_1 = -K_z (||Z_hat||_F + Z_M) a                         eq. (38)
// (the sign of gamma_1 in I_ad is minus: eqs. 15 and 16 disagree; with it
// the closed loop is eq. 16 and the Lyapunov derivative is negative outside
// the bound, docs/control.md). f1_hat = f1_0 + W^T sigma(V^T x_1) with the
// nominal feedforward f1_0 = M_a0 (qddot_d + Lambda edot) + C_a10 (qdot_d +
// Lambda e) + G_0 + F_0, or the MENN alone (the paper) without it.
// Inner loop (eqs. 13, 18, 41), eta = I_ad - I:
//   u_e = f2_hat + K_P eta + gamma_2,   f2_hat = r_0 I + L_0 dI_ad/dt + N K_e0 qdot,
//   gamma_2 = eta rho_2^2 / (||eta|| rho_2 + eps_2).
// dI_ad/dt comes from a first-order filter (a controller state).
#ifndef MOBMAN_CONTROL_ARM_CONTROLLER_H_
#define MOBMAN_CONTROL_ARM_CONTROLLER_H_

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mobman/control/menn.h"
#include "mobman/model/nominal_model.h"

namespace mobman {

/// Inner armature-current loop of eqs. (18) and (41), shared by every
/// controller.
struct CurrentLoopOptions {
  double kp = 20.0;    ///< K_P = kp I of eq. (18) [V/A], > 0
  double rho2 = 2.0;   ///< rho_2 of eq. (41), bound on ||f2 - f2_hat|| [V], >= 0
  double eps2 = 0.05;  ///< eps_2 of eq. (41) [V], > 0
  /// Time constant of the filter whose output derivative is dI_ad/dt [s], > 0.
  double derivative_time_constant = 2e-3;
  /// The MENN's tuning laws (39)-(40), (59)-(60) learn from a joint's error
  /// only while its amplifier is not saturated: the error's weight falls
  /// from 1 at |u_e| = saturation_onset u_max to 0 at u_max
  /// (SaturationAdaptationWeights). In (0, 1).
  double saturation_onset = 0.9;
  /// false: the tuning laws ignore the saturation (the paper's; a negative
  /// control).
  bool saturation_aware = true;
  /// Throws InputError naming `prefix`.field for a value out of range.
  void Validate(const std::string& prefix) const;
};

/// The weight of each motor's error in the MENN's tuning laws at the
/// commanded voltages u (per motor): 1 for |u_k| <= onset u_max,k, 0 for
/// |u_k| >= u_max,k, a C1 smoothstep between. Conditional adaptation (an
/// anti-windup): while the amplifier saturates the error grows whatever
/// the network outputs, and learning from it winds the weights up. A
/// motor without a voltage limit (u_max <= 0) weighs 1.
Eigen::VectorXd SaturationAdaptationWeights(const std::vector<Motor>& nominal,
                                            const Eigen::VectorXd& voltage, double onset);

/// u_e of eq. (18) with gamma_2 of eq. (41) for motors with nominal
/// constants: desired current, its derivative, measured current and joint
/// speed (all per motor). Returns the commanded voltages [V].
Eigen::VectorXd CurrentLoopVoltage(const std::vector<Motor>& nominal,
                                   const CurrentLoopOptions& options,
                                   const Eigen::VectorXd& current_desired,
                                   const Eigen::VectorXd& current_desired_rate,
                                   const Eigen::VectorXd& current,
                                   const Eigen::VectorXd& joint_speed);

enum class ArmLaw {
  kMenn,            ///< the paper's robust MENN controller (eq. 29)
  kPdGravity,       ///< baseline: tau_d = K_D a + G_0(q)
  kComputedTorque,  ///< baseline: tau_d = f1_0 + K_D a (nominal model, no MENN)
};
std::string ArmLawName(ArmLaw law);
/// "menn", "pd_gravity", "computed_torque"; throws InputError otherwise.
ArmLaw ParseArmLaw(const std::string& name);

/// The arm controller's gains and settings (eqs. 15, 18, 38-41).
struct ArmControllerOptions {
  ArmLaw law = ArmLaw::kMenn;
  double kd = 10.0;                 ///< K_D = kd I of eq. (15) [N m s/rad], > 0
  double lambda = 5.0;              ///< Lambda = lambda I of the filtered error [1/s], >= 0
  double kz = 0.05;                 ///< K_z of eq. (38) [N m s/rad], >= 0
  double z_max = 20.0;              ///< Z_M of eq. (38), bound on ||Z||_F, > 0
  bool nominal_feedforward = true;  ///< f1_hat = f1_0 + MENN (false: the MENN alone)
  /// The tuning laws (39)-(40) run (false: the weights stay at their initial
  /// values; a deliberately broken controller for the negative controls of
  /// `mobman uub`).
  bool adaptation = true;
  /// The robust term enters I_ad with the sign printed in eq. (15), +gamma_1,
  /// which makes it anti-damping (docs/control.md, Section 1); a deliberately
  /// broken controller for the negative controls. Default: the corrected sign.
  bool robust_sign_as_printed = false;
  CurrentLoopOptions current;
  /// Hidden units, gains, e-modification, context; inputs and outputs are set
  /// by the controller.
  MennOptions menn;
  /// Throws InputError naming arm.field for a value out of range.
  void Validate() const;
};

/// Joint reference: minimum-jerk motion from start to goal over move_time,
/// plus an optional sinusoid (persistent excitation), then [q_d, qdot_d,
/// qddot_d] at time t; or, if `trajectory` is set, that trajectory alone
/// (an excitation trajectory, say).
struct ArmReference {
  using Trajectory =
      std::function<void(double t, Eigen::VectorXd* q, Eigen::VectorXd* qd, Eigen::VectorXd* qdd)>;
  Eigen::VectorXd start, goal;     ///< [rad]
  double move_time = 2.0;          ///< [s], > 0
  Eigen::VectorXd sine_amplitude;  ///< [rad] (empty: none)
  double sine_frequency = 0.5;     ///< [Hz]
  Trajectory trajectory;           ///< replaces the above when set; n entries each
  void Evaluate(double t, Eigen::VectorXd* q, Eigen::VectorXd* qd, Eigen::VectorXd* qdd) const;
};

/// What the arm controller measures.
struct ArmMeasurement {
  double t = 0.0;                  ///< [s]
  Eigen::VectorXd q, qd, current;  ///< joint angles [rad], speeds [rad/s], armature currents [A]
  /// Platform inputs of x_1 when the base moves: [v, omega, vdot, omegadot]
  /// (eq. 43: qdot_v = S v); empty on a fixed base.
  Eigen::VectorXd platform;
  Eigen::VectorXd artificial_force;  ///< F_art of eq. (15) [N m] (empty: zero)
};

/// Everything one evaluation computes (for recording and the bounds).
struct ArmOutput {
  Eigen::VectorXd voltage;     ///< commanded u_e [V]
  Eigen::VectorXd q_d, e, a;   ///< reference, position error, filtered error a
  Eigen::VectorXd tau_d;       ///< K_1 I_ad [N m]
  Eigen::VectorXd i_ad, eta;   ///< desired current, current error [A]
  Eigen::VectorXd f1_hat;      ///< the MENN's output (zero for the baselines) [N m]
  Eigen::VectorXd f1_nominal;  ///< f1_0 (zero without the nominal feedforward) [N m]
  Eigen::VectorXd sigma;       ///< [1; sigma(V^T x_1)] of the MENN (empty for the baselines)
  double x1_norm = 0.0;        ///< ||x_1|| (0 for the baselines)
  Eigen::VectorXd i_ad_rate;   ///< filtered dI_ad/dt [A/s]
  double weight_norm = 0.0;    ///< ||Z_hat||_F (0 for the baselines)
  double norm_w = 0.0, norm_v = 0.0;
};

/// The part of an evaluation that does not depend on the controller state
/// (reference, errors, nominal feedforward, MENN inputs).
struct ArmPrepared {
  Eigen::VectorXd q_d, qd_d, qdd_d, e, a;
  Eigen::VectorXd tau_known;   ///< terms of tau_d without the MENN and gamma_1 [N m]
  Eigen::VectorXd f1_nominal;  ///< f1_0, the nominal feedforward (zero if not used) [N m]
  Eigen::VectorXd menn_input;
};

/// The controller's description (const, thread-safe to share). Its working
/// state is a flat vector: [filter of I_ad (n); MENN state (law kMenn only)],
/// the MENN part last (it is the non-stiff part, numSlow()).
class ArmController {
 public:
  /// platform_inputs: the base moves and x_1 has the 4 platform inputs.
  /// Throws InputError for invalid options or a reference of wrong size.
  ArmController(NominalArmModel nominal, const ArmControllerOptions& options,
                ArmReference reference, bool platform_inputs);
  const ArmControllerOptions& options() const { return options_; }  ///< as constructed
  const NominalArmModel& nominal() const { return nominal_; }   ///< M_a0, C_a10, G_0, F_0, motors
  const ArmReference& reference() const { return reference_; }  ///< the joint reference
  /// The MENN of eq. (29), or null for the baselines.
  const Menn* menn() const { return law() == ArmLaw::kMenn ? &menn_ : nullptr; }
  ArmLaw law() const { return options_.law; }  ///< the control law
  int n() const { return nominal_.n(); }       ///< the arm's joints
  /// x_1 has the platform inputs [v, omega, vdot, omegadot].
  bool platformInputs() const { return platform_inputs_; }
  int stateSize() const;
  /// Trailing entries of the state that are the MENN's (0 for the baselines).
  int numSlow() const { return law() == ArmLaw::kMenn ? menn_.stateSize() : 0; }
  /// Initial controller state: MENN from the seed, filter at I_ad of the
  /// first measurement.
  Eigen::VectorXd initialState(const ArmMeasurement& m, std::uint64_t seed) const;
  /// Evaluates the law at (m, x); writes dx/dt when xdot is not null.
  void Compute(const ArmMeasurement& m, const double* x, ArmOutput* out, double* xdot) const;
  /// The same in two parts: what does not depend on x, then the rest.
  void Prepare(const ArmMeasurement& m, ArmPrepared* p) const;
  void Compute(const ArmMeasurement& m, const ArmPrepared& p, const double* x, ArmOutput* out,
               double* xdot) const;
  /// d tau_d/d(the MENN part of x) (n x numSlow()) at (p, x): the state
  /// enters tau_d of eq. (29) only through the network's output (eqs. 22,
  /// 25) and the norm ||Z_hat|| of eq. (38)'s robust term, so that a
  /// Jacobian of what tau_d drives (the current loops, the I_ad filter)
  /// follows by the chain rule (ClosedLoop::JacobianColumns). Empty for the
  /// baselines.
  void CommandJacobian(const ArmPrepared& p, const double* x, Eigen::MatrixXd* D) const;
  /// The inner current loop alone (eqs. 18, 41): voltages for desired
  /// currents and their rate, at the measured currents and joint speeds.
  Eigen::VectorXd CurrentLoop(const Eigen::VectorXd& i_ad, const Eigen::VectorXd& i_ad_rate,
                              const Eigen::VectorXd& current, const Eigen::VectorXd& qd) const {
    return CurrentLoopVoltage(nominal_.motors, options_.current, i_ad, i_ad_rate, current, qd);
  }
  /// Names of the MENN inputs u (x_1 without bias and context), in order.
  std::vector<std::string> inputNames() const;

 private:
  Eigen::VectorXd DesiredTorqueNominal(const ArmMeasurement& m, const Eigen::VectorXd& qd_d,
                                       const Eigen::VectorXd& qdd_d, const Eigen::VectorXd& e,
                                       const Eigen::VectorXd& ed) const;
  NominalArmModel nominal_;
  ArmControllerOptions options_;
  ArmReference reference_;
  bool platform_inputs_;
  Menn menn_;
  Eigen::VectorXd k1_;
};

}  // namespace mobman

#endif  // MOBMAN_CONTROL_ARM_CONTROLLER_H_
