#include "mobman/planning/cooperative.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "mobman/model/plant.h"
#include "mobman/planning/arm_clearance.h"
#include "mobman/planning/multibody_stability.h"
#include "support/test_scene.h"
#include "support/test_support.h"

namespace mobman {
namespace {

// Sums of products of metre-sized numbers.
constexpr double kTol = 1e-12;

const StabilityModel& Model() {
  static const StabilityModel m(testing::DefaultRobot());
  return m;
}

Eigen::VectorXd Travel() {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(5);
  q.head(3) << 0.0, 0.2, 1.2;
  return q;
}

TEST(StabilityModel, ZmpIsTheCentreOfMassAtRestAndMovesBackUnderAcceleration) {
  const Eigen::VectorXd q = Travel();
  const Eigen::Vector3d c = Model().centerOfMass(q);
  Eigen::Vector2d zmp0, zmp1;
  const double m0 = Model().margin(q, Eigen::Vector2d::Zero(), &zmp0);
  EXPECT_NEAR((zmp0 - c.head<2>()).norm(), 0.0, kTol);
  EXPECT_GT(m0, 0.0);  // the travel pose is stable at rest
  const double m1 = Model().margin(q, Eigen::Vector2d(20.0, 0.0), &zmp1);
  EXPECT_NEAR(zmp1.x(), zmp0.x() - c.z() / 9.80665 * 20.0, kTol);  // cart-table model
  EXPECT_NEAR(zmp1.y(), zmp0.y(), kTol);
  EXPECT_LT(m1, m0);  // 2 g forward: the ZMP nears the back edge
  // The platform's 100 kg dominate: the centre of mass is near its own.
  EXPECT_GT(c.z(), 0.0);
}

TEST(StabilityModel, NormalisedStabilityIsZeroAtTheReferenceAndSignedBySide) {
  const Eigen::VectorXd q = Travel();
  const double ref = Model().margin(q, Eigen::Vector2d::Zero());
  EXPECT_NEAR(Model().normalisedStability(q, Eigen::Vector2d::Zero(), ref), 0.0, kTol);
  // Accelerating to the left (+y) throws the ZMP to the right: positive.
  EXPECT_GT(Model().normalisedStability(q, Eigen::Vector2d(0.0, 3.0), ref), 0.0);
  EXPECT_LT(Model().normalisedStability(q, Eigen::Vector2d(0.0, -3.0), ref), 0.0);
  // Accelerating forward throws it back: negative (the paper's BC side).
  EXPECT_LT(Model().normalisedStability(q, Eigen::Vector2d(20.0, 0.0), ref), 0.0);
}

TEST(PlatformGoalForTask, PutsTheTaskAtTheReachInFrontOfTheArmBase) {
  const Eigen::Vector3d task(4.0, 2.0, 0.6);
  const double heading = 0.7, reach = 0.35;
  const Pose2 p = PlatformGoalForTask(Model(), task, heading, reach);
  const Eigen::Vector3d b = Model().armBase().translation();
  const Eigen::Vector2d base_W = p.toWorld({b.x(), b.y()});
  EXPECT_NEAR((task.head<2>() - base_W).norm(), reach, kTol);
  EXPECT_NEAR(std::atan2(task.y() - base_W.y(), task.x() - base_W.x()), heading, kTol);
}

TEST(CooperativePlanner, ArmHoldsItsTravelPoseWithTheStabilityConstraint) {
  const Scene scene = testing::DoorwayScene();
  const Polygon fp = testing::TablePlatformFootprint();
  RoadmapOptions ro;
  ro.nodes = 300;
  ro.seed = 11;
  Roadmap map = Roadmap::Learn(scene, fp, ro, {});
  PlatformLimits limits;
  limits.max_accel = 2.0;  // brisk: the constraint has something to do
  FuzzyBandPlanner band(FuzzyBandOptions{}, limits, fp);
  Navigator nav(&map, &scene, &band, NavigatorOptions{});
  CooperativeOptions co;
  co.min_margin = 0.145;  // just under the rest margin (0.154 m): turns must be gentle
  CooperativePlanner coop(Model(), co, &nav);
  UltrasonicOptions so;
  so.noise_sd = 0.0;
  UltrasonicRing ring(so, fp);
  const Pose2 start{1.5, 2.0, 0.0}, goal{8.5, 3.0, 0.0};
  Pose2 pose = start;
  double v = 0, w = 0;
  Eigen::VectorXd q = coop.options().travel_pose;
  Eigen::VectorXd task = q;
  task.head(3) << 0.0, 0.8, 0.9;  // reaching forward
  UltrasonicScan scan = ring.measure(scene, pose, 0.0);
  BandObstacles obstacles{&scene, ring.unknownEchoes(scan, scene, pose, 0.05)};
  ASSERT_TRUE(nav.start(start, goal, 0.0, obstacles).solved());
  const double dt = 0.05;
  std::set<std::string> modes;
  double min_margin = 1e9;
  bool limited = false;
  for (int k = 0; k < 6000 && nav.state() != Navigator::State::kArrived; ++k) {
    const double t = k * dt;
    if (ring.due(t)) {
      scan = ring.measure(scene, pose, t);
      obstacles.echoes_W = ring.unknownEchoes(scan, scene, pose, 0.05);
    }
    LocalInput in;
    in.t = t;
    in.pose = pose;
    in.v = v;
    in.omega = w;
    in.scan = &scan;
    const CooperativeStep s = coop.step(in, obstacles, dt, q, task);
    modes.insert(s.arm_mode);
    limited = limited || s.limited;
    min_margin = std::min(min_margin, s.margin);
    if (s.arm_mode != "task") {
      const Eigen::VectorXd& base =
          s.arm_mode == "narrow" ? coop.options().narrow_pose : coop.options().travel_pose;
      // While driving only the waist and the shoulder are corrected (Fig. 15).
      for (int j = 2; j < 5; ++j) EXPECT_EQ(s.arm_target[j], base[j]) << "joint " << j;
    }
    q += (s.arm_target - q) * std::min(1.0, dt / 0.3);  // a servo with a 0.3 s lag
    v = s.platform.v;
    w = s.platform.omega;
    pose.x += v * std::cos(pose.theta) * dt;
    pose.y += v * std::sin(pose.theta) * dt;
    pose.theta = WrapAngle(pose.theta + w * dt);
    EXPECT_FALSE(scene.staticCollision(Transform(fp, pose)));
  }
  ASSERT_EQ(nav.state(), Navigator::State::kArrived)
      << ToString(nav.state()) << " at (" << pose.x << ", " << pose.y << ")"
      << (nav.events().empty()
              ? ""
              : ", last event: " + nav.events().back().kind + " " + nav.events().back().detail);
  EXPECT_TRUE(modes.count("travel"));
  EXPECT_TRUE(modes.count("narrow"));  // the doorway
  // The constraint holds the predicted margin (a bisection to 1e-9 of the
  // command's change: 1 mm spares it).
  EXPECT_GE(min_margin, co.min_margin - 1e-3);
  EXPECT_TRUE(limited);  // the fuzzy commands ask for more than that margin allows
}

}  // namespace
}  // namespace mobman

