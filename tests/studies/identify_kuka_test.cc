// Identification on a real robot's log (tests/data/kuka_lwr4, LGPL-3.0, its
// NOTICE.md): a KUKA LWR4+ with link-side torque sensors, 25 s at 200 Hz,
// the last 7.7 s held out. The default estimate is chosen by blocked
// cross-validation of the training part; a joint predicted worse than a
// model of zero torque is a warning. docs/identification.md shows the run.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "identify.h"
#include "mobman/identification/cross_validation.h"
#include "mobman/model/robot_description.h"
#include "support/test_support.h"

namespace mobman {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

std::string Kuka(const std::string& f) {
  return testing::DataDir() + "/../tests/data/kuka_lwr4/" + f;
}

// The command's run on the log with the window held out.
IdentifyResult IdentifyKuka(const IdentifyOptions& given, const testing::TempDir& dir) {
  IdentifyOptions o = given;
  o.window_t0 = 17.5;
  o.window_t1 = 25.2;
  const RobotDescription robot = LoadRobotDescription(Kuka("kuka_lwr4.urdf"), "");
  std::ostringstream report;
  return IdentifyToFile(robot, Kuka("measurements_2.csv"), "", o, dir.file("m.yaml"), report);
}

// Options that force the estimator and the friction model.
IdentifyOptions Forced(const std::string& method, const std::string& friction, bool free_sign) {
  IdentifyOptions o;
  o.method = method;
  o.friction = friction;
  o.free_friction_sign = free_sign;
  return o;
}

// The warnings that say a joint is predicted worse than zero torque.
std::string WorseThanZero(const IdentifyResult& r) {
  std::string all;
  for (const std::string& w : r.warnings)
    if (w.find("worse than a model of zero torque") != std::string::npos) all += w + "\n";
  return all;
}

int WarningsWorseThanZero(const IdentifyResult& r) {
  const std::string all = WorseThanZero(r);
  return int(std::count(all.begin(), all.end(), '\n'));
}

// 100 ||tau_hat - tau|| / ||tau|| over the held-out window.
double StackedRelativeError(const IdentifyResult& r) {
  return 100.0 * std::sqrt(r.validation_rms.squaredNorm() / r.validation_torque_rms.squaredNorm());
}

TEST(KukaLog, TheChosenEstimatePredictsEveryJointBetterThanZeroTorque) {
  testing::TempDir dir;
  const IdentifyResult r = IdentifyKuka(IdentifyOptions{}, dir);
  ASSERT_TRUE(r.method_chosen && r.friction_chosen);
  // The torque sensors' offsets dominate where the torques are small: the
  // choice keeps an offset on lwr_0 and lwr_6 (without it, the control
  // below, both are predicted worse than zero torque).
  EXPECT_EQ(r.friction_models[0], "coulomb+offset");
  EXPECT_EQ(r.friction_models[6], "coulomb+offset");
  // Physical friction: no viscous or Coulomb coefficient below zero.
  for (size_t j = 0; j < r.friction.size(); ++j) {
    for (const FrictionValue& f : r.friction[j]) {
      if (f.name == "fv" || f.name == "fc") EXPECT_GE(f.value, 0.0) << r.joints[j] << " " << f.name;
    }
  }
  // Every joint below its measured torque's RMS on the held-out window
  // (lwr_6, the smallest torque, 0.79 of it on the development machine;
  // the bound is the property, not the figure) and no warning says otherwise.
  for (Eigen::Index j = 0; j < r.validation_rms.size(); ++j)
    EXPECT_LT(r.validation_rms[j], r.validation_torque_rms[j]) << r.joints[size_t(j)];
  EXPECT_EQ(WarningsWorseThanZero(r), 0);
  // The bound on the stacked error, 4 % (1.6 % measured; the
  // coulomb model of the earlier default gave 5.5 %).
  EXPECT_LT(StackedRelativeError(r), 4.0);
  // The table: two friction candidates, three estimators, one chosen.
  int methods = 0, chosen = 0;
  for (const CandidateScore& c : r.candidates) {
    methods += c.stage == "method";
    chosen += c.stage == "method" && c.chosen;
  }
  EXPECT_EQ(methods, 3);
  EXPECT_EQ(chosen, 1);
}

// The negative control of the warning: the earlier default (Ceres, Huber,
// Coulomb friction without the sensors' offsets) predicts lwr_0 and lwr_6
// worse than zero torque (1.24 and 1.95 of their RMS): both are named.
TEST(KukaLog, AModelWithoutTheSensorsOffsetsIsWarnedWorseThanZero) {
  testing::TempDir dir;
  const IdentifyResult r = IdentifyKuka(Forced("ceres", "coulomb", false), dir);
  EXPECT_FALSE(r.method_chosen || r.friction_chosen);
  EXPECT_GT(r.validation_rms[0], r.validation_torque_rms[0]);
  EXPECT_GT(r.validation_rms[6], r.validation_torque_rms[6]);
  const std::string all = WorseThanZero(r);
  EXPECT_THAT(all, HasSubstr("joint 'lwr_0_joint': the ceres estimate's torque RMS error on the "
                             "validation set"));
  EXPECT_THAT(all, HasSubstr("joint 'lwr_6_joint'"));
  EXPECT_THAT(all, Not(HasSubstr("joint 'lwr_1_joint'")));
  EXPECT_GT(StackedRelativeError(r), 4.0);
}

// Physical friction is the default: the viscous coefficients the free fit
// makes negative (the negative control: --free-friction-sign) are held at
// zero and each is named in a warning.
TEST(KukaLog, FrictionIsPhysicalAndACoefficientAtItsBoundIsNamed) {
  testing::TempDir dir;
  const IdentifyResult bounded = IdentifyKuka(Forced("wls", "coulomb+offset", false), dir);
  const IdentifyResult free = IdentifyKuka(Forced("wls", "coulomb+offset", true), dir);
  int negative = 0;
  for (size_t j = 0; j < free.friction.size(); ++j) {
    const double fv_free = free.friction[j][0].value, fv = bounded.friction[j][0].value;
    ASSERT_EQ(free.friction[j][0].name, "fv");
    EXPECT_GE(fv, 0.0) << free.joints[j];
    if (fv_free >= 0) continue;
    ++negative;
    EXPECT_EQ(fv, 0.0) << free.joints[j];
    std::string named;
    for (const std::string& w : bounded.warnings)
      if (w.find("joint '" + free.joints[j] + "': fv is at its physical bound") !=
          std::string::npos)
        named = w;
    EXPECT_FALSE(named.empty()) << free.joints[j];
  }
  EXPECT_GE(negative, 1);  // the free fit does break the bound on this log
  for (const std::string& w : free.warnings) EXPECT_THAT(w, Not(HasSubstr("physical bound")));
}

// A fit stopped at its iteration cap is said to be so: the consistent fit
// of this log runs into its 200 iterations; the unconstrained one (the
// control) converges and says nothing.
TEST(KukaLog, AFitStoppedAtItsIterationCapIsWarnedAbout) {
  testing::TempDir dir;
  IdentifyOptions o = Forced("ceres", "coulomb+offset", false);
  const auto capped = [](const IdentifyResult& r) {
    int count = 0;
    for (const std::string& w : r.warnings) count += w.find("iteration cap") != std::string::npos;
    return count;
  };
  EXPECT_EQ(capped(IdentifyKuka(o, dir)), 0);
  o.consistent = true;
  const IdentifyResult consistent = IdentifyKuka(o, dir);
  ASSERT_THAT(consistent.ceres.termination, HasSubstr("Maximum number of iterations"));
  EXPECT_EQ(capped(consistent), 1);
}

TEST(CrossValidation, BlocksAreConsecutiveAndCoverEverySampleOnce) {
  EXPECT_EQ(BlockEdges(10, 3), (std::vector<int>{0, 3, 6, 10}));
  EXPECT_EQ(BlockEdges(5, 5), (std::vector<int>{0, 1, 2, 3, 4, 5}));
  EXPECT_THROW(BlockEdges(3, 4), std::invalid_argument);
  EXPECT_THROW(BlockEdges(10, 1), std::invalid_argument);
  // A block's held-out rows are its samples' n rows each, in order.
  Regression d;
  d.joints = 2;
  d.Y = Eigen::MatrixXd::Zero(12, 1);
  d.tau = Eigen::VectorXd::LinSpaced(12, 0, 11);
  d.qd = d.tau;
  const Regression test = SampleRows(d, 2, 4, true), train = SampleRows(d, 2, 4, false);
  EXPECT_EQ(test.tau, (Eigen::Vector4d(4, 5, 6, 7)));
  EXPECT_EQ(train.tau.size(), 8);
  EXPECT_EQ(train.tau[4], 8.0);
}

// The one-standard-error rule takes the simplest candidate within a
// standard error of the best, and a better one when it is clearly better.
TEST(CrossValidation, TheOneStandardErrorRulePrefersTheSimplerCandidate) {
  Eigen::MatrixXd mse(4, 2);
  // Candidate 1 better by 0.02 on average; the blocks' spread is 0.2.
  mse.col(0) << 1.0, 1.2, 0.8, 1.0;
  mse.col(1) << 0.98, 1.18, 0.78, 0.98;
  EXPECT_EQ(OneStandardErrorChoice(mse), 0);
  // Better by 0.5 on every block: taken.
  mse.col(1) = mse.col(0).array() - 0.5;
  EXPECT_EQ(OneStandardErrorChoice(mse), 1);
}

// The least-squares fits of the cross-validation are EstimateLeastSquares'.
TEST(CrossValidation, TheFastFitsAreTheLeastSquaresEstimates) {
  Regression d;
  d.joints = 2;
  d.Y = Eigen::MatrixXd::Random(400, 5);
  d.Y.col(2) *= 1e3;  // columns of different units
  const Eigen::VectorXd theta = (Eigen::VectorXd(5) << 1, -2, 3e-3, 4, 0.5).finished();
  Eigen::VectorXd noise = Eigen::VectorXd::Random(400);
  for (Eigen::Index k = 1; k < 400; k += 2) noise[k] *= 10.0;  // joint 2 is noisier
  d.tau = d.Y * theta + 0.01 * noise;
  d.qd = Eigen::VectorXd::Zero(400);
  BaseParameters base;
  base.rank = 5;
  base.names = {"a", "b", "c", "d", "e"};
  for (bool weighted : {false, true}) {
    const Eigen::VectorXd reference = EstimateLeastSquares(d, base, weighted, "log").theta;
    // Normal equations against QR on a well-conditioned problem: rounding.
    EXPECT_TRUE(testing::CompareMatrices(LeastSquaresFit(d, weighted, base), reference, 1e-9))
        << weighted;
  }
}

}  // namespace
}  // namespace mobman
