#include "mobman/identification/least_squares.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mobman/identification/base_parameters.h"
#include "mobman/identification/synthetic_log.h"
#include "mobman/model/robot_description.h"
#include "support/default_arm.h"
#include "support/test_support.h"

namespace mobman {
namespace {

using ::testing::HasSubstr;

using Arm = testing::DefaultArm;
const Arm& TheArm() { return testing::TheDefaultArm(); }

// Synthetic logs of the default arm at 200 Hz (support/synthetic_log.h).
MotionLog SyntheticLog(double seconds, const Eigen::VectorXd& sigma, std::uint64_t seed,
                       bool only_first_joint = false) {
  const Arm& a = TheArm();
  return SyntheticArmLog(a.arm, a.lower, a.upper, a.pi, seconds, 200.0, sigma, seed,
                         only_first_joint);
}

TEST(BaseParameters, ReproduceTheRegressorExactly) {
  const Arm& a = TheArm();
  EXPECT_GT(a.base.rank, 0);
  EXPECT_LT(a.base.rank, a.arm.numParameters());
  EXPECT_EQ(a.base.names.size(), static_cast<size_t>(a.base.rank));
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd q(5), qd(5), qdd(5), pi(a.arm.numParameters());
    for (int i = 0; i < 5; ++i) {
      q[i] = a.lower[i] + (a.upper[i] - a.lower[i]) * (0.5 + 0.5 * u(rng));
      qd[i] = u(rng);
      qdd[i] = 3 * u(rng);
    }
    for (int i = 0; i < pi.size(); ++i) pi[i] = u(rng);
    const Eigen::MatrixXd Y = Regressor<double>(a.arm, q, qd, qdd);
    // Torques of O(1-10) N m; the base reduction is exact up to the QR's
    // rounding, 1e-9 N m.
    EXPECT_TRUE(testing::CompareMatrices(Y * pi, a.base.Reduce(Y) * a.base.FromStandard(pi), 1e-9));
  }
  // The first link turns about the vertical: its mass never enters.
  const std::vector<std::string> names = a.arm.parameterNames();
  bool mass_1 = false;
  for (int k : a.base.unidentifiable) mass_1 |= names[k] == "m_" + a.arm.link_names[0];
  EXPECT_TRUE(mass_1);
}

TEST(LeastSquares, NoiseFreeDataRecoversTheBaseParameters) {
  const Arm& a = TheArm();
  const MotionLog log = SyntheticLog(20.0, Eigen::VectorXd::Zero(5), 1);
  const Regression data = StackRegression(a.arm, a.base, log);
  const LinearEstimate e = EstimateLeastSquares(data, a.base, false, log.path);
  const Eigen::VectorXd truth = a.base.FromStandard(a.pi);
  // Exact data: the error is the solve's rounding, eps times the condition
  // number (~12) times the growth over 20000 rows: 1e-10 of the largest
  // parameter is a wide margin above that (measured: 5e-14).
  EXPECT_LT((e.theta - truth).cwiseAbs().maxCoeff(), 1e-10 * truth.cwiseAbs().maxCoeff())
      << "condition " << e.condition_number;
  EXPECT_LT(e.residual_rms.maxCoeff(), 1e-9);
}

TEST(LeastSquares, TrueParametersLieWithinThreeStandardDeviations) {
  const Arm& a = TheArm();
  const Eigen::VectorXd truth = a.base.FromStandard(a.pi);
  const Eigen::VectorXd sigma = (Eigen::VectorXd(5) << 0.05, 0.2, 0.1, 0.02, 0.01).finished();
  int inside = 0, total = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const MotionLog log = SyntheticLog(10.0, sigma, seed);
    const LinearEstimate e =
        EstimateLeastSquares(StackRegression(a.arm, a.base, log), a.base, true, log.path);
    for (int k = 0; k < truth.size(); ++k) {
      inside += std::abs(e.theta[k] - truth[k]) <= 3 * e.std_dev[k];
      ++total;
    }
    // WLS estimates each joint's noise from the OLS residuals: within 10 %
    // for 2000 samples per joint.
    for (int j = 0; j < 5; ++j) EXPECT_NEAR(e.joint_sigma[j], sigma[j], 0.1 * sigma[j]);
  }
  // 3 sigma covers 99.7 % of a Gaussian; 97 % allows for the seeded sample.
  EXPECT_GE(inside, 0.97 * total) << inside << " of " << total;
}

TEST(LeastSquares, RankDeficientExcitationNamesWhatCannotBeIdentified) {
  const Arm& a = TheArm();
  const MotionLog log = SyntheticLog(5.0, Eigen::VectorXd::Zero(5), 1, true);
  try {
    EstimateLeastSquares(StackRegression(a.arm, a.base, log), a.base, false, log.path);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("log 'synthetic': the excitation is rank-deficient"));
    EXPECT_THAT(e.what(), HasSubstr("cannot be identified from it: "));
  }
  // A current log whose torques were not filled in.
  MotionLog currents = log;
  currents.effort = EffortKind::kCurrent;
  currents.current = currents.tau;
  currents.tau.resize(0, 0);
  EXPECT_THAT(testing::InputErrorOf([&] { StackRegression(a.arm, a.base, currents); }),
              HasSubstr("has armature currents (i_<joint>) and no joint torques"));
}

}  // namespace
}  // namespace mobman
