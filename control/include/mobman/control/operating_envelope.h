// The operating envelope of a closed loop: the largest magnitudes of the
// references and known inputs the controllers of Section 4 of the paper
// (Mbede et al., see menn.h) were driven with. A navigation run measures the
// envelope it used, the UUB study the envelope its trials covered, and a
// monitor says when a run leaves the envelope a study certified
// (docs/uub.md, "Operating envelope"). Also the references that cover an
// envelope: planner-like commands drawn at random within the planners'
// limits, shaped as navigation shapes them (reference_shaper.h).
#ifndef MOBMAN_CONTROL_OPERATING_ENVELOPE_H_
#define MOBMAN_CONTROL_OPERATING_ENVELOPE_H_

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "mobman/control/reference_shaper.h"

namespace mobman {

/// One instant's references: the platform's [v_d, omega_d] and its
/// derivative, the arm's joint reference speeds and accelerations, the
/// artificial force F_art of eq. (15) and its rate (empty: none).
struct EnvelopeSample {
  double v = 0.0;                    ///< v_d [m/s]
  double omega = 0.0;                ///< omega_d [rad/s]
  double v_dot = 0.0;                ///< dv_d/dt [m/s^2]
  double omega_dot = 0.0;            ///< domega_d/dt [rad/s^2]
  Eigen::VectorXd arm_speed;         ///< qdot_d per joint [rad/s]
  Eigen::VectorXd arm_acceleration;  ///< qddot_d per joint [rad/s^2]
  Eigen::VectorXd force;             ///< F_art per joint [N m] (empty: zero)
  /// F_art's planned change over the present planner period, divided by
  /// the period, per joint [N m/s] (empty: zero): the rate the arm
  /// planner's limit bounds (ArtificialForceLimits::rate), which the
  /// quintic over the period reaches 1.875 times at its middle.
  Eigen::VectorXd force_rate;
  /// A sample of the platform's reference v = [v_d, omega_d] and its
  /// derivative; the arm's and F_art's parts empty.
  static EnvelopeSample OfPlatform(const Eigen::Vector2d& v, const Eigen::Vector2d& vdot);
};

/// The largest magnitude of every quantity of EnvelopeSample over a set of
/// instants (the arm's per joint).
struct EnvelopeExtent {
  double v = 0.0;                    ///< largest |v_d| [m/s]
  double omega = 0.0;                ///< largest |omega_d| [rad/s]
  double v_dot = 0.0;                ///< largest |dv_d/dt| [m/s^2]
  double omega_dot = 0.0;            ///< largest |domega_d/dt| [rad/s^2]
  Eigen::VectorXd arm_speed;         ///< per joint, largest |qdot_d| [rad/s]
  Eigen::VectorXd arm_acceleration;  ///< per joint, largest |qddot_d| [rad/s^2]
  Eigen::VectorXd force;             ///< per joint, largest |F_art| [N m]
  Eigen::VectorXd force_rate;        ///< per joint, largest |dF_art/dt| [N m/s]
  long samples = 0;                  ///< instants observed
  /// Takes the sample's magnitudes in (the vectors sized on the first one).
  void Observe(const EnvelopeSample& s);
  /// The larger of this and `other`, quantity by quantity.
  void Merge(const EnvelopeExtent& other);
};

/// An instant's quantity beyond a certified extent.
struct EnvelopeExcess {
  std::string quantity;  ///< v, omega, v_dot, omega_dot, arm_speed[j], ... (j from 0)
  double value = 0.0;    ///< the instant's magnitude
  double limit = 0.0;    ///< the certified largest
};

/// The extent over all instants and over those while the platform turns
/// (|omega_d| >= turning_rate): the arm's motion and F_art during turns are
/// what couples the subsystems most.
struct OperatingEnvelope {
  /// An instant counts as turning from this |omega_d| on [rad/s].
  static constexpr double kTurningRate = 0.1;
  EnvelopeExtent all;      ///< over every instant
  EnvelopeExtent turning;  ///< over the instants while the platform turns
  /// Takes one instant in.
  void Observe(const EnvelopeSample& s);
  /// The larger of this and `other`.
  void Merge(const OperatingEnvelope& other);
  /// The sample's quantities beyond this envelope (a turning instant
  /// against `turning`, any other against `all`), each beyond its limit by
  /// more than a relative 1e-6 (the rounding of a written envelope); empty:
  /// inside. Quantities this envelope has no entry for (an arm of other
  /// size) are beyond it.
  std::vector<EnvelopeExcess> Excesses(const EnvelopeSample& s) const;
};

/// References of the platform, the arm and F_art over time, as a closed
/// loop's controllers take them.
class OperatingReference {
 public:
  virtual ~OperatingReference() = default;
  /// The platform's reference [v_d, omega_d] and its derivative at t.
  virtual void Platform(double t, Eigen::Vector2d* v, Eigen::Vector2d* vdot) const = 0;
  /// The arm's reference and its first two derivatives at t.
  virtual void Arm(double t, Eigen::VectorXd* q, Eigen::VectorXd* qd,
                   Eigen::VectorXd* qdd) const = 0;
  /// F_art at t and its time derivative [N m, N m/s] (empty: none).
  virtual void Force(double t, Eigen::VectorXd* f, Eigen::VectorXd* fdot) const = 0;
  /// The references at t as an envelope sample (F_art's rate its time
  /// derivative).
  virtual EnvelopeSample Sample(double t) const;
};

/// The limits a planner keeps its commands in, and how navigation shapes
/// them (docs/navigation.md): the references that cover an envelope are
/// drawn within these.
struct EnvelopeLimits {
  double max_speed = 0.5;           ///< forward |v| [m/s] (platform.max_speed)
  double max_reverse_speed = 0.25;  ///< backward |v| [m/s] (platform.max_reverse_speed)
  double max_yaw_rate = 1.0;        ///< |omega| [rad/s] (platform.max_yaw_rate)
  double max_accel = 0.5;           ///< command change per second [m/s^2] (platform.max_accel)
  double max_yaw_accel = 2.0;       ///< [rad/s^2] (platform.max_yaw_accel)
  double velocity_ramp = 0.4;       ///< the velocity reference's ramp [s] (closed_loop)
  double planner_dt = 0.05;         ///< the planners' period [s] (run.dt)
  double arm_max_speed = 0.6;       ///< peak joint speed of an arm move [rad/s] (closed_loop)
  double arm_min_move_time = 0.6;   ///< shortest arm move [s] (closed_loop)
  /// The arm's targets are drawn per joint in [arm_low, arm_high] [rad].
  Eigen::VectorXd arm_low;
  Eigen::VectorXd arm_high;  ///< the targets' upper ends per joint [rad]
  /// F_art's bound per joint [N m] (the arm planner's
  /// ArtificialForceLimits; empty: no artificial force).
  Eigen::VectorXd force_bound;
  Eigen::VectorXd force_rate;  ///< F_art's rate limit per joint [N m/s]
  /// Throws InputError naming `prefix` + the field for a value out of range.
  void Validate(const std::string& prefix) const;
};

/// The corners' run of EnvelopeReference, for the runs that estimate a
/// disturbance bound (the whole robot's pilots).
struct EnvelopeExtremes {
  bool enabled = false;  ///< the corners instead of random segments
  /// The cycle begins here [s], at rest before: the time from which the
  /// run's disturbance is measured, so that every move and stop of the
  /// cycle falls where it counts.
  double start = 0.0;
  /// The cycle's first move: 0 ahead, 1 the spot turn, 2 backwards, 3 the
  /// arc (modulo 4). A 10 s run from t_w = 2.5 s holds two moves and their
  /// stops; runs starting at each move cover every corner.
  int first = 0;
};

/// Planner-like references over [0, duration]: segments of 0.8-2.5 s, each
/// a spot turn, an arc, a straight run or a safety stop (one in four each)
/// with its commands drawn up to the limits (a spot turn at the largest yaw
/// rate, either sign; half the straight runs at full speed; a stop drops
/// the command to rest at once, as the safety governor does), an arm move to a
/// random target at each segment's start (so the arm moves while the
/// platform turns) and F_art driven toward a target per joint (its bound,
/// either sign, or within it, even odds) at its rate limit. Each
/// planner period the command moves toward the segment's by at most the
/// acceleration limits and the shapers retarget, as navigation does; the
/// references are C2. Deterministic in (limits, seed, start).
///
/// With `extremes` enabled, the envelope's corners instead, from
/// extremes.start on (at rest before) and from the cycle's move
/// extremes.first: full speed ahead, a stop, a spot turn at the full yaw
/// rate, a stop, full speed backwards, a stop, a full-speed arc, a stop,
/// and again (2 s each move, 1 s each stop, signs at random), the arm from
/// corner to corner of its targets' box, F_art at its bound on every joint
/// with its sign drawn at each segment.
class EnvelopeReference : public OperatingReference {
 public:
  /// The arm starts at rest at q0 (size of arm_low); duration > 0.
  EnvelopeReference(const EnvelopeLimits& limits, double duration, std::uint64_t seed,
                    const Eigen::VectorXd& q0, const EnvelopeExtremes& extremes = {});
  void Platform(double t, Eigen::Vector2d* v, Eigen::Vector2d* vdot) const override;
  void Arm(double t, Eigen::VectorXd* q, Eigen::VectorXd* qd, Eigen::VectorXd* qdd) const override;
  /// F_art (zero without a bound).
  void Force(double t, Eigen::VectorXd* f, Eigen::VectorXd* fdot) const override;
  /// The references at t, F_art's rate that of the planner period.
  EnvelopeSample Sample(double t) const override;
  /// The segments' kinds in order: spot_turn, arc, straight, safety_stop.
  const std::vector<std::string>& segments() const { return kinds_; }

