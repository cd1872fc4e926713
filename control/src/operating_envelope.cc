#include "mobman/control/operating_envelope.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "mobman/model/errors.h"
#include "mobman/model/format.h"

namespace mobman {

namespace {

// Per-entry max of |x| into *m (sized on first use; an empty x is zero).
void MaxAbs(const Eigen::VectorXd& x, Eigen::VectorXd* m) {
  if (x.size() == 0) return;
  if (m->size() == 0) m->setZero(x.size());
  if (m->size() != x.size()) return;
  *m = m->cwiseMax(x.cwiseAbs());
}

void MaxOf(const Eigen::VectorXd& x, Eigen::VectorXd* m) {
  if (x.size() == 0) return;
  if (m->size() == 0) m->setZero(x.size());
  if (m->size() == x.size()) *m = m->cwiseMax(x);
}

bool Beyond(double value, double limit) { return !(value <= limit * (1.0 + 1e-6) + 1e-12); }

void Check(const std::string& name, double value, double limit, std::vector<EnvelopeExcess>* out) {
  if (Beyond(std::abs(value), limit)) out->push_back({name, std::abs(value), limit});
}

void CheckVector(const std::string& name, const Eigen::VectorXd& x, const Eigen::VectorXd& limit,
                 std::vector<EnvelopeExcess>* out) {
  for (int j = 0; j < x.size(); ++j) {
    const double lim = j < limit.size() ? limit[j] : 0.0;
    Check(name + "[" + std::to_string(j) + "]", x[j], lim, out);
  }
}

}  // namespace

EnvelopeSample EnvelopeSample::OfPlatform(const Eigen::Vector2d& v, const Eigen::Vector2d& vdot) {
  EnvelopeSample s;
  s.v = v[0];
  s.omega = v[1];
  s.v_dot = vdot[0];
  s.omega_dot = vdot[1];
  return s;
}

void EnvelopeExtent::Observe(const EnvelopeSample& s) {
  v = std::max(v, std::abs(s.v));
  omega = std::max(omega, std::abs(s.omega));
  v_dot = std::max(v_dot, std::abs(s.v_dot));
  omega_dot = std::max(omega_dot, std::abs(s.omega_dot));
  MaxAbs(s.arm_speed, &arm_speed);
  MaxAbs(s.arm_acceleration, &arm_acceleration);
  MaxAbs(s.force, &force);
  MaxAbs(s.force_rate, &force_rate);
  ++samples;
}

void EnvelopeExtent::Merge(const EnvelopeExtent& o) {
  v = std::max(v, o.v);
  omega = std::max(omega, o.omega);
  v_dot = std::max(v_dot, o.v_dot);
  omega_dot = std::max(omega_dot, o.omega_dot);
  MaxOf(o.arm_speed, &arm_speed);
  MaxOf(o.arm_acceleration, &arm_acceleration);
  MaxOf(o.force, &force);
  MaxOf(o.force_rate, &force_rate);
  samples += o.samples;
}

void OperatingEnvelope::Observe(const EnvelopeSample& s) {
  all.Observe(s);
  if (std::abs(s.omega) >= kTurningRate) turning.Observe(s);
}

void OperatingEnvelope::Merge(const OperatingEnvelope& o) {
  all.Merge(o.all);
  turning.Merge(o.turning);
}

std::vector<EnvelopeExcess> OperatingEnvelope::Excesses(const EnvelopeSample& s) const {
  const EnvelopeExtent& e = std::abs(s.omega) >= kTurningRate ? turning : all;
  std::vector<EnvelopeExcess> out;
  // Turning instants are judged against the turning extent, but a turn
  // rate itself only against the whole run's (the turning extent is a part
  // of it).
  Check("v", s.v, e.v, &out);
  Check("omega", s.omega, all.omega, &out);
  Check("v_dot", s.v_dot, e.v_dot, &out);
  Check("omega_dot", s.omega_dot, e.omega_dot, &out);
  CheckVector("arm_speed", s.arm_speed, e.arm_speed, &out);
  CheckVector("arm_acceleration", s.arm_acceleration, e.arm_acceleration, &out);
  CheckVector("force", s.force, e.force, &out);
  CheckVector("force_rate", s.force_rate, e.force_rate, &out);
  return out;
}

void EnvelopeLimits::Validate(const std::string& prefix) const {
  const auto positive = [&](const char* field, double v) {
    if (!(v > 0) || !std::isfinite(v)) {
      throw InputError(prefix + field + " = " + FormatNumber(v) + ", must be > 0 and finite");
    }
  };
  const auto nonnegative = [&](const char* field, double v) {
    if (!(v >= 0) || !std::isfinite(v)) {
      throw InputError(prefix + field + " = " + FormatNumber(v) + ", must be >= 0 and finite");
    }
  };
  positive("max_speed", max_speed);
  nonnegative("max_reverse_speed", max_reverse_speed);
  positive("max_yaw_rate", max_yaw_rate);
  positive("max_accel", max_accel);
  positive("max_yaw_accel", max_yaw_accel);
  positive("velocity_ramp", velocity_ramp);
  positive("planner_dt", planner_dt);
  positive("arm_max_speed", arm_max_speed);
  positive("arm_min_move_time", arm_min_move_time);
  if (arm_low.size() != arm_high.size() || !(arm_low.array() <= arm_high.array()).all() ||
      !arm_low.allFinite() || !arm_high.allFinite()) {
    throw InputError(prefix + "arm_low, arm_high: must be finite, of one size, low <= high");
  }
  if (force_bound.size() != force_rate.size() || (force_bound.array() < 0).any() ||
      (force_rate.array() < 0).any() || !force_bound.allFinite() || !force_rate.allFinite()) {
    throw InputError(prefix + "force_bound, force_rate: must be finite, >= 0, of one size");
  }
}

template <class S>
size_t EnvelopeReference::Schedule<S>::Index(double time) const {
  // The first state holds before the first retarget.
  const auto it = std::upper_bound(t.begin(), t.end(), time);
  return it == t.begin() ? 0 : static_cast<size_t>(it - t.begin()) - 1;
}

EnvelopeReference::EnvelopeReference(const EnvelopeLimits& L, double duration, std::uint64_t seed,
                                     const Eigen::VectorXd& q0, const EnvelopeExtremes& corners)
    : n_(static_cast<int>(q0.size())),
      has_force_(L.force_bound.size() == q0.size()),
      planner_dt_(L.planner_dt) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  VelocityReferenceShaper vel(L.velocity_ramp);
  ArmReferenceShaper arm(q0, L.arm_max_speed, L.arm_min_move_time);
  QuinticShaper force(Eigen::VectorXd::Zero(n_));
  const double lowest = -std::numeric_limits<double>::infinity();
  platform_ = {{lowest}, {vel}};
  arm_ = {{lowest}, {arm}};
  force_ = {{lowest}, {force}};
  Eigen::Vector2d cmd = Eigen::Vector2d::Zero(), goal = Eigen::Vector2d::Zero();
  Eigen::VectorXd f = Eigen::VectorXd::Zero(n_), f_goal = f;
  const bool extremes = corners.enabled;
  double next_segment = extremes ? std::max(0.0, corners.start) : 0.0;
  long segment = 0;
  const long ticks = static_cast<long>(std::ceil(duration / L.planner_dt));
  for (long k = 0; k <= ticks; ++k) {
    const double t = k * L.planner_dt;
    if (t >= next_segment) {
      // A new segment: its kind, its command, an arm target, a force target.
      // The extremes' cycle: ahead, stop, spot turn, stop, back, stop, arc, stop.
      static const int kCycle[] = {2, 3, 0, 3, 2, 3, 1, 3};
      const long at = (segment + 2 * (((corners.first % 4) + 4) % 4)) % 8;  // in the cycle
      const int kind = extremes ? kCycle[at] : static_cast<int>(4.0 * unit(rng)) % 4;
      const double sign = unit(rng) < 0.5 ? -1.0 : 1.0;
      // Half the straight runs at full speed, every spot turn at the full
      // yaw rate (as the planners command them), the arcs anywhere within.
      const bool full = unit(rng) < 0.5;
      if (kind == 0) {
        goal << 0.0, sign * L.max_yaw_rate;
      } else if (kind == 1) {
        goal << uniform(-L.max_reverse_speed, L.max_speed), uniform(-1.0, 1.0) * L.max_yaw_rate;
        if (extremes) goal << L.max_speed, sign * L.max_yaw_rate;
      } else if (kind == 2) {
        goal << (full ? L.max_speed : uniform(-L.max_reverse_speed, L.max_speed)), 0.0;
        if (extremes) goal[0] = at == 0 ? L.max_speed : -L.max_reverse_speed;
      } else {
        // The safety governor's stop (navigation_supervisor.h): the command
        // drops to rest at once, past the acceleration limits.
        goal.setZero();
        cmd.setZero();
      }
      static const char* const kKinds[] = {"spot_turn", "arc", "straight", "safety_stop"};
      kinds_.push_back(kKinds[kind]);
      Eigen::VectorXd target(n_);
      for (int j = 0; j < n_; ++j) {
        target[j] = uniform(L.arm_low[j], L.arm_high[j]);
        if (extremes) target[j] = segment % 2 == (j % 2) ? L.arm_low[j] : L.arm_high[j];
      }
      arm.Retarget(t, target);
      arm_.t.push_back(t);
      arm_.state.push_back(arm);
      // F_art: half the joints' targets at their bound (the arm planner's
      // saturated push), the others within it.
      if (has_force_) {
        for (int j = 0; j < n_; ++j) {
          const double u = uniform(-1.0, 1.0);
          const bool at_bound = extremes || unit(rng) < 0.5;
          f_goal[j] = (at_bound ? (u < 0 ? -1.0 : 1.0) : u) * L.force_bound[j];
        }
      }
      next_segment = t + (extremes ? (kind == 3 ? 1.0 : 2.0) : uniform(0.8, 2.5));
      ++segment;
    }
    // The planner's period: the command toward the segment's within the
    // acceleration limits (local_planner.cc), F_art toward its target
    // within its rate (LimitArtificialForce), both shaped over the period.
    const Eigen::Vector2d step(L.max_accel * L.planner_dt, L.max_yaw_accel * L.planner_dt);
    cmd = cmd + (goal - cmd).cwiseMax(-step).cwiseMin(step);
    vel.Retarget(t, cmd);
    platform_.t.push_back(t);
    platform_.state.push_back(vel);
    if (has_force_) {
      const Eigen::VectorXd df = L.force_rate * L.planner_dt;
      f = f + (f_goal - f).cwiseMax(-df).cwiseMin(df);
      force.Retarget(t, f, L.planner_dt);
      force_.t.push_back(t);
      force_.state.push_back(force);
    }
  }
}

