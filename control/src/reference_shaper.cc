#include "mobman/control/reference_shaper.h"

#include <algorithm>
#include <cmath>

namespace mobman {

QuinticShaper::QuinticShaper(const Eigen::VectorXd& p0) : c_(Eigen::MatrixXd::Zero(p0.size(), 6)) {
  c_.col(0) = p0;
  target_ = p0;
}

void QuinticShaper::Retarget(double t, const Eigen::VectorXd& target, double duration) {
  Eigen::VectorXd p0, v0, a0;
  Evaluate(t, &p0, &v0, &a0);
  Start(t, p0, v0, a0, target, duration);
}

double QuinticShaper::Excursion() const {
  const Eigen::VectorXd p0 = c_.col(0);
  const Eigen::VectorXd lo = p0.cwiseMin(target_), hi = p0.cwiseMax(target_);
  double out = 0.0;
  Eigen::VectorXd p, v, a;
  for (int k = 1; k < 50; ++k) {
    Evaluate(t0_ + duration_ * k / 50.0, &p, &v, &a);
    out = std::max(out, (lo - p).maxCoeff());
    out = std::max(out, (p - hi).maxCoeff());
  }
  return out;
}

void QuinticShaper::Start(double t, const Eigen::VectorXd& p0, const Eigen::VectorXd& v0,
                          const Eigen::VectorXd& a0, const Eigen::VectorXd& target,
                          double duration) {
  const Eigen::VectorXd h = target - p0;
  const double T = duration;
  // p(0) = p0, p'(0) = v0, p''(0) = a0, p(T) = target, p'(T) = p''(T) = 0.
  c_.col(0) = p0;
  c_.col(1) = v0;
  c_.col(2) = 0.5 * a0;
  c_.col(3) = (20 * h - 12 * v0 * T - 3 * a0 * T * T) / (2 * std::pow(T, 3));
  c_.col(4) = (-30 * h + 16 * v0 * T + 3 * a0 * T * T) / (2 * std::pow(T, 4));
  c_.col(5) = (12 * h - 6 * v0 * T - a0 * T * T) / (2 * std::pow(T, 5));
  t0_ = t;
  duration_ = T;
  target_ = target;
}

void QuinticShaper::Evaluate(double t, Eigen::VectorXd* p, Eigen::VectorXd* v,
                             Eigen::VectorXd* a) const {
  if (t - t0_ >= duration_) {
    *p = target_;
    v->setZero(p->size());
    a->setZero(p->size());
    return;
  }
  const double s = std::max(0.0, t - t0_);
  *p = c_.col(0) +
       s * (c_.col(1) + s * (c_.col(2) + s * (c_.col(3) + s * (c_.col(4) + s * c_.col(5)))));
  *v = c_.col(1) +
       s * (2 * c_.col(2) + s * (3 * c_.col(3) + s * (4 * c_.col(4) + s * 5 * c_.col(5))));
  *a = 2 * c_.col(2) + s * (6 * c_.col(3) + s * (12 * c_.col(4) + s * 20 * c_.col(5)));
}

ArmReferenceShaper::ArmReferenceShaper(const Eigen::VectorXd& q0, double max_speed, double min_time)
    : stop_(q0), move_(q0), max_speed_(max_speed), min_time_(min_time) {}

void ArmReferenceShaper::Retarget(double t, const Eigen::VectorXd& target) {
  // 1e-9 rad: a target the planner repeats is not a new move.
  if ((target - move_.target()).lpNorm<Eigen::Infinity>() < 1e-9) return;
  Eigen::VectorXd p0, v0, a0;
  Evaluate(t, &p0, &v0, &a0);
  const auto duration = [&](const Eigen::VectorXd& from) {
    return std::max(min_time_, 1.875 * (target - from).lpNorm<Eigen::Infinity>() / max_speed_);
  };
  move_.Start(t, p0, v0, a0, target, duration(p0));
  t_move_ = t;
  // 1e-3 rad: the swing of a quintic that starts at rest is none; one that
  // starts moving swings by about its speed times its duration.
  if (move_.Excursion() <= 1e-3) return;
  const double ts = 0.5 * min_time_;
  const Eigen::VectorXd rest = p0 + v0 * (ts / 2) + a0 * (ts * ts / 12);
  stop_.Start(t, p0, v0, a0, rest, ts);
  move_.Start(t + ts, rest, Eigen::VectorXd::Zero(p0.size()), Eigen::VectorXd::Zero(p0.size()),
              target, duration(rest));
  t_move_ = t + ts;
}

void ArmReferenceShaper::Evaluate(double t, Eigen::VectorXd* q, Eigen::VectorXd* qd,
                                  Eigen::VectorXd* qdd) const {
  (t < t_move_ ? stop_ : move_).Evaluate(t, q, qd, qdd);
}

VelocityReferenceShaper::VelocityReferenceShaper(double ramp)
    : v_(Eigen::VectorXd::Zero(2)), ramp_(ramp) {}

void VelocityReferenceShaper::Retarget(double t, const Eigen::Vector2d& command) {
  if ((command - Eigen::Vector2d(v_.target())).lpNorm<Eigen::Infinity>() < 1e-12) return;
  v_.Retarget(t, command, ramp_);
}

void VelocityReferenceShaper::Evaluate(double t, Eigen::Vector2d* v, Eigen::Vector2d* vdot) const {
  Eigen::VectorXd p, d, dd;
  v_.Evaluate(t, &p, &d, &dd);
  *v = p;
  *vdot = d;
}

}  // namespace mobman
