// Closed-loop tests of the controllers on the high-fidelity plant.
#include "mobman/control/closed_loop.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "mobman/control/uub_bounds.h"
#include "mobman/model/nominal_model.h"
#include "support/test_support.h"

namespace mobman {
namespace {

using testing::DefaultRobot;

// Tolerances of the integration: rtol 1e-6 keeps integration errors two
// orders below every quantity compared here.
ClosedLoopOptions LoopOptions() {
  ClosedLoopOptions o;
  o.integrator.rtol = 1e-6;
  o.integrator.atol_u = 1e-6;
  o.integrator.atol_z = 1e-5;
  o.atol_controller = 1e-5;
  o.record_interval = 0.005;
  return o;
}

class Sinusoid : public DisturbanceLaw {
 public:
  Sinusoid(double amplitude, double bias, int n_motors)
      : amplitude_(amplitude), bias_(bias), n_(n_motors) {}
  void Compute(double t, Eigen::VectorXd* tau) const override {
    tau->setZero(n_);
    for (int i = 0; i < 5; ++i) (*tau)[i] = bias_ + amplitude_ * std::sin(2.0 * t + i);
  }

 private:
  double amplitude_, bias_;
  int n_;
};

// A fixed-base arm with its controller; truth_scale scales the true link
// masses and inertias against the nominal model.
struct ArmRig {
  ArmRig(ArmControllerOptions options, ArmReference reference, double truth_scale = 1.0,
         double payload = 0.0, ClosedLoopOptions loop_options = LoopOptions())
      : truth(Scaled(DefaultRobot(), truth_scale)),
        plant(truth,
              [&] {
                PlantOptions p;
                p.fixed_base = true;
                p.payload_mass = payload;
                return p;
              }()),
        controller(MakeNominalArmModel(DefaultRobot(), 0.0), options, std::move(reference), false),
        loop(plant, &controller, nullptr, loop_options) {}
  static RobotDescription Scaled(RobotDescription r, double f) {
    for (Link& l : r.links) {
      l.inertia.mass *= f;
      l.inertia.inertia_com *= f;
    }
    return r;
  }
  // Starts at rest at q0 with the currents at I_ad(0).
  SimTK::State Start(const Eigen::VectorXd& q0, Eigen::VectorXd* x0) {
    SimTK::State s = plant.defaultState();
    plant.setConfiguration(s, q0);
    plant.system().realize(s, SimTK::Stage::Velocity);
    *x0 = loop.restingStart(s, 7);
    return s;
  }
  RobotDescription truth;
  Plant plant;
  ArmController controller;
  ClosedLoop loop;
};

Eigen::VectorXd Goal() { return (Eigen::VectorXd(5) << 0.6, 0.4, 0.5, -0.4, 0.6).finished(); }

ArmReference PointToPoint(double move_time = 1.5) {
  ArmReference r;
  r.start = Eigen::VectorXd::Zero(5);
  r.goal = Goal();
  r.move_time = move_time;
  return r;
}

ArmReference Tracking() {
  ArmReference r = PointToPoint(2.0);
  r.sine_amplitude = Eigen::VectorXd::Constant(5, 0.15);
  r.sine_frequency = 0.5;
  return r;
}

TEST(ArmController, MennReachesAGoalAtRest) {
  ArmControllerOptions o;
  ArmRig rig(o, PointToPoint());
  Eigen::VectorXd x0;
  const SimTK::State s0 = rig.Start(Eigen::VectorXd::Zero(5), &x0);
  ClosedLoopSample last;
  Eigen::VectorXd q_end, qd_end;
  const ClosedLoopSummary sum = rig.loop.Run(s0, x0, 4.0, [&](const ClosedLoopSample& smp) {
    q_end = smp.q;
    qd_end = smp.nu;
    return true;
  });
  ASSERT_TRUE(sum.ok) << sum.message;
  // 2.5 s after the motion ends the filtered error has decayed by
  // exp(-lambda t) ~ 4e-6 from its transient; the rest is friction and
  // the current loop: 1e-3 rad (0.06 deg) and 1e-2 rad/s.
  EXPECT_LT((Goal() - q_end).cwiseAbs().maxCoeff(), 1e-3) << (Goal() - q_end).transpose();
  EXPECT_LT(qd_end.cwiseAbs().maxCoeff(), 1e-2) << qd_end.transpose();
}

// Sup of ||a|| after t_after, and the tracking RMS, of one run.
struct Measured {
  double ultimate = 0.0, rms = 0.0, weight_first_half = 0.0, weight_end = 0.0;
  bool ok = false;
};

Measured RunArm(ArmRig& rig, double duration, double t_after) {
  Eigen::VectorXd x0;
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(5);
  q0[1] = 0.05;  // a small initial error
  const SimTK::State s0 = rig.Start(q0, &x0);
  Measured m;
  double sum = 0.0;
  int count = 0;
  const ClosedLoopSummary sum_ = rig.loop.Run(s0, x0, duration, [&](const ClosedLoopSample& smp) {
    if (smp.t >= t_after) m.ultimate = std::max(m.ultimate, smp.arm.a.norm());
    if (smp.t <= duration / 2) m.weight_first_half = smp.arm.weight_norm;
    m.weight_end = smp.arm.weight_norm;
    sum += smp.arm.e.squaredNorm();
    ++count;
    return true;
  });
  m.ok = sum_.ok;
  m.rms = std::sqrt(sum / count);
  return m;
}

TEST(ArmController, UltimateErrorShrinksWhenKdDoubles) {
  // 30 % heavier links, a 1 kg payload and a disturbance: the MENN leaves a
  // residual error; doubling K_D must shrink its ultimate size.
  ArmControllerOptions o;
  o.kd = 10.0;
  Sinusoid d(0.5, 0.0, 5);
  ArmRig low(o, Tracking(), 1.3, 1.0);
  low.plant.setDisturbanceLaw(&d);
  o.kd = 20.0;
  ArmRig high(o, Tracking(), 1.3, 1.0);
  high.plant.setDisturbanceLaw(&d);
  const Measured a = RunArm(low, 4.0, 2.0);
  const Measured b = RunArm(high, 4.0, 2.0);
  ASSERT_TRUE(a.ok && b.ok);
  // The bound scales as 1 / K_D; the measured error must at least shrink
  // by 10 % (it shrinks by more; the margin absorbs the adaptation's part).
  EXPECT_LT(b.ultimate, 0.9 * a.ultimate) << a.ultimate << " -> " << b.ultimate;
  EXPECT_LT(b.rms, a.rms);
}

TEST(ArmController, MennTracksBetterThanPdWithGravityUnderMismatch) {
  ArmControllerOptions o;
  ArmRig menn(o, Tracking(), 1.3, 1.2);
  o.law = ArmLaw::kPdGravity;
  ArmRig pd(o, Tracking(), 1.3, 1.2);
  const Measured m = RunArm(menn, 4.0, 2.0);
  const Measured p = RunArm(pd, 4.0, 2.0);
  ASSERT_TRUE(m.ok && p.ok);
  // The target: at most half the RMS of PD with gravity compensation.
  EXPECT_LT(m.rms, 0.5 * p.rms) << m.rms << " vs " << p.rms;
}

// ||Z_hat||_F at t = 4 s and its change to t = 12 s, and its sup after 4 s.
struct WeightDrift {
  double at4 = 0.0, change = 0.0, sup = 0.0;
  bool ok = false;
};

WeightDrift RunDrift(double e_modification) {
  // A 3 Hz disturbance is no function of x_1 (the reference moves at
  // 0.3 Hz): a stays persistently non-zero and the tuning laws keep
  // integrating it (Lewis et al. 1996, Sec. IV: parameter drift).
  ArmControllerOptions o;
  o.menn.e_modification = e_modification;
  o.menn.gain_w = 200.0;
  o.menn.gain_v = 20.0;
  o.kd = 2.0;
  o.lambda = 2.0;
  ArmReference ref;
  ref.start = Eigen::VectorXd::Zero(5);
  ref.goal = Eigen::VectorXd::Constant(5, 0.4);
  ref.move_time = 1.0;
  ref.sine_amplitude = Eigen::VectorXd::Constant(5, 0.2);
  ref.sine_frequency = 0.3;
  ArmRig rig(o, ref);
  class Fast : public DisturbanceLaw {
   public:
    void Compute(double t, Eigen::VectorXd* tau) const override {
      tau->setZero(5);
      for (int i = 0; i < 5; ++i) (*tau)[i] = 2.0 * std::sin(2 * M_PI * 3.0 * t + i);
    }
  } fast;
  rig.plant.setDisturbanceLaw(&fast);
  Eigen::VectorXd x0;
  const SimTK::State s0 = rig.Start(Eigen::VectorXd::Zero(5), &x0);
  WeightDrift d;
  double at12 = 0.0;
  const ClosedLoopSummary sum = rig.loop.Run(s0, x0, 12.0, [&](const ClosedLoopSample& smp) {
    if (std::abs(smp.t - 4.0) < 1e-9) d.at4 = smp.arm.weight_norm;
    if (smp.t >= 4.0) d.sup = std::max(d.sup, smp.arm.weight_norm);
    at12 = smp.arm.weight_norm;
    return true;
  });
  d.ok = sum.ok;
  d.change = at12 - d.at4;
  return d;
}

TEST(ArmController, EModificationBoundsTheWeightsWhichDriftWithoutIt) {
  const WeightDrift plain = RunDrift(0.0);
  const WeightDrift emod = RunDrift(1.0);
  ASSERT_TRUE(plain.ok && emod.ok);
  // Measured on this machine: without, ||Z|| grows 11.1 -> 14.3 over 4-12 s
  // (linearly, no sign of settling); with k = 1 it oscillates in 1.2-1.5.
  EXPECT_GT(plain.change, 2.0) << plain.at4 << " -> +" << plain.change;
  EXPECT_LT(std::abs(emod.change), 0.3) << emod.at4 << " -> +" << emod.change;
  EXPECT_LT(emod.sup, 3.0);
}

// ||Z_hat||_F at the end of a shoulder load the amplifier cannot hold, how
// long the amplifier saturates, and when the error has settled after it.
struct Windup {
  double end_of_load = 0.0, saturated_time = 0.0;
  double settled_at = 0.0;  // the last record with ||e|| above 0.01 rad [s]
  bool ok = false;
};

Windup RunOverload(bool saturation_aware) {
  // 130 N m against the shoulder from t = 1 s to 3 s (its motor gives 96 N m
  // at stall at 12 V), smoothly on and off over 0.1 s.
  class Load : public DisturbanceLaw {
   public:
    void Compute(double t, Eigen::VectorXd* tau) const override {
      auto ramp = [](double s) {
        s = std::clamp(s / 0.1, 0.0, 1.0);
        return s * s * (3 - 2 * s);
      };
      tau->setZero(5);
      (*tau)[1] = -130.0 * ramp(t - 1.0) * (1.0 - ramp(t - 3.0));
    }
  } load;
  ArmControllerOptions o;
  o.current.saturation_aware = saturation_aware;
  ArmReference ref;
  ref.start = ref.goal = (Eigen::VectorXd(5) << 0.0, 0.3, 1.0, 0.3, 0.0).finished();
  ArmRig rig(o, ref, 1.0, 1.0);
  rig.plant.setDisturbanceLaw(&load);
  Eigen::VectorXd x0;
  const SimTK::State s0 = rig.Start(ref.start, &x0);
  Windup w;
  const double dt = LoopOptions().record_interval;
  const ClosedLoopSummary sum = rig.loop.Run(s0, x0, 6.0, [&](const ClosedLoopSample& smp) {
    if (smp.t <= 3.1) w.end_of_load = smp.arm.weight_norm;
    if (smp.arm.e.norm() > 0.01) w.settled_at = smp.t;
    if (std::abs(smp.arm.voltage[1]) >= 12.0) w.saturated_time += dt;
    return true;
  });
  w.ok = sum.ok;
  return w;
}

TEST(ArmController, TheTuningLawsDoNotLearnFromASaturatedAmplifier) {
  const Windup aware = RunOverload(true);
  const Windup plain = RunOverload(false);
  ASSERT_TRUE(aware.ok && plain.ok);
  // The load saturates the shoulder's amplifier in both (measured 0.8 s and
  // 2.3 s of the 6 s).
  EXPECT_GT(aware.saturated_time, 0.2);
  EXPECT_GT(plain.saturated_time, 0.2);
  // Learning from the error the amplifier could not act on winds the
  // weights up past Z_M, the bound eq. (38)'s robust term assumes (measured
  // 6.0 -> 59.5); leaving the saturated joint's error out keeps them inside
  // it (6.0 -> 15.8).
  const double z_max = ArmControllerOptions{}.z_max;
  EXPECT_GT(plain.end_of_load, z_max) << plain.end_of_load;
  EXPECT_LT(aware.end_of_load, z_max) << aware.end_of_load;
  // Both come back to the reference once the load is gone (within 0.01 rad
  // by t = 5.3 s, measured; the plain one 0.7 s sooner: its wound-up weights
  // push back harder).
  EXPECT_LT(aware.settled_at, 5.9);
  EXPECT_LT(plain.settled_at, 5.9);
}

TEST(ArmController, SampledDataModeTracksLikeTheContinuousController) {
  ArmControllerOptions o;
  ArmRig cont(o, Tracking(), 1.2, 0.5);
  ClosedLoopOptions lo = LoopOptions();
  lo.sample_rate = 1000.0;
  ArmRig sampled(o, Tracking(), 1.2, 0.5, lo);
  const Measured c = RunArm(cont, 0.25, 0.1);
  const Measured s = RunArm(sampled, 0.25, 0.1);
  ASSERT_TRUE(c.ok && s.ok);
  // A 1 kHz zero-order hold of the current command is a 0.5 ms delay, far
  // below the outer loop's bandwidth (K_D / M ~ 100 rad/s): the tracking RMS
  // agrees to 25 %.
  EXPECT_NEAR(s.rms, c.rms, 0.25 * c.rms);
}

TEST(ArmController, LyapunovFunctionDecreasesOutsideTheBound) {
  // Exact nominal model, no disturbance: the ideal weights are W = 0 with
  // V = V(0), so L = a^T M_a0 a / 2 + tr(W^T W) / (2 G1) + ||V - V0||^2 / (2 G2)
  // is computable, and the bound of docs/control.md with these constants
  // must be one outside which L decreases.
  ArmControllerOptions o;
  o.kd = 20.0;
  o.menn.hidden = 2;
  o.menn.initial_v_scale = 0.1;
  o.menn.e_modification = 2.0;
  o.kz = 1.0;
  ArmReference ref = PointToPoint(1.0);
  ref.start = ref.goal;  // hold the goal: the error is the initial one
  ArmRig rig(o, ref);
  const Menn& net = *rig.controller.menn();
  Eigen::VectorXd x0;
  Eigen::VectorXd q0 = ref.goal;
  q0 += Eigen::VectorXd::Constant(5, 0.04);  // ||a(0)|| = lambda ||e(0)|| ~ 0.45 rad/s
  const SimTK::State s0 = rig.Start(q0, &x0);
  const int slow0 = static_cast<int>(x0.size()) - net.stateSize();
  const Eigen::MatrixXd V0 = net.V(x0.data() + slow0);
  UubConstants k;
  k.epsilon_n = 0.0;
  k.tau_dm = 0.0;
  k.z_m = V0.norm();
  k.q_m = std::sqrt(1.0 + 2 + 2 * ref.goal.squaredNorm());
  k.c_x = 1.0 / o.lambda + 2.0;
  k.r_x = 100.0;
  k.hidden = 2;
  k.current_loop_torque =
      rig.controller.nominal().torquePerAmpere().norm() * std::sqrt(o.current.eps2 / o.current.kp);
  const UubBounds b = ComputeUubBounds(k, o.kd, o.kz, o.menn.e_modification);
  const NominalArmModel& nom = rig.controller.nominal();
  std::vector<double> L, na;
  const ClosedLoopSummary sum = rig.loop.Run(s0, x0, 1.0, [&](const ClosedLoopSample& smp) {
    const double* xm = smp.x + slow0;
    const Eigen::MatrixXd Vt = net.V(xm) - V0;
    const double lw = net.W(xm).squaredNorm() / (2 * o.menn.gain_w);
    const double lv = Vt.squaredNorm() / (2 * o.menn.gain_v);
    const Eigen::VectorXd& a = smp.arm.a;
    L.push_back(0.5 * a.dot(nom.massMatrix(smp.q) * a) + lw + lv);
    na.push_back(a.norm());
    return true;
  });
  ASSERT_TRUE(sum.ok) << sum.message;
  int outside = 0;
  for (size_t i = 2; i + 1 < L.size(); ++i) {  // after the current loop's first millisecond
    if (na[i] <= b.bound_a) continue;
    ++outside;
    EXPECT_LT(L[i + 1], L[i]) << "at sample " << i << ", ||a|| = " << na[i] << " > bound "
                              << b.bound_a;
  }
  // Not vacuous: the error starts well outside the bound.
  EXPECT_GT(outside, 10) << "bound " << b.bound_a << ", ||a(0)|| " << na.front();
}

TEST(ArmController, InvalidGainsNameTheOption) {
  ArmControllerOptions o;
  o.kd = 0.0;
  try {
    ArmController c(MakeNominalArmModel(DefaultRobot()), o, PointToPoint(), false);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "Invalid option: arm.kd = 0, must be > 0");
  }
  o = ArmControllerOptions();
  o.current.kp = -1.0;
  EXPECT_THROW(ArmController(MakeNominalArmModel(DefaultRobot()), o, PointToPoint(), false),
               InputError);
  ArmReference bad = PointToPoint();
  bad.goal.resize(3);
  try {
    ArmController c(MakeNominalArmModel(DefaultRobot()), ArmControllerOptions(), bad, false);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("goal has 3 entries, expected 5"), std::string::npos)
        << e.what();
  }
}