namespace mobman {
namespace {

// The planner's lumped quasi-static ZMP against the plant's (Simbody, the
// foundation's stability margin) at rest, over seeded arm configurations.
TEST(StabilityModel, AgreesWithThePlantsZmpAtRest) {
  Plant plant(testing::DefaultRobot());
  SimTK::State s = plant.defaultState();
  std::mt19937 gen(8);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd qa = testing::RandomArmConfiguration(testing::DefaultRobot(), gen);
    Eigen::VectorXd q(3 + qa.size());
    q << 0.0, 0.0, 0.0, qa;
    plant.setConfiguration(s, q);
    const ZmpReport z = plant.zmp(s, Eigen::VectorXd::Zero(plant.numSpeeds()));
    Eigen::Vector2d zmp_B;
    const double margin = Model().margin(qa, Eigen::Vector2d::Zero(), &zmp_B);
    // The plant's 1 g rotor bodies sit on the joint axes, the lumped model
    // counts them in their carriers: measured differences up to 1e-5 m; 0.1
    // mm is far below what the planner acts on.
    EXPECT_NEAR(zmp_B.x(), z.zmp.x(), 1e-4) << "trial " << trial;
    EXPECT_NEAR(zmp_B.y(), z.zmp.y(), 1e-4) << "trial " << trial;
    EXPECT_NEAR(margin, z.stability_margin, 1e-4) << "trial " << trial;
  }
}

}  // namespace
}  // namespace mobman

