#include "mobman/model/plant.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <random>

#include "support/test_support.h"

namespace mobman {
namespace {

using testing::CompareMatrices;
using testing::DefaultRobot;

Eigen::VectorXd RandomMobileConfiguration(std::mt19937& rng) {
  std::uniform_real_distribution<double> pos(-3.0, 3.0), ang(-3.1, 3.1);
  Eigen::VectorXd q(8);
  q << pos(rng), pos(rng), ang(rng), testing::RandomArmConfiguration(DefaultRobot(), rng);
  return q;
}

Eigen::VectorXd RandomVector(int n, double scale, std::mt19937& rng) {
  std::normal_distribution<double> nrm(0.0, scale);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = nrm(rng);
  return v;
}

TEST(Plant, NamesAndSizes) {
  Plant plant(DefaultRobot());
  EXPECT_EQ(plant.numCoordinates(), 8);
  EXPECT_EQ(plant.numSpeeds(), 7);
  EXPECT_EQ(plant.numMotors(), 7);
  EXPECT_EQ(plant.speedNames()[0], "v");
  EXPECT_EQ(plant.coordinateNames()[2], "theta");
  EXPECT_EQ(plant.motorNames().back(), "wheel_left_joint");
  Plant fixed(DefaultRobot(), [] {
    PlantOptions o;
    o.fixed_base = true;
    return o;
  }());
  EXPECT_EQ(fixed.numCoordinates(), 5);
  EXPECT_EQ(fixed.numMotors(), 5);
}

TEST(Plant, StateRoundTrip) {
  Plant plant(DefaultRobot());
  std::mt19937 rng(1);
  const Eigen::VectorXd q = RandomMobileConfiguration(rng);
  const Eigen::VectorXd nu = RandomVector(7, 1.0, rng);
  SimTK::State s = plant.defaultState();
  plant.setConfiguration(s, q);
  plant.setSpeeds(s, nu);
  // Pure copies and one cos/sin rotation of nu: rounding only.
  EXPECT_TRUE(CompareMatrices(plant.configuration(s), q, 0.0));
  EXPECT_TRUE(CompareMatrices(plant.speeds(s), nu, 1e-14));
  // u = S nu satisfies the rolling and gear constraints exactly.
  EXPECT_LT(plant.constraintError(s), 1e-13);
  EXPECT_LT(std::abs(plant.lateralAxleSpeed(s)), 1e-14);
}

TEST(Plant, MassMatrixSymmetricPositiveDefinite) {
  Plant plant(DefaultRobot());
  std::mt19937 rng(2);
  for (int trial = 0; trial < 50; ++trial) {
    SimTK::State s = plant.defaultState();
    plant.setConfiguration(s, RandomMobileConfiguration(rng));
    const Eigen::MatrixXd M = plant.massMatrix(s);
    EXPECT_TRUE(CompareMatrices(M, M.transpose(), 0.0));
    Eigen::LLT<Eigen::MatrixXd> llt(M);
    EXPECT_EQ(llt.info(), Eigen::Success) << "trial " << trial;
    // The platform's mass block includes the whole robot: at least the
    // 100 kg platform plus the 19 kg arm (Tables 1-2).
    EXPECT_GT(M(0, 0), 119.0);
  }
}

TEST(Plant, ForwardThenInverseDynamicsReturnsAppliedForces) {
  // Forward dynamics through Simbody's constrained realization; inverse
  // dynamics through the reduced residual S^T (M udot + c - f_gravity).
  // The difference is rounding in the constrained solve of a system whose
  // reduced mass matrix has condition number ~1e4: 1e-8 N (m).
  constexpr double kTolerance = 1e-8;
  Plant plant(DefaultRobot());
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    SimTK::State s = plant.defaultState();
    plant.setConfiguration(s, RandomMobileConfiguration(rng));
    plant.setSpeeds(s, RandomVector(7, 0.8, rng));
    plant.setCurrents(s, RandomVector(7, 2.0, rng));
    const Eigen::VectorXd tau_ext = RandomVector(7, 10.0, rng);
    plant.setExternalForces(s, tau_ext);
    const Eigen::VectorXd nudot = plant.forwardDynamics(s);
    const Eigen::VectorXd tau = plant.inverseDynamics(s, nudot);
    EXPECT_TRUE(CompareMatrices(tau, tau_ext + plant.actuatorForces(s), kTolerance))
        << "trial " << trial;
  }
}

TEST(Plant, MassMatrixMatchesInverseDynamicsColumns) {
  Plant plant(DefaultRobot());
  std::mt19937 rng(4);
  SimTK::State s = plant.defaultState();
  plant.setConfiguration(s, RandomMobileConfiguration(rng));
  plant.setSpeeds(s, RandomVector(7, 0.5, rng));
  const Eigen::MatrixXd M = plant.massMatrix(s);
  const Eigen::VectorXd h = plant.biasForces(s);
  const Eigen::VectorXd a = RandomVector(7, 1.0, rng);
  // Linear in nudot: rounding on O(100) N terms, 1e-10.
  EXPECT_TRUE(CompareMatrices(plant.inverseDynamics(s, a), M * a + h, 1e-10));
}

TEST(Plant, ArmBlocksAndReducedPlatformDynamics) {
  Plant plant(DefaultRobot());
  std::mt19937 rng(5);
  SimTK::State s = plant.defaultState();
  plant.setConfiguration(s, RandomMobileConfiguration(rng));
  plant.setSpeeds(s, RandomVector(7, 0.5, rng));
  const Eigen::MatrixXd M = plant.massMatrix(s);
  EXPECT_TRUE(CompareMatrices(plant.armMassMatrix(s), M.block(2, 2, 5, 5), 0.0));
  const Eigen::MatrixXd Ra = plant.armPlatformCoupling(s);
  ASSERT_EQ(Ra.rows(), 5);
  ASSERT_EQ(Ra.cols(), 2);
  const ReducedPlatformDynamics rp = plant.reducedPlatformDynamics(s);
  EXPECT_TRUE(CompareMatrices(rp.Rv_bar, Ra.transpose(), 0.0));
  EXPECT_TRUE(CompareMatrices(rp.Mv_bar, M.block(0, 0, 2, 2), 0.0));
  // On level ground gravity does no work along v and omega.
  EXPECT_LT(rp.gravity.norm(), 1e-9);
  // E maps wheel torques to tau_v_bar as the external-force mapping does.
  const Eigen::Vector2d tw(3.0, -1.0);
  const double r = DefaultRobot().platform.wheel_radius, b = DefaultRobot().platform.track;
  EXPECT_NEAR((rp.E * tw)[0], (tw[0] + tw[1]) / r, 1e-12);
  EXPECT_NEAR((rp.E * tw)[1], 0.5 * b * (tw[0] - tw[1]) / r, 1e-12);
}

TEST(Plant, ZmpOfRobotAtRestIsCentreOfMassProjection) {
  Plant plant(DefaultRobot());
  SimTK::State s = plant.defaultState();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(8);
  q << 1.0, -2.0, 0.3, 0.0, 0.0, 0.5, 0.0, 0.0;
  plant.setConfiguration(s, q);
  const ZmpReport z = plant.zmp(s, Eigen::VectorXd::Zero(7));
  plant.system().realize(s, SimTK::Stage::Position);
  const SimTK::Vec3 com = plant.matter().calcSystemMassCenterLocationInGround(s);
  // Static ZMP = projection of the centre of mass; the arithmetic is the
  // same to rounding on metre-sized moments: 1e-12 m.
  EXPECT_NEAR(z.zmp.x(), com[0], 1e-12);
  EXPECT_NEAR(z.zmp.y(), com[1], 1e-12);
  EXPECT_GT(z.stability_margin, 0.0);
  EXPECT_NEAR(z.normal_force, plant.matter().calcSystemMass(s) * 9.80665, 1e-9);
}

TEST(Plant, ZmpLeavesSupportUnderHardBraking) {
  // Braking at 3 g pushes the ZMP forward out of the support polygon.
  Plant plant(DefaultRobot());
  SimTK::State s = plant.defaultState();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(8);
  plant.setConfiguration(s, q);
  Eigen::VectorXd nudot = Eigen::VectorXd::Zero(7);
  nudot[0] = -3.0 * 9.81;
  const ZmpReport z = plant.zmp(s, nudot);
  EXPECT_LT(z.stability_margin, 0.0);
  EXPECT_GT(z.zmp.x(), 0.27);  // beyond the front casters
}

}  // namespace
}  // namespace mobman

