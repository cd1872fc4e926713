// The Reeds-Shepp wrapper's sense of travel: a path's pieces shorter than
// rounding do not make a cusp.
#include "mobman/planning/reeds_shepp.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mobman {
namespace {

// Two poses of a band in the robustness sweep (roadmap 44, seed 1), one
// straight ahead of the other: OMPL gives a left turn of 1.3e-15, a
// straight and a left turn of -4.4e-16 (a reversal by rounding).
const Pose2 kA{5.4036765210796727, 3.5819354346159429, 0.2668653176495871};
const Pose2 kB{5.4605757502883154, 3.5974909024583481, 0.26686531764958887};

TEST(ReedsShepp, AStraightPathIsDrivenForwardThroughout) {
  const ReedsShepp rs(0.5);
  const double d = rs.distance(kA, kB);
  // The positions' distance (the path is the straight line between them).
  EXPECT_NEAR(d, std::hypot(kB.x - kA.x, kB.y - kA.y), 1e-12);
  EXPECT_EQ(rs.cusps(kA, kB), 0);
  EXPECT_EQ(rs.firstSegment(kA, kB).direction, 1);
  EXPECT_EQ(rs.firstSegment(kA, kB).turn, 0);  // the rounding turn is no segment
  for (double step : {d, d / 3, d / 10}) {
    for (const PathSample& p : rs.sample(kA, kB, step)) EXPECT_EQ(p.direction, 1) << p.s;
  }
}

TEST(ReedsShepp, AReversalIsStillOne) {
  // The negative control: the same pose 5.7 cm behind is driven backwards.
  const ReedsShepp rs(0.5);
  const std::vector<PathSample> s = rs.sample(kB, kA, 0.01);
  ASSERT_GT(s.size(), 2u);
  for (const PathSample& p : s) EXPECT_EQ(p.direction, -1) << p.s;
  EXPECT_EQ(rs.cusps(kB, kA), 0);
  EXPECT_EQ(rs.firstSegment(kB, kA).direction, -1);
  // Forward, then back: a cusp.
  const Pose2 side{kA.x, kA.y + 0.3, kA.theta};
  EXPECT_GE(rs.cusps(kA, side), 1);
}

}  // namespace
}  // namespace mobman