TEST(CurrentLoop, VoltageIsEq18WithTheRobustTermOfEq41) {
  Motor m;
  m.resistance = 2.0;
  m.inductance = 1e-3;
  m.back_emf_constant = 0.05;
  m.gear_ratio = 10.0;
  CurrentLoopOptions o;
  o.kp = 5.0;
  o.rho2 = 1.0;
  o.eps2 = 0.5;
  const Eigen::VectorXd Id = Eigen::VectorXd::Constant(1, 3.0),
                        Id_rate = Eigen::VectorXd::Constant(1, 100.0);
  const Eigen::VectorXd I = Eigen::VectorXd::Constant(1, 2.0),
                        w = Eigen::VectorXd::Constant(1, 4.0);
  const Eigen::VectorXd u = CurrentLoopVoltage({m}, o, Id, Id_rate, I, w);
  // eta = 1: f2_hat = 2 * 2 + 1e-3 * 100 + 10 * 0.05 * 4 = 6.1; K_P eta = 5;
  // gamma_2 = 1 * 1 / (1 * 1 + 0.5) = 2/3.
  EXPECT_NEAR(u[0], 6.1 + 5.0 + 2.0 / 3.0, 1e-12);
}

// The quantities a closed-loop run measures for the bounds, on numbers
// worked by hand.
TEST(UubBounds, MeasuredQuantitiesFollowTheirEquations) {
  Motor nominal;
  nominal.resistance = 2.0;
  nominal.inductance = 1e-3;
  nominal.back_emf_constant = 0.01;
  nominal.gear_ratio = 100.0;
  Motor truth = nominal;
  truth.resistance = 2.5;          // (2.5 - 2) * 3 A = 1.5 V
  truth.back_emf_constant = 0.02;  // (100 * 0.02 - 100 * 0.01) * 0.5 rad/s = 0.5 V
  const Eigen::VectorXd current = Eigen::VectorXd::Constant(1, 3.0);
  const Eigen::VectorXd rate = Eigen::VectorXd::Constant(1, 40.0);  // L equal: no term
  const Eigen::VectorXd speed = Eigen::VectorXd::Constant(1, 0.5);
  EXPECT_NEAR(CurrentLoopMismatch({truth}, {nominal}, current, rate, speed)[0], 2.0, 1e-12);
  EXPECT_EQ(CurrentLoopMismatch({nominal}, {nominal}, current, rate, speed)[0], 0.0);

  const Eigen::Matrix2d M = (Eigen::Matrix2d() << 2.0, 0.5, 0.5, 1.0).finished();
  const Eigen::Vector2d adot(1.0, -2.0), c0a(0.3, 0.1), a(0.2, 0.4), k1(10.0, 20.0);
  const Eigen::Vector2d I(0.1, 0.2), tau(0.05, -0.05), ff(1.0, 2.0);
  // w = M adot + C a + k_d a = (1.0, -1.5) + (0.3, 0.1) + 4 (0.2, 0.4)
  const Eigen::VectorXd w = ArmLumpedDisturbance(M, adot, c0a, 4.0, a);
  EXPECT_NEAR(w[0], 2.1, 1e-12);
  EXPECT_NEAR(w[1], 0.2, 1e-12);
  // g = M adot + C a + K_1 I + tau - f1_0 = (1.0, -1.5) + (0.3, 0.1) + (1, 4) + tau - ff
  const Eigen::VectorXd g = MennTarget(M, adot, c0a, k1, I, tau, ff);
  EXPECT_NEAR(g[0], 1.35, 1e-12);
  EXPECT_NEAR(g[1], 0.55, 1e-12);
  // without the nominal feedforward f1_0 is zero
  EXPECT_NEAR(MennTarget(M, adot, c0a, k1, I, tau, Eigen::VectorXd())[1], 2.55, 1e-12);
  const Eigen::Vector2d wv =
      PlatformLumpedDisturbance(M, adot, Eigen::Vector2d(100.0, 10.0), Eigen::Vector2d(0.01, 0.1));
  EXPECT_NEAR(wv[0], 2.0, 1e-12);
  EXPECT_NEAR(wv[1], -0.5, 1e-12);
}

