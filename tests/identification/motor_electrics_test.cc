#include "mobman/identification/motor_electrics.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mobman/model/robot_description.h"

namespace mobman {
namespace {

using ::testing::HasSubstr;

// A motor log consistent with eq. (4): current and speed are smooth
// multisines, the voltage follows from u = r I + L dI/dt + N K_e qdot.
MotionLog ElectricsLog(double r, double L, double ke, double N, double noise_v,
                       bool proportional = false, double noise_i = 0.0) {
  MotionLog log;
  log.path = "motor.csv";
  log.joints = {"shoulder"};
  log.effort = EffortKind::kCurrent;
  const int rows = 4001;  // 2 s at 2 kHz
  log.t.resize(rows);
  log.q.resize(rows, 1);
  log.dq.resize(rows, 1);
  log.ddq.resize(rows, 1);
  log.current.resize(rows, 1);
  log.voltage.resize(rows, 1);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n01;
  for (int k = 0; k < rows; ++k) {
    const double t = k / 2000.0;
    log.t[k] = t;
    const double w1 = 2 * M_PI * 3.0, w2 = 2 * M_PI * 11.0;
    const double I = proportional ? 0.4 * std::sin(w1 * t)
                                  : 1.5 * std::sin(w1 * t) + 0.6 * std::sin(w2 * t + 1.0);
    const double dI = proportional
                          ? 0.4 * w1 * std::cos(w1 * t)
                          : 1.5 * w1 * std::cos(w1 * t) + 0.6 * w2 * std::cos(w2 * t + 1.0);
    const double qd = proportional ? 0.1 * std::sin(w1 * t) : 0.8 * std::cos(2 * M_PI * 0.7 * t);
    log.q(k, 0) = 0.0;
    log.dq(k, 0) = qd;
    log.ddq(k, 0) = 0.0;
    log.voltage(k, 0) = r * I + L * dI + N * ke * qd + noise_v * n01(rng);
    log.current(k, 0) = I + noise_i * n01(rng);  // what the current sensor reads
  }
  return log;
}

TEST(MotorElectrics, RecoversResistanceInductanceAndBackEmf) {
  const double r = 0.8, L = 1.6e-4, ke = 0.04, N = 160;
  const auto e = EstimateMotorElectrics(ElectricsLog(r, L, ke, N, 0.0), {N}, LogOptions(), 400);
  ASSERT_EQ(e.size(), 1u);
  // Noise-free: the errors are those of the filtered dI/dt (11 Hz content
  // under a 20 Hz cut-off: 0.3 % attenuation of the fastest component),
  // which L absorbs; r and K_e see them only through correlation.
  EXPECT_NEAR(e[0].resistance, r, 1e-3 * r);
  EXPECT_NEAR(e[0].back_emf_constant, ke, 1e-3 * ke);
  EXPECT_NEAR(e[0].inductance, L, 0.02 * L);
}

TEST(MotorElectrics, StandardDeviationsCoverTheTruthWithNoise) {
  const double r = 1.6, L = 3e-4, ke = 0.035, N = 100;
  const auto e = EstimateMotorElectrics(ElectricsLog(r, L, ke, N, 0.05), {N}, LogOptions(), 400);
  EXPECT_NEAR(e[0].resistance, r, 4 * e[0].resistance_sd + 1e-3 * r);
  EXPECT_NEAR(e[0].back_emf_constant, ke, 4 * e[0].back_emf_constant_sd + 1e-3 * ke);
  // The residual of the filtered equation: the voltage noise through the
  // filter, 0.05 sqrt(2 f_c / rate) = 0.007 V for a brick-wall filter; the
  // Butterworth's noise bandwidth is a little below f_c.
  EXPECT_GT(e[0].residual_rms, 0.5 * 0.05 * std::sqrt(40.0 / 2000.0));
  EXPECT_LT(e[0].residual_rms, 1.2 * 0.05 * std::sqrt(40.0 / 2000.0));
}

TEST(MotorElectrics, NoisyCurrentSensorDoesNotBiasTheEstimate) {
  // 0.2 A of white sensor noise on a 1.6 A current: unfiltered least
  // squares would shrink r by 1 / (1 + 0.2^2 / 1.16) = 3 % (errors in
  // variables); the parallel filter cuts the noise power by 2 f_c / rate.
  const double r = 1.6, L = 3e-4, ke = 0.035, N = 100;
  const auto e =
      EstimateMotorElectrics(ElectricsLog(r, L, ke, N, 0.0, false, 0.2), {N}, LogOptions(), 400);
  EXPECT_NEAR(e[0].resistance, r, 4 * e[0].resistance_sd + 0.003 * r);
  EXPECT_NEAR(e[0].back_emf_constant, ke, 4 * e[0].back_emf_constant_sd + 0.003 * ke);
}

TEST(MotorElectrics, BadLogsAreNamed) {
  MotionLog log = ElectricsLog(1, 1e-4, 0.04, 100, 0.0);
  try {
    EstimateMotorElectrics(ElectricsLog(1, 1e-4, 0.04, 100, 0.0, true), {100.0});
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("joint 'shoulder'"));
    EXPECT_THAT(e.what(), HasSubstr("cannot be separated"));
  }
  MotionLog no_u = log;
  no_u.voltage.resize(0, 0);
  EXPECT_THROW(EstimateMotorElectrics(no_u, {100.0}), InputError);
  EXPECT_THROW(EstimateMotorElectrics(log, {100.0, 50.0}), InputError);
}

}  // namespace
}  // namespace mobman
