// `mobman identify` end to end on synthetic logs, and the identified model
// file read back as the controllers' nominal model.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "mobman/model/nominal_model.h"
#include "mobman/model/robot_description.h"
#include "support/synthetic_log.h"
#include "support/test_support.h"

namespace mobman {
namespace {

using ::testing::HasSubstr;

struct TrueArm {
  TrueArm() : arm(BuildArmStructure(testing::DefaultRobot())), lower(arm.n()), upper(arm.n()) {
    for (int i = 0; i < arm.n(); ++i) {
      lower[i] = testing::DefaultRobot().joint(arm.joint_names[i]).lower;
      upper[i] = testing::DefaultRobot().joint(arm.joint_names[i]).upper;
    }
    // The "true" robot: the nominal one carrying 0.8 kg.
    pi = StandardParameters(testing::DefaultRobot(), arm, 0.8);
  }
  ArmStructure arm;
  Eigen::VectorXd lower, upper, pi;
};

TEST(IdentifyCommand, IdentifiedModelReproducesTheTrueDynamics) {
  const TrueArm s;
  testing::TempDir dir;
  const Eigen::VectorXd sigma = Eigen::VectorXd::Constant(5, 0.02);
  testing::WriteTorqueLogCsv(
      testing::SyntheticArmLog(s.arm, s.lower, s.upper, s.pi, 10.0, 100.0, sigma, 1),
      dir.file("train.csv"));
  testing::WriteTorqueLogCsv(
      testing::SyntheticArmLog(s.arm, s.lower, s.upper, s.pi, 5.0, 100.0, sigma, 2),
      dir.file("valid.csv"));
  const std::string out = dir.file("model.yaml");
  const testing::CommandResult r =
      testing::RunMobman("identify --log " + dir.file("train.csv") + " --validate " +
                         dir.file("valid.csv") + " --out " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("validation torque RMS per joint"));
  const NominalArmModel m = LoadNominalArmModel(out, testing::DefaultRobot());
  // The identified standard parameters are dynamically equivalent to the
  // truth: inverse dynamics agree at random states to the estimate's
  // accuracy (noise 0.02 N m over 1000 samples: ~1e-3 N m).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 5; ++k) {
    Eigen::VectorXd q(5), qd(5), qdd(5);
    for (int i = 0; i < 5; ++i) {
      q[i] = s.lower[i] + (s.upper[i] - s.lower[i]) * (0.3 + 0.4 * u(rng));
      qd[i] = u(rng) - 0.5;
      qdd[i] = 2 * u(rng) - 1;
    }
    const Eigen::VectorXd tau_true = InverseDynamics<double>(s.arm, s.pi, q, qd, qdd);
    const Eigen::VectorXd tau_id = InverseDynamics<double>(m.arm, m.parameters, q, qd, qdd);
    EXPECT_TRUE(testing::CompareMatrices(tau_id, tau_true, 0.02)) << "state " << k;
  }
  // The same file again: refused without --force.
  const testing::CommandResult again =
      testing::RunMobman("identify --log " + dir.file("train.csv") + " --out " + out);
  EXPECT_EQ(again.status, 2);
  EXPECT_THAT(again.out, HasSubstr("exists; pass --force"));
}

TEST(IdentifyCommand, BadLogsAreOneLine) {
  const TrueArm s;
  testing::TempDir dir;
  testing::WriteText(dir.file("bad.csv"), "t,q_waist\n0,0\n");
  const testing::CommandResult r =
      testing::RunMobman("identify --log " + dir.file("bad.csv") + " --out " + dir.file("m.yaml"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("mobman: error: log '"));
  EXPECT_THAT(r.out, HasSubstr("missing column 'q_shoulder'"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("m.yaml")));
  // Only the waist moves: the message names what cannot be identified.
  testing::WriteTorqueLogCsv(testing::SyntheticArmLog(s.arm, s.lower, s.upper, s.pi, 5.0, 100.0,
                                                      Eigen::VectorXd::Zero(5), 1, true),
                             dir.file("waist.csv"));
  const testing::CommandResult w = testing::RunMobman("identify --log " + dir.file("waist.csv") +
                                                      " --out " + dir.file("m.yaml"));
  EXPECT_EQ(w.status, 2);
  EXPECT_THAT(w.out, HasSubstr("rank-deficient"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("m.yaml")));
}

TEST(NominalModelFile, MalformedFilesNameTheProblem) {
  testing::TempDir dir;
  testing::WriteText(dir.file("a.yaml"), "joints: [waist]\nstandard_parameters: [1]\n");
  try {
    LoadNominalArmModel(dir.file("a.yaml"), testing::DefaultRobot());
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("joints do not match the robot's arm"));
  }
  testing::WriteText(dir.file("b.yaml"), "joints: [waist\n");
  EXPECT_THROW(LoadNominalArmModel(dir.file("b.yaml"), testing::DefaultRobot()), InputError);
}

}  // namespace
}  // namespace mobman
