// The navigation supervisor: a sensor that returns garbage stops the
// platform and then the run; the metrics of the footprint.
#include "mobman/planning/navigation_supervisor.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/test_scene.h"

namespace mobman {
namespace {

using ::testing::HasSubstr;

Roadmap DoorwayRoadmap() {
  RoadmapOptions o;
  o.nodes = 300;
  o.seed = 2;
  return Roadmap::Learn(testing::DoorwayScene(), testing::TablePlatformFootprint(), o, {});
}

std::unique_ptr<LocalPlanner> Fuzzy() {
  return std::make_unique<FuzzyBandPlanner>(FuzzyBandOptions{}, PlatformLimits{},
                                            testing::TablePlatformFootprint());
}

// Drives the supervisor's commands exactly (a kinematic platform) until it
// finishes or t_max; returns the commands' speeds per tick.
std::vector<Eigen::Vector2d> Drive(NavigationSupervisor* sup, const Pose2& start, double dt,
                                   double t_max) {
  std::vector<Eigen::Vector2d> speeds;
  Pose2 pose = start;
  Eigen::Vector2d v = Eigen::Vector2d::Zero();
  for (int k = 0; k * dt <= t_max && !sup->finished(); ++k) {
    SupervisorInput in;
    in.t = k * dt;
    in.pose = pose;
    in.v = v[0];
    in.omega = v[1];
    const SupervisorCommand cmd = sup->tick(in);
    if (!cmd.platform) continue;
    v = cmd.platform_velocity;
    speeds.push_back(cmd.platform_velocity);
    pose.x += cmd.platform_velocity[0] * dt * std::cos(pose.theta);
    pose.y += cmd.platform_velocity[0] * dt * std::sin(pose.theta);
    pose.theta = WrapAngle(pose.theta + cmd.platform_velocity[1] * dt);
  }
  return speeds;
}

TEST(NavigationSupervisor, AGarbageSonarStopsThePlatformThenFailsTheRun) {
  const Scene scene = testing::DoorwayScene();
  Roadmap map = DoorwayRoadmap();
  auto local = Fuzzy();
  NavigationSupervisorOptions o;
  o.sonar_garbage_at = 2.0;
  o.sensor_timeout = 1.5;
  NavigationSupervisor sup(&map, scene, local.get(), NavigatorOptions{}, o);
  sup.start({1.5, 3.0, 0.0}, {8.5, 3.0, 0.0}, {});
  const std::vector<Eigen::Vector2d> speeds = Drive(&sup, {1.5, 3.0, 0.0}, o.dt, 20.0);
  ASSERT_EQ(sup.outcome(), SupervisorOutcome::kSensorFailed) << sup.message();
  // The last scan that was valid was before 2 s; the run fails once 1.5 s
  // passed without one, so by 2 + 1.5 + one scan period.
  EXPECT_THAT(sup.message(), HasSubstr("no valid sonar scan since t = "));
  const std::vector<NavigationEvent> events = sup.events();
  const auto kind = [&](const std::string& k) {
    return std::find_if(events.begin(), events.end(),
                        [&](const NavigationEvent& e) { return e.kind == k; });
  };
  ASSERT_NE(kind("sensor_invalid"), events.end());
  ASSERT_NE(kind("sensor_failed"), events.end());
  EXPECT_GE(kind("sensor_invalid")->t, 2.0);
  EXPECT_LE(kind("sensor_failed")->t, 2.0 + 1.5 + 0.25);
  // Driving before the fault, stopped (zero commands) after it.
  EXPECT_GT(speeds.front().norm() + speeds[20].norm(), 0.0);
  EXPECT_EQ(speeds.back().norm(), 0.0);
  EXPECT_FALSE(sup.reachedGoal());
}

TEST(NavigationSupervisor, WithoutAFaultItArrives) {
  const Scene scene = testing::DoorwayScene();
  Roadmap map = DoorwayRoadmap();
  auto local = Fuzzy();
  NavigationSupervisorOptions o;
  o.sensor_timeout = 1.5;
  NavigationSupervisor sup(&map, scene, local.get(), NavigatorOptions{}, o);
  sup.start({1.5, 3.0, 0.0}, {8.5, 3.0, 0.0}, {});
  Drive(&sup, {1.5, 3.0, 0.0}, o.dt, 200.0);
  EXPECT_EQ(sup.outcome(), SupervisorOutcome::kArrived) << sup.message();
  EXPECT_TRUE(sup.reachedGoal());
  EXPECT_GT(sup.plannerCycles(), 100);
}

TEST(NavigationSupervisor, StopEndsTheRunWithItsEvent) {
  const Scene scene = testing::DoorwayScene();
  Roadmap map = DoorwayRoadmap();
  auto local = Fuzzy();
  NavigationSupervisor sup(&map, scene, local.get(), NavigatorOptions{}, {});
  sup.start({1.5, 3.0, 0.0}, {8.5, 3.0, 0.0}, {});
  sup.stop(1.0, "controller_diverged", "the arm's tracking error exceeds its limit");
  EXPECT_TRUE(sup.finished());
  SupervisorInput in;
  in.t = 1.05;
  in.pose = {1.5, 3.0, 0.0};
  EXPECT_FALSE(sup.tick(in).platform);  // a stopped run commands nothing
  EXPECT_EQ(sup.events().back().kind, "controller_diverged");
}

TEST(FootprintMetrics, CountsContactsAndTheSmallestClearance) {
  const Scene scene = testing::DoorwayScene();
  const Polygon fp = testing::TablePlatformFootprint();
  FootprintMetrics m;
  // 0.25 m half-length: at x = 4.5 the footprint's front is 0.15 m from the wall.
  EXPECT_NEAR(m.record(scene, fp, {4.5, 1.0, 0.0}, 0.0), 4.9 - 4.75, 1e-9);
  EXPECT_EQ(m.collisions, 0);
  m.record(scene, fp, {4.8, 1.0, 0.0}, 0.1);  // into the wall
  EXPECT_EQ(m.collisions, 1);
  EXPECT_LE(m.min_clearance, 0.0);
}

}  // namespace
}  // namespace mobman
