#include "mobman/planning/roadmap.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "support/test_scene.h"
#include "support/test_support.h"

namespace mobman {
namespace {

using ::testing::HasSubstr;

// Dense re-check: a fifth of the planner's own collision spacing.
constexpr double kDenseStep = 0.004;
// A stored edge length and a fresh Reeds-Shepp distance are the same
// computation: they may differ only by rounding.
constexpr double kSameComputation = 1e-12;

RoadmapOptions SmallOptions() {
  RoadmapOptions o;
  o.nodes = 300;
  o.seed = 11;
  return o;
}

const std::vector<std::pair<std::string, Pose2>> kLabels = {
    {"A", {1.0, 1.0, 0.0}}, {"B", {4.0, 3.0, 0.0}}, {"C", {6.0, 3.0, 0.0}}, {"D", {9.0, 5.0, 0.0}}};

Roadmap& SmallRoadmap() {
  static Roadmap map = Roadmap::Learn(testing::DoorwayScene(), testing::TablePlatformFootprint(),
                                      SmallOptions(), kLabels);
  return map;
}

bool DenselyFree(const Scene& scene, const Roadmap& map, const std::vector<Pose2>& waypoints) {
  for (size_t i = 0; i + 1 < waypoints.size(); ++i) {
    for (const auto& p : map.metric().sample(waypoints[i], waypoints[i + 1], kDenseStep)) {
      if (scene.staticCollision(Transform(map.footprint(), p.pose))) return false;
    }
  }
  return true;
}

TEST(Roadmap, LearnsLabelledNodesFirstAndConnectsTheRoom) {
  LearnSummary summary;
  const Roadmap map = Roadmap::Learn(testing::DoorwayScene(), testing::TablePlatformFootprint(),
                                     SmallOptions(), kLabels, &summary);
  EXPECT_TRUE(summary.complete);
  EXPECT_EQ(summary.nodes, 300);
  EXPECT_EQ(map.find("A"), 0);
  EXPECT_EQ(map.find("D"), 3);
  EXPECT_EQ(map.find("Z"), -1);
  for (const auto& e : map.edges()) {
    EXPECT_LT(e.a, e.b);
    EXPECT_NEAR(e.length, map.metric().distance(map.nodes()[e.a].pose, map.nodes()[e.b].pose),
                kSameComputation);
  }
}

TEST(Roadmap, SameSeedGrowsTheSameRoadmap) {
  const Roadmap a = Roadmap::Learn(testing::DoorwayScene(), testing::TablePlatformFootprint(),
                                   SmallOptions(), kLabels);
  ASSERT_EQ(a.nodes().size(), SmallRoadmap().nodes().size());
  ASSERT_EQ(a.edges().size(), SmallRoadmap().edges().size());
  for (size_t i = 0; i < a.nodes().size(); ++i) {
    EXPECT_EQ(a.nodes()[i].pose.x, SmallRoadmap().nodes()[i].pose.x);
    EXPECT_EQ(a.nodes()[i].pose.theta, SmallRoadmap().nodes()[i].pose.theta);
  }
}

TEST(Roadmap, RandomQueriesGiveCollisionFreePathsThroughTheDoor) {
  const Scene scene = testing::DoorwayScene();
  Roadmap& map = SmallRoadmap();
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> left(0.5, 4.4), right(5.6, 9.5), y(0.5, 5.5),
      th(-M_PI, M_PI);
  int solved = 0, tried = 0;
  while (tried < 20) {
    const Pose2 a{left(gen), y(gen), th(gen)}, b{right(gen), y(gen), th(gen)};
    if (scene.staticCollision(Transform(map.footprint(), a)) ||
        scene.staticCollision(Transform(map.footprint(), b))) {
      continue;
    }
    ++tried;
    const RoadmapQuery q = map.query(scene, a, b);
    if (!q.solved()) continue;
    ++solved;
    EXPECT_EQ(q.nodes.front(), RoadmapQuery::kStart);
    EXPECT_EQ(q.nodes.back(), RoadmapQuery::kGoal);
    EXPECT_TRUE(DenselyFree(scene, map, q.waypoints)) << "query " << tried;
    // The Reeds-Shepp length is at least the straight line; every path must
    // pass the doorway (x = 5, 2.5 < y < 3.5).
    EXPECT_GE(q.length, (a.position() - b.position()).norm());
    const auto smooth = map.smooth(scene, q.waypoints, 0.05);
    std::vector<Pose2> poses;
    for (const auto& s : smooth) poses.push_back(s.pose);
    EXPECT_TRUE(DenselyFree(scene, map, {poses.front(), poses.front()}));
    bool crossed = false;
    for (size_t k = 0; k + 1 < poses.size(); ++k) {
      EXPECT_FALSE(scene.staticCollision(Transform(map.footprint(), poses[k])));
      if ((poses[k].x - 5.0) * (poses[k + 1].x - 5.0) <= 0) {
        crossed = true;
        EXPECT_GT(poses[k].y, 2.5);
        EXPECT_LT(poses[k].y, 3.5);
      }
    }
    EXPECT_TRUE(crossed);
    EXPECT_LE(smooth.back().s, q.length + 1e-9);  // shortcuts never lengthen the path
  }
  // 300 nodes in a 60 m^2 room with one door: nearly every query is solved.
  EXPECT_GE(solved, 18);
}

TEST(Roadmap, SavedAndReloadedAnswersIdentically) {
  const Scene scene = testing::DoorwayScene();
  const std::string path = ::testing::TempDir() + "/roadmap_test.json";
  SmallRoadmap().save(path);
  ASSERT_FALSE(std::filesystem::exists(path + ".partial"));
  Roadmap loaded = Roadmap::Load(path, scene);
  ASSERT_EQ(loaded.nodes().size(), SmallRoadmap().nodes().size());
  EXPECT_EQ(loaded.find("C"), SmallRoadmap().find("C"));
  const Pose2 a{1.0, 5.0, 0.3}, b{8.5, 1.0, -2.0};
  const RoadmapQuery q1 = SmallRoadmap().query(scene, a, b), q2 = loaded.query(scene, a, b);
  ASSERT_TRUE(q1.solved()) << q1.message;
  EXPECT_EQ(q1.nodes, q2.nodes);
  EXPECT_EQ(q1.length, q2.length);  // bit for bit: the file keeps 17 digits
}

TEST(Roadmap, InvalidatedEdgesAreAvoided) {
  const Scene scene = testing::DoorwayScene();
  Roadmap map = SmallRoadmap();
  const Pose2 a{1.0, 5.0, 0.3}, b{8.5, 1.0, -2.0};
  RoadmapQuery q = map.query(scene, a, b);
  ASSERT_TRUE(q.solved());
  // Block edges of the found path, one at a time, until none is left.
  for (int round = 0; round < 5 && q.solved(); ++round) {
    const auto old = q.nodes;
    int blocked_a = -1, blocked_b = -1;
    for (size_t k = 1; k + 2 < old.size(); ++k) {
      if (map.invalidate(old[k], old[k + 1])) {
        blocked_a = old[k];
        blocked_b = old[k + 1];
        break;
      }
    }
    if (blocked_a < 0) break;
    q = map.query(scene, a, b);
    for (size_t k = 1; k + 2 < q.nodes.size(); ++k) {
      const bool same = (q.nodes[k] == blocked_a && q.nodes[k + 1] == blocked_b) ||
                        (q.nodes[k] == blocked_b && q.nodes[k + 1] == blocked_a);
      EXPECT_FALSE(same) << "blocked edge " << blocked_a << "-" << blocked_b << " used";
    }
  }
  map.restoreAll();
  EXPECT_EQ(map.query(scene, a, b).nodes, SmallRoadmap().query(scene, a, b).nodes);
}

TEST(Roadmap, InvalidQueriesAreStatusesNotExceptions) {
  const Scene scene = testing::DoorwayScene();
  Roadmap map = SmallRoadmap();  // a copy: the lazy re-check blocks edges
  RoadmapQuery q = map.query(scene, {5.0, 1.0, 0.0}, {8, 3, 0});
  EXPECT_EQ(q.status, RoadmapQuery::Status::kStartInvalid);
  EXPECT_THAT(q.message, HasSubstr("start (5, 1, 0) is outside the world or in collision"));
  q = map.query(scene, {1, 1, 0}, {20, 3, 0});
  EXPECT_EQ(q.status, RoadmapQuery::Status::kGoalInvalid);
  // A goal boxed in by a ring of obstacles added after learning.
  Scene boxed = scene;
  boxed.obstacles.push_back(
      {"cage_s", {{7, 2}, {9, 2}, {9, 2.2}, {7, 2.2}}, Eigen::Vector2d::Zero(), 0});
  boxed.obstacles.push_back(
      {"cage_n", {{7, 3.8}, {9, 3.8}, {9, 4}, {7, 4}}, Eigen::Vector2d::Zero(), 0});
  boxed.obstacles.push_back(
      {"cage_w", {{7, 2}, {7.2, 2}, {7.2, 4}, {7, 4}}, Eigen::Vector2d::Zero(), 0});
  boxed.obstacles.push_back(
      {"cage_e", {{8.8, 2}, {9, 2}, {9, 4}, {8.8, 4}}, Eigen::Vector2d::Zero(), 0});
  // The goal joins the nodes inside the cage, whose edges out are found
  // blocked by the lazy re-check: no path, or no connection at all.
  q = map.query(boxed, {1, 1, 0}, {8, 3, 0});
  EXPECT_TRUE(q.status == RoadmapQuery::Status::kNoPath ||
              q.status == RoadmapQuery::Status::kGoalUnconnected)
      << q.message;
  int blocked = 0;
  for (const auto& e : map.edges()) blocked += e.blocked;
  EXPECT_GT(blocked, 0);
  // The same query in the learned world still succeeds once the flags are cleared.
  map.restoreAll();
  EXPECT_TRUE(map.query(scene, {1, 1, 0}, {8, 3, 0}).solved());
}

TEST(Roadmap, LoadRejectsOtherWorldsAndMalformedFiles) {
  const std::string path = ::testing::TempDir() + "/roadmap_other.json";
  SmallRoadmap().save(path);
  EXPECT_THAT(testing::InputErrorOf([&] { Roadmap::Load(path, testing::DoorwayScene(1.2)); }),
              HasSubstr("learned for a different world"));
  { std::ofstream(path) << "{\"format\": \"mobman roadmap\", \"version\": 1}"; }
  EXPECT_THAT(testing::InputErrorOf([&] { Roadmap::Load(path, testing::DoorwayScene()); }),
              HasSubstr("missing or malformed field"));
  { std::ofstream(path) << "[1, 2"; }
  EXPECT_THAT(testing::InputErrorOf([&] { Roadmap::Load(path, testing::DoorwayScene()); }),
              HasSubstr("not valid JSON"));
  RoadmapOptions o;
  o.nodes = 1;
  EXPECT_THAT(testing::InputErrorOf([&] { o.validate(); }),
              HasSubstr("roadmap.nodes = 1, must be >= 2"));
  EXPECT_THAT(testing::InputErrorOf([&] {
                Roadmap::Learn(testing::DoorwayScene(), testing::TablePlatformFootprint(),
                               SmallOptions(), {{"A", {5.0, 1.0, 0.0}}});
              }),
              HasSubstr("labelled node 'A' at (5, 1, 0) is outside the world, in collision"));
}

}  // namespace
}  // namespace mobman
