#include "mobman/identification/ceres_estimate.h"

#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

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

Regression Data(double seconds, double sigma, std::uint64_t seed) {
  const Arm& a = TheArm();
  const MotionLog log = SyntheticArmLog(a.arm, a.lower, a.upper, a.pi, seconds, 200.0,
                                        Eigen::VectorXd::Constant(a.arm.n(), sigma), seed);
  return StackRegression(a.arm, a.base, log);
}

double RelativeError(const Eigen::VectorXd& x, const Eigen::VectorXd& truth) {
  return (x - truth).norm() / truth.norm();
}

TEST(CeresEstimate, NoiseFreeDataRecoversTheBaseParameters) {
  const Arm& a = TheArm();
  const Regression d = Data(10.0, 0.0, 1);
  const CeresEstimate e = EstimateCeres(d, a.base, CeresOptions{}, "synthetic");
  // Round-off of the regressor (1e-16 relative) amplified by the condition
  // number of the scaled regressor (~1e3 here): 1e-10 leaves a margin of 10.
  EXPECT_LT(RelativeError(e.theta, a.truth), 1e-10) << "condition " << e.condition_number;
  EXPECT_LT(e.residual_rms.maxCoeff(), 1e-10);
}

TEST(CeresEstimate, AgreesWithLinearLeastSquaresFromAFarStart) {
  const Arm& a = TheArm();
  const Regression d = Data(10.0, 0.0, 2);
  const LinearEstimate ols = EstimateLeastSquares(d, a.base, false, "synthetic");
  CeresOptions o;
  o.loss = RobustLoss::kNone;
  o.initial = Eigen::VectorXd::Zero(a.base.rank);  // not the least-squares answer
  const CeresEstimate e = EstimateCeres(d, a.base, o, "synthetic");
  // Both solve the same linear problem: they agree to round-off times the
  // condition number (as above).
  EXPECT_LT(RelativeError(e.theta, ols.theta), 1e-10);
  EXPECT_GE(e.iterations, 1);
}

TEST(CeresEstimate, TrueParametersLieWithinThreeReportedStandardDeviations) {
  const Arm& a = TheArm();
  int inside = 0, total = 0;
  for (std::uint64_t seed = 10; seed < 30; ++seed) {
    const Regression d = Data(5.0, 0.05, seed);
    const CeresEstimate e = EstimateCeres(d, a.base, CeresOptions{}, "synthetic");
    for (int k = 0; k < a.base.rank; ++k) {
      inside += std::abs(e.theta[k] - a.truth[k]) <= 3.0 * e.std_dev[k];
      ++total;
    }
  }
  // Gaussian noise: 99.7 % expected; 95 % allows for the correlation of
  // parameters within a run and for the finite sample (20 runs).
  EXPECT_GE(static_cast<double>(inside) / total, 0.95) << inside << " of " << total;
}

TEST(CeresEstimate, RobustLossResistsOutliers) {
  const Arm& a = TheArm();
  Regression d = Data(10.0, 0.02, 3);
  std::mt19937 rng(4);
  std::uniform_int_distribution<int> row(0, static_cast<int>(d.tau.size()) - 1);
  for (int k = 0; k < static_cast<int>(d.tau.size()) / 100; ++k) d.tau[row(rng)] += 5.0;
  const LinearEstimate ols = EstimateLeastSquares(d, a.base, false, "synthetic");
  const CeresEstimate huber = EstimateCeres(d, a.base, CeresOptions{}, "synthetic");
  CeresOptions cauchy;
  cauchy.loss = RobustLoss::kCauchy;
  const CeresEstimate c = EstimateCeres(d, a.base, cauchy, "synthetic");
  // 1 % of the equations shifted by 250 sigma: least squares follows them,
  // a bounded-influence loss does not (a factor 3 is far from chance).
  const double e_ols = RelativeError(ols.theta, a.truth);
  EXPECT_LT(RelativeError(huber.theta, a.truth), e_ols / 3.0);
  EXPECT_LT(RelativeError(c.theta, a.truth), e_ols / 3.0);
  EXPECT_GT(huber.outliers, 0);
}

