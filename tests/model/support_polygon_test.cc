#include "mobman/model/support_polygon.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mobman {
namespace {

TEST(SupportPolygon, HullDropsInteriorAndOrdersCounterClockwise) {
  std::vector<Eigen::Vector2d> pts = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}, {0.5, 0}};
  const auto hull = ConvexHull(pts);
  ASSERT_EQ(hull.size(), 4u);
  double area2 = 0.0;
  for (size_t i = 0; i < hull.size(); ++i) {
    const auto& a = hull[i];
    const auto& b = hull[(i + 1) % hull.size()];
    area2 += a.x() * b.y() - a.y() * b.x();
  }
  EXPECT_DOUBLE_EQ(area2, 2.0);  // positive: counter-clockwise, unit square
}

TEST(SupportPolygon, SignedDistance) {
  const auto sq = ConvexHull({{0, 0}, {2, 0}, {2, 1}, {0, 1}});
  EXPECT_DOUBLE_EQ(SignedDistanceToConvexPolygon(sq, {1.0, 0.5}), 0.5);
  EXPECT_NEAR(SignedDistanceToConvexPolygon(sq, {1.9, 0.5}), 0.1, 1e-15);
  EXPECT_DOUBLE_EQ(SignedDistanceToConvexPolygon(sq, {3.0, 0.5}), -1.0);
  EXPECT_DOUBLE_EQ(SignedDistanceToConvexPolygon(sq, {3.0, 2.0}), -std::sqrt(2.0));
}

}  // namespace
}  // namespace mobman
