#include "mobman/model/robot_description.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/test_support.h"

namespace mobman {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using testing::ReadText;
using testing::ReplaceOnce;
using testing::TempDir;
using testing::WriteText;

TEST(RobotDescription, LoadsDefaultRobot) {
  const RobotDescription& r = testing::DefaultRobot();
  EXPECT_EQ(r.name, "rv_m1_platform");
  EXPECT_EQ(r.armJoints(),
            (std::vector<std::string>{"waist", "shoulder", "elbow", "wrist_pitch", "wrist_roll"}));
  ASSERT_EQ(r.motors.size(), 7u);
  double arm_mass = 0.0;
  for (const char* l : {"arm_base", "waist_link", "upper_arm", "forearm", "wrist_link", "hand"})
    arm_mass += r.link(l).inertia.mass;
  EXPECT_DOUBLE_EQ(arm_mass, 19.0);  // Table 1
  const double platform_mass = r.link("platform").inertia.mass + r.link("wheel_left").inertia.mass +
                               r.link("wheel_right").inertia.mass;
  EXPECT_DOUBLE_EQ(platform_mass, 100.0);  // Table 2
  EXPECT_NEAR(r.joint("shoulder").upper - r.joint("shoulder").lower, 130.0 * M_PI / 180.0, 1e-6);
  // Electrical time constants L/r of 0.1-0.3 ms (DESIGN.md): stiff.
  for (const Motor& m : r.motors) {
    EXPECT_GE(m.inductance / m.resistance, 1e-4) << m.joint;
    EXPECT_LE(m.inductance / m.resistance, 3e-4) << m.joint;
  }
}

TEST(RobotDescription, TheShippedRobotsLinksAndWheelsHaveTheirHousingsGeometry) {
  // docs/robot-parameters.md: the arm's links are the cylinders their
  // inertias are computed from, each from its joint along the link; the
  // wheels of the actuation file's radius; the platform and the arm's base
  // keep their boxes. Exact: the file's numbers.
  const RobotDescription& r = testing::DefaultRobot();
  const struct {
    const char* link;
    double radius, length;
  } housings[] = {{"waist_link", 0.08, 0.300}, {"upper_arm", 0.05, 0.215},
                  {"forearm", 0.04, 0.250},    {"wrist_link", 0.035, 0.160},
                  {"hand", 0.03, 0.145},       {"wheel_left", 0.08, 0.04},
                  {"wheel_right", 0.08, 0.04}};
  for (const auto& h : housings) {
    SCOPED_TRACE(h.link);
    const Link& l = r.link(h.link);
    ASSERT_TRUE(l.has_cylinder);
    EXPECT_FALSE(l.has_box);
    EXPECT_DOUBLE_EQ(l.cylinder_radius, h.radius);
    EXPECT_DOUBLE_EQ(l.cylinder_length, h.length);
  }
  // Along the link: centred half its length up its z axis.
  EXPECT_TRUE(
      r.link("upper_arm").cylinder_pose.translation().isApprox(Eigen::Vector3d(0, 0, 0.1075)));
  // A wheel's axis is the y of its axle (the cylinder's z turned by 90 deg).
  EXPECT_NEAR(
      std::abs((r.link("wheel_left").cylinder_pose.linear() * Eigen::Vector3d::UnitZ()).y()), 1.0,
      1e-7);
  EXPECT_TRUE(r.link("platform").has_box);
  EXPECT_TRUE(r.link("arm_base").has_box);
}

// Writes modified copies of the default files and returns the loader's error.
class BadInput : public ::testing::Test {
 protected:
  std::string urdf_ = ReadText(testing::RobotUrdf());
  std::string act_ = ReadText(testing::RobotActuation());
  TempDir dir_;
  std::string Load() {
    WriteText(dir_.file("r.urdf"), urdf_);
    WriteText(dir_.file("a.yaml"), act_);
    try {
      LoadRobotDescription(dir_.file("r.urdf"), dir_.file("a.yaml"));
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  }
};

TEST_F(BadInput, MissingUrdfFile) {
  try {
    LoadRobotDescription(dir_.file("nope.urdf"), testing::RobotActuation());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("nope.urdf"), HasSubstr("cannot be opened")));
  }
}

TEST_F(BadInput, MalformedUrdf) {
  urdf_ = ReplaceOnce(urdf_, "</robot>", "");
  EXPECT_THAT(Load(), AllOf(HasSubstr("r.urdf"), HasSubstr("not a valid URDF")));
}

// Elements nested 100000 deep overflowed TinyXML's recursive parser's
// stack (a crash, found reviewing the readers for issue 8): now a message.
TEST_F(BadInput, DeeplyNestedXmlIsAMessageNotACrash) {
  std::string deep;
  for (int k = 0; k < 100000; ++k) deep += "<a>";
  urdf_ = ReplaceOnce(urdf_, "</robot>", deep + "</robot>");
  EXPECT_THAT(Load(), AllOf(HasSubstr("r.urdf"), HasSubstr("nested more than 256 deep")));
}