TEST(CeresEstimate, CostDerivativesPassAGradientCheck) {
  const Arm& a = TheArm();
  std::mt19937 rng(5);
  std::normal_distribution<double> g;
  Eigen::VectorXd row(a.base.rank), x(a.base.rank);
  for (int k = 0; k < a.base.rank; ++k) {
    row[k] = g(rng);
    x[k] = g(rng);
  }
  ceres::NumericDiffOptions nd;
  const std::unique_ptr<ceres::CostFunction> linear = MakeRegressionRowCost(row, 0.3);
  const ceres::GradientChecker check_linear(
      linear.get(), static_cast<const std::vector<const ceres::Manifold*>*>(nullptr), nd);
  ceres::GradientChecker::ProbeResults results;
  const double* px = x.data();
  // Central differences of a linear function are exact up to round-off.
  EXPECT_TRUE(check_linear.Probe(&px, 1e-8, &results)) << results.error_log;

  // The consistent mode's data term at a random consistent point.
  const int n = a.arm.n();
  Eigen::VectorXd phi(10 * n), q(3 * n);
  for (int k = 0; k < 10 * n; ++k) phi[k] = 0.3 * g(rng);
  for (int k = 0; k < 3 * n; ++k) q[k] = std::abs(g(rng));
  Eigen::MatrixXd Lt = Eigen::MatrixXd::Random(a.base.rank, a.base.rank);
  const std::unique_ptr<ceres::CostFunction> consistent =
      MakeConsistentCost(a.arm, a.base, Lt, a.truth);
  const ceres::GradientChecker check_consistent(
      consistent.get(), static_cast<const std::vector<const ceres::Manifold*>*>(nullptr), nd);
  const double* params[2] = {phi.data(), q.data()};
  // Ridders-free central differences on exp and products: 1e-6 relative is
  // their truncation error at Ceres' default step.
  EXPECT_TRUE(check_consistent.Probe(params, 1e-6, &results)) << results.error_log;
}

TEST(ConsistentMode, LogCholeskyRoundTripsEveryLink) {
  const Arm& a = TheArm();
  for (int i = 0; i < a.arm.n(); ++i) {
    const double* link = a.pi.data() + 10 * i;
    ASSERT_TRUE(IsPhysicallyConsistent(link)) << a.arm.link_names[i];
    const Eigen::Matrix<double, 10, 1> phi = LogCholeskyFromLink(link, a.arm.link_names[i]);
    double back[10];
    LinkFromLogCholesky(phi.data(), back);
    for (int k = 0; k < 10; ++k) {
      // A 4x4 Cholesky factorisation and its product: round-off only.
      EXPECT_NEAR(back[k], link[k], 1e-12 * (1.0 + std::abs(link[k])))
          << a.arm.link_names[i] << " entry " << k;
    }
  }
}

TEST(ConsistentMode, InconsistentLinksAreRecognised) {
  double negative_mass[10] = {-1, 0, 0, 0, 1, 0, 0, 1, 0, 1};
  EXPECT_FALSE(IsPhysicallyConsistent(negative_mass));
  // Principal moments 1, 1, 3 violate 1 + 1 >= 3.
  double triangle[10] = {1, 0, 0, 0, 1, 0, 0, 1, 0, 3};
  EXPECT_FALSE(IsPhysicallyConsistent(triangle));
  double ok[10] = {1, 0, 0, 0, 1, 0, 0, 1, 0, 1.5};
  EXPECT_TRUE(IsPhysicallyConsistent(ok));
  EXPECT_THAT(testing::InputErrorOf([&] { LogCholeskyFromLink(triangle, "link_x"); }),
              HasSubstr("link_x: the pseudo-inertia is not positive definite"));
}

