// The three rotor models of the plant (RotorModel, docs/model.md#rotor-models):
// the armature plant's dynamics are eq. (1) with N^2 J_m added to the
// joints' diagonal, and it follows the rotor-body plant closely on a short
// run; the gyrostat plant has the rotor-body plant's dynamics without its
// rotor bodies.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "mobman/model/plant.h"
#include "support/test_support.h"

namespace mobman {
namespace {

using testing::ArmatureRobot;
using testing::BodiesRobot;
using testing::GyrostatRobot;

// A moving, powered state: arm posed, platform driving and turning, every
// motor carrying current, every amplifier commanding a voltage.
SimTK::State PoweredState(const Plant& plant) {
  SimTK::State s = plant.defaultState();
  Eigen::VectorXd q(8);
  q << 0.3, -0.2, 0.4, 0.3, 0.6, 0.9, -0.4, 0.2;
  plant.setConfiguration(s, q);
  Eigen::VectorXd nu(7);
  nu << 0.3, 0.2, 0.5, -0.3, 0.4, 0.2, 1.0;
  plant.setSpeeds(s, nu);
  Eigen::VectorXd I(7);
  I << 1.0, -2.0, 1.5, 0.5, -0.3, 2.0, 1.2;
  plant.setCurrents(s, I);
  Eigen::VectorXd u(7);
  u << 3.0, -4.0, 5.0, -2.0, 1.0, 8.0, 5.0;
  plant.setHeldVoltages(s, u);
  return s;
}

// |M nudot + h - tau| relative to |h| + |tau|: eq. (1)'s residual.
double Eq1Residual(const Eigen::MatrixXd& M, const Eigen::VectorXd& h, const Eigen::VectorXd& tau,
                   const Eigen::VectorXd& nudot) {
  return (M * nudot + h - tau).norm() / (h.norm() + tau.norm());
}

// Simbody's solve with the armature element's force -A udot returns the
// accelerations of (M + A) nudot + h = tau: M from massMatrix() (which adds
// A), h and tau from the independent inverse-dynamics and actuator queries.
// The armature element's dense solves (10 mobilities, 3 constraints; the 7 x 7
// reduced M + A has a condition number of 5.5e3) leave a relative residual
// of 1.5e-16 here (measured); eps times that condition number is 1.2e-12,
// and 1e-9 leaves room for other states, far below the armature's own
// effect (the negative control must exceed 1e-6).
TEST(RotorModel, ArmatureDynamicsAreEq1WithReflectedInertia) {
  constexpr double kRounding = 1e-9;
  const Plant plant(ArmatureRobot());
  const SimTK::State s = PoweredState(plant);
  const Eigen::MatrixXd M = plant.massMatrix(s);
  const Eigen::VectorXd h = plant.biasForces(s);
  const Eigen::VectorXd tau = plant.actuatorForces(s);
  const Eigen::VectorXd nudot = plant.forwardDynamics(s);
  EXPECT_LT(Eq1Residual(M, h, tau, nudot), kRounding);
  // M includes the armature: the shoulder's diagonal exceeds the rotor-free
  // plant's by N^2 J_m.
  // (J_m scaled by 1e-12, not zeroed: a rotor keeps its small point mass on
  // its parent only while it has an inertia.)
  RobotDescription bare = ArmatureRobot();
  for (Motor& m : bare.motors) m.rotor_inertia *= 1e-12;
  const Plant without(bare);
  const SimTK::State s0 = PoweredState(without);
  const Motor& shoulder = plant.motors()[1];
  EXPECT_NEAR(M(3, 3) - without.massMatrix(s0)(3, 3),
              shoulder.gear_ratio * shoulder.gear_ratio * shoulder.rotor_inertia,
              1e-11);  // the 5e-13 left of the scaled armature plus rounding of a ~1 kg m^2 entry
  // Negative control: the rotor-free plant's accelerations violate the
  // armature plant's equation by far more than rounding.
  EXPECT_GT(Eq1Residual(M, h, tau, without.forwardDynamics(s0)), 1e3 * kRounding);
}

// A locked arm (Plant::lockArm) is a row udot = 0 of the armature
// element's own solve: the platform's rows of eq. (1) hold with the arm's
// accelerations zero (the arm's rows then carry the lock's reaction).
TEST(RotorModel, ArmatureKeepsLockedJointsStill) {
  constexpr double kRounding = 1e-9;  // as above
  const Plant plant(ArmatureRobot());
  SimTK::State s = PoweredState(plant);
  plant.lockArm(s, true);
  Eigen::VectorXd nu = plant.speeds(s);
  nu.tail(5).setZero();
  plant.setSpeeds(s, nu);
  const Eigen::VectorXd nudot = plant.forwardDynamics(s);
  EXPECT_EQ(nudot.tail(5).cwiseAbs().maxCoeff(), 0.0);
  const Eigen::MatrixXd M = plant.massMatrix(s);
  const Eigen::VectorXd h = plant.biasForces(s);
  const Eigen::VectorXd tau = plant.actuatorForces(s);
  const Eigen::Vector2d r = (M * nudot + h - tau).head<2>();
  EXPECT_LT(r.norm() / (h.head<2>().norm() + tau.head<2>().norm()), kRounding);
  // Not vacuous: the wheels accelerate.
  EXPECT_GT(nudot.head<2>().cwiseAbs().maxCoeff(), 1e-2);
}

// Integrates 2 s of the lossless plant (ideal coils, no friction, no
// stops, no voltage) from the powered state with RK-Merson at 1e-8 and
// returns the largest energy drift relative to the energy at the start;
// *kinetic_gap, if given, gets |T - nu^T M nu / 2| / T at the start.
double LosslessEnergyDrift(RobotDescription robot, double* kinetic_gap = nullptr) {
  for (Motor& m : robot.motors) m.inductance *= 100.0;  // see the rotor-body test
  PlantOptions o;
  o.enable_friction = false;
  o.enable_joint_stops = false;
  o.enable_armature_resistance = false;
  const Plant plant(robot, o);
  SimTK::State s = PoweredState(plant);
  plant.setHeldVoltages(s, Eigen::VectorXd::Zero(7));
  const double e0 = plant.energy(s).total();
  if (kinetic_gap != nullptr) {
    // Two evaluations of one quadratic form: the energy's rotor terms
    // against nu^T M nu / 2 with the mass matrix's.
    const Eigen::VectorXd nu = plant.speeds(s);
    *kinetic_gap = std::abs(plant.energy(s).kinetic - 0.5 * nu.dot(plant.massMatrix(s) * nu)) /
                   plant.energy(s).kinetic;
  }
  SimTK::RungeKuttaMersonIntegrator integ(plant.system());
  integ.setAccuracy(1e-8);
  integ.setInternalStepLimit(1000000);
  integ.initialize(s);
  double drift = 0.0;
  for (int k = 1; k <= 40; ++k) {
    while (integ.getTime() < 0.05 * k) integ.stepTo(0.05 * k);
    drift = std::max(drift, std::abs(plant.energy(integ.getState()).total() - e0));
  }
  return drift / std::abs(e0);
}

// Kinetic energy adds A u^2 / 2 per joint, and with ideal coils and no
// friction the armature plant conserves energy like the rotor-body plant
// (PlantSimulation.LosslessEnergyIsConserved): a wrong sign or a missing
// lock row in the element's solve would show as drift.
TEST(RotorModel, ArmatureConservesEnergyWithIdealCoils) {
  constexpr double kRelativeDrift = 1e-5;  // as the rotor-body test
  double kinetic_gap = 0.0;
  EXPECT_LT(LosslessEnergyDrift(ArmatureRobot(), &kinetic_gap), kRelativeDrift);
  // The energy's armature term is there: without it the total would be off
  // by the rotors' share at the start.
  EXPECT_LT(kinetic_gap, 1e-9);  // rounding of one quadratic form
}

// Integrates 1 s from the powered state with CPodes (BDF) at accuracy 1e-9
// and returns the configuration q every 0.05 s.
std::vector<Eigen::VectorXd> ShortRun(const RobotDescription& robot) {
  const Plant plant(robot);
  SimTK::CPodesIntegrator integ(plant.system(), SimTK::CPodes::BDF);
  integ.setAccuracy(1e-9);
  integ.setInternalStepLimit(1000000);
  integ.initialize(PoweredState(plant));
  std::vector<Eigen::VectorXd> q{plant.configuration(integ.getState())};
  for (int k = 1; k <= 20; ++k) {
    while (integ.getTime() < 0.05 * k) integ.stepTo(0.05 * k);
    q.push_back(plant.configuration(integ.getState()));
  }
  return q;
}

double LargestDifference(const std::vector<Eigen::VectorXd>& a,
                         const std::vector<Eigen::VectorXd>& b) {
  double d = 0.0;
  for (size_t k = 0; k < a.size(); ++k) d = std::max(d, (a[k] - b[k]).cwiseAbs().maxCoeff());
  return d;
}

// The armature model neglects the rotor's own angular momentum J_m N qdot
// (N times smaller than the reflected N^2 J_m qdot) and the rotor's
// coupling with its carrier's rotation. Over 1 s of powered motion (the arm
// turns up to ~1 rad) it follows the rotor-body plant to 1.8e-4 rad
// (measured); leaving the rotors out altogether moves the plant by 1.7e-2
// rad. The bound 1e-3 rad (0.1 % of the motion) is ~5 times the measured
// difference, and the rotor-free plant, the negative control, fails it by
// a factor 17.
TEST(RotorModel, ArmatureFollowsRotorBodiesOnAShortRun) {
  constexpr double kTolerance = 1e-3;  // rad or m, see above
  const std::vector<Eigen::VectorXd> bodies = ShortRun(BodiesRobot());
  const std::vector<Eigen::VectorXd> armature = ShortRun(ArmatureRobot());
  double motion = 0.0;
  for (const Eigen::VectorXd& q : bodies) {
    motion = std::max(motion, (q - bodies[0]).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(motion, 0.5);  // not vacuous: the robot moved
  EXPECT_LT(LargestDifference(bodies, armature), kTolerance);
  RobotDescription bare = ArmatureRobot();
  for (Motor& m : bare.motors) m.rotor_inertia = 0.0;
  EXPECT_GT(LargestDifference(bodies, ShortRun(bare)), kTolerance);
}

// The gyrostat is the rotor-body plant written without the rotor bodies
// (their inertia lumped into the carriers, their spin as internal angular
// momentum): at a moving, powered state its accelerations, mass matrix and
// inverse dynamics are the rotor-body plant's. The two are different
// Simbody systems (10 against 17 mobilities, 3 against 10 constraint rows,
// dense against recursive solves), so they agree to rounding only.
// Measured: accelerations 1.3e-14 relative, mass matrix 1.8e-17, bias
// forces 1.7e-16. The bound 1e-10 leaves ~1e4 for other states; the
// armature model, the negative control, differs by 4.3e-3 (accelerations),
// 2.1e-5 (mass matrix) and 1.6e-5 (bias forces), which must exceed 1e4
// times the bound.
TEST(RotorModel, GyrostatHasTheRotorBodiesDynamics) {
  constexpr double kRounding = 1e-10;
  const Plant bodies(BodiesRobot());
  const Plant gyro(GyrostatRobot());
  const Plant arm(ArmatureRobot());
  const SimTK::State sb = PoweredState(bodies);
  const SimTK::State sg = PoweredState(gyro);
  const SimTK::State sa = PoweredState(arm);
  const Eigen::VectorXd nb = bodies.forwardDynamics(sb);
  const auto rel = [&](const Eigen::VectorXd& x) { return (x - nb).norm() / nb.norm(); };
  EXPECT_LT(rel(gyro.forwardDynamics(sg)), kRounding);
  EXPECT_GT(rel(arm.forwardDynamics(sa)), 1e4 * kRounding);  // armature neglects the coupling
  const Eigen::MatrixXd Mb = bodies.massMatrix(sb);
  EXPECT_LT((gyro.massMatrix(sg) - Mb).norm() / Mb.norm(), kRounding);
  EXPECT_GT((arm.massMatrix(sa) - Mb).norm() / Mb.norm(), 1e4 * kRounding);
  const Eigen::VectorXd hb = bodies.biasForces(sb);
  EXPECT_LT((gyro.biasForces(sg) - hb).norm() / hb.norm(), kRounding);
  EXPECT_GT((arm.biasForces(sa) - hb).norm() / hb.norm(), 1e4 * kRounding);
  const Eigen::VectorXd tb = bodies.actuatorForces(sb);
  EXPECT_LT((gyro.actuatorForces(sg) - tb).norm() / tb.norm(), kRounding);
  EXPECT_NEAR(gyro.energy(sg).kinetic, bodies.energy(sb).kinetic,
              kRounding * bodies.energy(sb).kinetic);
  // The ZMP counts the rate of the rotors' spin momenta (Plant::zmp): 1e-10
  // m is rounding of a position of ~0.1 m; the armature's ZMP, without the
  // spin momenta and with other accelerations, is the negative control.
  const Eigen::Vector2d zb = bodies.zmp(sb).zmp;
  EXPECT_LT((gyro.zmp(sg).zmp - zb).norm(), 1e-10);
  EXPECT_GT((arm.zmp(sa).zmp - zb).norm(), 1e-6);
}

// With the arm locked (Plant::lockArm) the gyrostat's rotors stop with
// their joints, as the geared rotor bodies do: the platform accelerates as
// in the rotor-body plant (measured: 3.5e-15 relative).
// With the armature and gyrostat models the plant gives its accelerations
// at Stage::Dynamics (Plant::dynamicsAccelerations, what a right-hand side
// then takes instead of Simbody's Stage::Acceleration): they are Simbody's
// to rounding (one dense solve of the 10 mobilities with 3 constraint rows
// against Simbody's own with the element's forces; measured 7.7e-15 and
// 1.4e-14 of the largest entry, 1e-12 allows for the reduced mass matrix's
// condition number of 5.5e3 times eps), a change of the
// state withdraws them until the next realization, and the rotor bodies
// have none.
TEST(RotorModel, DynamicsAccelerationsAreSimbodys) {
  for (const RobotDescription& robot : {ArmatureRobot(), GyrostatRobot()}) {
    const Plant plant(robot);
    ASSERT_TRUE(plant.hasDynamicsAccelerations());
    SimTK::State s = PoweredState(plant);
    plant.system().realize(s, SimTK::Stage::Velocity);
    EXPECT_EQ(plant.dynamicsAccelerations(s), nullptr);  // not realized to Dynamics yet
    plant.system().realize(s, SimTK::Stage::Dynamics);
    const SimTK::Vector* fast = plant.dynamicsAccelerations(s);
    ASSERT_NE(fast, nullptr);
    const SimTK::Vector udot_fast = *fast;
    plant.system().realize(s, SimTK::Stage::Acceleration);
    const SimTK::Vector& udot = s.getUDot();
    ASSERT_EQ(udot_fast.size(), udot.size());
    double scale = 0.0, diff = 0.0;
    for (int i = 0; i < udot.size(); ++i) {
      scale = std::max(scale, std::abs(udot[i]));
      diff = std::max(diff, std::abs(udot_fast[i] - udot[i]));
    }
    EXPECT_LE(diff, 1e-12 * scale);
    EXPECT_GT(scale, 1.0);  // not vacuous: the powered robot accelerates
    // A new current, speed or position: nothing until realized again.
    s.updZ()[0] += 0.1;
    EXPECT_EQ(plant.dynamicsAccelerations(s), nullptr);
    plant.system().realize(s, SimTK::Stage::Dynamics);
    ASSERT_NE(plant.dynamicsAccelerations(s), nullptr);
    s.updU()[0] += 0.1;
    EXPECT_EQ(plant.dynamicsAccelerations(s), nullptr);
  }
  const Plant bodies(BodiesRobot());
  EXPECT_FALSE(bodies.hasDynamicsAccelerations());
  SimTK::State s = PoweredState(bodies);
  bodies.system().realize(s, SimTK::Stage::Acceleration);
  EXPECT_EQ(bodies.dynamicsAccelerations(s), nullptr);
}

TEST(RotorModel, GyrostatLockedArmMatchesRotorBodies) {
  constexpr double kRounding = 1e-10;  // as above
  const Plant bodies(BodiesRobot());
  const Plant gyro(GyrostatRobot());
  auto locked = [](const Plant& p) {
    SimTK::State s = PoweredState(p);
    p.lockArm(s, true);
    Eigen::VectorXd nu = p.speeds(s);
    nu.tail(5).setZero();
    p.setSpeeds(s, nu);
    return p.forwardDynamics(s);
  };
  const Eigen::VectorXd nb = locked(bodies);
  const Eigen::VectorXd ng = locked(gyro);
  EXPECT_EQ(ng.tail(5).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LT((ng - nb).norm() / nb.norm(), kRounding);
  EXPECT_GT(nb.head<2>().cwiseAbs().maxCoeff(), 1e-2);  // not vacuous: the wheels accelerate
}

// Lossless, the gyrostat plant conserves its energy (Simbody's kinetic
// energy of the bodies with the locked rotors, plus the spin's
// N J_m qdot (a . w_P) + N^2 J_m qdot^2 / 2): a wrong sign in the
// gyroscopic moment or the coupling would show as drift (measured: 1.3e-9
// of the energy).
TEST(RotorModel, GyrostatConservesEnergyWithIdealCoils) {
  constexpr double kRelativeDrift = 1e-5;  // as the rotor-body test
  double kinetic_gap = 0.0;
  EXPECT_LT(LosslessEnergyDrift(GyrostatRobot(), &kinetic_gap), kRelativeDrift);
  EXPECT_LT(kinetic_gap, 1e-9);  // the spin terms in the energy and in M alike
}

// Over the 1 s powered run of ArmatureFollowsRotorBodiesOnAShortRun the
// gyrostat follows the rotor-body plant to the integrators' accuracy: both
// at CPodes' 1e-9 (each on its own states, so each with its own error), they
// differ by 1.8e-10 rad (measured). The bound 1e-8 rad leaves a factor 50;
// the armature model (1.8e-4 rad) fails it.
TEST(RotorModel, GyrostatFollowsRotorBodiesOnAShortRun) {
  constexpr double kTolerance = 1e-8;  // rad or m, see above
  const std::vector<Eigen::VectorXd> bodies = ShortRun(BodiesRobot());
  EXPECT_LT(LargestDifference(bodies, ShortRun(GyrostatRobot())), kTolerance);
  EXPECT_GT(LargestDifference(bodies, ShortRun(ArmatureRobot())), kTolerance);
}

}  // namespace
}  // namespace mobman
