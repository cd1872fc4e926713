// The arm's clearance measured on its links' own geometry (the URDF's
// collision cylinders, ArmSolidsFromDescription) instead of capsules of one
// radius between the joints (arm_clearance.h).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mobman/planning/arm_clearance.h"
#include "mobman/planning/cooperative.h"
#include "support/test_support.h"

namespace mobman {
namespace {

const StabilityModel& Model() {
  static const StabilityModel m(testing::DefaultRobot());
  return m;
}

ArmGeometry Solids(double payload_radius = 0.0) {
  const RobotDescription& robot = testing::DefaultRobot();
  ArmGeometry g{Model().arm(),
                Model().armBase(),
                Model().toolPoint(),
                0.06,
                ArmSolidsFromDescription(robot, Model().arm()),
                payload_radius};
  return g;
}

Scene WithBox(const Eigen::Vector3d& center, const Eigen::Vector3d& size, double yaw = 0.0) {
  Scene s;
  ArmObstacle o;
  o.name = "box";
  o.center = center;
  o.size = size;
  o.yaw = yaw;
  s.arm_obstacles.push_back(o);
  return s;
}

// The link frames as the clearance computes them (link k after joint k's turn), in B.
std::vector<Eigen::Isometry3d> Frames(const ArmGeometry& g, const Eigen::VectorXd& q) {
  std::vector<Eigen::Isometry3d> f;
  Eigen::Isometry3d X = g.X_B_base;
  for (int k = 0; k < g.structure.n(); ++k) {
    X = X * g.structure.X_parent_joint[k] *
        Eigen::Isometry3d(Eigen::AngleAxisd(q[k], g.structure.axis[k]));
    f.push_back(X);
  }
  return f;
}

TEST(ArmSolids, TheShippedArmsLinksAreItsUrdfCylinders) {
  const ArmGeometry g = Solids();
  const ArmStructure& arm = Model().arm();
  // One per moving link (waist_link ... hand), none for the platform and
  // the wheels, which are not on the arm.
  ASSERT_EQ(g.solids.size(), size_t(arm.n()));
  const double radius[] = {0.08, 0.05, 0.04, 0.035, 0.03};  // the URDF's
  const double length[] = {0.3, 0.215, 0.25, 0.16, 0.145};
  for (int k = 0; k < arm.n(); ++k) {
    EXPECT_EQ(g.solids[size_t(k)].link, k) << arm.link_names[size_t(k)];
    EXPECT_DOUBLE_EQ(g.solids[size_t(k)].radius, radius[k]);
    EXPECT_NEAR((g.solids[size_t(k)].b - g.solids[size_t(k)].a).norm(), length[k], 1e-12);
  }
}

TEST(ArmSolids, ALinkFixedToAnArmLinkMovesWithIt) {
  RobotDescription robot = testing::DefaultRobot();
  Link tip;
  tip.name = "gripper";
  tip.has_cylinder = true;
  tip.cylinder_radius = 0.02;
  tip.cylinder_length = 0.1;
  tip.cylinder_pose.translation() = Eigen::Vector3d(0, 0, 0.05);
  robot.links.push_back(tip);
  Joint fixed;
  fixed.name = "gripper_mount";
  fixed.parent = "hand";
  fixed.child = "gripper";
  fixed.origin.translation() = Eigen::Vector3d(0, 0, 0.145);
  robot.joints.push_back(fixed);
  const std::vector<LinkSolid> solids = ArmSolidsFromDescription(robot, Model().arm());
  ASSERT_EQ(solids.size(), size_t(Model().arm().n() + 1));
  const LinkSolid& s = solids.back();
  EXPECT_EQ(s.link, Model().arm().n() - 1);  // the hand's frame
  // The axis from 0.145 to 0.245 along the hand's z (sums of 0.1 m terms).
  EXPECT_NEAR((s.a - Eigen::Vector3d(0, 0, 0.145)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((s.b - Eigen::Vector3d(0, 0, 0.245)).norm(), 0.0, 1e-12);
}

// A box just above the hand's tip: measured on the hand's cylinder (3 cm)
// the gap is 3 cm wider than on the 6 cm capsule, and a payload's sphere
// brings the capsule's back.
TEST(ArmSolids, TheClearanceAtTheTipIsTheHandsCylindersNotTheCapsules) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(5);  // the arm upright
  const ArmGeometry solids = Solids();
  ArmGeometry capsules = solids;
  capsules.solids.clear();
  const Eigen::Vector3d tip = Frames(solids, q).back() * solids.tool_B;
  const Scene s = WithBox(tip + Eigen::Vector3d(0, 0, 0.2 + 0.1), {0.4, 0.4, 0.2});
  const Pose2 at{0, 0, 0};
  // 0.2 m from the tip to the box's underside; the capsules' samples are
  // the joint segments' (the tip itself among them).
  EXPECT_NEAR(ArmClearance(s, capsules, q, at), 0.2 - 0.06, 1e-9);
  EXPECT_NEAR(ArmClearance(s, solids, q, at), 0.2 - 0.03, 1e-9);
  EXPECT_NEAR(ArmClearance(s, Solids(0.06), q, at), 0.2 - 0.06, 1e-9);
  // Into the box by 1 cm past the hand's surface: negative, by that depth.
  const Scene into = WithBox(tip + Eigen::Vector3d(0, 0, 0.1 + 0.03 - 0.01), {0.4, 0.4, 0.2});
  EXPECT_NEAR(ArmClearance(into, solids, q, at), -0.01, 1e-9);
}

// Trials of ArmClearance(g) against the true clearance of `truth`'s
// cylinders (their surfaces sampled densely, the flat ends too): random
// poses of the arm, a random box near a random link. Counts the trials
// where the measure is above the truth (beyond the 0.4 mm its samples along
// the axis leave) and where it is below by more than the largest radius.
struct BoundTrials {
  int near = 0, above = 0, far_below = 0;
};
BoundTrials TryTheBound(const ArmGeometry& g, const ArmGeometry& truth_of) {
  BoundTrials r;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const RobotDescription& robot = testing::DefaultRobot();
  for (int trial = 0; trial < 60; ++trial) {
    const Eigen::VectorXd q = testing::RandomArmConfiguration(robot, rng);
    const std::vector<Eigen::Isometry3d> f = Frames(g, q);
    const LinkSolid& pick = g.solids[size_t(rng() % g.solids.size())];
    const Eigen::Vector3d on = f[size_t(pick.link)] * (0.5 * (pick.a + pick.b));
    const Scene s =
        WithBox(on + Eigen::Vector3d(0.15 * u(rng), 0.15 * u(rng), 0.15 * u(rng)),
                {0.1 + 0.1 * std::abs(u(rng)), 0.1 + 0.1 * std::abs(u(rng)), 0.1}, u(rng) * M_PI);
    const double measured = ArmClearance(s, g, q, Pose2{0, 0, 0});
    double truth = 1e9;
    for (const LinkSolid& c : truth_of.solids) {
      const Eigen::Isometry3d& X = f[size_t(c.link)];
      const Eigen::Vector3d axis = (c.b - c.a).normalized();
      const Eigen::Vector3d e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
      for (int i = 0; i <= 60; ++i) {
        const Eigen::Vector3d p = c.a + (c.b - c.a) * (i / 60.0);
        for (int k = 0; k < 48; ++k) {
          const double phi = 2 * M_PI * k / 48;
          const Eigen::Vector3d rim = c.radius * (std::cos(phi) * e1 + std::sin(phi) * e2);
          for (int ring = (i == 0 || i == 60) ? 0 : 6; ring <= 6; ++ring) {  // the ends' discs
            truth = std::min(truth, s.arm_obstacles[0].distance(X * (p + rim * (ring / 6.0))));
          }
        }
      }
    }
    if (truth > 0.3) continue;  // far: nothing to learn
    ++r.near;
    // The surface's samples are 48 round and 60 along: the truth they give
    // is above the exact one by at most ~2 mm (the 8 cm waist's chord sag).
    // Inside the obstacle the bound is not claimed (the depth is the
    // deepest sample's).
    if (truth > 0.0 && measured > truth + 0.0004) ++r.above;
    if (measured < truth - 0.08 - 0.002) ++r.far_below;
  }
  return r;
}

// The measured clearance is a lower bound of the cylinders' true one, and
// short of it by at most the largest radius (8 cm, beyond a flat end).
TEST(ArmSolids, TheClearanceBoundsTheCylindersOwnFromBelow) {
  const ArmGeometry g = Solids();
  const BoundTrials r = TryTheBound(g, g);
  EXPECT_GT(r.near, 30);  // the property was exercised
  EXPECT_EQ(r.above, 0);
  EXPECT_EQ(r.far_below, 0);
  // Negative control: solids of half the links' radii are not a bound.
  ArmGeometry thin = g;
  for (LinkSolid& s : thin.solids) s.radius *= 0.5;
  EXPECT_GT(TryTheBound(thin, g).above, 5);  // 19 of 60 trials
}

}  // namespace
}  // namespace mobman