TEST(UubBounds, FollowTheLemmaAndTheTheorem) {
  UubConstants k;
  k.epsilon_n = 1.0;
  k.tau_dm = 0.5;
  k.z_m = 2.0;
  k.q_m = 3.0;
  k.c_x = 2.5;
  k.r_x = 8.0;
  k.hidden = 4;
  k.current_loop_torque = 0.25;
  const UubBounds b = ComputeUubBounds(k, 10.0, 3.0, 0.5);
  constexpr double kExact = 1e-12;  // closed forms evaluated in the same order
  EXPECT_NEAR(b.c0, 1.0 + 0.5 + 2.0 * 2.0 + 0.25, kExact);  // sqrt(4) Z_M
  EXPECT_NEAR(b.c1, 0.5 * 3.0 * 2.0, kExact);
  EXPECT_NEAR(b.c2, 0.5 * 2.5 * 2.0, kExact);
  const double s = (0.5 * 2.0 + 3.0) / (2 * 0.5);  // (k Z_M + C1) / (2k) = 4
  const double numerator = 5.75 + (0.5 * 2.0 + 3.0) * (0.5 * 2.0 + 3.0) / (4 * 0.5);  // 13.75
  EXPECT_NEAR(b.bound_a, numerator / 10.0, kExact);
  EXPECT_NEAR(b.bound_z, s + std::sqrt(s * s + 5.75 / 0.5), kExact);
  EXPECT_NEAR(b.initial_ball, (8.0 - 3.0) / 2.5, kExact);
  EXPECT_NEAR(b.kd_min, numerator / 2.0, kExact);  // eq. (37)
  EXPECT_TRUE(b.kd_sufficient);                    // 10 >= 6.875
  EXPECT_TRUE(b.kz_sufficient);                    // 3 >= C_2 = 2.5
  EXPECT_TRUE(b.warnings.empty());
  const UubBounds low = ComputeUubBounds(k, 5.0, 1.0, 0.5);
  EXPECT_FALSE(low.kd_sufficient);
  EXPECT_FALSE(low.kz_sufficient);
  ASSERT_EQ(low.warnings.size(), 2u);
  EXPECT_NE(low.warnings[0].find("the theorem does not guarantee"), std::string::npos);
  const UubBounds none = ComputeUubBounds(k, 10.0, 3.0, 0.0);
  EXPECT_TRUE(std::isinf(none.bound_a));  // no e-modification: no ultimate bound
  k.z_m = 0.0;
  try {
    ComputeUubBounds(k, 10.0, 3.0, 0.5);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "UUB constant z_m = 0, must be > 0");
  }
}

}  // namespace
}  // namespace mobman

