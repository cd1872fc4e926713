// The paper's observations (Section 5) checked on the full default scenario
// of `mobman navigate`, with its figures. Slow (about 27 s in a Release
// build, minutes under the sanitizers): labelled `slow`, run by CI.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace mobman {
namespace {

using testing::DataDir;

TEST(NavigateSlow, TheDefaultScenarioShowsWhatSection5Reports) {
  testing::TempDir dir;
  const std::string out = dir.file("section5");
  const testing::CommandResult r =
      testing::RunMobman("navigate --quiet --negative-controls --out " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto s = nlohmann::json::parse(testing::ReadText(out + "/summary.json"));
  EXPECT_EQ(s["status"], "arrived");
  EXPECT_TRUE(s["reached_goal"].get<bool>());
  // Beside the figures, the run in 3-D (tests/studies/replay_test.cc checks
  // the page itself).
  EXPECT_EQ(s["replay"], "written");
  EXPECT_TRUE(std::filesystem::exists(out + "/replay.html"));
  EXPECT_EQ(s["collisions"], 0);
  EXPECT_GT(s["min_stability_margin"].get<double>(), 0.0);
  // The arm's reactive planner in the loop (Section 3.1, eq. 15): the arm
  // passes below the duct within the planner's 0.3 m influence, without
  // touching it, and F_art reaches the controller.
  EXPECT_GT(s["arm"]["min_clearance"].get<double>(), 0.0);
  EXPECT_LT(s["arm"]["min_clearance"].get<double>(), 0.3);
  EXPECT_GT(s["arm"]["artificial_force_max"].get<double>(), 0.01);
  // The planner's multibody stability model (Section 3.3) by default, in
  // summary.json and config.json; compared with the plant's ZMP at every
  // planner cycle it errs by what the controllers do not know (the 1 kg
  // payload, the identified arm: measured 1.1 mm at most), less than the
  // lumped model that also leaves out the dynamics (5.0 mm).
  EXPECT_EQ(s["stability_model"], "multibody");
  // A platform that drives like the paper's (issue 20): no driving
  // backwards (the tracker turns on the spot, the return included), a path
  // at most 1.3 times the routes it was sent along (measured 1.009), a mean
  // driving speed of at least 0.2 m/s (measured 0.202).
  EXPECT_EQ(s["reverse_distance"].get<double>(), 0.0);
  EXPECT_LE(s["path_length"].get<double>(), 1.3 * s["route_length"].get<double>());
  EXPECT_GE(s["mean_driving_speed"].get<double>(), 0.2);
  // The route is the global planner's: no via; it passes A, B and E (the
  // labelled nodes it goes by) and the doorway, and the trolley cuts it
  // after E.
  const std::string events = testing::ReadText(out + "/events.csv");
  EXPECT_THAT(events, ::testing::HasSubstr(",route,start,\"start A B E C goal\""));
  const auto config = nlohmann::json::parse(testing::ReadText(out + "/config.json"));
  EXPECT_TRUE(config["scenario"]["query"]["via"].empty()) << config["scenario"]["query"].dump();
  EXPECT_EQ(config["scenario"]["cooperative"]["stability_model"], "multibody") << config.dump();
  const auto& cmp = s["stability_models_vs_plant"];
  EXPECT_GT(cmp["samples"].get<long>(), 1000);
  EXPECT_LT(cmp["multibody"]["max_abs_error"].get<double>(), 0.005);
  EXPECT_LT(cmp["multibody"]["rms_error"].get<double>(), cmp["lumped"]["rms_error"].get<double>());
  // The goal task (Fig. 19): at the goal the arm carries the 1 kg payload
  // to closed_loop.task_pose, within its 0.01 rad tolerance, the ZMP margin
  // positive throughout, and the run ends there.
  ASSERT_TRUE(s["goal_task"].is_object()) << s.dump();
  EXPECT_TRUE(s["goal_task"]["done"].get<bool>());
  EXPECT_LT(s["goal_task"]["final_error"].get<double>(), 0.01);
  EXPECT_GT(s["goal_task"]["min_stability_margin"].get<double>(), 0.0);
  EXPECT_GT(s["goal_task"]["time"].get<double>(), s["time_to_goal"].get<double>());
  // The platform placed the arm for closed_loop.task_point: the payload
  // ends within the goal's 4 cm arrival tolerance and 1 cm of the arm's
  // tracking (measured 0.030 m).
  EXPECT_LT(s["goal_task"]["tool_point_error"].get<double>(), 0.05);
  EXPECT_NEAR(s["time_simulated"].get<double>(), s["goal_task"]["time"].get<double>(), 1e-9);
  ASSERT_EQ(s["paper_checks"].size(), 5u);
  for (const auto& [name, check] : s["paper_checks"].items()) {
    EXPECT_TRUE(check["pass"].get<bool>()) << name << ": " << check.dump();
  }
  // The return is to node E, after the band was cut on the leg E -> C.
  EXPECT_EQ(s["paper_checks"]["returns_to_node_e_and_replans"]["returned_to"], "E");
  EXPECT_THAT(testing::ReadText(out + "/events.csv"), ::testing::HasSubstr(",band_separated,C,"));
  // Every check fails on the run of the variant designed to break it.
  const auto& checks = s["paper_checks"];
  const auto& controls = s["negative_controls"];
  ASSERT_EQ(controls.size(), 5u);
  for (const auto& [name, control] : controls.items()) {
    EXPECT_EQ(control["pass"], false) << name << ": " << control.dump();
    EXPECT_TRUE(checks.contains(name)) << name;
    // The variant's run's status by name, as the summary's own (it was
    // the enum's number).
    EXPECT_TRUE(control["status"].is_string()) << name << ": " << control.dump();
  }
  EXPECT_EQ(controls["steady_speed_after_doorway"]["status"], "sensor_failed");
  EXPECT_EQ(s["negative_controls_detected"], 5);
  // And for the reason it was designed to. At a constant speed the doorway
  // is driven as fast as the platform cruises before it.
  EXPECT_GT(controls["slows_in_doorway"]["doorway_mean_speed"].get<double>(),
            0.8 * controls["slows_in_doorway"]["cruise_speed"].get<double>());
  // The elbow folds by 0.4 rad in the narrow passage, against 0.6 mrad of
  // tracking error on the run (the limit: 0.02 rad); the waist and shoulder
  // sweep 0.40 rad on the run.
  EXPECT_GT(controls["only_waist_and_shoulder_move"]["other_joints_max_motion"].get<double>(), 0.3);
  EXPECT_LT(checks["only_waist_and_shoulder_move"]["other_joints_max_motion"].get<double>(), 0.02);
  EXPECT_GE(checks["only_waist_and_shoulder_move"]["waist_shoulder_range"].get<double>(), 0.05);
  // Without the trolley nothing cuts the band.
  EXPECT_TRUE(controls["returns_to_node_e_and_replans"]["band_cut_at"].is_null());
  // Stability: the run keeps 0.99 of its resting ZMP margin; 12 kg held out
  // to the side leaves 0.29 of it (a 4 cm margin).
  EXPECT_GE(checks["goal_without_collision_stable"]["stability_margin_over_rest"].get<double>(),
            0.5);
  EXPECT_LT(controls["goal_without_collision_stable"]["stability_margin_over_rest"].get<double>(),
            0.5);
  EXPECT_TRUE(std::filesystem::exists(out + "/negative_controls/constant_speed.fll"));
  EXPECT_EQ(s["plots"], "written");
  for (const char* f :
       {"fig12_top_view.png", "fig13_pose.png", "fig14_velocity.png", "fig15_arm_joints.png",
        "stability_margin.png", "currents_voltages.png", "tracking_errors.png", "weight_norms.png",
        "top_view.gif", "fig16_start.png", "fig17_doorway.png", "fig18_moving_obstacle.png",
        "fig19_goal_task.png", "arm_platform.gif"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
    EXPECT_FALSE(std::filesystem::exists(out + "/" + f + ".partial.png")) << f;
  }

  // The results do not depend on the process's memory layout: the same
  // scenario with one more key at its default value (a different heap
  // layout only), run to 100 s, is this run's trajectory to the byte up to
  // there. With ATLAS as the system's BLAS this diverged after about
  // 35-100 s; the reference BLAS and LAPACK the programs load
  // (CMakeLists.txt) compute the same bits wherever the data lies. (Once a
  // test of its own with two 100 s runs; this run is the first of them.)
  const std::string base = testing::ReadText(DataDir() + "/scenarios/section5.yaml");
  testing::WriteText(
      dir.file("b.yaml"),
      testing::ReplaceOnce(base, "closed_loop:\n", "closed_loop:\n  velocity_ramp: 0.4\n"));
  const testing::CommandResult rb =
      testing::RunMobman("navigate --t-max 100 --no-plots --quiet --scenario " +
                         dir.file("b.yaml") + " --out " + dir.file("run_b"));
  ASSERT_EQ(rb.status, 1) << rb.out;  // not at the goal by 100 s
  const std::string traj_a = testing::ReadText(out + "/trajectory.csv");
  const std::string traj_b = testing::ReadText(dir.file("run_b") + "/trajectory.csv");
  EXPECT_GT(traj_b.size(), traj_a.size() * 8 / 10);  // 100 s of the 111 s run
  EXPECT_EQ(traj_a.substr(0, traj_b.size()), traj_b);
  const auto config_b =
      nlohmann::json::parse(testing::ReadText(dir.file("run_b") + "/config.json"));
  EXPECT_THAT(config_b["libraries"]["blas"].get<std::string>(),
              ::testing::HasSubstr("/blas/libblas.so.3"));
  EXPECT_THAT(config_b["libraries"]["lapack"].get<std::string>(),
              ::testing::HasSubstr("/lapack/liblapack.so.3"));
}

// Six runs of the shipped robustness sweep (studies/sweeps/
// section5_robustness.yaml): three other samples of the roadmap, each with
// both seeds. Each arrives with the five paper checks, nothing touched (the
// platform nor the arm), the run's exit status 0. The roadmaps are three
// whose routes differ (7 enters the doorway from the west corridor, 29 and 48
// from the south-west; measured on this commit's 100-run sweep, which
// docs/navigation.md reports).
TEST(NavigateSlow, ASubsetOfTheRobustnessSweepArrivesWithFiveChecksAndNoContact) {
  testing::TempDir dir;
  std::string sweep = testing::ReadText(DataDir() + "/sweeps/section5_robustness.yaml");
  const size_t from = sweep.find("roadmap.seed: [");
  ASSERT_NE(from, std::string::npos);
  const size_t to = sweep.find(']', from);
  sweep.replace(from, to + 1 - from, "roadmap.seed: [7, 29, 48]");
  testing::WriteText(dir.file("subset.yaml"), sweep);
  const testing::CommandResult r = testing::RunMobman(
      "sweep " + dir.file("subset.yaml") + " --quiet --no-plots --jobs 2 --out " + dir.file("run"));
  ASSERT_EQ(r.status, 0) << r.out;
  for (int point = 0; point < 6; ++point) {
    const std::string run = dir.file("run") + "/points/" + std::to_string(point);
    const auto s = nlohmann::json::parse(testing::ReadText(run + "/summary.json"));
    EXPECT_EQ(s["status"], "arrived") << point << ": " << s["message"];
    EXPECT_TRUE(s["success"].get<bool>()) << point << ": " << s["failures"].dump();
    EXPECT_EQ(s["collisions"], 0) << point;
    EXPECT_EQ(s["arm"]["collisions"], 0) << point;
    EXPECT_GT(s["arm"]["min_clearance"].get<double>(), 0.0) << point;
  }
  const std::string results = testing::ReadText(dir.file("run") + "/results.csv");
  EXPECT_THAT(results, ::testing::HasSubstr("point,roadmap.seed,sonar.seed+closed_loop.seed,"));
}

}  // namespace
}  // namespace mobman
