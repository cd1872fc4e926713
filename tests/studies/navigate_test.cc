// `mobman navigate` end to end on a shortened default scenario: the summary
// against a committed answer, reproducibility, the output files and bad input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "mobman/planning/arm_planner.h"
#include "mobman/planning/cooperative.h"
#include "navigate_report.h"
#include "navigation.h"
#include "scenario.h"
#include "support/test_support.h"

namespace mobman {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

// The shortened default scenario: the platform leaves the start, passes A
// and drives toward B (20 s of the 195 s run).
constexpr const char* kShortRun = "navigate --t-max 20 --no-plots --quiet";

std::string AnswerPath() {
  return std::string(MOBMAN_SOURCE_DIR) + "/tests/data/navigate_short_answer.json";
}

std::string Write(const testing::TempDir& dir, const std::string& name, const std::string& text) {
  testing::WriteText(dir.file(name), text);
  return dir.file(name);
}

nlohmann::json Json(const std::string& path) {
  return nlohmann::json::parse(testing::ReadText(path));
}

// The part of a run's outputs the committed answer holds.
nlohmann::json AnswerOf(const std::string& dir) {
  const nlohmann::json s = Json(dir + "/summary.json");
  nlohmann::json a;
  for (const char* k : {"status", "navigator_state", "reached_goal", "collisions", "replans"}) {
    a[k] = s[k];
  }
  for (const char* k : {"time_simulated", "path_length", "min_clearance", "min_stability_margin"}) {
    a[k] = s[k];
  }
  const std::string traj = testing::ReadText(dir + "/trajectory.csv");
  const size_t last = traj.find_last_of('\n', traj.size() - 2);
  std::stringstream row(traj.substr(last + 1));
  std::vector<double> v;
  for (std::string cell; std::getline(row, cell, ',');) v.push_back(std::stod(cell));
  a["final_pose"] = {v[1], v[2], v[3]};
  a["events"] = nlohmann::json::array();
  std::stringstream ev(testing::ReadText(dir + "/events.csv"));
  std::string line;
  std::getline(ev, line);  // header
  while (std::getline(ev, line)) {
    std::stringstream cells(line);
    std::string t, kind, node;
    std::getline(cells, t, ',');
    std::getline(cells, kind, ',');
    std::getline(cells, node, ',');
    a["events"].push_back({std::stod(t), kind, node});
  }
  return a;
}

// events.csv is RFC 4180: a roadmap label with a comma and a detail with
// quotes come back intact (the detail was once written with its quotes
// turned into apostrophes, and a label's comma split its row).
TEST(NavigateCommand, EventsCsvQuotesTextCells) {
  testing::TempDir dir;
  const std::string path = dir.file("events.csv");
  WriteEvents(path, {{1.5, "node_reached", "dock, north", "said \"stop\""},
                     {2.0, "route", "start", "start A goal"}});
  EXPECT_EQ(testing::ReadText(path),
            "t,kind,node,detail\n"
            "1.5,node_reached,\"dock, north\",\"said \"\"stop\"\"\"\n"
            "2,route,start,\"start A goal\"\n");
}

TEST(NavigateCommand, ShortenedDefaultScenarioMatchesTheCommittedAnswer) {
  testing::TempDir dir;
  const std::string out = dir.file("short");
  const testing::CommandResult r = testing::RunMobman(std::string(kShortRun) + " --out " + out);
  // Not at the goal after 20 s: a result (exit 1), all outputs written.
  ASSERT_EQ(r.status, 1) << r.out;
  const nlohmann::json got = AnswerOf(out);
  if (std::getenv("MOBMAN_UPDATE_ANSWERS")) {
    testing::WriteText(AnswerPath(), got.dump(2) + "\n");
    GTEST_SKIP() << "answer written to " << AnswerPath();
  }
  // The controllers' nominal arm is the shipped identified model, not the
  // plant's own description, and the run says so.
  const nlohmann::json summary = Json(out + "/summary.json");
  EXPECT_THAT(summary["nominal_model"].get<std::string>(),
              ::testing::EndsWith("/models/rv-m1-identified.yaml"));
  EXPECT_EQ(Json(out + "/config.json")["scenario"]["closed_loop"]["nominal_model"], "identified");
  EXPECT_EQ(summary["rotor_model"], "gyrostat");  // the shipped actuation file's
  const nlohmann::json want = Json(AnswerPath());
  for (const char* k : {"status", "navigator_state", "reached_goal", "collisions", "replans"}) {
    EXPECT_EQ(got[k], want[k]) << k;
  }
  // Continuous results to 3 significant digits: CVODE runs at rtol 1e-4, and
  // a build with other floating-point contraction or evaluation order (the
  // sanitizer build) takes other steps, which moves results by about that
  // much; 1e-3 relative (or 1e-4 absolute near zero) is ten times that.
  auto near = [](double a, double b) { return std::abs(a - b) <= 1e-3 * std::abs(b) + 1e-4; };
  for (const char* k : {"time_simulated", "path_length", "min_clearance", "min_stability_margin"}) {
    EXPECT_PRED2(near, got[k].get<double>(), want[k].get<double>()) << k;
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_PRED2(near, got["final_pose"][i].get<double>(), want["final_pose"][i].get<double>())
        << "final pose " << i;
  }
  ASSERT_EQ(got["events"].size(), want["events"].size()) << got["events"].dump();
  for (size_t i = 0; i < got["events"].size(); ++i) {
    EXPECT_EQ(got["events"][i][1], want["events"][i][1]) << "event " << i;
    EXPECT_EQ(got["events"][i][2], want["events"][i][2]) << "event " << i;
    // Within one planner period (run.dt = 0.05 s), plus rounding.
    EXPECT_NEAR(got["events"][i][0].get<double>(), want["events"][i][0].get<double>(), 0.051)
        << "event " << i;
  }
  // The run directory: every output, the resolved configuration beside them.
  for (const char* f : {"config.json", "roadmap.json", "trajectory.csv", "events.csv", "scene.json",
                        "summary.json", "resources.json"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
  }
  const nlohmann::json config = Json(out + "/config.json");
  EXPECT_EQ(config["study"], "navigate");
  EXPECT_EQ(config["scenario"]["run"]["t_max"], 20.0);
  const nlohmann::json s = Json(out + "/summary.json");
  EXPECT_EQ(s["status"], "timeout");
  EXPECT_GT(s["integrator"]["steps"].get<long>(), 0);
  // The machine's measurements are beside the results, not in them.
  EXPECT_FALSE(s.contains("realtime_factor") || s.contains("wall_s"));
  const nlohmann::json res = Json(out + "/resources.json");
  EXPECT_GT(res["realtime_factor"].get<double>(), 0.0);
  EXPECT_GT(res["peak_rss_mib"].get<double>(), 1.0);
  EXPECT_TRUE(s["paper_checks"].contains("returns_to_node_e_and_replans"));
  // No progress bar when the output is not a terminal.
  EXPECT_THAT(r.out, Not(HasSubstr("\r")));
}

TEST(NavigateCommand, TrajectoryHasTheDocumentedColumns) {
  testing::TempDir dir;
  const std::string out = dir.file("cols");
  ASSERT_EQ(testing::RunMobman("navigate --t-max 0.5 --no-plots --quiet --out " + out).status, 1);
  const std::string traj = testing::ReadText(out + "/trajectory.csv");
  const std::string header = traj.substr(0, traj.find('\n'));
  EXPECT_THAT(header, ::testing::StartsWith("t,x,y,theta,v,omega,v_d,omega_d,waist,shoulder,"));
  for (const char* c : {",elbow_d,", ",i_waist,", ",i_wheel_left_joint,", ",u_wheel_right_joint,",
                        ",zmp_margin,", ",track_v,", ",track_wrist_roll,", ",weight_norm_arm,",
                        ",weight_norm_platform,", ",F_v,", ",X_G,"}) {
    EXPECT_THAT(header, HasSubstr(c));
  }
  // One row every closed_loop.record_interval (0.05 s) from t = 0.
  EXPECT_EQ(std::count(traj.begin(), traj.end(), '\n'), 1 + 11);
}

TEST(NavigateCommand, SameSeedGivesIdenticalFilesAndAnotherSeedDoesNot) {
  testing::TempDir dir;
  const std::string run = std::string("navigate --t-max 4 --no-plots --quiet --out ");
  ASSERT_EQ(testing::RunMobman(run + dir.file("a")).status, 1);
  ASSERT_EQ(testing::RunMobman(run + dir.file("b")).status, 1);
  ASSERT_EQ(testing::RunMobman(run + dir.file("c") + " --seed 7").status, 1);
  for (const char* f : {"trajectory.csv", "events.csv", "scene.json", "roadmap.json"}) {
    EXPECT_EQ(testing::ReadText(dir.file("a") + "/" + f),
              testing::ReadText(dir.file("b") + "/" + f))
        << f;
  }
  // The seed draws the sonar noise and the MENNs' initial weights.
  EXPECT_NE(testing::ReadText(dir.file("a") + "/trajectory.csv"),
            testing::ReadText(dir.file("c") + "/trajectory.csv"));
  EXPECT_EQ(Json(dir.file("c") + "/config.json")["scenario"]["closed_loop"]["seed"], 7);
}

// closed_loop.task_point: the platform's goal is placed so that the task
// pose puts the payload on the point (the heading kept); moving the point
// moves the goal by as much.
TEST(ResolveTaskGoal, PlacesThePlatformSoThatTheTaskPoseReachesThePoint) {
  Scenario s = LoadScenario(DefaultNavigationScenarioPath());
  ASSERT_EQ(s.closed_loop.task_point.size(), 3u);
  const RobotDescription& robot = testing::DefaultRobot();
  const Polygon footprint = PlatformFootprint(robot, 0.0);
  const double heading = s.goal.theta;
  ASSERT_TRUE(ResolveTaskGoal(&s, robot, footprint));
  EXPECT_EQ(s.goal.theta, heading);
  const ArmStructure arm = BuildArmStructure(robot);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << s.goal.x, s.goal.y, 0.0;
  X.linear() = Eigen::AngleAxisd(s.goal.theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::VectorXd q =
      Eigen::Map<const Eigen::VectorXd>(s.closed_loop.task_pose.data(), arm.n());
  const Eigen::Vector3d tool =
      ComputeArmControlPoints(arm, X * StabilityModel(robot).armBase(), q, robot.payload.position)
          .p_W.back();
  // Sums of products of metre-sized numbers.
  EXPECT_NEAR(tool.x(), s.closed_loop.task_point[0], 1e-12);
  EXPECT_NEAR(tool.y(), s.closed_loop.task_point[1], 1e-12);
  EXPECT_NEAR(tool.z(), s.closed_loop.task_point[2], 0.05);
  const Pose2 goal = s.goal;
  s.closed_loop.task_point[0] -= 0.3;
  s.closed_loop.task_point[1] += 0.2;
  ASSERT_TRUE(ResolveTaskGoal(&s, robot, footprint));
  EXPECT_NEAR(s.goal.x, goal.x - 0.3, 1e-12);
  EXPECT_NEAR(s.goal.y, goal.y + 0.2, 1e-12);
  // Into the island: refused, naming the key.
  s.closed_loop.task_point[0] = 10.0;
  s.closed_loop.task_point[1] = 2.5;
  EXPECT_THAT(testing::InputErrorOf([&] { ResolveTaskGoal(&s, robot, footprint); }),
              HasSubstr("closed_loop.task_point (10, 2.5"));
}

TEST(NavigateCommand, BadInputIsOneMessageBeforeAnythingRuns) {
  testing::TempDir dir;
  const std::string base = testing::ReadText(DefaultNavigationScenarioPath());
  struct Case {
    std::string yaml, message;
  };
  const std::vector<Case> cases = {
      {base + "  max_order: 7\n", "closed_loop.max_order = 7, must be 1 to 5"},
      {base + "  max_jacobian_age: 0\n", "closed_loop.max_jacobian_age = 0, must be >= 1"},
      {base + "  max_newton_iterations: 101\n",
       "closed_loop.max_newton_iterations = 101, must be 1 to 100"},
      {base + "  jacobian: analytic\n",
       "closed_loop.jacobian = 'analytic'; expected structured or differences"},
      {base + "  rtl: 1e-4\n", "unknown key 'closed_loop.rtl'"},
      {base + "  record_interval: 0.03\n", "must divide run.dt"},
      {testing::ReplaceOnce(base, "task_pose: [0.0, 0.7, 0.9, 0.4, 0.0]", "task_pose: [0, 1]"),
       "closed_loop.task_pose has 2 angles"},
      {base + "cooperative:\n  travel_pose: [0, 1, 2]\n", "cooperative.travel_pose has 3 angles"},
      {testing::ReplaceOnce(base, "start: [0.8, 1.0, 0.0]", "start: [6.0, 1.0, 0.0]"),
       "query.start (6, 1, 0) puts the platform outside the world or into an obstacle"},
      {testing::ReplaceOnce(base, "C: [12.6, 3.7, -0.3]", "C: [12.8, 5.8, 0.0]"),
       "roadmap.labels.C (12.8, 5.8, 0) is outside the world, in collision or closer than"},
      {testing::ReplaceOnce(base, "query:\n", "query:\n  via: [A, Q]\n"),
       "query.via names 'Q', which is not one of roadmap.labels"},
      {base + "  nominal_model: no-such-model.yaml\n", "no-such-model.yaml"},
      {base + "  nominal_mass_scale: 0\n", "closed_loop.nominal_mass_scale = 0, must be > 0"},
      {testing::ReplaceOnce(base, "box: {center: [7.9, 4.2, 1.2], size: [0.3, 1.8, 0.2]}",
                            "box: {center: [0.8, 1.0, 0.2], size: [0.3, 0.3, 0.3]}"),
       "world.arm_obstacles.duct overlaps the robot at the start"},
      {base + "arm_planner:\n  d_min: -1\n", "arm_planner.d_min = -1, must be > 0"},
      {testing::ReplaceOnce(base, "task_pose: [0.0, 0.7, 0.9, 0.4, 0.0]",
                            "task_pose: [0.0, 0.7, 3.0, 0.4, 0.0]"),
       "closed_loop.task_pose[2] = 3 rad is outside joint 'elbow''s limits"},
      {testing::ReplaceOnce(base, "task_point: [", "task_point: [0, 0, 0.1]\n  #"),
       "closed_loop.task_pose holds the payload at z = "},
      {testing::ReplaceOnce(base, "task_point: [", "task_point: [1.0, 1.0]\n  #"),
       "closed_loop.task_point must be a list of 3"},
      {base + "cooperative:\n  stability_model: rigid\n",
       "cooperative.stability_model = 'rigid', expected multibody or lumped"},
      // The goal walled in: a pen round it the roadmap cannot enter (node
      // C, which would be in the pen's wall, left out).
      {testing::ReplaceOnce(
           testing::ReplaceOnce(testing::ReplaceOnce(base, "    C: [12.6, 3.7, -0.3]\n", ""),
                                "query:\n", "query:\n  via: [A, B, E]\n"),
           "  obstacles:\n",
           "  obstacles:\n    - name: pen\n      polygon: [[12.4, 2.9], [13.9, 2.9], [13.9, "
           "3.0], [12.4, 3.0]]\n    - name: pen_w\n      polygon: [[12.4, 3.0], [12.5, 3.0], "
           "[12.5, 4.4], [12.4, 4.4]]\n    - name: pen_n\n      polygon: [[12.4, 4.4], [13.9, "
           "4.4], [13.9, 4.5], [12.4, 4.5]]\n"),
       ") cannot be reached from query.start through query.via [A, B, E]"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const std::string file = dir.file("s" + std::to_string(i) + ".yaml");
    testing::WriteText(file, cases[i].yaml);
    const std::string out = dir.file("run" + std::to_string(i));
    const testing::CommandResult r =
        testing::RunMobman("navigate --no-plots --scenario " + file + " --out " + out);
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_THAT(r.out, HasSubstr(cases[i].message)) << "case " << i;
    EXPECT_THAT(r.out, HasSubstr(file)) << "case " << i;
    EXPECT_FALSE(std::filesystem::exists(out)) << "case " << i;
  }
  const testing::CommandResult r = testing::RunMobman("navigate --scenario " + dir.file("none"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("cannot be opened"));
}

TEST(NavigateCommand, AFailedRunWritesItsOutputsAndSaysWhatHappened) {
  testing::TempDir dir;
  const std::string base = testing::ReadText(DefaultNavigationScenarioPath());
  // The integrator: at most 20 steps between two recorded instants, which
  // the start (the controllers' transients) needs more of.
  const std::string steps =
      Write(dir, "steps.yaml",
            testing::ReplaceOnce(base, "closed_loop:\n", "closed_loop:\n  max_steps: 20\n"));
  testing::CommandResult r = testing::RunMobman("navigate --no-plots --quiet --scenario " + steps +
                                                " --out " + dir.file("a"));
  EXPECT_EQ(r.status, 1) << r.out;
  auto s = Json(dir.file("a") + "/summary.json");
  EXPECT_EQ(s["status"], "integrator_failed");
  EXPECT_THAT(s["message"].get<std::string>(), HasSubstr("at t = "));
  EXPECT_FALSE(s["reached_goal"].get<bool>());
  EXPECT_TRUE(std::filesystem::exists(dir.file("a") + "/trajectory.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir.file("a") + "/events.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir.file("a") + "/scene.json"));
  // The navigator gives up: a gate the map does not know (a moving obstacle
  // that never moves) shuts the only doorway; the sonar finds it, the band
  // is cut, and back at B no route remains (measured: t = 24.35 s).
  const std::string gate = Write(
      dir, "gate.yaml",
      testing::ReplaceOnce(base, "  moving:\n",
                           "  moving:\n    - name: gate\n      footprint: [[-0.1, -0.5], [0.1, "
                           "-0.5], [0.1, 0.5], [-0.1, 0.5]]\n      waypoints: [[0, 6.0, 4.0, 0], "
                           "[1, 6.0, 4.0, 0]]\n"));
  r = testing::RunMobman("navigate --no-plots --quiet --scenario " + gate + " --out " +
                         dir.file("b"));
  EXPECT_EQ(r.status, 1) << r.out;
  s = Json(dir.file("b") + "/summary.json");
  EXPECT_EQ(s["status"], "failed");
  EXPECT_EQ(s["navigator_state"], "failed");
  EXPECT_THAT(testing::ReadText(dir.file("b") + "/events.csv"), HasSubstr(",no_path,"));
  EXPECT_TRUE(std::filesystem::exists(dir.file("b") + "/trajectory.csv"));
}

// Exit status 1 for a run that arrives with a paper check failed, and for a
// run in which anything was touched (README: 0 only for a success).
TEST(NavigateCommand, AFailedCheckOrAContactIsExitStatusOne) {
  testing::TempDir dir;
  const std::string base = testing::ReadText(DefaultNavigationScenarioPath());
  // The narrow-passage pose folds the elbow (the negative control of
  // only_waist_and_shoulder_move): the run goes on to the goal, the check
  // fails.
  const std::string elbow =
      Write(dir, "elbow.yaml",
            testing::ReplaceOnce(base, "closed_loop:\n",
                                 "cooperative:\n  narrow_pose: [0.0, 0.0, 1.6, 0.0, 0.0]\n"
                                 "closed_loop:\n"));
  testing::CommandResult r = testing::RunMobman("navigate --no-plots --quiet --scenario " + elbow +
                                                " --out " + dir.file("a"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("not a success"));
  auto s = Json(dir.file("a") + "/summary.json");
  EXPECT_FALSE(s["paper_checks"]["only_waist_and_shoulder_move"]["pass"].get<bool>());
  EXPECT_FALSE(s["success"].get<bool>());
  EXPECT_THAT(s["failures"].dump(), HasSubstr("only_waist_and_shoulder_move failed"));
  // A cart that runs into the platform at its start (0.6 m/s from the
  // east, faster than the platform can leave): contact, the run ends
  // 'collision' at once.
  const std::string ram = Write(
      dir, "ram.yaml",
      testing::ReplaceOnce(base, "  moving:\n",
                           "  moving:\n    - name: cart\n      footprint: [[-0.2, -0.3], [0.2, "
                           "-0.3], [0.2, 0.3], [-0.2, 0.3]]\n      waypoints: [[0, 2.4, 1.0, 0], "
                           "[3, 0.6, 1.0, 0]]\n"));
  r = testing::RunMobman("navigate --no-plots --quiet --t-max 10 --scenario " + ram + " --out " +
                         dir.file("b"));
  EXPECT_EQ(r.status, 1) << r.out;
  s = Json(dir.file("b") + "/summary.json");
  EXPECT_EQ(s["status"], "collision");
  EXPECT_GT(s["collisions"].get<int>(), 0);
  EXPECT_LT(s["time_simulated"].get<double>(), 10.0);  // ended by the contact
  EXPECT_FALSE(s["success"].get<bool>());
  EXPECT_THAT(s["failures"].dump(), HasSubstr("touched an obstacle"));
  // And the same scenario without the cart: no contact by 10 s.
  r = testing::RunMobman("navigate --no-plots --quiet --t-max 10 --out " + dir.file("c"));
  EXPECT_EQ(Json(dir.file("c") + "/summary.json")["collisions"], 0);
}

TEST(NavigateCommand, AnExistingRunDirectoryIsNotOverwrittenWithoutForce) {
  testing::TempDir dir;
  const std::string out = dir.file("mine");
  std::filesystem::create_directory(out);
  testing::WriteText(out + "/notes.txt", "keep me");
  testing::CommandResult r =
      testing::RunMobman("navigate --t-max 0.2 --no-plots --quiet --out " + out);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("--force"));
  EXPECT_EQ(testing::ReadText(out + "/notes.txt"), "keep me");
  r = testing::RunMobman("navigate --t-max 0.2 --no-plots --quiet --force --out " + out);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_EQ(testing::ReadText(out + "/notes.txt"), "keep me");
  EXPECT_TRUE(std::filesystem::exists(out + "/summary.json"));
}

// The monitor of the certified envelope (closed_loop.certified_envelope):
// silent on a run inside the shipped study's envelope; a warning, an event
// and the summary's envelope_monitor when the run turns faster than the
// certified envelope; not applicable to another robot's; a file that
// certifies nothing is bad input naming it.
TEST(NavigateCommand, TheMonitorSaysWhenARunLeavesTheCertifiedEnvelopeAndIsSilentInside) {
  testing::TempDir dir;
  const testing::CommandResult inside =
      testing::RunMobman(std::string(kShortRun) + " --out " + dir.file("inside"));
  ASSERT_EQ(inside.status, 1) << inside.out;  // not at the goal after 20 s
  const nlohmann::json s = Json(dir.file("inside") + "/summary.json");
  const auto& m = s["envelope_monitor"];
  EXPECT_EQ(m["status"], "checked");
  EXPECT_EQ(m["left_certified_envelope"], false);
  EXPECT_EQ(m["records_outside"], 0);
  EXPECT_THAT(inside.out, Not(HasSubstr("left the envelope")));
  // The run turns (0.46 rad/s measured): certify half of that.
  const double omega = s["envelope"]["all"]["omega"].get<double>();
  ASSERT_GT(omega, 0.2);
  nlohmann::json slow =
      Json(std::string(MOBMAN_SOURCE_DIR) + "/studies/models/certified-envelope.json");
  slow["envelope_covered"]["all"]["omega"] = 0.5 * omega;
  slow["envelope_covered"]["turning"]["omega"] = 0.5 * omega;
  Write(dir, "slow.json", slow.dump());
  const std::string base = testing::ReadText(DefaultNavigationScenarioPath());
  // A relative file is the scenario's directory's.
  const std::string scenario = Write(dir, "s.yaml", base + "  certified_envelope: slow.json\n");
  const testing::CommandResult fast = testing::RunMobman(std::string(kShortRun) + " --scenario " +
                                                         scenario + " --out " + dir.file("fast"));
  EXPECT_EQ(fast.status, 1) << fast.out;  // a warning: the status is the run's
  EXPECT_THAT(fast.out,
              HasSubstr("the run left the envelope certified by " + dir.file("slow.json")));
  const nlohmann::json f = Json(dir.file("fast") + "/summary.json");
  EXPECT_EQ(f["envelope_monitor"]["left_certified_envelope"], true);
  EXPECT_GE(f["envelope_monitor"]["departures"].get<int>(), 1);
  ASSERT_GE(f["envelope_monitor"]["excesses"].size(), 1u);
  EXPECT_EQ(f["envelope_monitor"]["excesses"][0]["quantity"], "omega");
  EXPECT_NEAR(f["envelope_monitor"]["excesses"][0]["value_max"].get<double>(), omega, 1e-9);
  const std::string events = testing::ReadText(dir.file("fast") + "/events.csv");
  EXPECT_THAT(events, HasSubstr(",left_certified_envelope,"));
  EXPECT_THAT(events, HasSubstr("omega"));
  // The run itself is the same: the monitor only watches.
  EXPECT_EQ(f["time_simulated"], s["time_simulated"]);
  EXPECT_EQ(f["path_length"], s["path_length"]);
  // Another robot's envelope is not applied.
  nlohmann::json other = slow;
  other["robot"] = "another_robot";
  Write(dir, "slow.json", other.dump());
  const testing::CommandResult na = testing::RunMobman(std::string(kShortRun) + " --scenario " +
                                                       scenario + " --out " + dir.file("na"));
  EXPECT_THAT(na.out, HasSubstr("not checked: certified for robot 'another_robot'"));
  EXPECT_EQ(Json(dir.file("na") + "/summary.json")["envelope_monitor"]["status"], "not_applicable");
  // A study whose verdicts did not hold certifies nothing; a missing file.
  nlohmann::json uncertified = slow;
  uncertified["envelope_certified"] = false;
  Write(dir, "slow.json", uncertified.dump());
  const testing::CommandResult bad = testing::RunMobman(std::string(kShortRun) + " --scenario " +
                                                        scenario + " --out " + dir.file("bad"));
  EXPECT_EQ(bad.status, 2) << bad.out;
  EXPECT_THAT(bad.out, HasSubstr("closed_loop.certified_envelope: certified envelope '" +
                                 dir.file("slow.json") + "': envelope_certified is false"));
  const std::string missing = Write(dir, "m.yaml", base + "  certified_envelope: nothing.json\n");
  const testing::CommandResult gone = testing::RunMobman(std::string(kShortRun) + " --scenario " +
                                                         missing + " --out " + dir.file("gone"));
  EXPECT_EQ(gone.status, 2) << gone.out;
  EXPECT_THAT(gone.out, HasSubstr("nothing.json': cannot be read"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("gone") + "/summary.json"));
}

}  // namespace
}  // namespace mobman
