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

// A local planner that ignores the world: (v, omega) on every leg, always.
class Reckless : public LocalPlanner {
 public:
  Reckless(double v, double omega) : LocalPlanner(PlatformLimits{}), v_(v), omega_(omega) {}
  const char* name() const override { return "reckless"; }
  bool startLeg(const Pose2&, const Pose2&, const BandObstacles&,
                const std::vector<Pose2>&) override {
    return true;
  }
  LocalOutput step(const LocalInput&, const BandObstacles&, double) override {
    LocalOutput out;
    out.v = v_;
    out.omega = omega_;
    return out;
  }
  const std::string& reason() const override { return reason_; }

 private:
  double v_, omega_;
  std::string reason_;
};

// The platform driven kinematically by `command` (the supervisor's, or a
// raw constant one without it) for t_max; the true clearance at every tick.
FootprintMetrics DriveAt(const Scene& scene, NavigationSupervisor* sup, const Pose2& start,
                         const Eigen::Vector2d& raw, double t_max, long* stops = nullptr) {
  const Polygon fp = testing::TablePlatformFootprint();
  FootprintMetrics m;
  Pose2 pose = start;
  Eigen::Vector2d v = Eigen::Vector2d::Zero();
  const double dt = 0.05;
  for (int k = 0; k * dt <= t_max; ++k) {
    const double t = k * dt;
    m.record(scene, fp, pose, t);
    if (sup) {
      SupervisorInput in;
      in.t = t;
      in.pose = pose;
      in.v = v[0];
      in.omega = v[1];
      const SupervisorCommand cmd = sup->tick(in);
      if (sup->finished()) break;
      if (cmd.platform) v = cmd.platform_velocity;
    } else {
      v = raw;
    }
    pose.x += v[0] * dt * std::cos(pose.theta);
    pose.y += v[0] * dt * std::sin(pose.theta);
    pose.theta = WrapAngle(pose.theta + v[1] * dt);
  }
  if (sup && stops) *stops = sup->safetyStops();
  return m;
}

// The supervisor's safety governor (navigation_supervisor.h) under a local
// planner that drives straight at the south wall's corner (the doorway's
// jamb at (4.9 ... 5.1, 2.5)): the platform stops short of it, at every
// tick outside the map, whatever the planner asks.
TEST(NavigationSupervisor, TheGovernorStopsAPlatformDrivenAtAWallCornerBeforeContact) {
  const Scene scene = testing::DoorwayScene();
  Roadmap map = DoorwayRoadmap();
  // Its right front corner (y 2.6 - 0.17) aimed 0.07 m inside the jamb.
  const Pose2 start{3.0, 2.6, 0.0};
  for (double speed : {0.2, 0.5}) {
    Reckless local(speed, 0.0);
    NavigationSupervisor sup(&map, scene, &local, NavigatorOptions{}, {});
    sup.start(start, {8.5, 3.0, 0.0}, {});
    long stops = 0;
    const FootprintMetrics m = DriveAt(scene, &sup, start, {}, 15.0, &stops);
    EXPECT_EQ(m.collisions, 0) << speed;
    // Stopped within safety_margin (0.02 m), not far short: the governor
    // looks one period ahead (a step of speed x 0.05 s, at most 0.025 m).
    EXPECT_GT(m.min_clearance, 0.0) << speed;
    EXPECT_LT(m.min_clearance, 0.02 + speed * 0.05 + 1e-9) << speed;
    EXPECT_GT(stops, 0) << speed;
  }
  // Negative control: the same commands without the supervisor touch it.
  const FootprintMetrics raw = DriveAt(scene, nullptr, start, {0.5, 0.0}, 15.0);
  EXPECT_GT(raw.collisions, 0);
}

// A trolley crossing the platform's way (1 m long, moving north at
// 0.15 m/s), its long side toward the platform, which the planner drives at
// regardless: the governor sees it only through the sonar's echoes and stops
// the platform before its side; the trolley goes by, the platform goes on.
TEST(NavigationSupervisor, TheGovernorStopsAPlatformDrivenAtAMovingTrolleysSideBeforeContact) {
  Scene scene = testing::DoorwayScene();
  MovingObstacle trolley;
  trolley.name = "trolley";
  trolley.footprint_B = RectangleFootprint(0.4, 1.0, {0, 0}, 0.0);
  trolley.times = {0.0};
  trolley.poses = {{3.0, 0.6, 0.0}};
  trolley.velocity = {0.0, 0.15};
  scene.moving.push_back(trolley);
  Roadmap map = DoorwayRoadmap();
  const Pose2 start{1.0, 1.0, 0.0};
  Reckless local(0.4, 0.0);
  NavigationSupervisor sup(&map, scene, &local, NavigatorOptions{}, {});
  sup.start(start, {8.5, 3.0, 0.0}, {});
  long stops = 0;
  const FootprintMetrics m = DriveAt(scene, &sup, start, {}, 12.0, &stops);
  EXPECT_EQ(m.collisions, 0);
  EXPECT_GT(m.min_clearance, 0.0);
  EXPECT_GT(stops, 0);
  // Negative control: without the supervisor the platform meets the side.
  const FootprintMetrics raw = DriveAt(scene, nullptr, start, {0.4, 0.0}, 12.0);
  EXPECT_GT(raw.collisions, 0);
}

}  // namespace
}  // namespace mobman
