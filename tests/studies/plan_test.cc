// `mobman plan` end to end, and the scenario reader.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "scenario.h"
#include "support/test_support.h"

namespace mobman {
namespace {

using ::testing::HasSubstr;

std::string DefaultScenario() { return testing::ReadText(DefaultScenarioPath()); }

nlohmann::json Summary(const std::string& dir) {
  return nlohmann::json::parse(testing::ReadText(dir + "/summary.json"));
}

TEST(PlanCommand, WritesPathsRoadmapAndPlotAndReloadsIdentically) {
  testing::TempDir dir;
  const std::string first = dir.file("first");
  testing::CommandResult r = testing::RunMobman("plan --nodes 300 --out " + first);
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* f :
       {"config.json", "roadmap.json", "nodes.csv", "path.csv", "scene.json", "summary.json"}) {
    EXPECT_TRUE(std::filesystem::exists(first + "/" + f)) << f;
  }
  const auto s = Summary(first);
  EXPECT_EQ(s["status"], "solved");
  EXPECT_EQ(s["roadmap"]["nodes"], 300);
  EXPECT_LE(s["smoothed_length"].get<double>(), s["path_length"].get<double>() + 1e-9);
  // The saved roadmap, loaded, answers the same query with the same nodes.
  const std::string second = dir.file("second");
  r = testing::RunMobman("plan --no-plots --roadmap " + first + "/roadmap.json --out " + second);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(testing::ReadText(first + "/nodes.csv"), testing::ReadText(second + "/nodes.csv"));
  EXPECT_EQ(testing::ReadText(first + "/path.csv"), testing::ReadText(second + "/path.csv"));
  EXPECT_EQ(Summary(second)["roadmap"]["source"], first + "/roadmap.json");
}

TEST(PlanCommand, SimulateDrivesAroundTheTrolley) {
  testing::TempDir dir;
  const std::string out = dir.file("sim");
  const testing::CommandResult r = testing::RunMobman("plan --simulate --no-plots --out " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto sim = Summary(out)["simulation"];
  EXPECT_TRUE(sim["reached_goal"].get<bool>());
  EXPECT_EQ(sim["collisions"], 0);
  // The trolley cuts the band in the lower corridor: at least one replan.
  EXPECT_GE(sim["replans"].get<int>(), 1);
  EXPECT_THAT(testing::ReadText(out + "/events.csv"), HasSubstr(",band_separated,"));
  EXPECT_THAT(testing::ReadText(out + "/events.csv"), HasSubstr(",goal_reached,goal,"));
  // scene.json: the resolved world, the trolley's track up to the end of
  // the run, the labelled nodes, the edges used (some blocked by the cut).
  const auto scene = nlohmann::json::parse(testing::ReadText(out + "/scene.json"));
  ASSERT_EQ(scene["moving"].size(), 1u);
  EXPECT_EQ(scene["moving"][0]["name"], "trolley");
  EXPECT_GE(scene["moving"][0]["poses"].size(), size_t(2 * 100));  // every 0.5 s, > 100 s
  EXPECT_EQ(scene["robot_footprint"].size(), 4u);
  int labelled = 0, blocked = 0;
  for (const auto& n : scene["roadmap_nodes"]) labelled += !n["label"].get<std::string>().empty();
  for (const auto& e : scene["edges_used"]) blocked += e["blocked"].get<bool>();
  EXPECT_EQ(labelled, 5);  // A-E
  EXPECT_GE(blocked, 1);
}

TEST(PlanCommand, UnreachableGoalIsAStatusWithItsOutputs) {
  testing::TempDir dir;
  // The goal boxed in by walls around it: valid, but not reachable.
  std::string text =
      testing::ReplaceOnce(DefaultScenario(), "  moving:",
                           "    - name: box_s\n"
                           "      polygon: [[8.7, 2.3], [9.9, 2.3], [9.9, 2.4], [8.7, 2.4]]\n"
                           "    - name: box_n\n"
                           "      polygon: [[8.7, 3.6], [9.9, 3.6], [9.9, 3.7], [8.7, 3.7]]\n"
                           "    - name: box_w\n"
                           "      polygon: [[8.7, 2.3], [8.8, 2.3], [8.8, 3.7], [8.7, 3.7]]\n"
                           "  moving:");
  testing::WriteText(dir.file("boxed.yaml"), text);
  const std::string out = dir.file("boxed");
  const testing::CommandResult r = testing::RunMobman("plan --nodes 300 --no-plots --scenario " +
                                                      dir.file("boxed.yaml") + " --out " + out);
  EXPECT_EQ(r.status, 1) << r.out;
  const auto s = Summary(out);
  EXPECT_NE(s["status"], "solved");
  EXPECT_TRUE(std::filesystem::exists(out + "/nodes.csv"));
}

TEST(PlanCommand, BadScenariosAreOneLine) {
  testing::TempDir dir;
  auto error_of = [&](const std::string& text) {
    testing::WriteText(dir.file("s.yaml"), text);
    const testing::CommandResult r = testing::RunMobman(
        "plan --no-plots --scenario " + dir.file("s.yaml") + " --out " + dir.file("o"));
    EXPECT_EQ(r.status, 2) << r.out;
    return r.out;
  };
  EXPECT_THAT(error_of(testing::ReplaceOnce(DefaultScenario(), "start: [1.5, 3.0, 0.0]",
                                            "start: [5.0, 1.0, 0.0]")),
              HasSubstr("query.start (5, 1, 0) puts the platform outside the world or into an "
                        "obstacle"));
  EXPECT_THAT(error_of(testing::ReplaceOnce(DefaultScenario(), "goal: [9.3, 3.0, 1.5708]",
                                            "goal: [12, 3.0, 0]")),
              HasSubstr("query.goal (12, 3, 0)"));
  EXPECT_THAT(
      error_of(testing::ReplaceOnce(DefaultScenario(), "  neighbours: 10", "  neighbors: 10")),
      HasSubstr("roadmap.neighbors"));
  EXPECT_THAT(error_of(testing::ReplaceOnce(DefaultScenario(), "radius: 0.3}", "radius: -1}")),
              HasSubstr("obstacle 'pillar': radius -1 must be > 0"));
  EXPECT_THAT(error_of(testing::ReplaceOnce(DefaultScenario(), "- name: pillar", "- name: [1, 2]")),
              HasSubstr("scenario '" + dir.file("s.yaml") + "', line 15"));
  testing::WriteText(dir.file("bad.fll"), "Engine: x\nInputVariable: d_v\n  term: A Wedge 1 2\n");
  EXPECT_THAT(error_of(DefaultScenario() + "band:\n  rules: " + dir.file("bad.fll") + "\n"),
              HasSubstr("line 3"));
  EXPECT_THAT(
      error_of(testing::ReplaceOnce(DefaultScenario(), "planner: fuzzy-band", "planner: astar")),
      HasSubstr("run.planner = 'astar', expected fuzzy-band or dwa"));
}

}  // namespace
}  // namespace mobman
