// The paper's observations (Section 5) checked on the full default scenario
// of `mobman navigate`, with its figures. Slow (about 20 s in a Release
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
  const testing::CommandResult r = testing::RunMobman("navigate --quiet --out " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto s = nlohmann::json::parse(testing::ReadText(out + "/summary.json"));
  EXPECT_EQ(s["status"], "arrived");
  EXPECT_TRUE(s["reached_goal"].get<bool>());
  EXPECT_EQ(s["collisions"], 0);
  EXPECT_GT(s["min_stability_margin"].get<double>(), 0.0);
  ASSERT_EQ(s["paper_checks"].size(), 5u);
  for (const auto& [name, check] : s["paper_checks"].items()) {
    EXPECT_TRUE(check["pass"].get<bool>()) << name << ": " << check.dump();
  }
  // The return is to node E, after the band was cut on the leg E -> C.
  EXPECT_EQ(s["paper_checks"]["returns_to_node_e_and_replans"]["returned_to"], "E");
  EXPECT_THAT(testing::ReadText(out + "/events.csv"), ::testing::HasSubstr(",band_separated,C,"));
  EXPECT_EQ(s["plots"], "written");
  for (const char* f : {"fig12_top_view.png", "fig13_pose.png", "fig14_velocity.png",
                        "fig15_arm_joints.png", "stability_margin.png", "currents_voltages.png",
                        "tracking_errors.png", "weight_norms.png", "top_view.gif"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
    EXPECT_FALSE(std::filesystem::exists(out + "/" + f + ".partial.png")) << f;
  }
}

TEST(NavigateSlow, TheResultsDoNotDependOnTheProcessMemoryLayout) {
  // The same scenario twice, once with one more key at its default value: a
  // different heap layout only. With ATLAS as the system's BLAS this diverged
  // after about 35-100 s; the reference BLAS and LAPACK the programs load
  // (CMakeLists.txt) compute the same bits wherever the data lies.
  testing::TempDir dir;
  const std::string base = testing::ReadText(DataDir() + "/scenarios/section5.yaml");
  testing::WriteText(dir.file("a.yaml"), base);
  testing::WriteText(dir.file("b.yaml"), base + "closed_loop:\n  velocity_ramp: 0.4\n");
  for (const char* f : {"a", "b"}) {
    const testing::CommandResult r = testing::RunMobman(
        std::string("navigate --t-max 100 --no-plots --quiet --scenario ") +
        dir.file(std::string(f) + ".yaml") + " --out " + dir.file(std::string("run_") + f));
    ASSERT_EQ(r.status, 1) << r.out;  // not at the goal by 100 s
  }
  EXPECT_EQ(testing::ReadText(dir.file("run_a") + "/trajectory.csv"),
            testing::ReadText(dir.file("run_b") + "/trajectory.csv"));
  const auto config = nlohmann::json::parse(testing::ReadText(dir.file("run_a") + "/config.json"));
  EXPECT_THAT(config["libraries"]["blas"].get<std::string>(),
              ::testing::HasSubstr("/blas/libblas.so.3"));
  EXPECT_THAT(config["libraries"]["lapack"].get<std::string>(),
              ::testing::HasSubstr("/lapack/liblapack.so.3"));
}

}  // namespace
}  // namespace mobman