namespace mobman {
namespace {

TEST(PlatformController, TracksAVelocityProfileOnTheFullPlant) {
  // The whole robot: platform with its rolling constraints, the arm held at
  // a folded posture by its own controller, seven motors with their
  // electrics. The platform accelerates to 0.4 m/s, then turns at 0.3 rad/s.
  const RobotDescription& robot = DefaultRobot();
  Plant plant(robot);
  const Eigen::VectorXd posture = (Eigen::VectorXd(5) << 0.0, 0.3, 1.2, 0.5, 0.0).finished();
  ArmReference hold;
  hold.start = hold.goal = posture;
  ArmControllerOptions ao;
  ao.law = ArmLaw::kComputedTorque;
  const ArmController arm(MakeNominalArmModel(robot, 0.0), ao, hold, true);
  SimTK::State s = plant.defaultState();
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(plant.numCoordinates());
  q0.tail(5) = posture;
  plant.setConfiguration(s, q0);
  plant.system().realize(s, SimTK::Stage::Velocity);
  VelocityReference ref;
  ref.times = {0.0, 1.5};
  ref.values = {Eigen::Vector2d(0.4, 0.0), Eigen::Vector2d(0.4, 0.3)};
  ref.ramp_time = 1.0;
  PlatformControllerOptions po;
  const PlatformController platform(MakeNominalPlatformModel(plant, s), po, ref, 5);
  ClosedLoop loop(plant, &arm, &platform, LoopOptions());
  const Eigen::VectorXd x0 = loop.initialState(s, 3);
  double sum = 0.0, peak = 0.0;
  int count = 0;
  double v_end = 0.0, w_end = 0.0;
  const ClosedLoopSummary result = loop.Run(s, x0, 3.0, [&](const ClosedLoopSample& smp) {
    if (smp.t >= 0.5) {
      sum += smp.platform.e_v.squaredNorm();
      peak = std::max(peak, smp.platform.e_v.norm());
      ++count;
    }
    v_end = smp.nu[0];
    w_end = smp.nu[1];
    return true;
  });
  ASSERT_TRUE(result.ok) << result.message;
  // Tracking to within 2 cm/s RMS (5 % of the cruise speed) and 5 cm/s peak
  // while the arm's reaction and the turn disturb the platform.
  EXPECT_LT(std::sqrt(sum / count), 0.02);
  EXPECT_LT(peak, 0.05);
  EXPECT_NEAR(v_end, 0.4, 0.02);
  EXPECT_NEAR(w_end, 0.3, 0.02);
}

}  // namespace
}  // namespace mobman