namespace mobman {
namespace {

TEST(CooperativePlanner, AMarginFunctionReplacesTheLumpedModelInTheConstraint) {
  const Scene scene = testing::DoorwayScene();
  const Polygon fp = testing::TablePlatformFootprint();
  RoadmapOptions ro;
  ro.nodes = 150;
  Roadmap map = Roadmap::Learn(scene, fp, ro, {});
  FuzzyBandPlanner band(FuzzyBandOptions{}, PlatformLimits{}, fp);
  Navigator nav(&map, &scene, &band, NavigatorOptions{});
  CooperativePlanner coop(Model(), CooperativeOptions{}, &nav);
  // A margin that is never enough: no change of speed may be commanded.
  coop.setMarginFunction([](const StabilityQuery&) { return StabilityEstimate{-1.0, {}}; });
  ASSERT_TRUE(nav.start({1.5, 2.0, 0.0}, {3.5, 2.0, 0.0}, 0.0, {&scene, {}}).solved());
  LocalInput in;
  in.v = 0.1;
  in.pose = {1.5, 2.0, 0.0};
  const CooperativeStep s =
      coop.step(in, {&scene, {}}, 0.05, coop.options().travel_pose, coop.options().travel_pose);
  EXPECT_TRUE(s.limited);
  EXPECT_EQ(s.platform.v, in.v);
  EXPECT_EQ(s.platform.omega, in.omega);
}

}  // namespace
}  // namespace mobman

