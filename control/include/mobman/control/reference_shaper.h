// References that a planner retargets at its rate and that the controllers
// can follow without a jump: quintic segments, C2 across every retarget (a
// jump in a lower derivative would excite the controllers' fast filters at
// every planner tick and cost the integrator a burst of short steps each
// time: docs/navigation.md).
#ifndef MOBMAN_CONTROL_REFERENCE_SHAPER_H_
#define MOBMAN_CONTROL_REFERENCE_SHAPER_H_

#include <Eigen/Core>

namespace mobman {

/// Quintic segments per channel, each from the present value and its first
/// two derivatives to a target reached at rest (zero first and second
/// derivative) after `duration`, then held.
class QuinticShaper {
 public:
  /// At rest at p0.
  explicit QuinticShaper(const Eigen::VectorXd& p0);
  /// From the value and derivatives at t to `target`, reached at rest at
  /// t + duration (> 0).
  void Retarget(double t, const Eigen::VectorXd& target, double duration);
  const Eigen::VectorXd& target() const { return target_; }  ///< the last target
  /// The value and its first two derivatives at t.
  void Evaluate(double t, Eigen::VectorXd* p, Eigen::VectorXd* v, Eigen::VectorXd* a) const;

 private:
  Eigen::MatrixXd c_;  // coefficients of s^0..s^5 per channel
  Eigen::VectorXd target_;
  double t0_ = 0.0, duration_ = 0.0;
};

/// The arm's joint reference toward a planner's target; a move's duration
/// keeps the peak joint speed (1.875 |h| / T for a rest-to-rest quintic)
/// under max_speed, and is at least min_time. A target within 1e-9 rad of
/// the present one is not a new move.
class ArmReferenceShaper {
 public:
  /// At rest at q0 [rad]; peak speed max_speed [rad/s], shortest move min_time [s].
  ArmReferenceShaper(const Eigen::VectorXd& q0, double max_speed, double min_time);
  /// A move from the reference at t to `target` [rad].
  void Retarget(double t, const Eigen::VectorXd& target);
  /// The reference and its first two derivatives at t.
  void Evaluate(double t, Eigen::VectorXd* q, Eigen::VectorXd* qd, Eigen::VectorXd* qdd) const;

 private:
  QuinticShaper q_;
  double max_speed_, min_time_;
};

/// The platform's velocity reference [v_d, omega_d]: the planner's command
/// reached in `ramp` seconds (C2 in v_d, so dv_d/dt of the feedforward is C1).
class VelocityReferenceShaper {
 public:
  /// At rest; a new command is reached in ramp seconds (> 0).
  explicit VelocityReferenceShaper(double ramp);
  /// From the reference at t to the command [v, omega] (a repeated one is
  /// not a new ramp).
  void Retarget(double t, const Eigen::Vector2d& command);
  /// The reference [v, omega] and its derivative at t.
  void Evaluate(double t, Eigen::Vector2d* v, Eigen::Vector2d* vdot) const;

 private:
  QuinticShaper v_;
  double ramp_;
};

}  // namespace mobman

#endif  // MOBMAN_CONTROL_REFERENCE_SHAPER_H_
