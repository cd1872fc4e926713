// Physical properties of the plant checked by simulation with Simbody's own
// integrators (the CVODE driver is tested in tests/integrators/).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "mobman/model/plant.h"
#include "support/test_support.h"

namespace mobman {
namespace {

using testing::DefaultRobot;

// Integrates with RK-Merson (or CPodes) and calls `sample` every dt.
void Simulate(const Plant& plant, SimTK::State& s, double t_end, double dt, double accuracy,
              const std::function<void(const SimTK::State&)>& sample, bool cpodes = false) {
  std::unique_ptr<SimTK::Integrator> integ;
  if (cpodes) {
    auto* c = new SimTK::CPodesIntegrator(plant.system(), SimTK::CPodes::BDF);
    integ.reset(c);
  } else {
    integ.reset(new SimTK::RungeKuttaMersonIntegrator(plant.system()));
  }
  integ->setAccuracy(accuracy);
  integ->setInternalStepLimit(1000000);
  integ->initialize(s);
  sample(integ->getState());
  const int n = static_cast<int>(std::lround(t_end / dt));
  for (int k = 1; k <= n; ++k) {
    // The first call only starts the continuous interval; step until there.
    while (integ->getTime() < k * dt) integ->stepTo(k * dt);
    sample(integ->getState());
  }
  s = integ->getState();
}

PlantOptions Lossless(bool fixed_base) {
  PlantOptions o;
  o.fixed_base = fixed_base;
  o.enable_friction = false;
  o.enable_joint_stops = false;
  o.enable_armature_resistance = false;
  return o;
}

TEST(PlantSimulation, LosslessEnergyIsConserved) {
  // r = 0, no friction, zero voltage, K_T = K_e (the default motors): the
  // shorted ideal coils exchange energy with the mechanics and nothing is
  // lost. The balance holds for any L; the inductances are scaled by 100 so
  // that the electro-mechanical oscillation (~600 rad/s with the real L)
  // drops to ~60 rad/s and an explicit integrator covers the 4 s (about 40
  // periods of that oscillation) quickly. RK-Merson at accuracy 1e-8 keeps
  // the relative drift below 1e-5.
  constexpr double kRelativeDrift = 1e-5;
  RobotDescription robot = DefaultRobot();
  for (Motor& m : robot.motors) {
    ASSERT_EQ(m.torque_constant, m.back_emf_constant) << m.joint;
    m.inductance *= 100.0;
  }
  Plant plant(robot, Lossless(false));
  SimTK::State s = plant.defaultState();
  Eigen::VectorXd q(8);
  q << 0.0, 0.0, 0.2, 0.3, 0.6, 0.9, -0.4, 0.2;
  plant.setConfiguration(s, q);
  Eigen::VectorXd nu(7);
  nu << 0.3, 0.2, 0.5, -0.3, 0.4, 0.2, 1.0;
  plant.setSpeeds(s, nu);
  const double e0 = plant.energy(s).total();
  double max_drift = 0.0;
  double max_magnetic = 0.0;
  Simulate(plant, s, 4.0, 0.05, 1e-8, [&](const SimTK::State& st) {
    const EnergyReport e = plant.energy(st);
    max_drift = std::max(max_drift, std::abs(e.total() - e0));
    max_magnetic = std::max(max_magnetic, e.magnetic);
  });
  const double ke0 = 0.5 * nu.dot(plant.massMatrix(plant.defaultState()) * nu);
  EXPECT_LT(max_drift, kRelativeDrift * std::abs(e0) + kRelativeDrift * ke0) << "e0 " << e0;
  // The exchange with the coils really happened.
  EXPECT_GT(max_magnetic, 1e-4);
}

TEST(PlantSimulation, EnergyNeverIncreasesWithLosses) {
  // With friction and resistance restored and zero voltage every power
  // term is dissipative. Between samples the integrator's local error may
  // add at most ~accuracy * |E| (1e-7 * 1e3 J): allow 1e-4 J.
  constexpr double kIncreaseAllowance = 1e-4;
  Plant plant(DefaultRobot());
  SimTK::State s = plant.defaultState();
  Eigen::VectorXd q(8);
  q << 0.0, 0.0, 0.0, 0.5, 0.8, 1.2, 0.5, 0.0;
  plant.setConfiguration(s, q);
  Eigen::VectorXd nu(7);
  nu << 0.4, -0.3, 1.0, 0.5, -0.5, 0.8, 2.0;
  plant.setSpeeds(s, nu);
  double last = plant.energy(s).total();
  const double first = last;
  int increases = 0;
  Simulate(
      plant, s, 3.0, 0.01, 1e-7,
      [&](const SimTK::State& st) {
        const double e = plant.energy(st).total();
        if (e > last + kIncreaseAllowance) ++increases;
        last = e;
      },
      /*cpodes=*/true);
  EXPECT_EQ(increases, 0);
  EXPECT_LT(last, first - 1.0);  // the arm fell and the platform stopped: energy left
}

TEST(PlantSimulation, LockedRotorCurrentStep) {
  // A locked rotor has no back-EMF: I(t) = V/r (1 - exp(-r t / L)). At
  // accuracy 1e-9 (relative, per state) the error is far below 1e-6 of V/r.
  constexpr double kRelative = 1e-6;
  PlantOptions o;
  o.fixed_base = true;
  Plant plant(DefaultRobot(), o);
  SimTK::State s = plant.defaultState();
  Eigen::VectorXd q(5);
  q << 0.0, 0.4, 0.8, 0.3, 0.0;
  plant.setConfiguration(s, q);
  plant.lockArm(s, true);
  Eigen::VectorXd volts(5);
  volts << 3.0, -2.0, 1.5, 5.0, -4.0;
  plant.setHeldVoltages(s, volts);
  double worst = 0.0;
  Simulate(plant, s, 2e-3, 1e-4, 1e-9, [&](const SimTK::State& st) {
    const Eigen::VectorXd I = plant.currents(st);
    for (int k = 0; k < 5; ++k) {
      const Motor& m = plant.motors()[k];
      const double i_ss = volts[k] / m.resistance;
      const double expect = i_ss * (1.0 - std::exp(-m.resistance * st.getTime() / m.inductance));
      worst = std::max(worst, std::abs(I[k] - expect) / std::abs(i_ss));
    }
  });
  EXPECT_LT(worst, kRelative);
}

TEST(PlantSimulation, VoltageSaturatesAtLimit) {
  PlantOptions o;
  o.fixed_base = true;
  Plant plant(DefaultRobot(), o);
  SimTK::State s = plant.defaultState();
  Eigen::VectorXd volts = Eigen::VectorXd::Constant(5, 100.0);
  volts[2] = -100.0;
  plant.setHeldVoltages(s, volts);
  const Eigen::VectorXd applied = plant.appliedVoltages(s);
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(std::abs(applied[k]), plant.motors()[k].voltage_limit);
  }
  EXPECT_LT(applied[2], 0.0);
}

struct DriveResult {
  double max_lateral = 0.0;
  double v = 0.0;
  double omega = 0.0;
  double i_right = 0.0;
  double i_left = 0.0;
};

DriveResult Drive(double u_right, double u_left, double accuracy, bool cpodes) {
  PlantOptions o;
  o.enable_friction = false;
  Plant plant(DefaultRobot(), o);
  SimTK::State s = plant.defaultState();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(8);
  q << 0.0, 0.0, 0.0, 0.0, 0.2, 1.2, 0.5, 0.0;
  plant.setConfiguration(s, q);
  plant.lockArm(s, true);
  Eigen::VectorXd volts = Eigen::VectorXd::Zero(7);
  volts[5] = u_right;
  volts[6] = u_left;
  plant.setHeldVoltages(s, volts);
  DriveResult r;
  // Mechanical time constant ~45 ms: steady to rounding after 1.5 s.
  Simulate(
      plant, s, 1.5, 0.05, accuracy,
      [&](const SimTK::State& st) {
        r.max_lateral = std::max(r.max_lateral, std::abs(plant.lateralAxleSpeed(st)));
      },
      cpodes);
  const Eigen::VectorXd nu = plant.speeds(s);
  r.v = nu[0];
  r.omega = nu[1];
  const Eigen::VectorXd I = plant.currents(s);
  r.i_right = I[5];
  r.i_left = I[6];
  return r;
}

TEST(PlantSimulation, RollingWithoutSlippingAndEq5SteadyState) {
  const RobotDescription& robot = DefaultRobot();
  const Motor& m = robot.motorFor(robot.platform.right_wheel_joint);
  const double rv = robot.platform.wheel_radius, b = robot.platform.track;
  // Eq. (5) with 2 pi N_v K_v^m = 1 / (N K_e): the no-load wheel speed.
  auto eq5_v = [&](double ur, double ul) {
    return rv * (ur + ul) / (2.0 * m.gear_ratio * m.back_emf_constant);
  };
  auto eq5_w = [&](double ur, double ul) {
    return rv * (ur - ul) / (b * m.gear_ratio * m.back_emf_constant);
  };
  for (bool cpodes : {false, true}) {
    SCOPED_TRACE(cpodes ? "CPodes" : "RK-Merson");
    // Straight: no load torque at steady state, so eq. (5) holds to the
    // integrator's accuracy (1e-7 relative).
    const DriveResult straight = Drive(6.0, 6.0, 1e-7, cpodes);
    EXPECT_NEAR(straight.v, eq5_v(6.0, 6.0), 1e-5 * eq5_v(6.0, 6.0));
    EXPECT_NEAR(straight.omega, 0.0, 1e-6);
    // The integrators project onto the constraint manifold at their
    // constraint tolerance (= accuracy, relative to speeds of O(1)).
    EXPECT_LT(straight.max_lateral, 10 * 1e-7);
    if (!cpodes) continue;  // RK-Merson is slow on the stiff electrics
    // Turning: the yaw moment of the lateral rolling force about the centre
    // of mass (ahead of the axle) needs a differential wheel torque, hence
    // currents and an r I drop of about 1.6% of the 2 V voltage difference.
    // Eq. (5) holds exactly for the back-EMF voltages u - r I (eq. 4 in
    // steady state) and to 3% for the terminal voltages.
    const DriveResult turn = Drive(6.0, 4.0, 1e-7, cpodes);
    const double r = m.resistance;
    EXPECT_NEAR(turn.v, eq5_v(6.0 - r * turn.i_right, 4.0 - r * turn.i_left), 1e-5 * turn.v);
    EXPECT_NEAR(turn.omega, eq5_w(6.0 - r * turn.i_right, 4.0 - r * turn.i_left),
                1e-5 * turn.omega);
    EXPECT_NEAR(turn.v, eq5_v(6.0, 4.0), 3e-2 * eq5_v(6.0, 4.0));
    EXPECT_NEAR(turn.omega, eq5_w(6.0, 4.0), 3e-2 * eq5_w(6.0, 4.0));
    EXPECT_GT(std::abs(turn.i_right - turn.i_left), 1e-3);
    EXPECT_LT(turn.max_lateral, 10 * 1e-7);
  }
}

}  // namespace
}  // namespace mobman