namespace mobman {
namespace {

// The multibody model with the true parameters (the description's arm
// through its standard parameters and back, a 0.8 kg payload) against the
// plant's own ZMP: at rest (quasi-static) and in motion, with the plant's
// forward-dynamics accelerations given to the planner as the commanded ones.
TEST(MultibodyStabilityModel, WithTheTrueParametersIsThePlantsZmpAtRestAndInMotion) {
  const RobotDescription& robot = testing::DefaultRobot();
  const double payload = 0.8;
  const ArmStructure arm = BuildArmStructure(robot);
  const MultibodyStabilityModel planner(
      WithStandardParameters(robot, arm, StandardParameters(robot, arm, payload)));
  PlantOptions po;
  po.payload_mass = payload;
  Plant plant(robot, po);
  const int n = plant.numArmJoints();
  std::mt19937 gen(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double largest_motion_effect = 0.0;
  for (int trial = 0; trial < 8; ++trial) {
    SimTK::State s = plant.defaultState();
    Eigen::VectorXd q(3 + n);
    q << 5.0 * u(gen), 3.0 * u(gen), M_PI * u(gen), testing::RandomArmConfiguration(robot, gen);
    plant.setConfiguration(s, q);
    const bool moving = trial % 2 == 1;
    Eigen::VectorXd nu = Eigen::VectorXd::Zero(2 + n);
    if (moving) {
      nu[0] = 0.4 * u(gen);
      nu[1] = 0.8 * u(gen);
      for (int i = 0; i < n; ++i) nu[2 + i] = 1.0 * u(gen);
      Eigen::VectorXd currents(plant.numMotors());
      for (int i = 0; i < currents.size(); ++i) currents[i] = 1.5 * u(gen);
      plant.setCurrents(s, currents);
    }
    plant.setSpeeds(s, nu);
    Eigen::VectorXd nudot = Eigen::VectorXd::Zero(2 + n);
    ZmpReport truth;
    if (moving) {
      nudot = plant.forwardDynamics(s);
      truth = plant.zmp(s);  // the plant's own accelerations
    } else {
      truth = plant.zmp(s, nudot);
    }
    StabilityQuery query;
    query.q_arm = q.tail(n);
    query.qd_arm = nu.tail(n);
    query.qdd_arm = nudot.tail(n);
    query.v = nu[0];
    query.omega = nu[1];
    query.vdot = nudot[0];
    query.omegadot = nudot[1];
    const StabilityEstimate e = planner.evaluate(query);
    // The truth in the platform frame: B's origin at (x, y), heading theta.
    const Eigen::Vector2d d = truth.zmp - q.head<2>();
    const double c = std::cos(q[2]), sn = std::sin(q[2]);
    const Eigen::Vector2d zmp_B(c * d.x() + sn * d.y(), -sn * d.x() + c * d.y());
    // The same Simbody code on the same mass distribution: only rounding
    // (the round trip of the parameters, a different pose) separates them,
    // 1e-9 m is many orders above it and far below any margin that matters.
    EXPECT_NEAR(e.margin, truth.stability_margin, 1e-9) << "trial " << trial;
    EXPECT_NEAR((e.zmp_B - zmp_B).norm(), 0.0, 1e-9) << "trial " << trial;
    if (moving) {
      StabilityQuery still;
      still.q_arm = query.q_arm;
      largest_motion_effect =
          std::max(largest_motion_effect, std::abs(planner.evaluate(still).margin - e.margin));
    }
  }
  // The motion cases are real tests of the dynamic terms: they move the
  // ZMP by centimetres, not by rounding.
  EXPECT_GT(largest_motion_effect, 0.01);
}

// Negative control: the lumped model is not the plant's ZMP in motion (it
// ignores the arm's accelerations), so the agreement above is the multibody
// model's, not the test's.
TEST(MultibodyStabilityModel, TheLumpedModelDisagreesWithThePlantInMotion) {
  const RobotDescription& robot = testing::DefaultRobot();
  Plant plant(robot);
  const int n = plant.numArmJoints();
  SimTK::State s = plant.defaultState();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(3 + n);
  q.tail(n) << 0.3, 0.4, 0.8, 0.2, 0.0;
  plant.setConfiguration(s, q);
  Eigen::VectorXd nu = Eigen::VectorXd::Zero(2 + n);
  nu.tail(n) << 1.0, -0.8, 1.2, 0.5, 0.0;
  plant.setSpeeds(s, nu);
  Eigen::VectorXd nudot = Eigen::VectorXd::Zero(2 + n);
  nudot.tail(n) << 6.0, -5.0, 8.0, 3.0, 0.0;
  const ZmpReport truth = plant.zmp(s, nudot);
  StabilityQuery query;
  query.q_arm = q.tail(n);
  query.qd_arm = nu.tail(n);
  query.qdd_arm = nudot.tail(n);
  const StabilityModel lumped(robot);
  // The arm's 5 kg against the platform's 100: these accelerations move the
  // ZMP by 3.4 mm (measured); 1 mm is a million times the tolerance below.
  EXPECT_GT(std::abs(lumped.evaluate(query).margin - truth.stability_margin), 1e-3);
  const MultibodyStabilityModel planner(robot);
  EXPECT_NEAR(planner.evaluate(query).margin, truth.stability_margin, 1e-9);
}

TEST(WithStandardParameters, RoundTripsTheParametersAndRefusesUnphysicalOnes) {
  const RobotDescription& robot = testing::DefaultRobot();
  const ArmStructure arm = BuildArmStructure(robot);
  const Eigen::VectorXd pi = StandardParameters(robot, arm, 0.5);
  const Eigen::VectorXd back = StandardParameters(WithStandardParameters(robot, arm, pi), arm);
  // Sums of products of metre-sized numbers, rounded twice.
  EXPECT_LT((back - pi).lpNorm<Eigen::Infinity>(), 1e-12);
  Eigen::VectorXd bad = pi;
  bad[10] = -0.1;  // the second link's mass
  try {
    WithStandardParameters(robot, arm, bad);
    ADD_FAILURE() << "a negative mass was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(arm.link_names[1]), std::string::npos) << e.what();
  }
  bad = pi;
  bad[4] = -1.0;  // I_xx of the first link
  EXPECT_THROW(WithStandardParameters(robot, arm, bad), InputError);
}

}  // namespace
}  // namespace mobman

namespace mobman {
namespace {

// The arm's links under an overhead beam (Sections 3.1, 3.3 with the links'
// extent, arm_clearance.h). The doorway scene with a beam across the right
// room (x 6.4 ... 7.6, the whole width), its underside 5 cm below the top of
// the travel pose's capsules: the arm must fold to pass, whatever the
// heading and speed the route has under it.
struct BeamScene {
  Scene scene = testing::DoorwayScene();
  ArmGeometry arm{Model().arm(),
                  Model().armBase(),
                  Model().toolPoint(),
                  CooperativeOptions{}.arm_link_radius,
                  {},
                  0.0};  // the capsules
  double travel_top = 0.0, folded_top = 0.0;

