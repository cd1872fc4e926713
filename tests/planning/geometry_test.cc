#include "mobman/planning/geometry.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mobman {
namespace {

// Hand-computed distances are exact up to a few roundings.
constexpr double kTol = 1e-12;

const Polygon kUnitSquare = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};

TEST(Geometry, PoseTransformsRoundTrip) {
  const Pose2 X{1.0, 2.0, M_PI / 2};
  const Eigen::Vector2d p_W = X.toWorld({1.0, 0.0});
  EXPECT_NEAR(p_W.x(), 1.0, kTol);
  EXPECT_NEAR(p_W.y(), 3.0, kTol);
  EXPECT_NEAR((X.toBody(p_W) - Eigen::Vector2d(1.0, 0.0)).norm(), 0.0, kTol);
}

TEST(Geometry, WrapAngleIntoHalfOpenInterval) {
  EXPECT_NEAR(WrapAngle(3 * M_PI), M_PI, kTol);
  EXPECT_NEAR(WrapAngle(-M_PI), M_PI, kTol);
  EXPECT_NEAR(WrapAngle(-0.5), -0.5, kTol);
}

TEST(Geometry, PolygonIntersectionCoversEdgesContainmentAndTouching) {
  const Polygon inside = {{0.4, 0.4}, {0.6, 0.4}, {0.6, 0.6}};
  const Polygon crossing = {{0.5, -1}, {0.6, -1}, {0.6, 2}, {0.5, 2}};
  const Polygon touching = {{1, 0}, {2, 0}, {2, 1}};
  const Polygon apart = {{1.5, 0}, {2, 0}, {2, 1}};
  EXPECT_TRUE(PolygonsIntersect(kUnitSquare, inside));
  EXPECT_TRUE(PolygonsIntersect(inside, kUnitSquare));
  EXPECT_TRUE(PolygonsIntersect(kUnitSquare, crossing));
  EXPECT_TRUE(PolygonsIntersect(kUnitSquare, touching));
  EXPECT_FALSE(PolygonsIntersect(kUnitSquare, apart));
  EXPECT_NEAR(PolygonDistance(kUnitSquare, apart), 0.5, kTol);
  EXPECT_EQ(PolygonDistance(kUnitSquare, crossing), 0.0);
}

TEST(Geometry, PolygonDistanceReportsClosestPoints) {
  const Polygon diamond = {{3, 0.5}, {4, -0.5}, {5, 0.5}, {4, 1.5}};
  Eigen::Vector2d a, b;
  EXPECT_NEAR(PolygonDistance(kUnitSquare, diamond, &a, &b), 2.0, kTol);
  EXPECT_NEAR((a - Eigen::Vector2d(1, 0.5)).norm(), 0.0, kTol);
  EXPECT_NEAR((b - Eigen::Vector2d(3, 0.5)).norm(), 0.0, kTol);
}

TEST(Geometry, DiscDistanceAndRays) {
  EXPECT_NEAR(PolygonDiscDistance(kUnitSquare, {3, 0.5}, 1.0), 1.0, kTol);
  EXPECT_EQ(PolygonDiscDistance(kUnitSquare, {0.5, 0.5}, 0.1), 0.0);
  EXPECT_NEAR(RayPolygon({-2, 0.5}, {1, 0}, kUnitSquare, 10), 2.0, kTol);
  EXPECT_TRUE(std::isinf(RayPolygon({-2, 0.5}, {1, 0}, kUnitSquare, 1.5)));
  EXPECT_TRUE(std::isinf(RayPolygon({-2, 0.5}, {-1, 0}, kUnitSquare, 10)));
  EXPECT_NEAR(RayCircle({0, 0}, {1, 0}, {5, 0}, 1, 10), 4.0, kTol);
  EXPECT_TRUE(std::isinf(RayCircle({0, 0}, {0, 1}, {5, 0}, 1, 10)));
}

TEST(Geometry, PointInNonConvexPolygon) {
  const Polygon u = {{0, 0}, {3, 0}, {3, 3}, {2, 3}, {2, 1}, {1, 1}, {1, 3}, {0, 3}};
  EXPECT_TRUE(PointInPolygon(u, {0.5, 2}));
  EXPECT_FALSE(PointInPolygon(u, {1.5, 2}));
  EXPECT_TRUE(PointInPolygon(u, {1.5, 1}));  // on the boundary
  EXPECT_NEAR(SignedArea(u), 7.0, kTol);
}

}  // namespace
}  // namespace mobman
