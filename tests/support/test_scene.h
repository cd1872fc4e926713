// Canonical planning worlds for the tests: a 10 m x 6 m room split by a
// wall with a doorway, the platform's footprint of Table 2.
#ifndef MOBMAN_TESTS_SUPPORT_TEST_SCENE_H_
#define MOBMAN_TESTS_SUPPORT_TEST_SCENE_H_

#include "mobman/planning/scene.h"

namespace mobman::testing {

/// Wall along x = 5 from y = 0 to 6, 0.2 m thick, with a doorway of
/// `door` metres centred at y = 3; a disc pillar at (2.5, 4.5).
inline Scene DoorwayScene(double door = 1.0) {
  Scene s;
  s.bounds_min = {0, 0};
  s.bounds_max = {10, 6};
  const double lo = 3.0 - 0.5 * door, hi = 3.0 + 0.5 * door;
  s.obstacles.push_back(
      {"wall_south", {{4.9, 0}, {5.1, 0}, {5.1, lo}, {4.9, lo}}, Eigen::Vector2d::Zero(), 0});
  s.obstacles.push_back(
      {"wall_north", {{4.9, hi}, {5.1, hi}, {5.1, 6}, {4.9, 6}}, Eigen::Vector2d::Zero(), 0});
  StaticObstacle pillar;
  pillar.name = "pillar";
  pillar.center = {2.5, 4.5};
  pillar.radius = 0.3;
  s.obstacles.push_back(pillar);
  return s;
}

/// The platform of Table 2: 0.5 m x 0.34 m, centred on the wheel axle.
inline Polygon TablePlatformFootprint() { return RectangleFootprint(0.5, 0.34, {0, 0}, 0.0); }

}  // namespace mobman::testing

#endif  // MOBMAN_TESTS_SUPPORT_TEST_SCENE_H_