namespace mobman {
namespace {

TEST(Plant, ToleranceScalesFollowTheSpeedMap) {
  // A wheel turns 1/r times, its rotor N/r times, an arm rotor N times
  // faster than the independent speed it follows (v; the yaw rate's factors
  // b/(2r) and N b/(2r) are smaller here); everything else keeps 1. The
  // rotor bodies (RotorModel::kBodies) have the rotors' angles and speeds.
  const RobotDescription& robot = testing::BodiesRobot();
  Plant plant(robot);
  SimTK::State s = plant.defaultState();
  const std::vector<double> scale = plant.toleranceScales(s);
  ASSERT_EQ(int(scale.size()), s.getNY());
  const double r = robot.platform.wheel_radius;
  std::vector<double> expected;
  for (const auto& m : robot.motors) {
    const bool wheel =
        m.joint == robot.platform.right_wheel_joint || m.joint == robot.platform.left_wheel_joint;
    if (wheel) expected.push_back(1.0 / r);
    if (m.rotor_inertia > 0.0) expected.push_back(wheel ? m.gear_ratio / r : m.gear_ratio);
  }
  std::sort(expected.begin(), expected.end());
  const int nq = s.getNQ(), nu = s.getNU();
  for (int part = 0; part < 2; ++part) {  // the angles, then the speeds
    std::vector<double> got;
    for (int i = 0; i < nu; ++i) {
      const double f = scale[part * nq + i];
      if (f != 1.0) got.push_back(f);
    }
    std::sort(got.begin(), got.end());
    ASSERT_EQ(got.size(), expected.size()) << (part ? "speeds" : "angles");
    for (size_t k = 0; k < got.size(); ++k) {
      EXPECT_NEAR(got[k], expected[k], 1e-12 * expected[k]) << (part ? "speeds " : "angles ") << k;
    }
  }
  for (int i = nq + nu; i < s.getNY(); ++i) EXPECT_EQ(scale[i], 1.0) << "current " << i - nq - nu;
}

}  // namespace
}  // namespace mobman

