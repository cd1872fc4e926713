// The arm model file's writer against its reader: what one writes the
// other reads, whatever is recorded between the keys.
#include "mobman/model/model_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mobman/model/nominal_model.h"
#include "mobman/model/parametric_model.h"
#include "support/test_support.h"

namespace mobman {
namespace {

TEST(ArmModelFileWriter, WritesWhatLoadNominalArmModelReads) {
  const RobotDescription& robot = testing::DefaultRobot();
  const ArmStructure arm = BuildArmStructure(robot);
  Eigen::VectorXd pi = StandardParameters(robot, arm, 0.7);
  pi[3] = 0.1 + 1.0 / 3.0;  // a number that needs all 17 digits
  ArmModelFileWriter w("a test model");
  w.scalar("method", "test");
  w.joints(arm.joint_names);
  w.beginMap("notes");
  w.scalar("rank", 42);
  w.list("residual_rms", std::vector<double>{0.1, 0.2});
  w.endMap();
  w.standardParameters(pi);
  w.beginMotors();
  w.motor(arm.joint_names[1], {{"resistance", 1.25}, {"resistance_sd", 0.01}});
  w.endMotors();
  w.beginMotors("motors_not_used");
  w.motor(arm.joint_names[2], {{"inductance", 7e-4}});
  w.endMotors();
  const std::string text = w.text();
  EXPECT_EQ(text.rfind("# a test model\n", 0), 0u);
  const NominalArmModel m = ParseNominalArmModel(text, "test.yaml", robot);
  EXPECT_EQ(m.parameters, pi);  // every digit round-trips
  EXPECT_EQ(m.motors[1].resistance, 1.25);
  // motors_not_used is a record, not a constant the controllers take.
  EXPECT_EQ(m.motors[2].inductance, robot.motorFor(arm.joint_names[2]).inductance);
}

TEST(ArmModelFileWriter, RefusesAMapLeftOpen) {
  ArmModelFileWriter w("open");
  w.beginMap("ceres");
  w.scalar("loss", "huber");
  try {
    w.text();
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "ArmModelFileWriter: 1 map(s) or sequence(s) left open");
  }
}

}  // namespace
}  // namespace mobman
