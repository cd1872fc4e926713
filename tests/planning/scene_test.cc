#include "mobman/planning/scene.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/test_scene.h"
#include "support/test_support.h"

namespace mobman {
namespace {

using ::testing::HasSubstr;
constexpr double kTol = 1e-12;  // exact geometry up to rounding

TEST(Scene, MovingObstacleInterpolatesAndHolds) {
  MovingObstacle m;
  m.radius = 0.2;
  m.times = {1.0, 3.0};
  m.poses = {{0, 0, 0}, {2, 4, 0}};
  EXPECT_NEAR(m.poseAt(2.0).x, 1.0, kTol);
  EXPECT_NEAR(m.poseAt(2.0).y, 2.0, kTol);
  EXPECT_NEAR(m.poseAt(0.0).x, 0.0, kTol);
  EXPECT_NEAR(m.poseAt(9.0).y, 4.0, kTol);
  MovingObstacle c;
  c.radius = 0.2;
  c.times = {1.0};
  c.poses = {{1, 1, 0}};
  c.velocity = {0.5, 0};
  EXPECT_NEAR(c.poseAt(3.0).x, 2.0, kTol);
  EXPECT_NEAR(c.poseAt(0.0).x, 1.0, kTol);  // held before its start time
}

TEST(Scene, CollisionAndClearanceAgainstWallAndBounds) {
  const Scene s = testing::DoorwayScene();
  const Polygon fp = testing::TablePlatformFootprint();
  EXPECT_FALSE(s.staticCollision(Transform(fp, {2, 1, 0})));
  EXPECT_TRUE(s.staticCollision(Transform(fp, {4.8, 1, 0})));   // into the wall
  EXPECT_TRUE(s.staticCollision(Transform(fp, {0.1, 1, 0})));   // out of the world
  EXPECT_FALSE(s.staticCollision(Transform(fp, {5.0, 3, 0})));  // in the doorway
  // Front edge at x = 4.25, wall face at x = 4.9.
  const Clearance c = s.staticClearance(Transform(fp, {4.0, 1, 0}));
  EXPECT_NEAR(c.distance, 0.65, kTol);
  EXPECT_EQ(c.obstacle, "wall_south");
}

// staticClearance skips an obstacle whose bounding box is farther than the
// nearest found so far; the result must be the nearest over every obstacle
// taken alone (and the bounds), exactly, and staticCollision must agree
// with it. Seeded random footprints all over the doorway world.
TEST(Scene, ClearanceIsTheNearestOverEveryObstacleAlone) {
  const Scene scene = testing::DoorwayScene();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> x(0.0, 10.0), y(0.0, 6.0), th(-M_PI, M_PI);
  int hits = 0;
  for (int k = 0; k < 500; ++k) {
    const Polygon fp = Transform(testing::TablePlatformFootprint(), {x(rng), y(rng), th(rng)});
    Scene none = scene;
    none.obstacles.clear();
    double nearest = none.staticClearance(fp).distance;
    for (const auto& o : scene.obstacles) {
      Scene alone = none;
      alone.obstacles.push_back(o);
      nearest = std::min(nearest, alone.staticClearance(fp).distance);
    }
    ASSERT_EQ(scene.staticClearance(fp).distance, nearest) << "footprint " << k;
    EXPECT_EQ(scene.staticCollision(fp), nearest == 0.0) << "footprint " << k;
    hits += nearest == 0.0;
  }
  // The draw has both kinds: footprints touching something and free ones.
  EXPECT_GT(hits, 10);
  EXPECT_LT(hits, 490);
}

TEST(Scene, UltrasonicRangesAreRayDistancesToTheNearestEcho) {
  const Scene s = testing::DoorwayScene();
  UltrasonicOptions o;
  o.count = 4;  // front, left, back, right
  o.noise_sd = 0.0;
  o.rays_per_beam = 1;
  o.max_range = 3.0;
  UltrasonicRing ring(o, testing::TablePlatformFootprint());
  const UltrasonicScan scan = ring.measure(s, {3.0, 1.0, 0.0}, 0.0);
  ASSERT_EQ(scan.range.size(), 4u);
  EXPECT_NEAR(scan.range[0], 4.9 - 3.25, kTol);  // wall, from the front edge
  EXPECT_NEAR(scan.range[1], 3.0, kTol);         // y = 6 is 4.83 m away: no echo
  EXPECT_NEAR(scan.range[2], 2.75, kTol);        // x = 0 wall from the back edge
  EXPECT_NEAR(scan.range[3], 1.0 - 0.17, kTol);  // y = 0 wall
  EXPECT_EQ(scan.nearest(o.max_range), 3);
  EXPECT_EQ(scan.echoPoints({3.0, 1.0, 0.0}, o.max_range).size(), 3u);
}

TEST(Scene, UltrasonicSeesTheMovingObstacleAndNoiseIsSeeded) {
  Scene s = testing::DoorwayScene();
  MovingObstacle m;
  m.name = "cart";
  m.radius = 0.2;
  m.times = {0.0, 10.0};
  m.poses = {{8, 1, 0}, {6, 1, 0}};
  s.moving.push_back(m);
  UltrasonicOptions o;
  o.count = 8;
  o.noise_sd = 0.02;
  UltrasonicRing a(o, testing::TablePlatformFootprint());
  UltrasonicRing b(o, testing::TablePlatformFootprint());
  const Pose2 X{6.0, 1.0, 0.0};
  const auto sa = a.measure(s, X, 5.0), sb = b.measure(s, X, 5.0);
  EXPECT_EQ(sa.range, sb.range);  // the same seed, the same scan
  // At t = 5 the cart is at (7, 1): 7 - 0.2 - 6.25 from the front sensor;
  // within 5 noise sd.
  EXPECT_NEAR(sa.range[0], 0.55, 5 * o.noise_sd);
  EXPECT_FALSE(a.due(5.05));
  EXPECT_TRUE(a.due(5.1));
}

TEST(Scene, ArmObstacleDistances) {
  ArmObstacle box;
  box.kind = ArmObstacle::Kind::kBox;
  box.center = {1, 0, 0.5};
  box.size = {0.4, 0.4, 1.0};
  box.yaw = M_PI / 2;
  EXPECT_NEAR(box.distance({1.5, 0, 0.5}), 0.3, kTol);
  EXPECT_NEAR(box.distance({1, 0, 0.5}), -0.2, kTol);  // at the centre: depth to a face
  EXPECT_NEAR(box.distance({1, 0, 1.3}), 0.3, kTol);
  ArmObstacle cyl;
  cyl.kind = ArmObstacle::Kind::kCylinder;
  cyl.center = {0, 2, 0};
  cyl.radius = 0.1;
  cyl.z_min = 0.0;
  cyl.z_max = 1.0;
  EXPECT_NEAR(cyl.distance({0, 1.5, 0.5}), 0.4, kTol);
  EXPECT_NEAR(cyl.distance({0, 2, 1.5}), 0.5, kTol);
  EXPECT_NEAR(cyl.distance({0.4, 2.0, 1.4}), 0.5, kTol);  // beyond the cap's rim: 0.3-0.4-0.5
  Scene s;
  s.arm_obstacles = {box, cyl};
  const ArmProximity p = ArmProximityOf(s, {{0, 0, 2}, {0, 1.5, 0.5}});
  EXPECT_EQ(p.point, 1);
  EXPECT_NEAR(p.distance, 0.4, kTol);
}

TEST(Scene, ValidationNamesTheObstacle) {
  Scene s = testing::DoorwayScene();
  s.obstacles[0].polygon.resize(2);
  EXPECT_THAT(testing::InputErrorOf([&] { ValidateScene(s, "f.yaml"); }),
              HasSubstr("f.yaml: obstacle 'wall_south' has 2 vertices, expected at least 3"));
  s = testing::DoorwayScene();
  MovingObstacle m;
  m.name = "cart";
  m.radius = 0.2;
  m.times = {1.0, 1.0};
  m.poses = {{0, 0, 0}, {1, 0, 0}};
  s.moving.push_back(m);
  EXPECT_THAT(testing::InputErrorOf([&] { ValidateScene(s, "f.yaml"); }),
              HasSubstr("moving obstacle 'cart' waypoint 2: time 1 must be after"));
  UltrasonicOptions o;
  o.count = 0;
  EXPECT_THAT(testing::InputErrorOf([&] { o.validate(); }),
              HasSubstr("sonar.count = 0, must be >= 1"));
}

}  // namespace
}  // namespace mobman
