// The references a planner retargets: C2 across every retarget, at rest at
// the target after the move, the arm's moves under their speed limit.
#include "mobman/control/reference_shaper.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mobman {
namespace {

// One-sided values at t -/+ a small offset: C2 means the value and both
// derivatives agree to the offset times the next derivative's size.
struct Jet {
  Eigen::VectorXd p, v, a;
};
Jet At(const QuinticShaper& s, double t) {
  Jet j;
  s.Evaluate(t, &j.p, &j.v, &j.a);
  return j;
}

TEST(QuinticShaper, IsTwiceContinuouslyDifferentiableAcrossARetarget) {
  QuinticShaper s(Eigen::Vector2d(0.0, 1.0));
  s.Retarget(0.0, Eigen::Vector2d(1.0, -1.0), 2.0);
  // Mid-move, the old segment's value, speed and acceleration at t = 0.7.
  const Jet before = At(s, 0.7);
  ASSERT_GT(before.v.norm(), 0.1);  // moving: the check below is not at rest
  ASSERT_GT(before.a.norm(), 0.1);
  s.Retarget(0.7, Eigen::Vector2d(-2.0, 3.0), 1.5);
  const Jet after = At(s, 0.7);
  // The new segment starts from the old one's state exactly (its
  // coefficients are those values): rounding only.
  constexpr double kRounding = 1e-14;
  EXPECT_LT((after.p - before.p).norm(), kRounding);
  EXPECT_LT((after.v - before.v).norm(), kRounding);
  EXPECT_LT((after.a - before.a).norm(), kRounding);
  // At rest at the target after the move, and held.
  for (double t : {2.2, 2.2 + 1e-9, 10.0}) {
    const Jet end = At(s, t);
    EXPECT_LT((end.p - Eigen::Vector2d(-2.0, 3.0)).norm(), 1e-12) << t;
    EXPECT_LT(end.v.norm(), 1e-9) << t;
  }
  // The end of the segment meets the hold with zero speed and acceleration
  // (a quintic's boundary conditions), to the polynomial's rounding.
  const Jet last = At(s, 2.2 - 1e-9);
  EXPECT_LT(last.v.norm(), 1e-6);
  EXPECT_LT(last.a.norm(), 1e-5);
  // Negative control: a jump of the target without the shaper is a jump.
  QuinticShaper fresh(Eigen::Vector2d(-2.0, 3.0));
  EXPECT_GT((At(fresh, 0.7).p - before.p).norm(), 1.0);
}

TEST(ArmReferenceShaper, MovesNoFasterThanItsSpeedLimit) {
  const double max_speed = 0.5;
  ArmReferenceShaper arm(Eigen::VectorXd::Zero(3), max_speed, 0.2);
  arm.Retarget(0.0, (Eigen::VectorXd(3) << 1.0, -0.5, 0.2).finished());
  double peak = 0.0;
  for (int k = 0; k <= 4000; ++k) {
    Eigen::VectorXd q, qd, qdd;
    arm.Evaluate(k * 0.001, &q, &qd, &qdd);
    peak = std::max(peak, qd.lpNorm<Eigen::Infinity>());
  }
  // A rest-to-rest quintic peaks at 1.875 h / T with T = 1.875 h / max_speed:
  // at the limit, sampled at 1 ms.
  EXPECT_LE(peak, max_speed * (1 + 1e-9));
  EXPECT_GT(peak, 0.99 * max_speed);
  // A repeated target is not a new move (the reference goes on undisturbed).
  Eigen::VectorXd q1, qd1, qdd1, q2, qd2, qdd2;
  arm.Evaluate(1.0, &q1, &qd1, &qdd1);
  arm.Retarget(0.5, (Eigen::VectorXd(3) << 1.0, -0.5, 0.2).finished());
  arm.Evaluate(1.0, &q2, &qd2, &qdd2);
  EXPECT_EQ((q1 - q2).norm(), 0.0);
}

TEST(ArmReferenceShaper, ARetargetBehindTheMotionStopsFirstAndNeverSwingsOut) {
  // Moving fast toward +1 rad, the target turns back to -0.2 rad (a joint
  // limit just beyond it, as a planner's retreat from an obstacle asks).
  const double max_speed = 1.0, min_time = 0.4;
  ArmReferenceShaper arm(Eigen::VectorXd::Zero(1), max_speed, min_time);
  arm.Retarget(0.0, Eigen::VectorXd::Constant(1, 1.0));
  Eigen::VectorXd p0, v0, a0;
  arm.Evaluate(0.9, &p0, &v0, &a0);
  ASSERT_GT(v0[0], 0.5);  // moving toward the old target
  const Eigen::VectorXd target = Eigen::VectorXd::Constant(1, -0.2);
  arm.Retarget(0.9, target);
  EXPECT_EQ(arm.target()[0], -0.2);
  // C2 across the retarget: the same state on both sides, to rounding.
  Eigen::VectorXd p1, v1, a1;
  arm.Evaluate(0.9, &p1, &v1, &a1);
  constexpr double kRounding = 1e-12;
  EXPECT_LT(std::abs(p1[0] - p0[0]) + std::abs(v1[0] - v0[0]) + std::abs(a1[0] - a0[0]), kRounding);
  // Never beyond the start by more than the natural stopping distance
  // (v0 T / 2 + a0 T^2 / 12 with T = min_time / 2), never below the target,
  // and continuous (1 ms samples: a jump would show as a step > speed * dt).
  const double ts = 0.5 * min_time;
  const double stop = p0[0] + v0[0] * ts / 2 + a0[0] * ts * ts / 12;
  double hi = -1e9, lo = 1e9, prev = p0[0], worst_step = 0.0;
  for (int k = 1; k <= 6000; ++k) {
    Eigen::VectorXd q, qd, qdd;
    arm.Evaluate(0.9 + k * 0.001, &q, &qd, &qdd);
    hi = std::max(hi, q[0]);
    lo = std::min(lo, q[0]);
    worst_step = std::max(worst_step, std::abs(q[0] - prev));
    prev = q[0];
  }
  EXPECT_LE(hi, stop + 1e-9);
  EXPECT_GE(lo, -0.2 - 1e-9);
  EXPECT_NEAR(prev, -0.2, 1e-12);                  // at rest at the target in the end
  EXPECT_LE(worst_step, 3.0 * max_speed * 0.001);  // 3x: the stop's own speed
  // Negative control: the one quintic from the moving state to the target
  // (the shaper's former rule) swings well beyond the stopping point.
  QuinticShaper one(p0);
  one.Start(0.9, p0, v0, a0, target, std::max(min_time, 1.875 * (p0[0] + 0.2) / max_speed));
  EXPECT_GT(one.Excursion(), 0.05);
}

TEST(VelocityReferenceShaper, ReachesTheCommandInTheRampTime) {
  VelocityReferenceShaper v(0.5);
  v.Retarget(1.0, Eigen::Vector2d(0.3, -0.2));
  Eigen::Vector2d vel, acc;
  v.Evaluate(1.0, &vel, &acc);
  EXPECT_EQ(vel.norm(), 0.0);
  v.Evaluate(1.25, &vel, &acc);
  EXPECT_NEAR(vel[0], 0.15, 1e-12);  // the quintic's midpoint is half way
  v.Evaluate(1.5, &vel, &acc);
  EXPECT_NEAR(vel[0], 0.3, 1e-12);
  EXPECT_NEAR(vel[1], -0.2, 1e-12);
  EXPECT_LT(acc.norm(), 1e-9);
}

}  // namespace
}  // namespace mobman