  static double Top(const ArmGeometry& g, const Eigen::VectorXd& q) {
    double z = -1e9;
    for (const Eigen::Vector3d& p : ArmLinkPoints(g, q)) z = std::max(z, p.z());
    return z + g.link_radius;
  }
  // The underside `below` the travel pose's top (default 5 cm).
  explicit BeamScene(double below = 0.05) {
    travel_top = Top(arm, Travel());
    Eigen::VectorXd folded = Travel();
    folded[1] = Model().arm().q_upper[1] - 0.05;
    folded_top = Top(arm, folded);
    const double bottom = travel_top - below;
    ArmObstacle beam;
    beam.name = "beam";
    beam.center = {7.0, 3.0, bottom + 0.1};
    beam.size = {1.2, 6.0, 0.2};
    scene.arm_obstacles.push_back(beam);
  }
};

struct ArmRun {
  bool arrived = false;
  double min_clearance = 1e9;  // the arm's links to the beam, every step [m]
  double max_speed_under = 0.0;
  double min_speed = 0.0;  // the most negative v (backing) [m/s]
  std::string where;
  std::string events;     // the navigator's events, "kind: detail" per line
  double duration = 0.0;  // until arrived, failed or the horizon [s]
};

// Drives the navigator's commands kinematically (the arm a servo with a 0.3 s
// lag toward the cooperative planner's target) from start to goal; the
// planner sees `planner_scene`, the clearance is measured in `beam.scene`.
ArmRun DriveUnderTheBeam(const BeamScene& beam, const Scene& planner_scene, const Pose2& start,
                         const Pose2& goal, double max_speed,
                         const CooperativeOptions& co = CooperativeOptions{},
                         const Eigen::VectorXd& q0 = Eigen::VectorXd(), double horizon = 400.0) {
  const Polygon fp = testing::TablePlatformFootprint();
  RoadmapOptions ro;
  ro.nodes = 300;
  ro.seed = 11;
  Roadmap map = Roadmap::Learn(planner_scene, fp, ro, {});
  PlatformLimits limits;
  limits.max_speed = max_speed;
  FuzzyBandPlanner band(FuzzyBandOptions{}, limits, fp);
  Navigator nav(&map, &planner_scene, &band, NavigatorOptions{});
  CooperativePlanner coop(Model(), co, &nav);
  const BandObstacles obstacles{&planner_scene, {}};
  ArmRun run;
  if (!nav.start(start, goal, 0.0, obstacles).solved()) return run;
  Pose2 pose = start;
  double v = 0, w = 0;
  Eigen::VectorXd q = q0.size() ? q0 : coop.options().travel_pose;
  const double dt = 0.05;
  const int steps = int(std::lround(horizon / dt));
  int k = 0;
  for (; k < steps && nav.state() != Navigator::State::kArrived &&
         nav.state() != Navigator::State::kFailed;
       ++k) {
    LocalInput in;
    in.t = k * dt;
    in.pose = pose;
    in.v = v;
    in.omega = w;
    const CooperativeStep s = coop.step(in, obstacles, dt, q, coop.options().travel_pose);
    q += (s.arm_target - q) * std::min(1.0, dt / 0.3);
    v = s.platform.v;
    w = s.platform.omega;
    pose.x += v * std::cos(pose.theta) * dt;
    pose.y += v * std::sin(pose.theta) * dt;
    pose.theta = WrapAngle(pose.theta + w * dt);
    const double c = ArmClearance(beam.scene, beam.arm, q, pose);
    if (c < run.min_clearance) {
      run.min_clearance = c;
      run.where = "(" + std::to_string(pose.x) + ", " + std::to_string(pose.y) + ", " +
                  std::to_string(pose.theta) + ")";
    }
    if (pose.x > 6.0 && pose.x < 8.0) run.max_speed_under = std::max(run.max_speed_under, v);
    run.min_speed = std::min(run.min_speed, v);
  }
  run.arrived = nav.state() == Navigator::State::kArrived;
  run.duration = k * dt;
  for (const NavigationEvent& e : nav.events()) run.events += e.kind + ": " + e.detail + "\n";
  return run;
}

TEST(CooperativePlanner, KeepsTheArmsLinksOutOfAnOverheadBeamOnEveryHeadingAndSpeed) {
  const BeamScene beam;
  // The scene is what the test says: the travel pose does not pass under
  // the beam, the folded one does with the planner's margin to spare.
  ASSERT_GT(beam.folded_top + CooperativeOptions{}.arm_clearance, 0.0);
  ASSERT_LT(beam.folded_top + CooperativeOptions{}.arm_clearance, beam.travel_top - 0.05);
  struct Route {
    Pose2 start, goal;
  };
  // Under the beam heading east, north-east and south-east (the routes from
  // the door to the goals), at a slow and at the full platform speed.
  const std::vector<Route> routes = {{{1.5, 2.0, 0.0}, {8.8, 3.0, 0.0}},
                                     {{1.5, 2.0, 0.0}, {8.8, 5.2, 1.2}},
                                     {{1.5, 4.5, 0.0}, {8.8, 0.8, -1.2}}};
  for (const Route& r : routes) {
    for (double speed : {0.2, 0.5}) {
      const ArmRun run = DriveUnderTheBeam(beam, beam.scene, r.start, r.goal, speed);
      const std::string what = "goal (" + std::to_string(r.goal.x) + ", " +
                               std::to_string(r.goal.y) + ") at " + std::to_string(speed);
      EXPECT_TRUE(run.arrived) << what;
      // Outside the beam at every step; the planner keeps arm_clearance
      // (0.1 m) for its targets and half of it for the arm where it is.
      EXPECT_GT(run.min_clearance, 0.0) << what << " at " << run.where;
      EXPECT_GT(run.max_speed_under, 0.05) << what;  // it drove under, not round
    }
  }
  // Negative control: a planner blind to the beam (its scene without the
  // arm obstacles) drives the travel pose into it.
  Scene blind = beam.scene;
  blind.arm_obstacles.clear();
  const ArmRun run = DriveUnderTheBeam(beam, blind, routes[0].start, routes[0].goal, 0.5);
  EXPECT_LT(run.min_clearance, 0.0);
}

// A beam no arm pose passes under (its underside below the folded arm's
// top): the platform is held before it, and after arm_stall_time (5 s) the
// leg counts as blocked, the navigator goes back and looks for another way
// (there is none: the beam spans the room) instead of waiting for good; the
// arm never inside the beam.
// The arm on the far side of the beam: the shoulder at its lower limit (the
// arm leaning forward, under the beam's edge) does not pass under it, the
// folded arm does, and from where the platform stands every straight
// joint-space line from the one to the other crosses the beam. The platform
// backs out along its heading until the line is clear, the arm reconfigures
// at rest, and the platform drives under the beam; with arm_back_out 0 it
// holds and the leg is blocked, again and again (the trap of the robustness
// sweep's roadmap 21, docs/navigation.md).
TEST(CooperativePlanner, AnArmOnTheFarSideOfABeamBacksOutAndReconfigures) {
  const BeamScene beam;
  Eigen::VectorXd low = Travel();
  low[1] = Model().arm().q_lower[1];
  // Facing the beam from the west and from the east, 0.6 m and 0.4 m from
  // its edge (x 6.4 and 7.6).
  for (const Pose2& start : {Pose2{5.8, 2.0, 0.0}, Pose2{8.2, 2.0, M_PI}, Pose2{6.0, 2.0, 0.0}}) {
    const Pose2 goal{start.theta == 0.0 ? 8.8 : 4.0, 3.0, start.theta};
    const std::string what = "from x = " + std::to_string(start.x);
    const double c0 = ArmClearance(beam.scene, beam.arm, low, start);
    ASSERT_GT(c0, 0.0) << what;
    const ArmRun run = DriveUnderTheBeam(beam, beam.scene, start, goal, 0.3, {}, low);
    EXPECT_TRUE(run.arrived) << what << "\n" << run.events;
    EXPECT_LT(run.min_speed, -0.05) << what;  // it backed out
    // Never into the beam (the line keeps half the margin, or, for an arm
    // caught closer, what it had on the way ahead: 9.5 mm from x = 6.0,
    // measured, where it started 13 mm from the beam).
    EXPECT_GT(run.min_clearance, 0.0) << what << " at " << run.where;
    CooperativeOptions holds;
    holds.arm_back_out = 0.0;
    const ArmRun held = DriveUnderTheBeam(beam, beam.scene, start, goal, 0.3, holds, low);
    EXPECT_FALSE(held.arrived) << what;
    EXPECT_NE(held.events.find("the arm found no pose keeping"), std::string::npos) << what;
    EXPECT_GT(held.min_clearance, 0.0) << what;
  }
}

TEST(CooperativePlanner, ABeamNoArmPosePassesBlocksTheLegAfterTheStallTime) {
  const BeamScene probe;
  const BeamScene beam(probe.travel_top - probe.folded_top + 0.02);
  const ArmRun run = DriveUnderTheBeam(beam, beam.scene, {1.5, 2.0, 0.0}, {8.8, 3.0, 0.0}, 0.5);
  EXPECT_FALSE(run.arrived);
  EXPECT_GT(run.min_clearance, 0.0) << run.where;
  EXPECT_NE(run.events.find("the arm found no pose keeping cooperative.arm_clearance"),
            std::string::npos)
      << run.events;
  EXPECT_NE(run.events.find("no_path"), std::string::npos) << run.events;
  // Given up (every leg to the goal blocked in turn: 87 s, measured) well
  // inside the negative control's drive.
  EXPECT_LT(run.duration, 120.0);
  // Negative control: with a stall time longer than the drive (200 s of
  // a 150 s drive, in which the default 5 s gave up every leg) the platform
  // waits before the beam to the end.
  CooperativeOptions patient;
  patient.arm_stall_time = 200.0;
  const ArmRun waits = DriveUnderTheBeam(beam, beam.scene, {1.5, 2.0, 0.0}, {8.8, 3.0, 0.0}, 0.5,
                                         patient, Eigen::VectorXd(), 150.0);
  EXPECT_EQ(waits.events.find("the arm found no pose"), std::string::npos) << waits.events;
  EXPECT_EQ(waits.events.find("no_path"), std::string::npos) << waits.events;
}

// The swept clearance is a lower bound on the clearance at every heading
// (inside an obstacle it gives -link_radius, no depth: a bound on
// max(clearance, -link_radius)).
TEST(ArmSweptClearance, IsALowerBoundOnTheClearanceAtEveryHeading) {
  const BeamScene beam;
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> x(5.8, 8.2), y(0.5, 5.5), s(-0.5, 1.5);
  for (int trial = 0; trial < 40; ++trial) {
    Eigen::VectorXd q = Travel();
    q[1] = std::clamp(s(gen), Model().arm().q_lower[1], Model().arm().q_upper[1]);
    const Eigen::Vector2d p(x(gen), y(gen));
    const double swept = ArmSweptClearance(beam.scene, beam.arm, q, p);
    double lowest = 1e9;
    for (int k = 0; k < 72; ++k) {
      const double c = ArmClearance(beam.scene, beam.arm, q, {p.x(), p.y(), k * M_PI / 36});
      EXPECT_LE(swept, std::max(c, -beam.arm.link_radius) + 1e-12)
          << "trial " << trial << " heading " << k * 5 << " deg";
      lowest = std::min(lowest, c);
    }
    // A bound, not a guess: within the arm's horizontal extent of the
    // true lowest (the ring's gap is the worst heading's, at most the
    // distance a point travels round it, 2 x its reach, here < 1.5 m).
    EXPECT_GT(swept, lowest - 1.5) << "trial " << trial;
  }
}

}  // namespace
}  // namespace mobman