namespace mobman {
namespace {

// A voltage law commanding 30 V on the first motor (above its 24 V limit)
// and nothing on the others.
class ThirtyVolts : public VoltageLaw {
 public:
  void Compute(const Plant&, const SimTK::State&, Eigen::VectorXd* u) const override {
    u->setZero();
    (*u)[0] = 30.0;
  }
};

int FunctionIndex(const std::vector<SwitchingFunction>& f, const std::string& name) {
  for (size_t i = 0; i < f.size(); ++i)
    if (f[i].name == name) return static_cast<int>(i);
  ADD_FAILURE() << "no switching function '" << name << "'";
  return 0;
}

// The switching functions name every place the plant's right-hand side
// changes its form, and each is the signed distance to it: the shoulder
// 0.01 rad past its upper stop leaving it at 2 rad/s (its damping, 1 s/rad,
// would pull: 1 - 2 < 0, which counts inside the stop only), a 30 V
// command above the waist motor's limit by 30 V less the limit. Without a law, stops or friction,
// the functions of what is off are not there.
TEST(Plant, SwitchingFunctionsMeasureTheDistanceToEachSwitch) {
  Plant plant(DefaultRobot());
  const std::vector<SwitchingFunction> held = plant.switchingFunctions();
  auto count = [](const std::vector<SwitchingFunction>& f, const std::string& kind) {
    return std::count_if(f.begin(), f.end(), [&](const auto& x) { return x.kind == kind; });
  };
  EXPECT_EQ(count(held, "voltage_saturation"), 0);  // held voltages switch between steps only
  EXPECT_EQ(count(held, "joint_stop"), 2 * plant.numArmJoints());  // every arm joint has limits
  EXPECT_EQ(count(held, "stop_damping"), 2 * plant.numArmJoints());
  EXPECT_EQ(count(held, "friction_zero_speed"), plant.numMotors());  // arm and wheel joints
  ThirtyVolts law;
  plant.setVoltageLaw(&law);
  const std::vector<SwitchingFunction> f = plant.switchingFunctions();
  ASSERT_EQ(count(f, "voltage_saturation"), 2 * plant.numMotors());
  SimTK::State s = plant.defaultState();
  const RobotDescription& robot = plant.robot();
  const double upper = robot.joints[size_t(robot.jointIndex("shoulder"))].upper;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(plant.numCoordinates());
  q[4] = upper + 0.01;
  plant.setConfiguration(s, q);
  Eigen::VectorXd nu = Eigen::VectorXd::Zero(plant.numSpeeds());
  nu[3] = -2.0;
  plant.setSpeeds(s, nu);
  std::vector<double> g(f.size());
  plant.evaluateSwitchingFunctions(s, g.data());
  const int stop = FunctionIndex(f, "shoulder upper stop");
  const int damping = FunctionIndex(f, "shoulder upper stop damping");
  EXPECT_NEAR(g[size_t(stop)], 0.01, 1e-12);
  EXPECT_NEAR(g[size_t(damping)], 1.0 - 2.0 * robot.joint_stop_damping, 1e-12);
  EXPECT_TRUE(plant.switchingFunctionApplies(s, damping));
  EXPECT_FALSE(plant.switchingFunctionApplies(s, FunctionIndex(f, "shoulder lower stop damping")));
  EXPECT_NEAR(g[size_t(FunctionIndex(f, "shoulder zero speed"))], -2.0, 1e-12);
  const std::string first = plant.motorNames()[0];
  const double limit = plant.motors()[0].voltage_limit;
  EXPECT_NEAR(g[size_t(FunctionIndex(f, first + " upper saturation"))], 30.0 - limit, 1e-12);
  EXPECT_NEAR(g[size_t(FunctionIndex(f, first + " lower saturation"))], 30.0 + limit, 1e-12);
  EXPECT_TRUE(f[size_t(stop)].kink);
  EXPECT_FALSE(f[size_t(FunctionIndex(f, "shoulder zero speed"))].kink);  // tanh: smooth
  q[4] = upper - 0.01;
  plant.setConfiguration(s, q);
  EXPECT_FALSE(plant.switchingFunctionApplies(s, damping));  // outside the stop
  PlantOptions off;
  off.enable_joint_stops = false;
  off.enable_friction = false;
  Plant bare(DefaultRobot(), off);
  EXPECT_TRUE(bare.switchingFunctions().empty());
}

}  // namespace
}  // namespace mobman