TEST(ConsistentMode, NeverReturnsAnInconsistentInertia) {
  const Arm& a = TheArm();
  // Short, noisy logs: the unconstrained estimate is far from the truth and
  // the fit is pulled towards inconsistent inertias.
  for (std::uint64_t seed = 40; seed < 48; ++seed) {
    const double sigma = seed % 2 ? 0.5 : 0.05;
    const Regression d = Data(2.0, sigma, seed);
    const CeresEstimate u = EstimateCeres(d, a.base, CeresOptions{}, "synthetic");
    const CeresEstimate c =
        EstimateConsistent(a.arm, a.base, d, u, a.prior, ConsistentOptions{}, "synthetic");
    for (int i = 0; i < a.arm.n(); ++i) {
      double lambda = 0;
      EXPECT_TRUE(IsPhysicallyConsistent(c.standard.data() + 10 * i, &lambda))
          << "seed " << seed << " " << a.arm.link_names[i] << " min eigenvalue " << lambda;
    }
    for (int k = 10 * a.arm.n(); k < a.arm.numParameters(); ++k)
      EXPECT_GE(c.standard[k], 0.0) << "seed " << seed << " parameter " << k;
  }
}

TEST(ConsistentMode, FitsConsistentTruthAsWellAsTheUnconstrainedEstimate) {
  const Arm& a = TheArm();
  const Regression d = Data(10.0, 0.05, 50);
  const CeresEstimate u = EstimateCeres(d, a.base, CeresOptions{}, "synthetic");
  const CeresEstimate c =
      EstimateConsistent(a.arm, a.base, d, u, a.prior, ConsistentOptions{}, "synthetic");
  // The truth is consistent, so the constraint costs (almost) nothing: the
  // residual grows by under 1 % and the base parameters stay within 3
  // standard deviations of the truth (as the unconstrained ones do).
  for (int j = 0; j < a.arm.n(); ++j) EXPECT_LT(c.residual_rms[j], 1.01 * u.residual_rms[j]);
  int inside = 0;
  for (int k = 0; k < a.base.rank; ++k)
    inside += std::abs(c.theta[k] - a.truth[k]) <= 3.0 * u.std_dev[k];
  EXPECT_GE(inside, a.base.rank - 1);
}

TEST(CeresEstimate, RankDeficientDataNamesTheParameters) {
  const Arm& a = TheArm();
  const MotionLog log = SyntheticArmLog(a.arm, a.lower, a.upper, a.pi, 5.0, 200.0,
                                        Eigen::VectorXd::Zero(a.arm.n()), 6, true);
  const Regression d = StackRegression(a.arm, a.base, log);
  const std::string msg =
      testing::InputErrorOf([&] { EstimateCeres(d, a.base, CeresOptions{}, "first-only.csv"); });
  EXPECT_THAT(msg, HasSubstr("log 'first-only.csv': the excitation is rank-deficient"));
  EXPECT_THAT(msg, HasSubstr("cannot be identified from it"));
}

TEST(CeresEstimate, BadOptionsAreRejected) {
  CeresOptions o;
  o.loss_scale = 0.0;
  EXPECT_THAT(testing::InputErrorOf([&] { o.Validate(); }), HasSubstr("loss scale 0"));
  CeresOptions t;
  t.parameter_tolerance = 0.0;
  EXPECT_THAT(testing::InputErrorOf([&] { t.Validate(); }), HasSubstr("expected positive numbers"));
  EXPECT_THAT(testing::InputErrorOf([] { ParseRobustLoss("l1", "--loss"); }),
              HasSubstr("--loss 'l1': expected none, huber or cauchy"));
  ConsistentOptions c;
  c.prior_weight = -1;
  EXPECT_THAT(testing::InputErrorOf([&] { c.Validate(); }), HasSubstr("prior weight -1"));
}

}  // namespace
}  // namespace mobman
