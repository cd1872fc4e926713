#include "mobman/planning/elastic_band.h"

#include <gtest/gtest.h>

#include <random>

#include "mobman/model/robot_description.h"
#include "support/test_scene.h"

namespace mobman {
namespace {

constexpr double kRho = 0.5;  // turning radius of the tests [m]

ElasticBand MakeBand() {
  return ElasticBand(ElasticBandOptions{}, testing::TablePlatformFootprint(), kRho);
}

// Every consecutive pair of bubbles overlaps (the band is connected).
void ExpectConnected(const ElasticBand& band) {
  const auto& b = band.bubbles();
  for (size_t i = 0; i + 1 < b.size(); ++i) {
    EXPECT_LT(band.metric().distance(b[i].pose, b[i + 1].pose), b[i].radius + b[i + 1].radius)
        << "bubbles " << i << " and " << i + 1;
  }
}

TEST(ElasticBand, BubblesAreFreeBallsInTheReedsSheppMetric) {
  const Scene scene = testing::DoorwayScene();
  const Polygon fp = testing::TablePlatformFootprint();
  ElasticBand band = MakeBand();
  BandObstacles obstacles{&scene, {}};
  ASSERT_TRUE(band.reset({3.5, 2.0, 0.3}, {6.5, 4.0, 0.0}, obstacles));
  ExpectConnected(band);
  // Seeded poses inside each bubble, reached by Reeds-Shepp paths from its
  // centre: every pose on those paths must be free.
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0;
  for (const auto& b : band.bubbles()) {
    for (int k = 0; k < 40; ++k) {
      const Pose2 q{b.pose.x + b.radius * u(gen), b.pose.y + b.radius * u(gen),
                    b.pose.theta + b.radius / kRho * u(gen)};
      if (band.metric().distance(b.pose, q) >= b.radius) continue;
      for (const auto& s : band.metric().sample(b.pose, q, 0.002)) {
        EXPECT_FALSE(scene.staticCollision(Transform(fp, s.pose)));
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 50);  // enough poses inside the balls for the check to mean something
}

TEST(ElasticBand, ContractsTowardTheShortestPathInFreeSpace) {
  Scene empty;
  empty.bounds_min = {-10, -10};
  empty.bounds_max = {10, 10};
  ElasticBand band = MakeBand();
  BandObstacles obstacles{&empty, {}};
  // A detour: lay the band through a waypoint off the line, as one path.
  ASSERT_TRUE(band.reset({0, 0, 0}, {4, 0, 0}, obstacles));
  const double straight = band.length();
  EXPECT_NEAR(straight, 4.0, 0.01);  // already the straight segment
  // Push the interior sideways with echoes, then remove them: it contracts back.
  BandObstacles pushed{&empty, {{2.0, -0.3}, {1.5, -0.3}, {2.5, -0.3}}};
  for (int k = 0; k < 40; ++k) ASSERT_TRUE(band.update({0, 0, 0}, pushed, 1.0));
  const double bent = band.length();
  EXPECT_GT(bent, straight + 0.01);
  for (int k = 0; k < 200; ++k) ASSERT_TRUE(band.update({0, 0, 0}, obstacles, 1.0));
  EXPECT_LT(band.length(), bent);
  EXPECT_NEAR(band.length(), straight, 0.02);  // within 2 cm of the straight line
  ExpectConnected(band);
}

TEST(ElasticBand, AnObstacleAcrossTheBandSeparatesIt) {
  const Scene scene = testing::DoorwayScene();
  ElasticBand band = MakeBand();
  ASSERT_TRUE(band.reset({3.5, 3.0, 0.0}, {6.5, 3.0, 0.0}, {&scene, {}}));
  // A row of echoes filling the doorway: no bubble fits through.
  BandObstacles blocked{&scene, {}};
  for (double y = 2.5; y <= 3.5; y += 0.05) blocked.echoes_W.emplace_back(5.0, y);
  EXPECT_FALSE(band.update({3.5, 3.0, 0.0}, blocked, 1.0));
  EXPECT_TRUE(band.separated());
  EXPECT_NE(band.reason().find("gap between bubbles"), std::string::npos) << band.reason();
}

TEST(ElasticBand, ValidationNamesTheField) {
  ElasticBandOptions o;
  o.min_radius = 0;
  try {
    o.validate();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "Invalid option: band.min_radius = 0, must be > 0 [m]");
  }
}

}  // namespace
}  // namespace mobman