namespace mobman {
namespace {

// The whole robot with the arm held by computed torque and the platform's
// velocity reference a function; `latest` is the largest time the
// reference was evaluated at so far.
struct PlannerRig {
  Plant plant{DefaultRobot()};
  double latest = -1.0;
  std::unique_ptr<ArmController> arm;
  std::unique_ptr<PlatformController> platform;
  SimTK::State s;
  explicit PlannerRig(ArmLaw law = ArmLaw::kComputedTorque) {
    const Eigen::VectorXd posture = (Eigen::VectorXd(5) << 0.0, 0.3, 1.2, 0.5, 0.0).finished();
    ArmReference hold;
    hold.start = hold.goal = posture;
    ArmControllerOptions ao;
    ao.law = law;
    arm = std::make_unique<ArmController>(MakeNominalArmModel(DefaultRobot(), 0.0), ao, hold, true);
    s = plant.defaultState();
    Eigen::VectorXd q0 = Eigen::VectorXd::Zero(plant.numCoordinates());
    q0.tail(5) = posture;
    plant.setConfiguration(s, q0);
    plant.system().realize(s, SimTK::Stage::Velocity);
    VelocityReference ref;
    ref.trajectory = [this](double t, Eigen::Vector2d* v, Eigen::Vector2d* vdot) {
      latest = std::max(latest, t);
      // A smooth start to 0.3 m/s: v = 0.3 (1 - exp(-t / 0.2)).
      *v << 0.3 * (1.0 - std::exp(-t / 0.2)), 0.0;
      *vdot << 1.5 * std::exp(-t / 0.2), 0.0;
    };
    platform = std::make_unique<PlatformController>(MakeNominalPlatformModel(plant, s),
                                                    PlatformControllerOptions{}, ref, 5);
  }
};

// restingStart puts each motor's current at its controller's first desired
// current (the arm's I_ad, the wheels' i_d, taken from the controller state
// at the unloaded start) and returns the controller state at the new plant
// state; a motor without a controller keeps its current.
TEST(ClosedLoop, RestingStartSetsTheDesiredCurrentsOfEachController) {
  PlannerRig rig;
  const int n = rig.plant.numArmJoints();
  {
    ClosedLoop loop(rig.plant, rig.arm.get(), rig.platform.get(), LoopOptions());
    SimTK::State s = rig.s;
    const Eigen::VectorXd before = loop.initialState(s, 5);
    const Eigen::VectorXd x = loop.restingStart(s, 5);
    const Eigen::VectorXd i = rig.plant.currents(s);
    EXPECT_EQ(i.head(n), before.head(n));
    EXPECT_EQ(i.segment<2>(n), before.segment<2>(n));
    // Not vacuous: gravity loads the arm's motors and the reference
    // accelerates the platform from t = 0, so the currents are far from 0.
    EXPECT_GT(i.head(n).norm(), 0.1);
    EXPECT_GT(i.segment<2>(n).norm(), 0.1);
    EXPECT_EQ(x, loop.initialState(s, 5));
  }
  {
    ClosedLoop loop(rig.plant, rig.arm.get(), nullptr, LoopOptions());
    SimTK::State s = rig.s;
    const Eigen::VectorXd before = loop.initialState(s, 5);
    loop.restingStart(s, 5);
    const Eigen::VectorXd i = rig.plant.currents(s);
    EXPECT_EQ(i.head(n), before.head(n));
    EXPECT_EQ(i.segment<2>(n), Eigen::Vector2d::Zero());  // no platform controller
  }
}

TEST(ClosedLoop, StopAtRecordsNeverIntegratesPastTheRecordInstant) {
  for (const bool stop : {true, false}) {
    PlannerRig rig;
    ClosedLoopOptions o;
    o.integrator.rtol = 1e-4;
    o.record_interval = 0.05;
    o.stop_at_records = stop;
    ClosedLoop loop(rig.plant, rig.arm.get(), rig.platform.get(), o);
    const Eigen::VectorXd x0 = loop.initialState(rig.s, 1);
    double worst_ahead = 0.0, v_end = 0.0;
    const ClosedLoopSummary sum = loop.Run(rig.s, x0, 1.0, [&](const ClosedLoopSample& smp) {
      // What a planner changing the reference here would have had the
      // integrator use already beyond this instant (the recorder's own
      // evaluation is at smp.t).
      worst_ahead = std::max(worst_ahead, rig.latest - smp.t);
      v_end = smp.nu[0];
      return true;
    });
    ASSERT_TRUE(sum.ok) << sum.message;
    if (stop) {
      EXPECT_EQ(worst_ahead, 0.0);  // exact: CVODE's stop time is the record instant
    } else {
      EXPECT_GT(worst_ahead, 1e-4);  // BDF steps past the output times and interpolates
    }
    // The function reference is what the platform tracks: 0.3 (1 - e^-5)
    // at t = 1 s, within the 2 cm/s of the profile test above.
    EXPECT_NEAR(v_end, 0.3 * (1.0 - std::exp(-5.0)), 0.02) << "stop_at_records " << stop;
  }
}

// The rig under the loop for 0.3 s from its resting start: the plant's
// state, the controllers' x and y = [Y; x] there (filters and weights
// moving).
struct ControlledState {
  bool ok = false;
  std::string message;
  SimTK::State s;
  std::vector<double> x, y;
};
ControlledState RunUnderControl(PlannerRig& rig, ClosedLoop& loop) {
  ControlledState c;
  SimTK::State s = rig.s;
  const ClosedLoopSummary sum =
      loop.Run(s, loop.restingStart(s, 1), 0.3, [&](const ClosedLoopSample& smp) {
        c.s = *smp.state;
        c.x.assign(smp.x, smp.x + loop.size());
        return true;
      });
  c.ok = sum.ok;
  c.message = sum.message;
  c.y.assign(&c.s.getY()[0], &c.s.getY()[0] + c.s.getNY());
  c.y.insert(c.y.end(), c.x.begin(), c.x.end());
  return c;
}

// Under the controllers (the arm's computed torque with its current
// loops, the platform's velocity loop), the structured Newton matrix is
// the difference-quotient one to rounding: the voltage laws read the
// speeds and currents, so the u and z columns at Stage::Dynamics carry
// their feedback; the controllers never read the platform's x, y, which
// ClosedLoop therefore declares ignorable with the rotors' angles.
TEST(ClosedLoop, StructuredJacobianMatchesDifferenceQuotientsUnderControl) {
  PlannerRig rig;
  ClosedLoopOptions o = LoopOptions();
  ClosedLoop loop(rig.plant, rig.arm.get(), rig.platform.get(), o);
  const ControlledState c = RunUnderControl(rig, loop);
  ASSERT_TRUE(c.ok) << c.message;
  const SimTK::State& s = c.s;
  const std::vector<double>& x = c.x;
  const std::vector<double>& y = c.y;
  const int nY = s.getNY();
  rig.plant.setVoltageLaw(&loop);
  std::vector<double> atol(s.getNQ(), o.integrator.atol_q);
  atol.insert(atol.end(), s.getNU(), o.integrator.atol_u);
  atol.insert(atol.end(), s.getNZ(), o.integrator.atol_z);
  for (int i = 0; i < loop.size(); ++i) atol.push_back(loop.absoluteTolerance(i));
  auto jacobian = [&](CvodeOptions::Jacobian method, std::vector<double>* f) {
    CvodeOptions co = o.integrator;
    co.jacobian = method;
    if (method == CvodeOptions::Jacobian::kStructured) {
      co.ignorable_q = rig.plant.ignorablePositions(s);
    }
    CvodeSimbodyIntegrator cv(rig.plant.system(), co);
    loop.Load(s.getTime(), x.data());
    cv.setAugmentation(&loop, x);
    cv.initialize(s);
    SimTK::State e = s;
    loop.Load(e.getTime(), x.data());
    rig.plant.system().realize(e, SimTK::Stage::Acceleration);
    f->assign(&e.getYDot()[0], &e.getYDot()[0] + nY);
    f->resize(y.size());
    loop.Derivatives(e, f->data() + nY);
    return cv.jacobianAt(s.getTime(), y);
  };
  std::vector<double> f;
  const std::vector<double> full = jacobian(CvodeOptions::Jacobian::kDifferences, &f);
  const std::vector<double> fast = jacobian(CvodeOptions::Jacobian::kStructured, &f);
  rig.plant.setVoltageLaw(nullptr);
  EXPECT_TRUE(testing::JacobiansAgreeToRounding(full, fast, y, f, atol, o.integrator.rtol));
  // Not vacuous: the current loops' feedback (eq. 41's robust term among
  // it) makes a current's own entry far more negative than -r/L alone.
  const int n = static_cast<int>(y.size());
  const int z0 = s.getNQ() + s.getNU();
  const Motor& m = rig.plant.motors()[0];
  EXPECT_LT(fast[z0 + static_cast<long>(n) * z0], -2.0 * m.resistance / m.inductance);
}

// The loop without its own Jacobian columns: the integrator then takes
// every column of x by differences of the whole right-hand side.
class WithoutColumns : public StateAugmentation {
 public:
  explicit WithoutColumns(ClosedLoop& loop) : loop_(loop) {}
  int size() const override { return loop_.size(); }
  int numSlow() const override { return loop_.numSlow(); }
  double absoluteTolerance(int i) const override { return loop_.absoluteTolerance(i); }
  void Load(double t, const double* x) override { loop_.Load(t, x); }
  void Derivatives(const SimTK::State& s, double* xdot) override { loop_.Derivatives(s, xdot); }

