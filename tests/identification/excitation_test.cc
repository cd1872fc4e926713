#include "mobman/identification/excitation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mobman/model/robot_description.h"
#include "support/test_support.h"

namespace mobman {
namespace {

using ::testing::HasSubstr;

struct Problem {
  Problem() : arm(BuildArmStructure(testing::DefaultRobot())) {
    const int n = arm.n();
    o.lower = arm.q_lower.array() + 0.15;
    o.upper = arm.q_upper.array() - 0.15;
    o.speed_limit.resize(n);
    for (int i = 0; i < n; ++i)
      o.speed_limit[i] = 0.6 * testing::DefaultRobot().joint(arm.joint_names[i]).velocity_limit;
    o.acceleration_limit = Eigen::VectorXd::Constant(n, 3.0);
    o.evaluations = 150;
    base = ComputeBaseParameters(arm, arm.q_lower, arm.q_upper);
  }
  ArmStructure arm;
  ExcitationOptions o;
  BaseParameters base;
};

TEST(Excitation, FourierDerivativesAreConsistent) {
  FourierTrajectory f;
  f.base_frequency = 0.2;
  f.q0 = Eigen::Vector2d(0.1, -0.2);
  f.a = Eigen::MatrixXd::Random(2, 3);
  f.b = Eigen::MatrixXd::Random(2, 3);
  Eigen::VectorXd q, qd, qdd, qp, qdp, qddp, qm, qdm, qddm;
  const double h = 1e-5;
  for (double t : {0.0, 0.7, 3.1}) {
    f.Evaluate(t, &q, &qd, &qdd);
    f.Evaluate(t + h, &qp, &qdp, &qddp);
    f.Evaluate(t - h, &qm, &qdm, &qddm);
    // Central differences: O(h^2) truncation (~1e-10) plus round-off
    // (~1e-16 / h = 1e-11); 1e-8 is far above both.
    EXPECT_TRUE(testing::CompareMatrices((qp - qm) / (2 * h), qd, 1e-8)) << "t = " << t;
    EXPECT_TRUE(testing::CompareMatrices((qdp - qdm) / (2 * h), qdd, 1e-8)) << "t = " << t;
  }
  // Periodic with period 1 / f_f.
  f.Evaluate(5.0 + 0.3, &qp, &qdp, &qddp);
  f.Evaluate(0.3, &q, &qd, &qdd);
  EXPECT_TRUE(testing::CompareMatrices(qp, q, 1e-12));
}

TEST(Excitation, DesignStaysInsideTheLimitsAndLowersTheConditionNumber) {
  const Problem p;
  const ExcitationDesign d = DesignExcitation(p.arm, p.base, p.o);
  EXPECT_EQ(d.evaluations, p.o.evaluations);
  // The fitter's 2 % margin covers the grid's 0.3 % error at 40 points per
  // period of the highest harmonic; this check is on a 10 times finer grid.
  EXPECT_LE(d.range_use, 1.0);
  EXPECT_LE(d.speed_use, 1.0);
  EXPECT_LE(d.acceleration_use, 1.0);
  // Each joint fills its tightest limit: some limit is used above 90 %.
  EXPECT_GT(std::max({d.range_use, d.speed_use, d.acceleration_use}), 0.9);
  EXPECT_TRUE(std::isfinite(d.condition_number));
  EXPECT_LE(d.condition_number, d.initial_condition_number);
  EXPECT_NEAR(ExcitationConditionNumber(p.arm, p.base, d.trajectory, p.o.samples),
              d.condition_number, 1e-9 * d.condition_number);
  // Deterministic for a seed, different for another.
  const ExcitationDesign again = DesignExcitation(p.arm, p.base, p.o);
  EXPECT_EQ(again.condition_number, d.condition_number);
  ExcitationOptions other = p.o;
  other.seed = 2;
  EXPECT_NE(DesignExcitation(p.arm, p.base, other).condition_number, d.condition_number);
}

TEST(Excitation, ARestingJointMakesTheRegressorRankDeficient) {
  const Problem p;
  const ExcitationDesign d = DesignExcitation(p.arm, p.base, p.o);
  FourierTrajectory still = d.trajectory;
  still.a.row(0).setZero();  // the waist does not move
  still.b.row(0).setZero();
  EXPECT_TRUE(std::isinf(ExcitationConditionNumber(p.arm, p.base, still, p.o.samples)));
}

TEST(Excitation, BadOptionsNameTheField) {
  const Problem p;
  ExcitationOptions o = p.o;
  o.harmonics = 0;
  EXPECT_THAT(testing::InputErrorOf([&] { o.Validate(5); }), HasSubstr("harmonics 0"));
  o = p.o;
  o.speed_limit.resize(3);
  EXPECT_THAT(testing::InputErrorOf([&] { o.Validate(5); }),
              HasSubstr("speed_limit has 3 entries, expected 5"));
  o = p.o;
  o.lower[2] = o.upper[2];
  EXPECT_THAT(testing::InputErrorOf([&] { o.Validate(5); }), HasSubstr("range of joint 3"));
}

}  // namespace
}  // namespace mobman
