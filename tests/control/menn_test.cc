#include "mobman/control/menn.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mobman/model/robot_description.h"
#include "support/test_support.h"

namespace mobman {
namespace {

// Central differences with step h = cbrt(eps) ~ 6e-6 have truncation error
// O(h^2 f''') ~ 1e-11 and rounding error O(eps / h) ~ 4e-11 for the O(1)
// functions here; 1e-8 leaves a wide margin while catching any wrong term.
constexpr double kFdStep = 6e-6;
constexpr double kFdTolerance = 1e-8;

MennOptions SmallNetwork() {
  MennOptions o;
  o.inputs = 4;
  o.outputs = 3;
  o.hidden = 5;
  o.gain_w = 2.0;
  o.gain_v = 3.0;
  o.e_modification = 0.0;
  o.initial_v_scale = 0.8;
  return o;
}

// A state with random W (not zero) so that every term of the laws is active.
Eigen::VectorXd RandomState(const Menn& net, unsigned seed) {
  Eigen::VectorXd x = net.initialState(seed);
  std::mt19937 rng(seed + 100);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < net.sizeW(); ++i) x[i] = u(rng);
  for (int i = 0; i < net.numHidden(); ++i) x[net.sizeW() + net.sizeV() + i] = 0.5 + 0.4 * u(rng);
  return x;
}

// s = a^T y(state): the scalar whose gradient the tuning laws follow.
double Output(const Menn& net, const Eigen::VectorXd& state, const Eigen::VectorXd& input,
              const Eigen::VectorXd& a) {
  MennEvaluation e;
  net.Evaluate(state.data(), input, &e);
  return a.dot(e.y);
}

TEST(Menn, SigmoidJacobianMatchesFiniteDifferences) {
  const Menn net(SmallNetwork());
  const Eigen::VectorXd x = RandomState(net, 1);
  const Eigen::VectorXd u = Eigen::VectorXd::LinSpaced(4, -1.0, 2.0);
  MennEvaluation e;
  net.Evaluate(x.data(), u, &e);
  for (int i = 0; i < net.numHidden(); ++i) {
    auto sigma = [](double z) { return 1.0 / (1.0 + std::exp(-z)); };
    const double fd = (sigma(e.z[i] + kFdStep) - sigma(e.z[i] - kFdStep)) / (2 * kFdStep);
    EXPECT_NEAR(e.sigma_dot[i], fd, kFdTolerance) << "hidden unit " << i;
  }
  EXPECT_DOUBLE_EQ(e.sigma[0], 1.0);  // the hidden layer's constant unit
}

TEST(Menn, TuningLawOfVIsTheGradientOfTheOutputAlongTheError) {
  // Eq. (40) with sigma'^T: dV/dt = G2 x_1 (sigma'^T W a)^T = G2 d(a^T y)/dV.
  const Menn net(SmallNetwork());
  const Eigen::VectorXd x = RandomState(net, 2);
  const Eigen::VectorXd u = Eigen::VectorXd::LinSpaced(4, 0.5, -1.5);
  const Eigen::VectorXd a = Eigen::Vector3d(0.3, -0.7, 1.1);
  MennEvaluation e;
  net.Evaluate(x.data(), u, &e);
  Eigen::VectorXd xdot(net.stateSize());
  net.Derivatives(x.data(), e, a, xdot.data());
  for (int j = 0; j < net.sizeV(); ++j) {
    Eigen::VectorXd xp = x, xm = x;
    xp[net.sizeW() + j] += kFdStep;
    xm[net.sizeW() + j] -= kFdStep;
    const double grad = (Output(net, xp, u, a) - Output(net, xm, u, a)) / (2 * kFdStep);
    EXPECT_NEAR(xdot[net.sizeW() + j], net.options().gain_v * grad, kFdTolerance)
        << "V entry " << j;
  }
}

TEST(Menn, TuningLawOfWMatchesItsTaylorDerivation) {
  // Eq. (39): dW/dt = G1 [sigma - sigma' V^T x_1] a^T. The first term is the
  // gradient of a^T y with respect to W; the second the directional
  // derivative of sigma(z) along z = V^T x_1 (eq. 27), times a^T.
  const Menn net(SmallNetwork());
  const Eigen::VectorXd x = RandomState(net, 3);
  const Eigen::VectorXd u = Eigen::VectorXd::LinSpaced(4, -2.0, 1.0);
  const Eigen::VectorXd a = Eigen::Vector3d(-0.4, 0.9, 0.2);
  MennEvaluation e;
  net.Evaluate(x.data(), u, &e);
  Eigen::VectorXd xdot(net.stateSize());
  net.Derivatives(x.data(), e, a, xdot.data());
  // sigma((1 + s) z) differentiated in s at 0, by differences.
  auto sigma_bar = [&](double s) {
    Eigen::VectorXd out(1 + net.numHidden());
    out[0] = 1.0;
    for (int i = 0; i < net.numHidden(); ++i)
      out[1 + i] = 1.0 / (1.0 + std::exp(-(1 + s) * e.z[i]));
    return out;
  };
  const Eigen::VectorXd directional = (sigma_bar(kFdStep) - sigma_bar(-kFdStep)) / (2 * kFdStep);
  const int rows = 1 + net.numHidden();
  for (int j = 0; j < net.sizeW(); ++j) {
    Eigen::VectorXd xp = x, xm = x;
    xp[j] += kFdStep;
    xm[j] -= kFdStep;
    const double grad = (Output(net, xp, u, a) - Output(net, xm, u, a)) / (2 * kFdStep);
    const double expected = net.options().gain_w * (grad - directional[j % rows] * a[j / rows]);
    EXPECT_NEAR(xdot[j], expected, kFdTolerance) << "W entry " << j;
  }
}

TEST(Menn, EModificationAddsMinusKGNormATimesTheWeights) {
  MennOptions o = SmallNetwork();
  const Menn plain(o);
  o.e_modification = 0.3;
  const Menn emod(o);
  const Eigen::VectorXd x = RandomState(plain, 4);
  const Eigen::VectorXd u = Eigen::VectorXd::Constant(4, 0.2);
  const Eigen::VectorXd a = Eigen::Vector3d(1.0, 2.0, -2.0);  // ||a|| = 3
  MennEvaluation e;
  plain.Evaluate(x.data(), u, &e);
  Eigen::VectorXd d0(plain.stateSize()), d1(plain.stateSize());
  plain.Derivatives(x.data(), e, a, d0.data());
  emod.Derivatives(x.data(), e, a, d1.data());
  constexpr double kRounding = 1e-12;  // the same products in a different order
  for (int j = 0; j < plain.sizeW(); ++j)
    EXPECT_NEAR(d1[j] - d0[j], -0.3 * o.gain_w * 3.0 * x[j], kRounding);
  for (int j = plain.sizeW(); j < plain.sizeW() + plain.sizeV(); ++j)
    EXPECT_NEAR(d1[j] - d0[j], -0.3 * o.gain_v * 3.0 * x[j], kRounding);
}

TEST(Menn, ContextUnitsRelaxToTheirHiddenUnits) {
  // T_c dc/dt = sigma - c: at c = sigma the context is at rest, and its rate
  // is (sigma - c) / T_c otherwise (the Pham-Liu self-feedback unit).
  const Menn net(SmallNetwork());
  Eigen::VectorXd x = RandomState(net, 5);
  const Eigen::VectorXd u = Eigen::VectorXd::Constant(4, -0.3);
  const Eigen::VectorXd a = Eigen::Vector3d::Zero();
  MennEvaluation e;
  net.Evaluate(x.data(), u, &e);
  Eigen::VectorXd xdot(net.stateSize());
  net.Derivatives(x.data(), e, a, xdot.data());
  const int c0 = net.sizeW() + net.sizeV();
  for (int i = 0; i < net.numHidden(); ++i) {
    EXPECT_NEAR(xdot[c0 + i], (e.sigma[1 + i] - x[c0 + i]) / net.options().context_time_constant,
                1e-12);
  }
  // With a = 0 and no e-modification the weights do not move.
  EXPECT_EQ(xdot.head(c0).cwiseAbs().maxCoeff(), 0.0);
}

TEST(Menn, InvalidOptionsNameTheField) {
  MennOptions o = SmallNetwork();
  o.hidden = 0;
  try {
    Menn net(o);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("menn.hidden = 0, must be > 0"), std::string::npos)
        << e.what();
  }
  o = SmallNetwork();
  o.gain_w = -1;
  EXPECT_THROW(Menn{o}, InputError);
  o = SmallNetwork();
  o.input_scale = {1.0, 2.0};
  EXPECT_THROW(Menn{o}, InputError);
}

}  // namespace
}  // namespace mobman
