#include "mobman/planning/local_planner.h"

#include <gtest/gtest.h>

#include <cmath>

#include "mobman/planning/elastic_band.h"
#include "support/test_scene.h"

namespace mobman {
namespace {

// The platform of Table 2 (0.5 m x 0.34 m, centred on its axle) in the
// doorway world (the wall x 4.9-5.1 below y = 2.5). The clearance is the
// band's: footprint to map, exact for these polygons.
class SafetyGovernor : public ::testing::Test {
 protected:
  SafetyGovernor()
      : scene_(testing::DoorwayScene()),
        band_(ElasticBandOptions{}, testing::TablePlatformFootprint(), 0.5) {}
  double clearance(const Pose2& p) const { return band_.clearanceAt(p, {&scene_, {}}).distance; }
  bool holds(const Pose2& p, double v, double omega) const {
    return SafetyGovernorHolds(p, v, omega, kHorizon, kMargin,
                               [&](const Pose2& q) { return clearance(q); });
  }
  static constexpr double kHorizon = 0.5, kMargin = 0.03;  // the planner's defaults
  Scene scene_;
  ElasticBand band_;
};

TEST_F(SafetyGovernor, BesideTheWallAnArcAwayIsAllowedAndOneCloserHeld) {
  // Facing west, its back 0.02 m from the wall's west face: inside the margin.
  const Pose2 backed{4.9 - 0.02 - 0.25, 1.0, M_PI};
  ASSERT_NEAR(clearance(backed), 0.02, 1e-9);
  // Forwards, straight or curving: every pose of the arc is farther from
  // the wall than now (the rule that frees a platform beside a jamb).
  EXPECT_FALSE(holds(backed, 0.2, 0.0));
  EXPECT_FALSE(holds(backed, 0.2, 0.3));
  // Negative control: backwards, into the wall.
  EXPECT_TRUE(holds(backed, -0.2, 0.0));
  // Parallel to the wall (facing south, its right side 0.02 m from it): the
  // clearance stays 0.02 m, no gain, held.
  const Pose2 beside{4.9 - 0.02 - 0.17, 1.5, -M_PI / 2};
  ASSERT_NEAR(clearance(beside), 0.02, 1e-9);
  EXPECT_TRUE(holds(beside, 0.2, 0.0));
}

TEST_F(SafetyGovernor, AnArcIntoTheMarginFromOutsideIsHeld) {
  // Facing east, its front 0.1 m from the wall: at 0.2 m/s the horizon's
  // 0.1 m of travel brings it within the margin (a step's 0.02 m each).
  const Pose2 facing{4.9 - 0.1 - 0.25, 1.0, 0.0};
  ASSERT_NEAR(clearance(facing), 0.1, 1e-9);
  EXPECT_TRUE(holds(facing, 0.2, 0.0));
  // At 0.1 m/s it stays 0.05 m clear: allowed.
  EXPECT_FALSE(holds(facing, 0.1, 0.0));
  // Standing still never comes closer.
  EXPECT_FALSE(holds(facing, 0.0, 0.0));
}

// World 18 of the randomised benchmark ended this way: 0.38 m from the
// leg's end, nearly facing it (0.04 rad off) but displaced from its heading
// (0.26 rad), the Reeds-Shepp band from there ends in a manoeuvre, and the
// platform crept forwards and back for 65 s. On the last stretch it drives
// straight at the end instead: it arrives, forwards only, within seconds.
TEST(FuzzyBandPlanner, TheLastStretchIsDrivenStraightAtTheLegsEnd) {
  const Scene scene = testing::DoorwayScene();
  const BandObstacles obstacles{&scene, {}};
  const Pose2 target{8.0, 3.16, 0.154};
  Pose2 pose{7.66, 3.0, 0.41};
  FuzzyBandPlanner planner(FuzzyBandOptions{}, PlatformLimits{}, testing::TablePlatformFootprint());
  ASSERT_TRUE(planner.startLeg(pose, target, obstacles));
  const double dt = 0.05;
  double v = 0.0, omega = 0.0, least_v = 0.0, t = 0.0;
  LocalOutput out;
  for (; t < 20.0; t += dt) {
    LocalInput in;
    in.t = t;
    in.pose = pose;
    in.v = v;
    in.omega = omega;
    in.distance_to_go = (target.position() - pose.position()).norm();
    out = planner.step(in, obstacles, dt);
    if (out.status != LocalOutput::Status::kMoving) break;
    v = out.v;
    omega = out.omega;
    least_v = std::min(least_v, v);
    pose.x += v * std::cos(pose.theta) * dt;
    pose.y += v * std::sin(pose.theta) * dt;
    pose.theta = WrapAngle(pose.theta + omega * dt);
  }
  EXPECT_EQ(out.status, LocalOutput::Status::kArrived) << "at t = " << t;
  // Its slow approach (F_v near the goal, at least min_speed 0.03 m/s)
  // covers the 0.38 m in well under 20 s: 0.38 / 0.03 = 12.7 s at worst.
  EXPECT_LT(t, 15.0);
  EXPECT_GE(least_v, 0.0);  // never a backward command
}

}  // namespace
}  // namespace mobman