void EnvelopeReference::Platform(double t, Eigen::Vector2d* v, Eigen::Vector2d* vdot) const {
  platform_.At(t).Evaluate(t, v, vdot);
}

void EnvelopeReference::Arm(double t, Eigen::VectorXd* q, Eigen::VectorXd* qd,
                            Eigen::VectorXd* qdd) const {
  arm_.At(t).Evaluate(t, q, qd, qdd);
}

void EnvelopeReference::Force(double t, Eigen::VectorXd* f, Eigen::VectorXd* fdot) const {
  Eigen::VectorXd fdd;
  force_.At(t).Evaluate(t, f, fdot, &fdd);
}

EnvelopeSample OperatingReference::Sample(double t) const {
  Eigen::Vector2d v, vdot;
  Platform(t, &v, &vdot);
  EnvelopeSample s = EnvelopeSample::OfPlatform(v, vdot);
  Eigen::VectorXd q;
  Arm(t, &q, &s.arm_speed, &s.arm_acceleration);
  Force(t, &s.force, &s.force_rate);
  return s;
}

EnvelopeSample EnvelopeReference::Sample(double t) const {
  EnvelopeSample s = OperatingReference::Sample(t);
  const size_t k = force_.Index(t);
  s.force_rate = k == 0
                     ? Eigen::VectorXd::Zero(n_)
                     : Eigen::VectorXd((force_.state[k].target() - force_.state[k - 1].target()) /
                                       planner_dt_);
  return s;
}

}  // namespace mobman

