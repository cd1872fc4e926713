#include "mobman/planning/navigator.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>

#include "mobman/planning/navigation_supervisor.h"
#include "support/test_scene.h"
#include "support/test_support.h"

namespace mobman {
namespace {

using ::testing::HasSubstr;

// The doorway world with an island in the right room: two corridors (below
// and above it, 1.5 m wide) lead to the goal on its east side.
Scene IslandScene() {
  Scene s = testing::DoorwayScene();
  s.obstacles.pop_back();  // no pillar
  s.obstacles.push_back(
      {"island", {{6.5, 1.5}, {8.5, 1.5}, {8.5, 4.5}, {6.5, 4.5}}, Eigen::Vector2d::Zero(), 0});
  return s;
}

const Pose2 kStart{1.5, 3.0, 0.0};
const Pose2 kGoal{9.3, 3.0, M_PI / 2};

Roadmap IslandRoadmap() {
  RoadmapOptions o;
  o.nodes = 400;
  o.seed = 4;
  return Roadmap::Learn(IslandScene(), testing::TablePlatformFootprint(), o,
                        {{"A", {3.0, 3.0, 0.0}}, {"B", {6.0, 3.0, 0.0}}});
}

KinematicRunOptions RunOptions() {
  KinematicRunOptions o;
  o.t_max = 300;  // the runs take 80-120 s of simulated time
  o.sonar.noise_sd = 0.01;
  return o;
}

std::unique_ptr<LocalPlanner> Fuzzy() {
  return std::make_unique<FuzzyBandPlanner>(FuzzyBandOptions{}, PlatformLimits{},
                                            testing::TablePlatformFootprint());
}

std::unique_ptr<LocalPlanner> Dwa() {
  return std::make_unique<DwaPlanner>(DwaOptions{}, PlatformLimits{},
                                      testing::TablePlatformFootprint());
}

// Lowest and highest y of the route's waypoints in the corridors' x range.
bool RouteBelowIsland(const RoadmapQuery& q) {
  for (const auto& w : q.waypoints) {
    if (w.x > 6.4 && w.x < 8.6) return w.y < 3.0;
  }
  return q.waypoints[q.waypoints.size() - 2].y < 3.0;
}

std::string Describe(const std::vector<NavigationEvent>& events) {
  std::string out;
  for (const auto& e : events) {
    out += std::to_string(e.t) + " " + e.kind + " " + e.node + ": " + e.detail + "\n";
  }
  return out;
}

void ExpectReachesGoalSafely(LocalPlanner* planner) {
  const Scene scene = IslandScene();
  Roadmap map = IslandRoadmap();
  const KinematicRun run =
      RunKinematic(&map, scene, planner, NavigatorOptions{}, RunOptions(), kStart, kGoal);
  ASSERT_TRUE(run.reached_goal) << ToString(run.final_state) << " at t = " << run.time << "\n"
                                << Describe(run.events);
  EXPECT_EQ(run.collisions, 0);
  EXPECT_GT(run.min_clearance, 0.0);
  const Pose2 end = run.samples.back().pose;
  EXPECT_LT((end.position() - kGoal.position()).norm(), PlatformLimits{}.arrive_tolerance);
  // The path is at least the straight line and the run ends by t_max.
  EXPECT_GT(run.path_length, (kGoal.position() - kStart.position()).norm());
  EXPECT_LT(run.time, RunOptions().t_max);
}

TEST(Navigator, FuzzyBandReachesTheGoalWithoutCollision) { ExpectReachesGoalSafely(Fuzzy().get()); }

TEST(Navigator, DynamicWindowReachesTheGoalWithoutCollision) {
  ExpectReachesGoalSafely(Dwa().get());
}

// Starting 0.7 m before the doorway with its back to it, the shortest
// Reeds-Shepp band reverses through it. The tracker turns on the spot instead and
// crosses the doorway forwards; the negative control (turn_on_spot off)
// drives the band's reverse stretch through the doorway.
TEST(Navigator, TheTrackerCrossesADoorwayWithoutReversing) {
  const Scene scene = testing::DoorwayScene();
  RoadmapOptions ro;
  ro.nodes = 300;
  ro.seed = 11;
  const Pose2 start{4.2, 3.0, M_PI}, goal{8.0, 3.0, 0.0};
  auto run = [&](bool turn_on_spot) {
    Roadmap map = Roadmap::Learn(scene, testing::TablePlatformFootprint(), ro, {});
    FuzzyBandOptions fo;
    fo.turn_on_spot = turn_on_spot;
    FuzzyBandPlanner planner(fo, PlatformLimits{}, testing::TablePlatformFootprint());
    return RunKinematic(&map, scene, &planner, NavigatorOptions{}, RunOptions(), start, goal);
  };
  // Backwards through the doorway's 0.2 m either side of the wall (x 4.9-5.1).
  auto reverse_in_doorway = [](const KinematicRun& r) {
    double d = 0.0;
    for (size_t k = 1; k < r.samples.size(); ++k) {
      const KinematicSample& s = r.samples[k];
      if (s.v < -1e-3 && std::abs(s.pose.x - 5.0) < 0.7) {
        d += (s.pose.position() - r.samples[k - 1].pose.position()).norm();
      }
    }
    return d;
  };
  const KinematicRun forward = run(true);
  ASSERT_TRUE(forward.reached_goal) << Describe(forward.events);
  EXPECT_EQ(forward.collisions, 0);
  double least_v = 0.0;
  for (const auto& s : forward.samples) least_v = std::min(least_v, s.v);
  EXPECT_GE(least_v, 0.0);  // not a single backward command
  EXPECT_EQ(reverse_in_doorway(forward), 0.0);
  const KinematicRun manoeuvre = run(false);
  // The band's reverse stretch: more than 1 m of the 1.4 m band of x.
  EXPECT_GT(reverse_in_doorway(manoeuvre), 1.0) << Describe(manoeuvre.events);
}

TEST(Navigator, ABandCutByAMovingObstacleSendsTheRobotBackAndReroutes) {
  Scene scene = IslandScene();
  Roadmap map = IslandRoadmap();
  const RoadmapQuery first = Roadmap(map).query(scene, kStart, kGoal);
  ASSERT_TRUE(first.solved());
  // A barrier slides into the corridor the first route takes (from outside
  // the world) and stays there: the map does not know it, the sonar sees it.
  const bool below = RouteBelowIsland(first);
  MovingObstacle barrier;
  barrier.name = "barrier";
  barrier.footprint_B = {{-0.2, -0.8}, {0.2, -0.8}, {0.2, 0.8}, {-0.2, 0.8}};
  barrier.times = {0.0, 6.0};
  barrier.poses = below ? std::vector<Pose2>{{7.5, -2.0, 0}, {7.5, 0.75, 0}}
                        : std::vector<Pose2>{{7.5, 8.0, 0}, {7.5, 5.25, 0}};
  scene.moving.push_back(barrier);
  auto planner = Fuzzy();
  const KinematicRun run =
      RunKinematic(&map, scene, planner.get(), NavigatorOptions{}, RunOptions(), kStart, kGoal);
  std::vector<std::string> kinds;
  for (const auto& e : run.events) kinds.push_back(e.kind);
  ASSERT_TRUE(run.reached_goal) << ToString(run.final_state) << "\n" << Describe(run.events);
  EXPECT_EQ(run.collisions, 0);
  // The first separation is followed by the return to the leg's first node
  // and a replanning from it.
  size_t cut = 0;
  while (cut < run.events.size() && run.events[cut].kind != "band_separated") ++cut;
  ASSERT_LT(cut + 3, run.events.size()) << ::testing::PrintToString(kinds);
  EXPECT_EQ(run.events[cut + 1].kind, "return_to_node");
  EXPECT_EQ(run.events[cut + 2].kind, "node_reached");
  EXPECT_EQ(run.events[cut + 2].node, run.events[cut + 1].node);
  EXPECT_EQ(run.events[cut + 3].kind, "replanned");
  // The other corridor stays open past the remembered echo: nothing is
  // forgotten (the negative control of the test below).
  EXPECT_THAT(kinds, ::testing::Not(::testing::Contains("forgot")));
  // The route that reached the goal takes the other corridor.
  ASSERT_GE(run.routes.size(), 2u);
  EXPECT_NE(RouteBelowIsland(run.routes.back()), below) << Describe(run.events);
  EXPECT_EQ(run.events.back().kind, "goal_reached");
}

// At the goal the platform turns on the spot to the goal's heading (the
// last leg heads straight for the goal's position, free_headings): it ends
// within heading_tolerance of it. The negative control, a tolerance of pi
// (no turn), ends facing the way it came, about pi/2 off kGoal's heading.
TEST(Navigator, AtTheGoalThePlatformTurnsToTheGoalsHeading) {
  const Scene scene = IslandScene();
  auto heading_error = [&](double tolerance) {
    Roadmap map = IslandRoadmap();
    NavigatorOptions no;
    no.heading_tolerance = tolerance;
    auto planner = Fuzzy();
    const KinematicRun run =
        RunKinematic(&map, scene, planner.get(), no, RunOptions(), kStart, kGoal);
    EXPECT_TRUE(run.reached_goal) << Describe(run.events);
    EXPECT_EQ(run.events.back().kind, "goal_reached");
    EXPECT_THAT(run.events.back().detail, ::testing::Not(HasSubstr("blocked")));
    return std::abs(WrapAngle(run.samples.back().pose.theta - kGoal.theta));
  };
  // The last sample is one step of at most max_yaw_rate * dt past the check.
  const double slack = PlatformLimits{}.max_yaw_rate * RunOptions().dt;
  EXPECT_LE(heading_error(NavigatorOptions{}.heading_tolerance),
            NavigatorOptions{}.heading_tolerance + slack);
  EXPECT_GT(heading_error(M_PI), 0.5);
}

// A trolley stands in the doorway, the only way to the goal, when the robot
// comes, and leaves later. The band is cut there; the echo remembered in the
// doorway closes every route, so after its return the robot forgets what it
// sensed ("forgot"), replans the same way and, the trolley gone, arrives
// (it forgets and looks again every hold_time until then). Its negative
// control is the barrier in one corridor (the test above): the echo leaves
// the other corridor open, and nothing is forgotten.
TEST(Navigator, WhenWhatItSensedClosesEveryWayTheRobotForgetsItAndLooksAgain) {
  Scene scene = IslandScene();
  MovingObstacle trolley;
  trolley.name = "trolley";
  trolley.radius = 0.3;
  trolley.times = {0.0, 14.0, 20.0};
  trolley.poses = {{5.5, 3.0, 0}, {5.5, 3.0, 0}, {5.5, 9.5, 0}};
  scene.moving.push_back(trolley);
  Roadmap map = IslandRoadmap();
  auto planner = Fuzzy();
  const KinematicRun r =
      RunKinematic(&map, scene, planner.get(), NavigatorOptions{}, RunOptions(), kStart, kGoal);
  std::vector<std::string> kinds;
  for (const auto& e : r.events) kinds.push_back(e.kind);
  ASSERT_TRUE(r.reached_goal) << ToString(r.final_state) << "\n" << Describe(r.events);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_THAT(kinds, ::testing::Contains("forgot")) << Describe(r.events);
  size_t forgot = 0;
  while (kinds[forgot] != "forgot") ++forgot;
  ASSERT_GT(forgot, 2u);
  EXPECT_EQ(kinds[forgot - 1], "node_reached");  // back at the leg's first node
  ASSERT_LT(forgot + 1, kinds.size());
  EXPECT_EQ(kinds[forgot + 1], "replanned");
  // The trolley leaves at 14 s: the robot drives on only after that.
  EXPECT_GT(r.events.back().t, 14.0);
}

// The way back blocked too: a trolley stops in the doorway ahead (the band
// is cut) and a second one behind the robot, on the leg's first node. The
// robot holds, tries the return again every hold_time, and after
// max_return_retries gives up ("no_path": the way back stayed blocked),
// without touching either. Its negative control, the second trolley away,
// gets back to the node (node_reached "returned").
TEST(Navigator, ABlockedWayBackIsTriedAgainAndThenGivenUp) {
  auto run = [](bool behind) {
    Scene scene = IslandScene();
    MovingObstacle ahead;
    ahead.name = "ahead";
    ahead.radius = 0.3;
    ahead.times = {0.0, 3.0, 5.0};
    ahead.poses = {{5.5, 9.5, 0}, {5.5, 9.5, 0}, {5.5, 3.0, 0}};
    scene.moving.push_back(ahead);
    if (behind) {
      MovingObstacle back = ahead;
      back.name = "behind";
      back.times = {0.0, 3.5, 5.5};
      back.poses = {{2.7, 9.5, 0}, {2.7, 9.5, 0}, {2.7, 3.0, 0}};
      scene.moving.push_back(back);
    }
    Roadmap map = IslandRoadmap();
    auto planner = Fuzzy();
    KinematicRunOptions ro = RunOptions();
    ro.t_max =
        30.0;  // the robot gives up at 17.4 s; without the second trolley it is back at 10.7 s
    return RunKinematic(&map, scene, planner.get(), NavigatorOptions{}, ro, kStart, kGoal);
  };
  auto kinds = [](const KinematicRun& r) {
    std::vector<std::string> k;
    for (const auto& e : r.events) k.push_back(e.kind);
    return k;
  };
  const KinematicRun blocked = run(true);
  EXPECT_EQ(blocked.final_state, Navigator::State::kFailed) << Describe(blocked.events);
  EXPECT_EQ(blocked.collisions, 0);
  const std::vector<std::string> k = kinds(blocked);
  auto at = std::find(k.begin(), k.end(), "return_blocked");
  ASSERT_NE(at, k.end()) << Describe(blocked.events);
  EXPECT_EQ(*(at - 1), "return_to_node");
  EXPECT_EQ(k.back(), "no_path");
  EXPECT_THAT(blocked.events.back().detail, HasSubstr("the way back stayed blocked"));
  // max_return_retries (5) held returns after the first, hold_time (2 s)
  // apart: it gives up 12 s after the way back was found blocked.
  const NavigatorOptions no;
  EXPECT_NEAR(blocked.events.back().t - blocked.events[at - k.begin()].t,
              (no.max_return_retries + 1) * no.hold_time, RunOptions().dt);
  EXPECT_THAT(k, ::testing::Not(::testing::Contains("replanned")));
  const KinematicRun free = run(false);
  const std::vector<std::string> kf = kinds(free);
  EXPECT_THAT(kf, ::testing::Not(::testing::Contains("return_blocked"))) << Describe(free.events);
  ASSERT_GE(free.events.size(), 5u);
  EXPECT_EQ(free.events[4].kind, "node_reached");
  EXPECT_EQ(free.events[4].detail, "returned");
}

TEST(Navigator, AnUnreachableGoalIsAStatus) {
  Scene scene = IslandScene();
  Roadmap map = IslandRoadmap();
  auto planner = Fuzzy();
  // The goal inside the island: invalid, reported as an event, no exception.
  const KinematicRun run = RunKinematic(&map, scene, planner.get(), NavigatorOptions{},
                                        RunOptions(), kStart, {7.5, 3.0, 0.0});
  EXPECT_EQ(run.final_state, Navigator::State::kFailed);
  ASSERT_FALSE(run.events.empty());
  EXPECT_EQ(run.events.front().kind, "no_path");
  EXPECT_THAT(run.events.front().detail, HasSubstr("goal (7.5, 3, 0) is outside the world"));
}

TEST(Navigator, RuleFileWithoutThePlannersVariablesIsRefused) {
  const std::string path = ::testing::TempDir() + "/two_inputs.fll";
  std::ofstream(path) << "Engine: e\nInputVariable: d_v\n  range: -1 1\n  term: A Triangle -1 0 1\n"
                         "OutputVariable: F_v\n  range: 0 1\n  term: Z Constant 0\n"
                         "RuleBlock: r\n  rule: if d_v is A then F_v is Z\n";
  FuzzyBandOptions o;
  o.rules = path;
  EXPECT_THAT(testing::InputErrorOf([&] {
                FuzzyBandPlanner(o, PlatformLimits{}, testing::TablePlatformFootprint());
              }),
              HasSubstr("needs exactly the inputs d_v, e_v, q_s and the outputs F_v, X_G"));
}

}  // namespace
}  // namespace mobman

