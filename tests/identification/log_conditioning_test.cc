// The log's conditioning before a fit: torques from currents, the filtered
// edges, selected rows, the sampling step, the period of an excitation.
#include "mobman/identification/log_conditioning.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mobman/identification/base_parameters.h"
#include "mobman/model/parametric_model.h"
#include "support/test_support.h"

namespace mobman {
namespace {

// A log of two joints sampled at `rate` for `duration` seconds, each joint
// a sum of sines of the given frequencies (rad/s).
MotionLog SineLog(double rate, double duration, double w1, double w2) {
  MotionLog log;
  log.joints = {"waist", "shoulder"};
  const int rows = static_cast<int>(duration * rate) + 1;
  log.t.resize(rows);
  log.q.resize(rows, 2);
  log.dq = log.ddq = log.current = Eigen::MatrixXd::Zero(rows, 2);
  for (int k = 0; k < rows; ++k) {
    const double t = k / rate;
    log.t[k] = t;
    log.q(k, 0) = std::sin(w1 * t) + 0.3 * std::sin(3 * w1 * t);
    log.q(k, 1) = std::cos(w2 * t);
    log.current(k, 0) = 1.0 + k;
    log.current(k, 1) = 2.0;
  }
  return log;
}

TEST(DetectPeriod, FindsTheCommonPeriodOfAPeriodicExcitation) {
  // Periods 2 s and 1 s: the common one is 2 s.
  const MotionLog log = SineLog(200.0, 10.0, M_PI, 2 * M_PI);
  // The first lag of the 50 Hz grid whose correlation exceeds 0.99: with the
  // third harmonic, cos(3 pi delta) > 0.99 holds within about 0.03 s of the
  // period, so the detection may stop one or two grid steps before it.
  constexpr double kBeforeThePeriod = 0.05;
  EXPECT_NEAR(DetectPeriod(log), 2.0, kBeforeThePeriod);
  EXPECT_LE(DetectPeriod(log), 2.0 + 1e-12);
  // Negative control: incommensurate frequencies over the log have no period.
  EXPECT_EQ(DetectPeriod(SineLog(200.0, 10.0, 1.0, std::sqrt(2.0) * 2.3)), 0.0);
  // Too short to tell (under 2 s of samples).
  EXPECT_EQ(DetectPeriod(SineLog(200.0, 1.5, M_PI, 2 * M_PI)), 0.0);
}

TEST(LogConditioning, SelectsRowsAndMeasuresTheStep) {
  MotionLog log = SineLog(100.0, 2.0, 1.0, 1.0);
  log.t[50] += 0.004;  // one irregular step: the median ignores it
  EXPECT_NEAR(MedianStep(log), 0.01, 1e-12);
  const MotionLog some = SelectRows(log, {3, 7, 40});
  ASSERT_EQ(some.rows(), 3);
  EXPECT_EQ(some.t[1], log.t[7]);
  EXPECT_EQ(some.q(2, 1), log.q(40, 1));
  EXPECT_EQ(some.current(0, 0), log.current(3, 0));
  EXPECT_EQ(some.voltage.size(), 0);  // an absent signal stays absent
}

TEST(LogConditioning, LeavesOutTheFilteredEdgesOnlyWhenDerived) {
  MotionLog log = SineLog(100.0, 2.0, 1.0, 1.0);
  EXPECT_EQ(EdgeRows(log, -1.0), 0);  // measured speeds: nothing to leave out
  log.dq_derived = true;
  EXPECT_EQ(EdgeRows(log, -1.0), 20);  // 0.2 s at 100 Hz
  EXPECT_EQ(EdgeRows(log, 0.05), 5);
}

TEST(LogConditioning, TorquesFromCurrentsAreTheGearedTorqueConstantTimesTheCurrent) {
  const RobotDescription& robot = testing::DefaultRobot();
  MotionLog log = SineLog(100.0, 0.5, 1.0, 1.0);
  const std::vector<double> kt = NominalTorqueConstants(robot, log.joints);
  TorquesFromCurrents(&log, robot, kt);
  for (int j = 0; j < 2; ++j) {
    const Motor& m = robot.motorFor(log.joints[j]);
    EXPECT_EQ(kt[j], m.torque_constant);
    EXPECT_DOUBLE_EQ(log.tau(10, j), m.gear_ratio * m.torque_constant * log.current(10, j));
  }
}

TEST(ParameterMap, NamesEachJointsRotorAndFrictionParameters) {
  const ArmStructure arm = BuildArmStructure(testing::DefaultRobot());
  const std::vector<std::string> names = arm.parameterNames();
  for (int j = 0; j < arm.n(); ++j) {
    EXPECT_EQ(names[arm.rotorInertiaIndex(j)], "J_" + arm.joint_names[j]);
    EXPECT_EQ(names[arm.viscousFrictionIndex(j)], "fv_" + arm.joint_names[j]);
    EXPECT_EQ(names[arm.coulombFrictionIndex(j)], "fc_" + arm.joint_names[j]);
  }
  const BaseParameters base = ComputeBaseParameters(arm, arm.q_lower, arm.q_upper);
  // Every joint's viscous friction is a base parameter of its own.
  for (int j = 0; j < arm.n(); ++j) {
    const int k = base.baseIndexOf(arm.viscousFrictionIndex(j));
    ASSERT_GE(k, 0) << arm.joint_names[j];
    EXPECT_EQ(base.names[k], "fv_" + arm.joint_names[j]);
  }
  // A parameter that enters no base parameter is in none.
  ASSERT_FALSE(base.unidentifiable.empty());
  EXPECT_EQ(base.baseIndexOf(base.unidentifiable.front()), -1);
}

}  // namespace
}  // namespace mobman