namespace mobman {

namespace {

// The second derivatives of natural cubic splines through the columns of y
// at the knots t (one channel per row; Thomas' algorithm, the same
// tridiagonal matrix for every channel).
Eigen::MatrixXd NaturalSplineMoments(const Eigen::VectorXd& t, const Eigen::MatrixXd& y) {
  const Eigen::Index T = t.size();
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(y.rows(), T);
  if (T < 3) return m;
  std::vector<double> c(static_cast<size_t>(T), 0.0);  // the eliminated super-diagonal
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(y.rows(), T);
  for (Eigen::Index i = 1; i + 1 < T; ++i) {
    const double h0 = t[i] - t[i - 1], h1 = t[i + 1] - t[i];
    const Eigen::VectorXd rhs =
        6.0 * ((y.col(i + 1) - y.col(i)) / h1 - (y.col(i) - y.col(i - 1)) / h0);
    const double pivot = 2.0 * (h0 + h1) - h0 * c[size_t(i - 1)];
    c[size_t(i)] = h1 / pivot;
    d.col(i) = (rhs - h0 * d.col(i - 1)) / pivot;
  }
  for (Eigen::Index i = T - 2; i >= 1; --i) m.col(i) = d.col(i) - c[size_t(i)] * m.col(i + 1);
  return m;
}

}  // namespace

RecordedReference::RecordedReference(const Eigen::VectorXd& t, const Eigen::MatrixXd& platform,
                                     const Eigen::MatrixXd& arm, double offset, double ramp)
    : t_(t),
      platform_(platform),
      arm_(arm),
      platform_m_(NaturalSplineMoments(t, platform)),
      arm_m_(NaturalSplineMoments(t, arm)),
      offset_(offset),
      ramp_(ramp) {}

void RecordedReference::Spline(double s, const Eigen::MatrixXd& y, const Eigen::MatrixXd& m,
                               Eigen::VectorXd* p, Eigen::VectorXd* d1, Eigen::VectorXd* d2) const {
  const Eigen::Index T = t_.size();
  if (s >= t_[T - 1]) {  // held after the last record
    *p = y.col(T - 1);
    d1->setZero(y.rows());
    d2->setZero(y.rows());
    return;
  }
  s = std::max(s, t_[0]);
  const auto it = std::upper_bound(t_.data(), t_.data() + T, s);
  const Eigen::Index k = std::max<Eigen::Index>(0, (it - t_.data()) - 1);
  const double h = t_[k + 1] - t_[k];
  const double A = (t_[k + 1] - s) / h, B = (s - t_[k]) / h;
  *p = A * y.col(k) + B * y.col(k + 1) +
       ((A * A * A - A) * m.col(k) + (B * B * B - B) * m.col(k + 1)) * (h * h / 6.0);
  *d1 = (y.col(k + 1) - y.col(k)) / h +
        ((1.0 - 3.0 * A * A) * m.col(k) + (3.0 * B * B - 1.0) * m.col(k + 1)) * (h / 6.0);
  *d2 = A * m.col(k) + B * m.col(k + 1);
}

void RecordedReference::Platform(double t, Eigen::Vector2d* v, Eigen::Vector2d* vdot) const {
  Eigen::VectorXd p, d1, d2;
  Spline(offset_ + t, platform_, platform_m_, &p, &d1, &d2);
  // sigma: a quintic from rest (0) to the recording (1) over the ramp.
  const double x = std::clamp(t / ramp_, 0.0, 1.0);
  const double sigma = x * x * x * (10.0 - 15.0 * x + 6.0 * x * x);
  const double dsigma = t < ramp_ && t > 0 ? 30.0 * x * x * (1.0 - x) * (1.0 - x) / ramp_ : 0.0;
  *v = sigma * p;
  *vdot = dsigma * p + sigma * d1;
}

void RecordedReference::Arm(double t, Eigen::VectorXd* q, Eigen::VectorXd* qd,
                            Eigen::VectorXd* qdd) const {
  Spline(offset_ + t, arm_, arm_m_, q, qd, qdd);
}

void RecordedReference::Force(double, Eigen::VectorXd* f, Eigen::VectorXd* fdot) const {
  f->resize(0);
  fdot->resize(0);
}

}  // namespace mobman