// The depth check reads comments, CDATA, quoted '>' and empty elements
// right: the shipped URDF, commented and with such attributes, still loads.
TEST_F(BadInput, TheNestingCheckAcceptsCommentsAndEmptyElements) {
  std::string noise = "<!-- <a><b><c> -->";
  for (int k = 0; k < 300; ++k) noise += "<e note=\"a>b\"/><![CDATA[<x><y>]]>";
  urdf_ = ReplaceOnce(urdf_, "</robot>", noise + "</robot>");
  EXPECT_EQ(Load(), "no error");
}

// The links must make one tree: checked before urdfdom builds its model
// (a cycle there leaked it, under LeakSanitizer) and after.
TEST_F(BadInput, JointsThatMakeNoTreeAreRefused) {
  const std::string good = urdf_;
  auto with_joint = [&](const std::string& parent, const std::string& child) {
    urdf_ = ReplaceOnce(good, "</robot>",
                        "<joint name=\"extra\" type=\"fixed\"><parent link=\"" + parent +
                            "\"/><child link=\"" + child + "\"/></joint></robot>");
    return Load();
  };
  EXPECT_THAT(with_joint("hand", "hand"), HasSubstr("'hand' as both its parent and its child"));
  EXPECT_THAT(with_joint("forearm", "waist_link"),
              HasSubstr("link 'waist_link' is the child of a second joint ('extra')"));
  // Two links that are each other's parent, and nobody else's child.
  urdf_ = ReplaceOnce(good, "</robot>",
                      "<link name=\"x\"/><link name=\"y\"/>"
                      "<joint name=\"xy\" type=\"fixed\"><parent link=\"x\"/>"
                      "<child link=\"y\"/></joint>"
                      "<joint name=\"yx\" type=\"fixed\"><parent link=\"y\"/>"
                      "<child link=\"x\"/></joint></robot>");
  EXPECT_THAT(Load(), HasSubstr("the joints make a cycle through link"));
  // A second tree beside the robot: urdfdom finds two roots.
  urdf_ = ReplaceOnce(good, "</robot>", "<link name=\"island\"/></robot>");
  EXPECT_THAT(Load(), HasSubstr("not a valid URDF"));
}

TEST_F(BadInput, RevoluteJointWithoutLimits) {
  urdf_ = ReplaceOnce(
      urdf_, R"(<limit lower="-2.6179939" upper="2.6179939" effort="26.0" velocity="2.0943951"/>)",
      "");
  EXPECT_THAT(Load(),
              AllOf(HasSubstr("r.urdf"), HasSubstr("not a valid URDF"), HasSubstr("waist")));
}

TEST_F(BadInput, ACylinderWithoutARadiusNamesItsLink) {
  for (int element = 0; element < 2; ++element) {  // its <visual> and its <collision>
    urdf_ = ReplaceOnce(urdf_, R"(<cylinder radius="0.05" length="0.215"/>)",
                        R"(<cylinder radius="0" length="0.215"/>)");
  }
  EXPECT_THAT(Load(), AllOf(HasSubstr("r.urdf"), HasSubstr("upper_arm")));
}

TEST_F(BadInput, NonPositiveMass) {
  urdf_ = ReplaceOnce(urdf_, R"(<mass value="2.8"/>)", R"(<mass value="-2.8"/>)");
  EXPECT_THAT(Load(), AllOf(HasSubstr("r.urdf"), HasSubstr("'forearm'"), HasSubstr("mass = -2.8"),
                            HasSubstr("expected")));
}

TEST_F(BadInput, InertiaViolatesTriangleInequality) {
  urdf_ =
      ReplaceOnce(urdf_, R"(ixx="0.015703" ixy="0" ixz="0" iyy="0.015703" iyz="0" izz="0.00224")",
                  R"(ixx="0.015703" ixy="0" ixz="0" iyy="0.015703" iyz="0" izz="0.04")");
  EXPECT_THAT(Load(), AllOf(HasSubstr("'forearm'"), HasSubstr("triangle inequality")));
}

TEST_F(BadInput, InertiaNotPositiveDefinite) {
  urdf_ = ReplaceOnce(urdf_, R"(ixx="0.0019771" ixy="0")", R"(ixx="-0.0019771" ixy="0")");
  EXPECT_THAT(Load(), AllOf(HasSubstr("'hand'"), HasSubstr("principal moment")));
}

TEST_F(BadInput, MissingActuationFile) {
  WriteText(dir_.file("r.urdf"), urdf_);
  try {
    LoadRobotDescription(dir_.file("r.urdf"), dir_.file("missing.yaml"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("missing.yaml"), HasSubstr("cannot be opened")));
  }
}

TEST_F(BadInput, MalformedYaml) {
  act_ = ReplaceOnce(act_, "  wheel_radius: 0.08", "  wheel_radius: [0.08");
  EXPECT_THAT(Load(), AllOf(HasSubstr("a.yaml"), HasSubstr("line"), HasSubstr("not valid YAML")));
}

