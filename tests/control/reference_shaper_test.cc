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
