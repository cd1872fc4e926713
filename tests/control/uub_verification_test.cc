// The UUB verification's measures (uub_monitor.h) and procedures
// (uub_verification.h) on synthetic data with known answers, and the
// monitor on a short closed-loop run of the fixed-base arm.
#include "mobman/control/uub_verification.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mobman/control/closed_loop.h"
#include "mobman/control/uub_monitor.h"
#include "mobman/model/nominal_model.h"
#include "support/test_support.h"

namespace mobman {
namespace {

using testing::DefaultRobot;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(UubTightMeasure, CountsFromTheStartTimeAndTheUltimatePartAfterTheTransient) {
  UubTightMeasure m;
  // t_w = 1, transient = 2: the sample at 0.5 is ignored, nu(t_w) is the
  // first one at or after t_w, the ultimate sup only from t = 2 on.
  m.Add(0.5, 1.0, 2.0, 100.0, 100.0, 0.01, 100.0);
  m.Add(1.0, 1.0, 2.0, 3.0, 0.5, 1.0, 2.0);
  m.Add(1.5, 1.0, 2.0, 4.0, 0.7, 0.8, 2.5);
  m.Add(2.0, 1.0, 2.0, 1.0, 0.2, 0.9, 1.5);
  m.Add(2.5, 1.0, 2.0, 1.5, 0.1, 1.1, 1.0);
  EXPECT_EQ(m.nu_tw, 3.0);
  EXPECT_EQ(m.nu_ultimate, 1.5);
  EXPECT_EQ(m.w_sup, 0.7);
  EXPECT_EQ(m.lambda_min_inf, 0.8);
  EXPECT_EQ(m.lambda_max_sup, 2.5);
}

TEST(PlatformDampingRate, IsTheSmallestGeneralizedEigenvalueOfTheGainsAndTheMass) {
  PlatformControllerOptions o;
  o.k_v = 10.0;
  o.k_omega = 4.0;
  o.kz = 0.5;
  o.z_max = 2.0;  // robust part K_z z_max + 1 = 2
  // Diagonal mass: the rates are (k_i + 2) / m_i = 12 / 3 = 4 and 6 / 0.5 = 12.
  const Eigen::Matrix2d M = Eigen::Vector2d(3.0, 0.5).asDiagonal();
  constexpr double kEigenTolerance = 1e-12;  // a 2 x 2 symmetric eigensolve
  EXPECT_NEAR(PlatformDampingRate(o, M), 4.0, kEigenTolerance);
  // A coupled mass: lambda_min of M^-1/2 K M^-1/2 is below both diagonal
  // ratios (interlacing), checked against the characteristic polynomial.
  const Eigen::Matrix2d Mc = (Eigen::Matrix2d() << 3.0, 0.8, 0.8, 0.5).finished();
  const double a = Mc.determinant(), b = -(12.0 * 0.5 + 6.0 * 3.0), c = 12.0 * 6.0;
  const double expected = (-b - std::sqrt(b * b - 4 * a * c)) / (2 * a);
  EXPECT_NEAR(PlatformDampingRate(o, Mc), expected, 1e-9);
  EXPECT_LT(PlatformDampingRate(o, Mc), 4.0);
}

TEST(ArmReferenceBound, IsTheLargestReferencePartOfTheMennInput) {
  ArmReference r;
  r.start = r.goal = Eigen::VectorXd::Constant(2, 0.5);
  r.move_time = 1.0;
  // At rest: sqrt(1 + n_h + 2 ||q||^2) = sqrt(1 + 4 + 2 * 0.5) exactly.
  EXPECT_NEAR(ArmReferenceBound(r, 3.0, 4), std::sqrt(6.0), 1e-14);
  // A move raises it (speeds and accelerations enter).
  r.goal = Eigen::VectorXd::Constant(2, 1.5);
  EXPECT_GT(ArmReferenceBound(r, 3.0, 4), std::sqrt(1 + 4 + 2 * 2 * 1.5 * 1.5));
}

// Pilots whose sampled g is exactly W^T sigma for a known W.
std::vector<UubRunMeasures> ExactPilots(const Eigen::MatrixXd& W, int samples, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<UubRunMeasures> pilots(2);
  for (UubRunMeasures& p : pilots) {
    p.a_max = 0.4;
    p.inertia_condition = 1.7;
    for (int k = 0; k < samples; ++k) {
      Eigen::VectorXd s(W.rows());
      s[0] = 1.0;
      for (int i = 1; i < s.size(); ++i) s[i] = u(rng);
      p.fit_sigma.push_back(s);
      p.fit_target.push_back(W.transpose() * s);
    }
  }
  pilots[1].a_max = 0.6;
  return pilots;
}

TEST(EstimateUubConstants, FitsTheIdealWeightsAndAppliesTheMargin) {
  const NominalArmModel nominal = MakeNominalArmModel(DefaultRobot(), 0.0);
  const int n = nominal.n(), nh = 3;
  Eigen::MatrixXd W(nh + 1, n);
  for (int i = 0; i < W.size(); ++i) W.data()[i] = 0.1 * (i + 1);
  const Eigen::MatrixXd V0 = Eigen::MatrixXd::Constant(2, nh, 0.5);
  UubEstimateOptions o;
  o.disturbance = 0.5;
  o.hidden = nh;
  o.lambda = 4.0;
  o.current_kp = 4.0;
  o.current_eps2 = 1.0;
  o.margin = 1.2;
  o.reference_bound = 3.0;
  const UubConstantsEstimate e = EstimateUubConstants(ExactPilots(W, 50, 1), {V0, V0}, nominal, o);
  // An exact target: the residual is the ridge's (1e-8 of the mean
  // diagonal) and the fitted W is W to that order.
  constexpr double kRidgeTolerance = 1e-6;
  EXPECT_LT(e.fit_residual_max, kRidgeTolerance);
  EXPECT_NEAR(e.z_fit, std::sqrt(W.squaredNorm() + V0.squaredNorm()), kRidgeTolerance);
  EXPECT_EQ(e.fit_samples, 100);
  const UubConstants& k = e.constants;
  EXPECT_NEAR(k.z_m, 1.2 * e.z_fit, 1e-12);
  EXPECT_NEAR(k.tau_dm, 0.5 * std::sqrt(double(n)), 1e-12);
  EXPECT_NEAR(k.c_x, 1.0 / 4.0 + 2.0, 1e-15);
  EXPECT_NEAR(k.r_x, 3.0 + k.c_x * 0.6, 1e-12);  // q_M + c_x sup ||a|| of the pilots
  EXPECT_EQ(k.inertia_condition, 1.7);
  EXPECT_NEAR(k.current_loop_torque, nominal.torquePerAmpere().norm() * 0.5, 1e-12);
  // Declared constants are kept and not listed as estimated.
  o.z_m = 7.0;
  o.epsilon_n = 0.25;
  const UubConstantsEstimate d = EstimateUubConstants(ExactPilots(W, 50, 1), {V0, V0}, nominal, o);
  EXPECT_EQ(d.constants.z_m, 7.0);
  EXPECT_EQ(d.constants.epsilon_n, 0.25);
  EXPECT_EQ(std::count(d.constants.estimated.begin(), d.constants.estimated.end(), "z_m"), 0);
  // A target the network cannot reach: the residual shows it.
  std::vector<UubRunMeasures> off = ExactPilots(W, 50, 2);
  for (auto& t : off[0].fit_target) t.array() += 1.0;
  EXPECT_GT(EstimateUubConstants(off, {V0, V0}, nominal, o).fit_residual_max, 0.1);
}

TEST(EstimateUubConstants, EveryPilotFailedIsOneMessage) {
  const NominalArmModel nominal = MakeNominalArmModel(DefaultRobot(), 0.0);
  std::vector<UubRunMeasures> pilots(2);
  for (UubRunMeasures& p : pilots) {
    p.ok = false;
    p.failure = "CVODE gave up at t = 1";
  }
  UubEstimateOptions o;
  o.hidden = 3;
  o.reference_bound = 1.0;
  try {
    EstimateUubConstants(pilots, {}, nominal, o);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "uub: every pilot trial failed (failed: CVODE gave up at t = 1); the bound "
                 "constants cannot be estimated");
  }
}

// A run whose arm measures are given: nu at t_w, the ultimate nu, sup ||w||
// and the eigenvalue range.
UubRunMeasures Measured(double nu_tw, double nu_ultimate, double w_sup, bool ok = true) {
  UubRunMeasures r;
  r.ok = ok;
  r.arm_tight.nu_tw = nu_tw;
  r.arm_tight.nu_ultimate = nu_ultimate;
  r.arm_tight.w_sup = w_sup;
  r.arm_tight.lambda_min_inf = 0.1;
  r.arm_tight.lambda_max_sup = 2.0;
  return r;
}

TEST(EvaluateTightBound, JudgesEachTrialAgainstItsComparisonLemmaBound) {
  // W_bar = 1.2 * 0.5; rate = (damping 10 - skew 0) / 2 = 5; over 1 s:
  // bound = nu_tw e^-5 + 0.6 / 5.
  const std::vector<UubRunMeasures> pilots = {Measured(1.0, 0.1, 0.5), Measured(1.0, 0.1, 0.3)};
  const double bound = 2.0 * std::exp(-5.0) + 0.6 / 5.0;
  const TightBoundEvaluation holds = EvaluateTightBound(
      "arm", pilots, {Measured(2.0, 0.5 * bound, 0.4), Measured(2.0, 0.9 * bound, 0.2)}, 1.2, 2.0,
      10.0, false);
  EXPECT_EQ(holds.result.verdict, UubVerdict::kHolds);
  EXPECT_NEAR(holds.disturbance_bound, 0.6, 1e-15);
  EXPECT_NEAR(holds.bound[0], bound, 1e-12);
  EXPECT_NEAR(holds.tightness_max, 0.9, 1e-12);
  EXPECT_EQ(holds.passed, 2);
  // The negative control: a trial above its bound is a violation.
  const TightBoundEvaluation violated = EvaluateTightBound(
      "arm", pilots, {Measured(2.0, 0.5 * bound, 0.4), Measured(2.0, 1.1 * bound, 0.2)}, 1.2, 2.0,
      10.0, false);
  EXPECT_EQ(violated.result.verdict, UubVerdict::kViolated);
  // No completed pilot: no disturbance bound, the premise fails.
  const TightBoundEvaluation no_pilots = EvaluateTightBound(
      "arm", {Measured(1, 1, 1, false)}, {Measured(2.0, 0.1, 0.1)}, 1.2, 2.0, 10.0, false);
  EXPECT_EQ(no_pilots.result.verdict, UubVerdict::kNotApplicable);
  EXPECT_EQ(no_pilots.passed, 0);
  // A skew residual above 1 % of the damping: not applicable.
  UubRunMeasures skewed = Measured(2.0, 0.1, 0.1);
  skewed.arm_tight.skew_residual = 0.2;
  EXPECT_EQ(EvaluateTightBound("arm", pilots, {skewed}, 1.2, 2.0, 10.0, false).result.verdict,
            UubVerdict::kNotApplicable);
  // An incomplete trial: inconclusive, its numbers NaN.
  const TightBoundEvaluation incomplete =
      EvaluateTightBound("arm", pilots, {Measured(2.0, 0.1, 0.1), Measured(kNaN, 0.0, 0.0, false)},
                         1.2, 2.0, 10.0, false);
  EXPECT_EQ(incomplete.result.verdict, UubVerdict::kInconclusive);
  EXPECT_TRUE(std::isnan(incomplete.bound[1]));
}

TEST(FiniteMedian, LeavesOutNonFiniteValues) {
  EXPECT_EQ(FiniteMedian({3.0, kNaN, 1.0, INFINITY, 2.0}), 2.0);
  EXPECT_EQ(FiniteMedian({4.0, 1.0, 2.0, 3.0}), 2.5);
  EXPECT_TRUE(std::isnan(FiniteMedian({kNaN})));
}

// The probe's estimate on a scalar loop with a known answer: M x' = -K x -
// f_d + eps, f_d the probe (8 Hz) and eps a slow disturbance (0.3 Hz, what
// the probe must not see), judged by a design that believes K_design and a
// nominal inertia 30 % off. The estimate is K / K_design whatever M0 and the
// probe's phase lag. Blocks of 1.25 s from t_w = 2.5 s, the instruments
// tapered in them as the monitor does (taper = false: cut square).
UubDampingBlocks ScalarLoop(double K, double K_design, double M, double M0, double amplitude,
                            bool taper = true, double slow = 0.5) {
  DampingProbe probe;
  probe.amplitude = amplitude;
  probe.frequency = 8.0;
  UubDampingBlocks m;
  m.block_length = 10.0 / probe.frequency;
  double x = 0.0;
  const double dt = 1e-5;
  const auto f = [&](double t, double xt) {
    const double eps = slow * std::sin(2 * M_PI * 0.3 * t + 1.0);
    return (-K * xt - probe.Torque(t, 1)[0] + eps) / M;
  };
  for (int k = 0; k <= 1000000; ++k) {  // 10 s, classical RK4
    const double t = k * dt;
    if (k % 1000 == 0 && t >= 2.5) {  // records every 0.01 s from t_w
      const double xdot = f(t, x);
      const Eigen::VectorXd X = Eigen::VectorXd::Constant(1, x);
      const Eigen::VectorXd w = Eigen::VectorXd::Constant(1, M0 * xdot + K_design * x);
      const double weight = taper ? m.Taper(t - 2.5) : 1.0;
      m.At(t - 2.5).Add(weight * probe.Torque(t, 1), weight * probe.Quadrature(t, 1), K_design * X,
                        Eigen::VectorXd::Constant(1, M0 * xdot), w + probe.Torque(t, 1));
    }
    const double k1 = f(t, x), k2 = f(t + dt / 2, x + dt / 2 * k1),
                 k3 = f(t + dt / 2, x + dt / 2 * k2), k4 = f(t + dt, x + dt * k3);
    x += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  m.Close();
  return m;
}

double ScalarLoopFraction(double K, double K_design, double M, double M0, double amplitude) {
  return ScalarLoop(K, K_design, M, M0, amplitude).fraction();
}

// The largest distance of a block's estimate from `expected`.
double WorstBlock(const UubDampingBlocks& blocks, double expected) {
  double worst = 0.0;
  for (const UubDampingMeasure& b : blocks.blocks)
    worst = std::max(worst, std::abs(b.fraction() - expected));
  return worst;
}

TEST(UubDampingMeasure, EstimatesTheDeliveredPartOfTheDesignsDamping) {
  // The slow disturbance's response is 3-4 times the probe's; the taper
  // leaves of it in the 8 Hz instruments about 3 % / 90 of that (the square
  // window's 1 / (pi 7.7 Hz * 1.25 s) = 3 % over the Hann's ~90): 0.012 %
  // measured, 1 % tolerance.
  EXPECT_NEAR(ScalarLoopFraction(11.0, 11.0, 0.3, 0.39, 0.3), 1.0, 0.01);
  EXPECT_NEAR(ScalarLoopFraction(5.5, 11.0, 0.3, 0.21, 0.3), 0.5, 0.01);
  EXPECT_NEAR(ScalarLoopFraction(11.0, 11.0, 0.05, 0.05, 0.3), 1.0, 0.01);  // little phase lag
  // Without a probe the moments are zero: no estimate.
  EXPECT_TRUE(std::isnan(ScalarLoopFraction(11.0, 11.0, 0.3, 0.3, 0.0)));
  EXPECT_TRUE(std::isnan(UubDampingMeasure{}.fraction()));
}

TEST(UubDampingBlocks, TheTaperKeepsABadlyDampedLoopsSlowErrorOutOfTheProbesBand) {
  // A loop with a hundredth of the design's damping under a large slow
  // disturbance: its slow error is ~1700 times its response to the probe,
  // and a block cut square leaks 1 / (pi 7.7 Hz * 1.25 s) = 3.3 % of it into
  // the instruments; most of that is the loop's own error and cancels in
  // the estimate, the rest moves a block's estimate of the true 0.01 by up
  // to 0.27 (measured). Tapered the leak is ~90 times smaller (measured 0.006,
  // 45 times): at least 10 times smaller, and every block within 0.03.
  const double square = WorstBlock(ScalarLoop(0.11, 11.0, 0.3, 0.39, 0.3, false, 20.0), 0.01);
  const double tapered = WorstBlock(ScalarLoop(0.11, 11.0, 0.3, 0.39, 0.3, true, 20.0), 0.01);
  EXPECT_GT(square, 0.15);
  EXPECT_LT(tapered, 0.1 * square);
  EXPECT_LT(tapered, 0.03);
  // The weight: 0 at a block's edges, 1 in its middle; 1 without blocks.
  UubDampingBlocks b;
  EXPECT_EQ(b.Taper(0.3), 1.0);
  b.block_length = 1.25;
  EXPECT_NEAR(b.Taper(1.25), 0.0, 1e-12);
  EXPECT_NEAR(b.Taper(1.25 + 0.625), 1.0, 1e-12);
}

// A run whose arm damping measure gives `fraction`: two blocks (moments the
// identity) delivering fraction -+ spread.
UubRunMeasures RunDelivering(double fraction, bool ok = true, double spread = 0.01) {
  UubRunMeasures r;
  r.ok = ok;
  r.arm_damping.block_length = 1.25;
  for (double f : {fraction - spread, fraction + spread}) {
    UubDampingMeasure b;
    b.moments = Eigen::Matrix2d::Identity();
    b.residual = Eigen::Vector2d(1.0 - f, 0.0);
    b.samples = 125;
    r.arm_damping.blocks.push_back(b);
  }
  return r;
}

TEST(EvaluateDamping, PoolsTheCompletedRunsAndPairsThemWithTheDesigns) {
  const std::vector<UubRunMeasures> design = {RunDelivering(1.2), RunDelivering(1.0)};
  const DampingEvaluation held = EvaluateDamping("arm", design, false, 0.1);
  EXPECT_EQ(held.verdict, UubVerdict::kHolds);
  EXPECT_NEAR(held.delivered, 1.1, 1e-12);  // equal moments: the mean
  // A loop that delivers 0.96 and 0.8 on plants where the design delivers
  // 1.2 and 1.0 lost a fifth: alone its 0.88 +- 2 x 0.046 straddles the
  // required 0.85 (the plants differ), paired it is 0.8 on every block.
  const std::vector<UubRunMeasures> broken = {RunDelivering(0.96), RunDelivering(0.8)};
  EXPECT_EQ(EvaluateDamping("c", broken, false, 0.15).verdict, UubVerdict::kInconclusive);
  const DampingEvaluation paired = EvaluateDamping("c", broken, false, 0.15, &design);
  EXPECT_EQ(paired.verdict, UubVerdict::kViolated);
  EXPECT_NEAR(paired.delivered, 0.88 / 1.1, 1e-12);
  EXPECT_EQ(paired.design_fraction.size(), 2u);
  // An incomplete run (or its design pair) is left out of the pool.
  const std::vector<UubRunMeasures> one_failed = {RunDelivering(0.96), RunDelivering(0.1, false)};
  const DampingEvaluation partial = EvaluateDamping("c", one_failed, false, 0.15, &design);
  EXPECT_EQ(partial.completed, 1);
  EXPECT_NEAR(partial.delivered, 0.8, 1e-12);
  EXPECT_TRUE(std::isnan(partial.fraction[1]));
  // The jackknife over the four blocks: leaving one out moves the mean of
  // 1.19, 1.21, 0.99, 1.01 by its deviation / 3, se = 0.058; a verdict
  // needs the required fraction outside delivered +- 2 se.
  EXPECT_NEAR(held.standard_error, 0.0577, 1e-3);
  EXPECT_EQ(EvaluateDamping("arm", design, false, 0.0).verdict, UubVerdict::kInconclusive);
  EXPECT_THAT(EvaluateDamping("arm", design, false, 0.0).reason, ::testing::HasSubstr("straddles"));
  const std::vector<UubRunMeasures> noisy = {RunDelivering(0.8, true, 0.3)};
  EXPECT_EQ(EvaluateDamping("c", noisy, false, 0.1).verdict, UubVerdict::kInconclusive);
  // No probe: the verdict does not apply; neither does it without a run.
  const DampingEvaluation none = EvaluateDamping("p", design, true, 0.1);  // platform: no blocks
  EXPECT_EQ(none.verdict, UubVerdict::kNotApplicable);
  EXPECT_THAT(none.reason, ::testing::HasSubstr("no probe"));
  EXPECT_EQ(EvaluateDamping("c", {RunDelivering(1.0, false)}, false, 0.1).verdict,
            UubVerdict::kNotApplicable);
}

// The monitor on 1.5 s of the fixed-base arm under the MENN controller,
// its nominal model the plant's own.
TEST(UubMonitor, MeasuresWhatTheRunDid) {
  const RobotDescription& robot = DefaultRobot();
  PlantOptions po;
  po.fixed_base = true;
  Plant plant(robot, po);
  const NominalArmModel nominal = MakeNominalArmModel(robot, 0.0);
  ArmReference ref;
  ref.start = Eigen::VectorXd::Zero(5);
  ref.goal = Eigen::VectorXd::Constant(5, 0.3);
  ref.move_time = 1.0;
  const ArmController ctrl(nominal, ArmControllerOptions{}, ref, false);
  ClosedLoopOptions lo;
  lo.record_interval = 0.01;
  ClosedLoop loop(plant, &ctrl, nullptr, lo);
  SimTK::State s = plant.defaultState();
  plant.system().realize(s, SimTK::Stage::Velocity);
  const Eigen::VectorXd x0 = loop.restingStart(s, 3);
  class NoDisturbance : public DisturbanceLaw {
   public:
    void Compute(double, Eigen::VectorXd* tau) const override { tau->setZero(7); }
  } none;
  UubMonitorOptions mo;
  mo.transient = 1.0;
  mo.record_interval = lo.record_interval;
  mo.pilot_fit = true;
  mo.keep_series = true;
  mo.kd = ctrl.options().kd;
  mo.kz = ctrl.options().kz;
  mo.z_max = ctrl.options().z_max;
  mo.lambda = ctrl.options().lambda;
  UubMonitor monitor(plant, nominal, ref, nullptr, nominal.motors, &none, mo);
  double a_last = 0.0, a_max = 0.0;
  long samples = 0;
  const ClosedLoopSummary sum = loop.Run(s, x0, 1.5, [&](const ClosedLoopSample& smp) {
    a_last = smp.arm.a.norm();
    if (smp.t >= 1.0) a_max = std::max(a_max, a_last);
    ++samples;
    return monitor.Record(smp);
  });
  ASSERT_TRUE(sum.ok) << sum.message;
  ASSERT_EQ(samples, 151);  // 0, 0.01, ..., 1.5 s
  const UubRunMeasures m = monitor.Finish(true, "");
  EXPECT_TRUE(m.ok);
  EXPECT_EQ(static_cast<long>(m.series.size()), samples);
  EXPECT_EQ(m.ultimate_error, a_max);
  EXPECT_EQ(m.series.back()[1], a_last);
  // The plant's motors are the nominal ones: the current loop's mismatch
  // of eq. (20) is zero.
  EXPECT_EQ(m.rho2_measured, 0.0);
  // The nominal model's C_a10 comes from Christoffel symbols of its own
  // M_a0: dM/dt - 2 C is skew up to the central difference's error of
  // dM/dt (h = 1e-6: about 1e-9 of M's scale).
  EXPECT_LT(m.arm_tight.skew_residual, 1e-6);
  EXPECT_GT(m.inertia_condition, 1.0);
  EXPECT_EQ(m.fit_sigma.size(), m.fit_target.size());
  EXPECT_EQ(static_cast<long>(m.fit_sigma.size()), samples);
  // An integration failure takes the ultimate numbers away.
  const UubRunMeasures failed = monitor.Finish(false, "CVODE failed");
  EXPECT_FALSE(failed.ok);
  EXPECT_EQ(failed.failure, "CVODE failed");
  EXPECT_TRUE(std::isnan(failed.ultimate_error));
  EXPECT_TRUE(std::isnan(failed.entered_at));
}

}  // namespace
}  // namespace mobman
