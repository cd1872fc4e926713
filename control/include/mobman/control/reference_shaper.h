// References that a planner retargets at its rate and that the controllers
// can follow without a jump: quintic segments, C2 across every retarget (a
// jump in a lower derivative would excite the controllers' fast filters at
// every planner tick and cost the integrator a burst of short steps each
// time: docs/navigation.md).
#ifndef MOBMAN_CONTROL_REFERENCE_SHAPER_H_
#define MOBMAN_CONTROL_REFERENCE_SHAPER_H_

#include <Eigen/Core>
#include <limits>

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
  /// From the value p0 and derivatives v0, a0 given at t (not this
  /// shaper's) to `target`, reached at rest at t + duration (> 0).
  void Start(double t, const Eigen::VectorXd& p0, const Eigen::VectorXd& v0,
             const Eigen::VectorXd& a0, const Eigen::VectorXd& target, double duration);
  /// How far the segment from t0 goes beyond the interval between its start
  /// and its target in any channel (sampled at 50 points) [units of p].
  double Excursion() const;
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
/// the present one is not a new move. A retarget while the reference moves
/// never swings it out beyond its start and its target by more than its
/// stopping distance: where the one quintic would (a target behind the
/// reference's motion, or one it would overshoot), the reference first
/// comes to rest in min_time / 2 (a quintic to its natural stop, v0 T / 2 +
/// a0 T^2 / 12 on), then moves to the target from rest; C2 throughout.
class ArmReferenceShaper {
 public:
  /// At rest at q0 [rad]; peak speed max_speed [rad/s], shortest move min_time [s].
  ArmReferenceShaper(const Eigen::VectorXd& q0, double max_speed, double min_time);
  /// A move from the reference at t to `target` [rad].
  void Retarget(double t, const Eigen::VectorXd& target);
  /// The reference and its first two derivatives at t.
  void Evaluate(double t, Eigen::VectorXd* q, Eigen::VectorXd* qd, Eigen::VectorXd* qdd) const;
  /// The last target [rad].
  const Eigen::VectorXd& target() const { return move_.target(); }

 private:
  QuinticShaper stop_, move_;  // the stop (before t_move_), the move (from t_move_)
  double t_move_ = -std::numeric_limits<double>::infinity();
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
