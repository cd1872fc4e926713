#include "mobman/model/parametric_model.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <random>

#include "mobman/model/nominal_model.h"
#include "mobman/model/plant.h"
#include "support/test_support.h"

namespace mobman {
namespace {

using testing::CompareMatrices;
using testing::DefaultRobot;

// Both models compute the same rigid-body quantities by different
// algorithms (Simbody's articulated-body recursions and constraint
// projection vs. recursive Newton-Euler); entries are O(1) N m or kg m^2, so
// agreement is limited by rounding in O(100) flops: 1e-10 absolute.
constexpr double kModelAgreement = 1e-10;
constexpr int kConfigurations = 20;

struct Fixture {
  Fixture(double payload)
      : robot(DefaultRobot()),
        arm(BuildArmStructure(robot)),
        pi(StandardParameters(robot, arm, payload)),
        plant(robot, [&] {
          PlantOptions o;
          o.fixed_base = true;
          o.enable_friction = false;
          o.enable_joint_stops = false;
          o.payload_mass = payload;
          return o;
        }()) {}
  RobotDescription robot;
  ArmStructure arm;
  Eigen::VectorXd pi;
  Plant plant;
};

TEST(ParametricModel, StructureFollowsUrdfOrder) {
  const ArmStructure arm = BuildArmStructure(DefaultRobot());
  ASSERT_EQ(arm.n(), 5);
  EXPECT_EQ(arm.joint_names,
            (std::vector<std::string>{"waist", "shoulder", "elbow", "wrist_pitch", "wrist_roll"}));
  EXPECT_EQ(arm.numParameters(), 65);
  EXPECT_EQ(arm.parameterNames()[10], "m_upper_arm");
  EXPECT_EQ(arm.parameterNames()[50], "J_waist");
}

TEST(ParametricModel, AgreesWithSimbodyOnMassBiasAndGravity) {
  for (double payload : {0.0, 1.2}) {
    Fixture f(payload);
    std::mt19937 rng(7);
    std::normal_distribution<double> speed(0.0, 1.0);
    for (int trial = 0; trial < kConfigurations; ++trial) {
      const Eigen::VectorXd q = testing::RandomArmConfiguration(f.robot, rng);
      Eigen::VectorXd qd(5);
      for (int i = 0; i < 5; ++i) qd[i] = speed(rng);
      SimTK::State s = f.plant.defaultState();
      f.plant.setConfiguration(s, q);
      f.plant.setSpeeds(s, qd);
      EXPECT_TRUE(CompareMatrices(MassMatrix<double>(f.arm, f.pi, q), f.plant.massMatrix(s),
                                  kModelAgreement))
          << "payload " << payload << ", trial " << trial;
      EXPECT_TRUE(CompareMatrices(BiasForces<double>(f.arm, f.pi, q, qd), f.plant.biasForces(s),
                                  kModelAgreement))
          << "payload " << payload << ", trial " << trial;
      EXPECT_TRUE(CompareMatrices(GravityForces<double>(f.arm, f.pi, q), f.plant.gravityForces(s),
                                  kModelAgreement));
    }
  }
}

TEST(ParametricModel, InverseDynamicsAgreesWithSimbodyForwardDynamics) {
  // Simbody integrates the plant with friction and currents; the parametric
  // model must return exactly the generalized forces that produced the
  // accelerations.
  const RobotDescription& robot = DefaultRobot();
  const ArmStructure arm = BuildArmStructure(robot);
  const Eigen::VectorXd pi = StandardParameters(robot, arm);
  PlantOptions o;
  o.fixed_base = true;
  o.enable_joint_stops = false;
  Plant plant(robot, o);
  std::mt19937 rng(11);
  std::normal_distribution<double> nrm(0.0, 1.0);
  for (int trial = 0; trial < kConfigurations; ++trial) {
    const Eigen::VectorXd q = testing::RandomArmConfiguration(robot, rng);
    Eigen::VectorXd qd(5), current(5), tau_ext(5);
    for (int i = 0; i < 5; ++i) {
      qd[i] = nrm(rng);
      current[i] = 2.0 * nrm(rng);
      tau_ext[i] = 5.0 * nrm(rng);
    }
    SimTK::State s = plant.defaultState();
    plant.setConfiguration(s, q);
    plant.setSpeeds(s, qd);
    plant.setCurrents(s, current);
    plant.setExternalForces(s, tau_ext);
    const Eigen::VectorXd qdd = plant.forwardDynamics(s);
    // Friction is in the model; the rest of the applied force is N K_T I + tau_ext.
    Eigen::VectorXd applied = tau_ext;
    for (int i = 0; i < 5; ++i) {
      const Motor& m = plant.motors()[i];
      applied[i] += m.gear_ratio * m.torque_constant * current[i];
    }
    // Accelerations come from a linear solve with M (condition ~1e3); 1e-9 N m.
    EXPECT_TRUE(CompareMatrices(InverseDynamics<double>(arm, pi, q, qd, qdd), applied, 1e-9))
        << "trial " << trial;
  }
}

TEST(ParametricModel, RegressorTimesParametersIsInverseDynamics) {
  const RobotDescription& robot = DefaultRobot();
  const ArmStructure arm = BuildArmStructure(robot);
  std::mt19937 rng(3);
  std::normal_distribution<double> nrm(0.0, 1.0);
  for (int trial = 0; trial < kConfigurations; ++trial) {
    Eigen::VectorXd pi = StandardParameters(robot, arm);
    // Perturbed parameters: linearity must hold for any pi, not only the true one.
    for (int k = 0; k < pi.size(); ++k) pi[k] *= 1.0 + 0.3 * nrm(rng);
    const Eigen::VectorXd q = testing::RandomArmConfiguration(robot, rng);
    Eigen::VectorXd qd(5), qdd(5);
    for (int i = 0; i < 5; ++i) {
      qd[i] = nrm(rng);
      qdd[i] = 3.0 * nrm(rng);
    }
    const Eigen::MatrixXd Y = Regressor<double>(arm, q, qd, qdd);
    // Same sums in another order: rounding of O(10) N m terms, 1e-11.
    EXPECT_TRUE(CompareMatrices(Y * pi, InverseDynamics<double>(arm, pi, q, qd, qdd), 1e-11))
        << "trial " << trial;
  }
}

TEST(ParametricModel, MassMatrixSymmetricPositiveDefinite) {
  const RobotDescription& robot = DefaultRobot();
  const ArmStructure arm = BuildArmStructure(robot);
  const Eigen::VectorXd pi = StandardParameters(robot, arm);
  std::mt19937 rng(5);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::MatrixXd M =
        MassMatrix<double>(arm, pi, testing::RandomArmConfiguration(robot, rng));
    EXPECT_TRUE(CompareMatrices(M, M.transpose(), 0.0));
    Eigen::LLT<Eigen::MatrixXd> llt(M);
    EXPECT_EQ(llt.info(), Eigen::Success) << "trial " << trial;
  }
}

// The controllers' feedforward in four passes is the sum of its four terms
// taken apart (M_a0 by n passes, then C_a10 v, G, F), and C_a10(q, qdot)
// qdot is the velocity term of the bias forces. Entries are O(1-10) N m
// from O(100) flops: 1e-10 absolute, as kModelAgreement.
TEST(NominalArmModel, FeedforwardIsTheSumOfItsTerms) {
  const NominalArmModel model = MakeNominalArmModel(DefaultRobot(), 0.5);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> speed(-1.5, 1.5);
  double largest = 0.0;
  for (int trial = 0; trial < kConfigurations; ++trial) {
    const Eigen::VectorXd q = testing::RandomArmConfiguration(DefaultRobot(), rng);
    Eigen::VectorXd qd(model.n()), v(model.n()), a(model.n());
    for (int i = 0; i < model.n(); ++i) {
      qd[i] = speed(rng);
      v[i] = speed(rng);
      a[i] = 3.0 * speed(rng);
    }
    const Eigen::VectorXd apart = model.massMatrix(q) * a + model.coriolisTimes(q, qd, v) +
                                  model.gravity(q) + model.friction(qd);
    const Eigen::VectorXd together = model.feedforward(q, qd, v, a);
    EXPECT_TRUE(CompareMatrices(together, apart, kModelAgreement)) << "trial " << trial;
    largest = std::max(largest, apart.lpNorm<Eigen::Infinity>());
    const Eigen::VectorXd h = BiasForces<double>(model.arm, model.parameters, q, qd) -
                              GravityForces<double>(model.arm, model.parameters, q);
    EXPECT_TRUE(CompareMatrices(model.coriolisTimes(q, qd, qd), h, kModelAgreement));
  }
  EXPECT_GT(largest, 1.0);  // not vacuous: torques of newton metres
}

}  // namespace
}  // namespace mobman
