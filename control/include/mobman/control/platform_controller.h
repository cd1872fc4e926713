// Robust neuro-fuzzy velocity controller of the platform, Section 4.2 of the
// paper (Mbede et al., see menn.h), eqs. (46)-(60), mapped to the two wheel
// voltages through their own current loops (eqs. 18, 41).
//
//   e_v = v_d - v                                                   eq. (46)
//   tau_v_bar = f_hat + K e_v - gamma                               eq. (49), (52)
//   gamma = -K_z (||Z_hat||_F + Z_M) e_v - e_v                      eq. (58)
//   f_hat = Mv0_bar dv_d/dt + Fv0_bar(v) (nominal feedforward) + W^T sigma(V^T x)
//   x = [v; v_d; dv_d/dt; qdot_a; qddot_a]                          (after eq. 48)
// with v = [v, omega]. The sign of f in eq. (47) is corrected (docs/control.md):
// Mv_bar de_v/dt = -Cv2_bar e_v + f - tau_v_bar, whose closed loop is eq. (50).
// Wheel torques tau_w = E^{-1} tau_v_bar (eq. 44: tau_v_bar = S^T E_v tau_v),
// desired wheel currents tau_w / (N K_T).
#ifndef MOBMAN_CONTROL_PLATFORM_CONTROLLER_H_
#define MOBMAN_CONTROL_PLATFORM_CONTROLLER_H_

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

#include "mobman/control/arm_controller.h"
#include "mobman/control/menn.h"
#include "mobman/model/plant.h"