 private:
  ClosedLoop& loop_;
};

// The MENN states' columns come by the chain rule through the controllers'
// commands (ClosedLoop::JacobianColumns, ArmController::CommandJacobian,
// PlatformController::CommandJacobian, Menn::OutputJacobian): in the rows
// the Newton matrix uses (the plant's and the controllers' stiff states)
// they are the whole right-hand side's difference quotients, under both
// MENN controllers (arm and platform) with adapted weights; the MENN
// states' own rows are not formed.
TEST(ClosedLoop, MennColumnsByTheChainRuleMatchDifferenceQuotients) {
  PlannerRig rig(ArmLaw::kMenn);
  const ClosedLoopOptions o = LoopOptions();
  ClosedLoop loop(rig.plant, rig.arm.get(), rig.platform.get(), o);
  const ControlledState c = RunUnderControl(rig, loop);
  ASSERT_TRUE(c.ok) << c.message;
  const SimTK::State& s = c.s;
  const std::vector<double>& x = c.x;
  const std::vector<double>& y = c.y;
  const int nY = s.getNY();
  rig.plant.setVoltageLaw(&loop);
  const int n = static_cast<int>(y.size());
  auto jacobian = [&](StateAugmentation* aug) {
    CvodeSimbodyIntegrator cv(rig.plant.system(), o.integrator);
    loop.Load(s.getTime(), x.data());
    cv.setAugmentation(aug, x);
    cv.initialize(s);
    return cv.jacobianAt(s.getTime(), y);
  };
  WithoutColumns whole(loop);
  const std::vector<double> chain = jacobian(&loop);
  const std::vector<double> full = jacobian(&whole);
  rig.plant.setVoltageLaw(nullptr);
  const int stiff = nY + loop.size() - loop.numSlow();  // the rows the Newton matrix uses
  double largest = 0.0;
  for (int j = stiff; j < n; ++j) {
    const Eigen::Map<const Eigen::VectorXd> a(chain.data() + static_cast<long>(n) * j, n);
    const Eigen::Map<const Eigen::VectorXd> b(full.data() + static_cast<long>(n) * j, n);
    EXPECT_EQ(a.tail(n - stiff).cwiseAbs().maxCoeff(), 0.0) << "column " << j;
    // Both are forward differences, the chain rule's in the commands, the
    // whole right-hand side's in the states, with increments of sqrt(eps)
    // of their variables. On the large columns they agree to the
    // curvature over the increments (eq. 41's robust gain; measured up to
    // 3.2e-6 relative); on the small ones to the whole right-hand side's
    // rounding: a current's derivative is a difference of terms of about
    // 1e4 A/s, eps 1e4 / 1.5e-7 per entry, measured up to 2.7e-3 per
    // column (the chain rule's columns are the same with 100 times larger
    // increments of the states, the whole right-hand side's are not).
    const double norm = b.head(stiff).norm();
    const double d = (a.head(stiff) - b.head(stiff)).norm();
    EXPECT_LE(d, 1e-5 * norm + 1e-2) << "column " << j << " of norm " << norm;
    largest = std::max(largest, norm);
  }
  // Not vacuous: a MENN weight moves the currents' derivatives (eq. 4)
  // through the voltages by far more than the bounds.
  EXPECT_GT(largest, 1e4);
}

TEST(ClosedLoop, ANonFiniteSignalStopsTheRunWithAStatus) {
  // A sensor or model fault: from t = 0.2 s the disturbance is NaN. The run
  // must stop with a status saying what and when, not throw or hang.
  class Broken : public DisturbanceLaw {
   public:
    void Compute(double t, Eigen::VectorXd* tau) const override {
      tau->setZero(5);
      if (t > 0.2) (*tau)[1] = std::numeric_limits<double>::quiet_NaN();
    }
  } broken;
  ArmRig rig(ArmControllerOptions(), PointToPoint());
  rig.plant.setDisturbanceLaw(&broken);
  Eigen::VectorXd x0;
  const SimTK::State s0 = rig.Start(Eigen::VectorXd::Zero(5), &x0);
  double last = -1.0;
  const ClosedLoopSummary sum = rig.loop.Run(s0, x0, 1.0, [&](const ClosedLoopSample& smp) {
    last = smp.t;
    return true;
  });
  EXPECT_FALSE(sum.ok);
  EXPECT_NE(sum.message.find("CVode failed at t = 0.2"), std::string::npos) << sum.message;
  EXPECT_NEAR(sum.t_end, 0.2, 0.01);
  EXPECT_LE(last, 0.2 + 1e-9);  // nothing recorded past the fault
}

// The theorem's verdict on crafted numbers: a failing (or unevaluable)
// premise makes it not_applicable whatever the trials did; with every premise
// holding, one trial outside the bound makes it violated, a trial that did
// not complete inconclusive, and only all trials inside give holds.
TEST(UubTheorem, VerdictFollowsPremisesThenTrials) {
  const std::vector<UubPremise> ok = {{"kd", "K_D >= K_D,min", 6.875, 10.0, true},
                                      {"initial_ball", "||a(0)|| in the ball", 2.0, 1.5, false}};
  const double bound = 1.0, weight_bound = 5.0;
  const UubTrialOutcome in{true, 0.5, 3.0}, out{true, 1.5, 3.0}, heavy{true, 0.5, 6.0},
      broken{false, 0.0, 0.0};
  EXPECT_EQ(EvaluateUubTheorem(ok, {in, in}, bound, weight_bound).verdict, UubVerdict::kHolds);
  const UubTheoremResult v = EvaluateUubTheorem(ok, {in, out}, bound, weight_bound);
  EXPECT_EQ(v.verdict, UubVerdict::kViolated);
  EXPECT_EQ(v.inside, 1);
  EXPECT_EQ(v.outside, 1);
  // The weights' bound counts too.
  EXPECT_EQ(EvaluateUubTheorem(ok, {heavy}, bound, weight_bound).verdict, UubVerdict::kViolated);
  EXPECT_EQ(EvaluateUubTheorem(ok, {in, broken}, bound, weight_bound).verdict,
            UubVerdict::kInconclusive);
  EXPECT_EQ(EvaluateUubTheorem(ok, {}, bound, weight_bound).verdict, UubVerdict::kInconclusive);

  std::vector<UubPremise> low_kd = ok;
  low_kd[0].actual = 5.0;  // K_D below K_D,min
  const UubTheoremResult na = EvaluateUubTheorem(low_kd, {in, out}, bound, weight_bound);
  EXPECT_EQ(na.verdict, UubVerdict::kNotApplicable);  // even with a trial outside
  ASSERT_EQ(na.failed_premises.size(), 1u);
  EXPECT_EQ(na.failed_premises[0], "kd: required >= 6.875, actual 5");
  std::vector<UubPremise> outside_ball = ok;
  outside_ball[1].actual = 2.5;  // an initial error outside the admissible ball
  EXPECT_EQ(EvaluateUubTheorem(outside_ball, {in}, bound, weight_bound).verdict,
            UubVerdict::kNotApplicable);
  std::vector<UubPremise> unknown = ok;
  unknown[0].required = std::numeric_limits<double>::infinity();  // K_D,min without a ball
  const UubTheoremResult ne = EvaluateUubTheorem(unknown, {in}, bound, weight_bound);
  EXPECT_EQ(ne.verdict, UubVerdict::kNotApplicable);
  EXPECT_NE(ne.failed_premises[0].find("cannot be evaluated"), std::string::npos);

  // A trial with its own bound (the tight bound depends on the trial's
  // measurements) is judged against it, not against the common one.
  UubTrialOutcome own = in;
  own.bound = 0.4;  // below its ultimate error 0.5
  EXPECT_EQ(EvaluateUubTheorem(ok, {in, own}, bound, weight_bound).verdict, UubVerdict::kViolated);
  own.bound = 0.6;
  EXPECT_EQ(EvaluateUubTheorem(ok, {own}, bound, weight_bound).verdict, UubVerdict::kHolds);
}

TEST(UubTheorem, TightBoundIsTheComparisonLemmasSolution) {
  // d nu/dt <= -2 nu + 4 from nu(t_w) = 3: after 1 s, nu <= 3 e^-2 + 4 / 2 (exact, [D13]).
  EXPECT_DOUBLE_EQ(TightUltimateBound(2.0, 4.0, 3.0, 1.0), 3.0 * std::exp(-2.0) + 2.0);
  // Long after t_w only the disturbance's part is left.
  EXPECT_DOUBLE_EQ(TightUltimateBound(2.0, 4.0, 3.0, 1e3), 2.0);
  EXPECT_TRUE(std::isinf(TightUltimateBound(0.0, 4.0, 3.0, 1.0)));  // no damping, no bound
  EXPECT_THROW(TightUltimateBound(2.0, std::nan(""), 3.0, 1.0), InputError);
  EXPECT_THROW(TightUltimateBound(2.0, 4.0, -1.0, 1.0), InputError);
}

}  // namespace
}  // namespace mobman