TEST_F(BadInput, NonPositiveInductance) {
  act_ = ReplaceOnce(act_, "inductance: 2.4e-4", "inductance: 0");
  EXPECT_THAT(Load(), AllOf(HasSubstr("a.yaml"), HasSubstr("motors.elbow.inductance = 0"),
                            HasSubstr("expected > 0 H")));
}

TEST_F(BadInput, NegativeResistance) {
  act_ = ReplaceOnce(act_, "resistance: 1.6", "resistance: -1.6");
  EXPECT_THAT(Load(), AllOf(HasSubstr("motors.waist.resistance = -1.6"), HasSubstr("> 0 Ohm")));
}

TEST_F(BadInput, NotANumber) {
  act_ = ReplaceOnce(act_, "gear_ratio: 160", "gear_ratio: fast");
  EXPECT_THAT(Load(),
              AllOf(HasSubstr("motors.shoulder.gear_ratio"), HasSubstr("'fast' is not a number")));
}

TEST_F(BadInput, RotorModelIsBodiesArmatureOrGyrostat) {
  act_ = ReplaceOnce(act_, "rotor_model: gyrostat", "rotor_model: bodies");
  EXPECT_EQ(Load(), "no error");
  EXPECT_EQ(LoadRobotDescription(dir_.file("r.urdf"), dir_.file("a.yaml")).rotor_model,
            RotorModel::kBodies);
  act_ = ReplaceOnce(act_, "rotor_model: bodies", "rotor_model: armature");
  EXPECT_EQ(Load(), "no error");
  EXPECT_EQ(LoadRobotDescription(dir_.file("r.urdf"), dir_.file("a.yaml")).rotor_model,
            RotorModel::kArmature);
  act_ = ReplaceOnce(act_, "rotor_model: armature", "rotor_model: gyrostat");
  EXPECT_EQ(Load(), "no error");
  EXPECT_EQ(LoadRobotDescription(dir_.file("r.urdf"), dir_.file("a.yaml")).rotor_model,
            RotorModel::kGyrostat);
  EXPECT_EQ(testing::DefaultRobot().rotor_model, RotorModel::kGyrostat);  // the shipped file's
  EXPECT_EQ(RobotDescription().rotor_model, RotorModel::kGyrostat);       // without the key
  act_ = ReplaceOnce(act_, "rotor_model: gyrostat", "rotor_model: massless");
  EXPECT_THAT(Load(),
              AllOf(HasSubstr("a.yaml"), HasSubstr("rotor_model = 'massless'"),
                    HasSubstr("expected bodies"), HasSubstr("armature"), HasSubstr("or gyrostat")));
  act_ = ReplaceOnce(act_, "rotor_model: massless", "rotor_model: [bodies]");
  EXPECT_THAT(Load(), AllOf(HasSubstr("rotor_model"), HasSubstr("expected bodies")));
}

TEST_F(BadInput, UnknownJointInActuation) {
  act_ = ReplaceOnce(act_, "  wrist_roll:\n", "  wrist_yaw:\n");
  EXPECT_THAT(Load(), AllOf(HasSubstr("motors.wrist_yaw"),
                            HasSubstr("no movable joint named 'wrist_yaw'")));
}

TEST_F(BadInput, MissingMotorForJoint) {
  const size_t start = act_.find("  wrist_roll:\n");
  const size_t end = act_.find("  wheel_left_joint:\n");
  act_.erase(start, end - start);
  EXPECT_THAT(Load(),
              AllOf(HasSubstr("motors.wrist_roll: missing"), HasSubstr("exactly one motor")));
}

TEST_F(BadInput, MissingField) {
  act_ = ReplaceOnce(
      act_, "  track: 0.32               # b in eq. 5, distance between the wheels [m]\n", "");
  EXPECT_THAT(Load(), AllOf(HasSubstr("a.yaml"), HasSubstr("platform.track: missing")));
}

TEST_F(BadInput, WheelGeometryDisagreesWithUrdf) {
  act_ = ReplaceOnce(act_, "wheel_radius: 0.08", "wheel_radius: 0.10");
  EXPECT_THAT(Load(),
              AllOf(HasSubstr("wheel joint 'wheel_left_joint'"), HasSubstr("wheel_radius")));
}

TEST_F(BadInput, ComOffsetDisagreesWithUrdf) {
  act_ = ReplaceOnce(act_, "com_offset: 0.05", "com_offset: 0.2");
  EXPECT_THAT(Load(), AllOf(HasSubstr("platform.com_offset = 0.2"), HasSubstr("'platform'")));
}

TEST_F(BadInput, WrongVectorLength) {
  act_ = ReplaceOnce(act_, "position: [0.0, 0.0, 0.145]", "position: [0.0, 0.145]");
  EXPECT_THAT(Load(), AllOf(HasSubstr("payload.position"), HasSubstr("list of 3 numbers")));
}

TEST_F(BadInput, NegativePayload) {
  act_ = ReplaceOnce(act_, "  mass: 0.0", "  mass: -1.0");
  EXPECT_THAT(Load(), AllOf(HasSubstr("payload.mass = -1"), HasSubstr(">= 0 kg")));
}

}  // namespace
}  // namespace mobman