namespace mobman {

/// Nominal platform model: eq. (45) terms the controller uses.
struct NominalPlatformModel {
  Eigen::Matrix2d Mv_bar = Eigen::Matrix2d::Identity();  ///< [kg, kg m; kg m, kg m^2]
  Eigen::Matrix2d E = Eigen::Matrix2d::Identity();       ///< tau_v_bar = E [tau_R; tau_L]
  std::vector<Motor> wheel_motors;                       ///< right, left
  double coulomb_smoothing_speed = 0.01;                 ///< s of tanh(phidot / s) [rad/s]
  /// Fv_bar(v) of eq. (45) from the wheels' nominal viscous and Coulomb
  /// friction: E [tau_f,R; tau_f,L] at the wheel speeds phidot = E^T v.
  Eigen::Vector2d friction(const Eigen::Vector2d& v) const;
};

/// Mv_bar and E of a (nominal) mobile plant at the configuration of state.
NominalPlatformModel MakeNominalPlatformModel(const Plant& plant, const SimTK::State& state);

/// The same of a description (its stated values, no payload beyond the
/// description's) at the mobile plant's coordinates q (size of
/// Plant::numCoordinates()): the controller's nominal model, never read off
/// the true plant.
NominalPlatformModel MakeNominalPlatformModel(const RobotDescription& robot,
                                              const Eigen::VectorXd& q);

/// The platform controller's gains and settings (eqs. 49, 58).
struct PlatformControllerOptions {
  double k_v = 1500.0;     ///< K of eq. (49), forward row [N s/m], > 0
  double k_omega = 150.0;  ///< K of eq. (49), yaw row [N m s/rad], > 0
  double kz = 0.05;        ///< K_z of eq. (58), >= 0
  double z_max = 20.0;     ///< Z_M of eq. (58), > 0
  /// f_hat = Mv0_bar dv_d/dt + Fv0_bar(v) + MENN (false: the MENN alone).
  bool nominal_feedforward = true;
  CurrentLoopOptions current;
  /// Inputs and outputs are set by the controller; the output layer learns
  /// forces of tens of newtons, hence the larger G1.
  MennOptions menn = [] {
    MennOptions m;
    m.gain_w = 200.0;
    return m;
  }();
  void Validate() const;
};

/// Velocity reference [v_d, omega_d]: smooth (minimum-jerk) ramps between
/// constant segments. Segment i holds value[i] from time[i] (ramp_time
/// to reach it); or, if `trajectory` is set, that function alone (a
/// planner's commands, say).
struct VelocityReference {
  /// A reference of the caller's own: [v, omega] and its derivative at t.
  using Trajectory = std::function<void(double t, Eigen::Vector2d* v, Eigen::Vector2d* vdot)>;
  std::vector<double> times;            ///< segment starts [s], increasing, times[0] = 0
  std::vector<Eigen::Vector2d> values;  ///< [m/s, rad/s]
  double ramp_time = 1.0;               ///< [s], > 0
  Trajectory trajectory;                ///< replaces the segments when set
  /// v_d = [v, omega] at t and its derivative: the segments' values joined
  /// by minimum-jerk ramps of ramp_time, or the trajectory if set.
  void Evaluate(double t, Eigen::Vector2d* v, Eigen::Vector2d* vdot) const;
  /// Throws InputError, its message starting with `prefix` (which names
  /// the caller's keys, e.g. "Invalid option: uub.platform.reference."),
  /// unless the segments are usable: 1 to 1000 of them, as many values as
  /// times, times starting at 0 and increasing, finite speeds within
  /// |v| <= 5 m/s and |omega| <= 10 rad/s, ramp_time > 0. A reference
  /// given as a trajectory has no segments to check.
  void Validate(const std::string& prefix) const;
};

/// What the platform controller measures at one instant.
struct PlatformMeasurement {
  double t = 0.0;
  Eigen::Vector2d v = Eigen::Vector2d::Zero();  ///< [v, omega]
  Eigen::VectorXd qd_arm, qdd_arm;              ///< arm speeds and (estimated) accelerations
  Eigen::Vector2d wheel_current = Eigen::Vector2d::Zero();  ///< right, left [A]
  Eigen::Vector2d wheel_speed = Eigen::Vector2d::Zero();    ///< right, left, joint side [rad/s]
};

/// The platform controller's voltages and the internal signals it reports.
struct PlatformOutput {
  Eigen::Vector2d voltage = Eigen::Vector2d::Zero();  ///< right, left [V]
  Eigen::Vector2d v_d = Eigen::Vector2d::Zero();
  Eigen::Vector2d e_v = Eigen::Vector2d::Zero();
  Eigen::Vector2d tau_v_bar = Eigen::Vector2d::Zero();
  Eigen::Vector2d i_d = Eigen::Vector2d::Zero(), eta = Eigen::Vector2d::Zero();
  double weight_norm = 0.0;
};

/// State: [filter of the desired wheel currents (2); MENN state] (the MENN
/// part last: it is the non-stiff part, numSlow()).
class PlatformController {
 public:
  PlatformController(NominalPlatformModel nominal, const PlatformControllerOptions& options,
                     VelocityReference reference, int n_arm);
  const PlatformControllerOptions& options() const { return options_; }
  const Menn& menn() const { return menn_; }
  int stateSize() const { return menn_.stateSize() + 2; }
  int numSlow() const { return menn_.stateSize(); }
  Eigen::VectorXd initialState(const PlatformMeasurement& m, std::uint64_t seed) const;
  /// Evaluates the law at (m, x); writes dx/dt when xdot is not null. With
  /// command_offset, tau_v_bar of eq. (49) is offset by it (for the
  /// Jacobian's chain rule: CommandJacobian).
  void Compute(const PlatformMeasurement& m, const double* x, PlatformOutput* out, double* xdot,
               const Eigen::Vector2d* command_offset = nullptr) const;
  /// d tau_v_bar/d(the MENN part of x) (2 x numSlow()) at (m, x): the state
  /// enters eq. (49) only through the network's output and the norm
  /// ||Z_hat|| of eq. (58)'s gamma (ClosedLoop::JacobianColumns).
  void CommandJacobian(const PlatformMeasurement& m, const double* x, Eigen::MatrixXd* D) const;
  /// The wheels' current loops alone (eqs. 18, 41).
  Eigen::VectorXd CurrentLoop(const Eigen::VectorXd& i_d, const Eigen::VectorXd& i_d_rate,
                              const Eigen::VectorXd& current,
                              const Eigen::VectorXd& wheel_speed) const {
    return CurrentLoopVoltage(nominal_.wheel_motors, options_.current, i_d, i_d_rate, current,
                              wheel_speed);
  }

 private:
  // The reference at m.t and the MENN's measured inputs u (x_1 = [1; c; s .* u]).
  Eigen::VectorXd MennInput(const PlatformMeasurement& m, Eigen::Vector2d* v_d,
                            Eigen::Vector2d* vd_dot) const;
  NominalPlatformModel nominal_;
  PlatformControllerOptions options_;
  VelocityReference reference_;
  Menn menn_;
  Eigen::Matrix2d E_inv_;
};

}  // namespace mobman

#endif  // MOBMAN_CONTROL_PLATFORM_CONTROLLER_H_