namespace mobman {
namespace {

TEST(QueryVia, TheRoutePassesTheViaNodesInOrderOnce) {
  const Scene scene = IslandScene();
  Roadmap map = IslandRoadmap();
  const int a = map.find("A"), b = map.find("B");
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  // Through B first, then back to A: a detour a plain query never takes.
  const RoadmapQuery q = QueryVia(&map, scene, kStart, {b, a}, kGoal);
  ASSERT_TRUE(q.solved()) << q.message;
  EXPECT_EQ(q.nodes.front(), RoadmapQuery::kStart);
  EXPECT_EQ(q.nodes.back(), RoadmapQuery::kGoal);
  const auto at_b = std::find(q.nodes.begin(), q.nodes.end(), b);
  ASSERT_NE(at_b, q.nodes.end());
  EXPECT_NE(std::find(at_b, q.nodes.end(), a), q.nodes.end()) << "A after B";
  EXPECT_EQ(std::count(q.nodes.begin(), q.nodes.end(), a), 1);
  EXPECT_EQ(std::count(q.nodes.begin(), q.nodes.end(), b), 1);
  ASSERT_EQ(q.nodes.size(), q.waypoints.size());
  for (size_t k = 0; k + 1 < q.nodes.size(); ++k) EXPECT_NE(q.nodes[k], q.nodes[k + 1]) << k;
  // Longer than the direct route by at least the way back from B to A.
  const RoadmapQuery direct = map.query(scene, kStart, kGoal);
  ASSERT_TRUE(direct.solved());
  EXPECT_GT(q.length,
            direct.length +
                0.9 * (map.nodes()[b].pose.position() - map.nodes()[a].pose.position()).norm());
  EXPECT_THAT(q.message, HasSubstr("via 2 given"));
  // No via: the plain query.
  EXPECT_EQ(QueryVia(&map, scene, kStart, {}, kGoal).nodes, direct.nodes);
  EXPECT_THROW(QueryVia(&map, scene, kStart, {int(map.nodes().size())}, kGoal), InputError);
}

}  // namespace
}  // namespace mobman