 private:
  template <class S>
  struct Schedule {
    std::vector<double> t;            // retarget instants, increasing
    std::vector<S> state;             // the shaper just after each
    size_t Index(double time) const;  // of the last retarget at or before time
    const S& At(double time) const { return state[Index(time)]; }
  };
  Schedule<VelocityReferenceShaper> platform_;
  Schedule<ArmReferenceShaper> arm_;
  Schedule<QuinticShaper> force_;
  std::vector<std::string> kinds_;
  int n_ = 0;
  bool has_force_ = false;
  double planner_dt_ = 0.05;
};

/// A recorded run's references (a navigate run's v_d, omega_d and arm joint
/// references) replayed from `offset` on: natural cubic splines through the
/// records (C2; the arm's qddot_d is the spline's), held after the last
/// record; the platform's reference rises from rest to the recording's as
/// a quintic over `ramp` seconds (the trial's plant starts at rest). No F_art
/// (a run's file does not record it).
class RecordedReference : public OperatingReference {
 public:
  /// t: the records' times, increasing (>= 2); platform: 2 x T [v_d;
  /// omega_d]; arm: n x T. offset >= 0, ramp > 0.
  RecordedReference(const Eigen::VectorXd& t, const Eigen::MatrixXd& platform,
                    const Eigen::MatrixXd& arm, double offset, double ramp);
  void Platform(double t, Eigen::Vector2d* v, Eigen::Vector2d* vdot) const override;
  void Arm(double t, Eigen::VectorXd* q, Eigen::VectorXd* qd, Eigen::VectorXd* qdd) const override;
  /// Empty: no F_art.
  void Force(double t, Eigen::VectorXd* f, Eigen::VectorXd* fdot) const override;

 private:
  // Values, first and second derivatives of every channel at the record time s.
  void Spline(double s, const Eigen::MatrixXd& y, const Eigen::MatrixXd& m, Eigen::VectorXd* p,
              Eigen::VectorXd* d1, Eigen::VectorXd* d2) const;
  Eigen::VectorXd t_;
  Eigen::MatrixXd platform_, arm_;      // records, one column each
  Eigen::MatrixXd platform_m_, arm_m_;  // second derivatives at the records
  double offset_, ramp_;
};

}  // namespace mobman

#endif  // MOBMAN_CONTROL_OPERATING_ENVELOPE_H_
