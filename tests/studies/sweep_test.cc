// `mobman sweep` and `mobman merge`: points, shards, merging, --jobs,
// random worlds, bad input.
#include "sweep.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "mobman/model/robot_description.h"
#include "navigation.h"
#include "scenario.h"
#include "support/test_support.h"
#include "yaml_config.h"

namespace mobman {
namespace {

using ::testing::HasSubstr;

// Four short navigation runs: two planners, two random draws each. The runs
// load one roadmap (learning it in each would be most of their cost,
// minutes under the sanitizers).
const char* kNavigateSweep = R"(study: navigate
args: [--t-max, "1.5", --roadmap, ROADMAP]
grid:
  run.planner: [fuzzy-band, dwa]
random:
  count: 2
  seed: 5
  integer:
    sonar.seed: [1, 1000]
  uniform:
    platform.max_speed: [0.2, 0.4]
)";

std::string Write(const testing::TempDir& dir, const std::string& name, const std::string& text) {
  testing::WriteText(dir.file(name), text);
  return dir.file(name);
}

// The navigation sweep with the default scenario's roadmap learned once in dir.
std::string NavigateSweep(const testing::TempDir& dir) {
  const std::string roadmap = dir.file("roadmap") + "/roadmap.json";
  if (!std::filesystem::exists(roadmap)) {
    const testing::CommandResult r =
        testing::RunMobman("plan --no-plots --scenario " + DefaultNavigationScenarioPath() +
                           " --out " + dir.file("roadmap"));
    EXPECT_EQ(r.status, 0) << r.out;
  }
  return testing::ReplaceOnce(kNavigateSweep, "ROADMAP", roadmap);
}

TEST(Sweep, PointsAreTheGridTimesTheDrawsAndDoNotDependOnTheShard) {
  testing::TempDir dir;
  const SweepSpec s = LoadSweep(Write(dir, "s.yaml", NavigateSweep(dir)));
  ASSERT_EQ(s.points.size(), 4u);
  EXPECT_EQ(s.grid_keys, std::vector<std::string>{"run.planner"});
  EXPECT_EQ(s.random_keys, (std::vector<std::string>{"platform.max_speed", "sonar.seed"}));
  // The grid's last key varies slowest across draws: points 0, 1 fuzzy-band.
  EXPECT_EQ(s.points[0].values[0].text, "fuzzy-band");
  EXPECT_EQ(s.points[1].values[0].text, "fuzzy-band");
  EXPECT_EQ(s.points[3].values[0].text, "dwa");
  for (const auto& p : s.points) {
    const double speed = std::stod(p.values[1].text);
    EXPECT_GE(speed, 0.2);
    EXPECT_LE(speed, 0.4);
    const long seed = std::stol(p.values[2].text);
    EXPECT_GE(seed, 1);
    EXPECT_LE(seed, 1000);
  }
  // The point's configuration is the base with its values written in, and
  // the scenario reader takes it.
  testing::WriteText(dir.file("p.yaml"), PointConfiguration(s, s.points[3]));
  const Scenario sc = LoadScenario(dir.file("p.yaml"));
  EXPECT_EQ(sc.planner, "dwa");
  EXPECT_EQ(sc.platform.max_speed, std::stod(s.points[3].values[1].text));
  EXPECT_EQ(long(sc.sonar.seed), std::stol(s.points[3].values[2].text));
  // The rest untouched: the base's labels (and no via: the planner routes).
  EXPECT_TRUE(sc.via.empty());
  ASSERT_EQ(sc.labels.size(), 5u);
  EXPECT_EQ(sc.labels[3].first, "C");
  EXPECT_EQ(sc.labels[3].second.x, 12.6);
  // Loading again gives the same points and fingerprint; another seed does not.
  const SweepSpec again = LoadSweep(dir.file("s.yaml"));
  EXPECT_EQ(again.fingerprint, s.fingerprint);
  const SweepSpec other = LoadSweep(
      Write(dir, "t.yaml", testing::ReplaceOnce(NavigateSweep(dir), "seed: 5", "seed: 6")));
  EXPECT_NE(other.fingerprint, s.fingerprint);
}

// A tied axis ("a+b"): one value written into each named key, as
// `navigate --seed S` sets the sonar's and the MENNs' seeds together.
TEST(Sweep, ATiedAxisWritesItsValueIntoEachKey) {
  testing::TempDir dir;
  const SweepSpec s = LoadSweep(Write(dir, "s.yaml",
                                      "study: navigate\ngrid:\n  roadmap.seed: [4, 5]\n"
                                      "  sonar.seed+closed_loop.seed: [7, 8]\n"));
  ASSERT_EQ(s.points.size(), 4u);
  EXPECT_EQ(s.grid_keys, (std::vector<std::string>{"roadmap.seed", "sonar.seed+closed_loop.seed"}));
  testing::WriteText(dir.file("p.yaml"), PointConfiguration(s, s.points[1]));
  const Scenario sc = LoadScenario(dir.file("p.yaml"));
  EXPECT_EQ(sc.roadmap.seed, 4u);
  EXPECT_EQ(sc.sonar.seed, 8u);
  EXPECT_EQ(sc.closed_loop.seed, 8);
}

// A node as text that tells apart what YAML does: kinds, order, scalars
// and what they are: a quoted scalar is a string, a plain one a string
// unless it reads as a boolean or a number ("a, b" plain and quoted are the
// same string; 1e-5 plain and quoted are not).
std::string Canonical(const YAML::Node& n) {
  if (n.IsScalar()) {
    bool typed = false;
    if (n.Tag() == "?") {
      try {
        n.as<bool>();
        typed = true;
      } catch (const YAML::Exception&) {
      }
      double x = 0.0;
      typed = typed || YamlConfig::AsDouble(n, &x);
    }
    return (typed ? "plain|" : "string|") + n.Scalar();
  }
  if (n.IsNull()) return "null";
  std::string out = n.IsMap() ? "{" : "[";
  for (const auto& e : n) {
    out += n.IsMap() ? Canonical(e.first) + ":" + Canonical(e.second) : Canonical(e);
    out += ",";
  }
  return out + (n.IsMap() ? "}" : "]");
}

// PointConfigurations (the base emitted once, each point's values put in
// their places) gives every point the configuration PointNode and
// PointConfiguration do: values that need quoting in a flow context or a
// block one, tied keys, keys that make new sections, a section in flow
// style in the base, random draws.
TEST(Sweep, FastPointConfigurationsAreThePointsOwnConfigurations) {
  testing::TempDir dir;
  Write(dir, "base.yaml",
        "study_label: base\nclosed_loop: {seed: 3, rtol: 1.0e-6}\nrun:\n  planner: dwa\n"
        "list: [1, 2]\n");
  const SweepSpec s = LoadSweep(Write(
      dir, "s.yaml",
      "study: navigate\nbase: base.yaml\ngrid:\n"
      "  study_label+closed_loop.label: ['a, b', 'x: y', \"it's\", '#hash', '[1]', '', 'yes', '~', "
      "1e-5, true,"
      " '{k: v}', \"two\\nlines\", '-', '? q', 'mobman-sweep-value-']\n"
      "  closed_loop.seed+new.section.seed: [1, 20]\n"
      "random:\n  count: 2\n  seed: 3\n  uniform:\n    closed_loop.rtol: [1.0e-8, 1.0e-4]\n"));
  ASSERT_EQ(s.points.size(), 15u * 2u * 2u);
  PointConfigurations fast(s);
  for (const SweepPoint& p : s.points) {
    const YAML::Node reference = PointNode(s, p);
    EXPECT_EQ(Canonical(fast.node(p)), Canonical(reference)) << "point " << p.index;
    // The text, read back, is what the reference's own text reads back as.
    EXPECT_EQ(Canonical(YAML::Load(fast.text(p))), Canonical(YAML::Load(PointConfiguration(s, p))))
        << "point " << p.index << ":\n"
        << fast.text(p);
  }
  // The spec's base is not changed by either.
  EXPECT_EQ(s.base_root["closed_loop"]["seed"].as<int>(), 3);
  EXPECT_FALSE(s.base_root["new"]);
}

// The dry run checks the points on every core; the point reported is the
// first refused one, its message naming the line of its own file.
TEST(Sweep, TheFirstRefusedPointIsReportedWithItsFilesLine) {
  testing::TempDir dir;
  const std::string file =
      Write(dir, "s.yaml",
            "study: navigate\ngrid:\n  platform.max_speed: [0.3, 0.4, 0.5, fast, 0.2, -2, 0.1, "
            "slow]\n  sonar.seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16]\n");
  const testing::CommandResult r =
      testing::RunMobman("sweep " + file + " --dry-run --out " + dir.file("r"));
  EXPECT_EQ(r.status, 2) << r.out;
  // Point 48 = max_speed "fast" with sonar.seed 1 (the grid's last key
  // varies fastest); the line is the file's, where the base has none.
  const std::string config = dir.file("r") + "/configs/48.yaml";
  EXPECT_THAT(r.out, HasSubstr("point 48 ( platform.max_speed=fast sonar.seed=1 ): scenario '" +
                               config + "', line "))
      << r.out;
  const std::string text = testing::ReadText(config);
  const size_t at = text.find("max_speed: fast");
  ASSERT_NE(at, std::string::npos);
  const long line = 1 + std::count(text.begin(), text.begin() + long(at), '\n');
  EXPECT_THAT(r.out, HasSubstr("line " + std::to_string(line) +
                               ": platform.max_speed has the wrong type or is not a number"))
      << r.out;
}

TEST(Sweep, ShardedAndMergedEqualsTheWholeSweepAtAnyJobs) {
  testing::TempDir dir;
  const std::string file = Write(dir, "s.yaml", NavigateSweep(dir));
  const std::string whole = dir.file("whole"), p1 = dir.file("p1"), p2 = dir.file("p2"),
                    merged = dir.file("merged"), serial = dir.file("serial");
  testing::CommandResult r =
      testing::RunMobman("sweep " + file + " --quiet --jobs 2 --out " + whole);  // with its figure
  ASSERT_EQ(r.status, 0) << r.out;
  ASSERT_EQ(testing::RunMobman("sweep " + file + " --quiet --no-plots --out " + serial).status, 0);
  ASSERT_EQ(
      testing::RunMobman("sweep " + file + " --quiet --no-plots --shard 2/2 --out " + p2).status,
      0);
  ASSERT_EQ(
      testing::RunMobman("sweep " + file + " --quiet --no-plots --shard 1/2 --out " + p1).status,
      0);
  r = testing::RunMobman("merge " + p2 + " " + p1 + " --no-plots --out " + merged);
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* f : {"results.csv", "aggregate.csv"}) {
    const std::string w = testing::ReadText(whole + "/" + f);
    EXPECT_EQ(w, testing::ReadText(merged + "/" + f)) << f;
    EXPECT_EQ(w, testing::ReadText(serial + "/" + f)) << f << " with --jobs 1";
  }
  // Each shard ran its own points only: 2 of 4, disjoint.
  const std::string a = testing::ReadText(p1 + "/results.csv");
  const std::string b = testing::ReadText(p2 + "/results.csv");
  EXPECT_EQ(std::count(a.begin(), a.end(), '\n'), 3);
  EXPECT_EQ(std::count(b.begin(), b.end(), '\n'), 3);
  EXPECT_THAT(a, HasSubstr("\n0,"));
  EXPECT_THAT(b, HasSubstr("\n1,"));
  // Every run's directory and log are kept.
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(std::filesystem::exists(whole + "/points/" + std::to_string(i) + "/summary.json"));
    EXPECT_TRUE(std::filesystem::exists(whole + "/logs/" + std::to_string(i) + ".log"));
  }
  EXPECT_TRUE(std::filesystem::exists(whole + "/sweep.png"));
  EXPECT_FALSE(std::filesystem::exists(serial + "/sweep.png"));
  const auto j = nlohmann::json::parse(testing::ReadText(whole + "/sweep.json"));
  EXPECT_EQ(j["rows"], 4);
  EXPECT_EQ(j["run_errors"], 0);
  // Merging an incomplete or mixed set of parts is refused.
  r = testing::RunMobman("merge " + p1 + " --out " + dir.file("m2"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("shards 2 of 2 are missing"));
  r = testing::RunMobman("merge " + p1 + " " + p1 + " --out " + dir.file("m3"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("shard 1 is given twice"));
  const std::string other =
      Write(dir, "o.yaml", testing::ReplaceOnce(NavigateSweep(dir), "seed: 5", "seed: 6"));
  ASSERT_EQ(testing::RunMobman("sweep " + other + " --quiet --no-plots --shard 2/2 --out " +
                               dir.file("o2"))
                .status,
            0);
  r = testing::RunMobman("merge " + p1 + " " + dir.file("o2") + " --out " + dir.file("m4"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("is a part of another sweep"));
  // A part's results.csv damaged: each row is checked against its sweep.json
  // (each of these merged with exit 0 before: a point missing, a 5-field
  // row, a point that does not exist).
  const std::string rows = testing::ReadText(p1 + "/results.csv");
  const size_t last = rows.rfind('\n', rows.size() - 2) + 1;
  const std::string row2 = rows.substr(last);
  for (const auto& [damaged, says] : std::vector<std::pair<std::string, std::string>>{
           {rows.substr(0, last), "has 1 rows, its sweep.json says 2"},
           {rows.substr(0, last + row2.size() / 2) + "\n", "fields, the header"},
           {rows.substr(0, last) + "98" + row2.substr(row2.find(',')),
            "a row's point '98' is not a point of shard 1/2 of a sweep of 4 points"}}) {
    SCOPED_TRACE(says);
    const std::string part = dir.file("damaged");
    std::filesystem::remove_all(part);
    std::filesystem::copy(p1, part, std::filesystem::copy_options::recursive);
    testing::WriteText(part + "/results.csv", damaged);
    r = testing::RunMobman("merge " + part + " " + p2 + " --no-plots --out " + dir.file("m5"));
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_THAT(r.out, HasSubstr(says));
    EXPECT_FALSE(std::filesystem::exists(dir.file("m5")));
  }
}

TEST(Sweep, ARerunWithForceResumesWhatFinishedAndRerunsTheRest) {
  // A sweep killed during a point and rerun with --force showed the earlier
  // runs' summaries for points its own runs refused (exit 2), and after other
  // arguments the old numbers.
  testing::TempDir dir;
  const std::string file = Write(dir, "s.yaml", NavigateSweep(dir));
  const std::string out = dir.file("run");
  ASSERT_EQ(testing::RunMobman("sweep " + file + " --quiet --no-plots --out " + out).status, 0);
  const std::string first = testing::ReadText(out + "/results.csv");
  // As if killed while point 2 ran: it never recorded that it finished.
  std::filesystem::remove(out + "/points/2/sweep_point.json");
  testing::CommandResult r =
      testing::RunMobman("sweep " + file + " --no-plots --force --out " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  size_t resumed = 0;
  for (size_t at = r.out.find("resumed ("); at != std::string::npos;
       at = r.out.find("resumed (", at + 1))
    ++resumed;
  EXPECT_EQ(resumed, 3u) << r.out;
  EXPECT_THAT(r.out, HasSubstr("point 2: exit"));
  EXPECT_EQ(testing::ReadText(out + "/results.csv"), first);  // the runs are deterministic
  EXPECT_EQ(nlohmann::json::parse(testing::ReadText(out + "/sweep.json"))["resumed_points"], 3);
  // Other arguments: every point runs again, with them.
  const std::string longer =
      Write(dir, "s2.yaml",
            testing::ReplaceOnce(NavigateSweep(dir), "--t-max, \"1.5\"", "--t-max, \"2.5\""));
  r = testing::RunMobman("sweep " + longer + " --quiet --no-plots --force --out " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(nlohmann::json::parse(testing::ReadText(out + "/sweep.json"))["resumed_points"], 0);
  EXPECT_NE(testing::ReadText(out + "/results.csv"), first);
  const auto summary = nlohmann::json::parse(testing::ReadText(out + "/points/1/summary.json"));
  EXPECT_THAT(summary.dump(), HasSubstr("2.5")) << "the point ran with --t-max 2.5";
}

TEST(Sweep, AUubSweepRunsTheStudyPerPoint) {
  testing::TempDir dir;
  Write(dir, "uub.yaml", R"(trials: 1
duration: 1.0
transient: 0.5
series_trials: 1
baselines: [pd_gravity]
reference:
  move_time: 0.5
bounds:
  pilot_trials: 1
kd_sweep:
  values: [10.0]
  trials: 1
subsystems: [arm_fixed_base]
negative_controls:
  names: []
)");
  const std::string file = Write(dir, "s.yaml", R"(study: uub
base: uub.yaml
grid:
  controller.kd: [5.0, 20.0]
)");
  const testing::CommandResult r =
      testing::RunMobman("sweep " + file + " --quiet --no-plots --jobs 2 --out " + dir.file("run"));
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string res = testing::ReadText(dir.file("run") + "/results.csv");
  EXPECT_THAT(res, HasSubstr("point,controller.kd,exit_status,complete,trials,passed"));
  EXPECT_THAT(res, HasSubstr("\n0,5.0,0,true,1,"));  // the value as written in the sweep file
  EXPECT_THAT(res, HasSubstr("\n1,20.0,0,true,1,"));
  // sweep.json's all_runs: each metric over every run of the sweep (its
  // extremes are the two points' values).
  const auto sweep = nlohmann::json::parse(testing::ReadText(dir.file("run") + "/sweep.json"));
  const auto& all = sweep["all_runs"];
  EXPECT_EQ(all["runs"], 2);
  EXPECT_EQ(all["run_errors"], 0);
  const auto& worst = all["metrics"]["worst_ultimate_error_over_bound"];
  ASSERT_EQ(worst["count"], 2);
  std::vector<double> values;
  for (const auto& line : {res.substr(res.find("\n0,")), res.substr(res.find("\n1,"))}) {
    const std::string row = line.substr(1, line.find('\n', 1) - 1);
    // The column after numerical_failures (the 9th).
    size_t at = 0;
    for (int k = 0; k < 8; ++k) at = row.find(',', at) + 1;
    values.push_back(std::stod(row.substr(at, row.find(',', at) - at)));
  }
  EXPECT_EQ(worst["max"].get<double>(), std::max(values[0], values[1]));
  EXPECT_EQ(worst["min"].get<double>(), std::min(values[0], values[1]));
  EXPECT_EQ(all["metrics"]["complete"]["rate"], 1.0);  // true/false metrics: their rate
  const auto cfg =
      nlohmann::json::parse(testing::ReadText(dir.file("run") + "/points/1/config.json"));
  EXPECT_EQ(cfg["controller"]["kd"], 20.0);
  // Again into the same directory: refused without --force; with it, every
  // point runs again (each run writing into its earlier directory) and the
  // table is the same.
  const testing::CommandResult again =
      testing::RunMobman("sweep " + file + " --quiet --no-plots --jobs 2 --out " + dir.file("run"));
  EXPECT_EQ(again.status, 2) << again.out;
  const testing::CommandResult forced = testing::RunMobman(
      "sweep " + file + " --quiet --no-plots --jobs 2 --force --out " + dir.file("run"));
  ASSERT_EQ(forced.status, 0) << forced.out;
  const std::string res2 = testing::ReadText(dir.file("run") + "/results.csv");
  EXPECT_THAT(res2, HasSubstr("\n0,5.0,0,true,1,"));
  EXPECT_THAT(res2, HasSubstr("\n1,20.0,0,true,1,"));
}

// A metric's part of digits indexes an array of the summary (the operating
// envelope's per-joint arrays, per_trial); past its end the cell is empty.
TEST(Sweep, AMetricCanIndexAnArrayOfTheSummary) {
  testing::TempDir dir;
  Write(dir, "uub.yaml", R"(trials: 1
duration: 1.0
transient: 0.5
series_trials: 0
baselines: []
bounds:
  pilot_trials: 1
kd_sweep:
  values: []
  trials: 0
subsystems: [arm_fixed_base]
negative_controls:
  names: []
)");
  const std::string file = Write(dir, "s.yaml", R"(study: uub
base: uub.yaml
grid:
  controller.kd: [10.0]
metrics: [per_trial.0.status, per_trial.0.trial, per_trial.1.status, trials.0]
)");
  const testing::CommandResult r =
      testing::RunMobman("sweep " + file + " --quiet --no-plots --out " + dir.file("run"));
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string res = testing::ReadText(dir.file("run") + "/results.csv");
  EXPECT_THAT(res, HasSubstr("per_trial.0.status,per_trial.0.trial,per_trial.1.status,trials.0\n"));
  // Trial 0 is there (the point's own exit status before it: a one-second
  // study's verdict); there is no second trial; `trials` is a number, not
  // an array.
  EXPECT_THAT(res, HasSubstr(",\"ok\",0,,\n"));
}

TEST(Sweep, RandomWorldsAreValidScenariosWithAFreeStartAndGoal) {
  testing::TempDir dir;
  const RobotDescription& robot = testing::DefaultRobot();
  const Polygon footprint = PlatformFootprint(robot, 0.0);
  std::set<std::string> distinct;
  for (int w = 0; w < 30; ++w) {
    const std::string text = RandomWorldScenario(1, w);
    distinct.insert(text);
    testing::WriteText(dir.file("w.yaml"), text);
    const Scenario s = LoadScenario(dir.file("w.yaml"));
    EXPECT_NO_THROW(CheckQuery(s, footprint)) << "world " << w;
    EXPECT_GE(s.scene.moving.size(), 1u) << "world " << w;
    EXPECT_GE(s.scene.obstacles.size(), 2u) << "world " << w;  // the doorway's wall
  }
  EXPECT_EQ(distinct.size(), 30u);
  EXPECT_EQ(RandomWorldScenario(1, 3), RandomWorldScenario(1, 3));
  EXPECT_NE(RandomWorldScenario(1, 3), RandomWorldScenario(2, 3));
}

// The solvability check: a disc of the platform's radius through a wall's
// doorway (the negative controls: no doorway, and one narrower than the
// disc).
TEST(Sweep, WorldSolvableFindsTheWayThroughADoorwayAndNoneWithout) {
  const Eigen::Vector2d start(1.0, 3.0), goal(11.0, 3.0);
  auto wall = [](double lo, double hi) {
    return std::vector<std::array<double, 4>>{{4.9, 0.0, 5.1, lo}, {4.9, hi, 5.1, 6.0}};
  };
  EXPECT_TRUE(WorldSolvable(12, 6, wall(2.5, 3.5), start, goal, 0.4));     // a 1 m door
  EXPECT_FALSE(WorldSolvable(12, 6, wall(2.65, 3.35), start, goal, 0.4));  // 0.7 m < 0.8 m
  EXPECT_FALSE(WorldSolvable(12, 6, wall(3.0, 3.0), start, goal, 0.4));    // no door
  // A box round the goal closes it off, even with the door.
  auto boxed = wall(2.5, 3.5);
  boxed.push_back({10.2, 2.2, 11.8, 2.3});
  boxed.push_back({10.2, 3.7, 11.8, 3.8});
  boxed.push_back({10.2, 2.2, 10.3, 3.8});
  EXPECT_FALSE(WorldSolvable(12, 6, boxed, start, goal, 0.4));
}

// World 4 of seed 1 is one whose first draw of boxes closes the right room
// (no route at all); its boxes are drawn again until the roadmap finds a
// route, which `mobman navigate` checks before it runs.
TEST(Sweep, EveryRandomWorldOfTheBenchmarkHasARouteToItsGoal) {
  testing::TempDir dir;
  testing::WriteText(dir.file("w4.yaml"), RandomWorldScenario(1, 4));
  const Scenario s = LoadScenario(dir.file("w4.yaml"));
  const Polygon footprint = PlatformFootprint(testing::DefaultRobot(), 0.0);
  Roadmap map = Roadmap::Learn(s.scene, footprint, s.roadmap, s.labels);
  EXPECT_NO_THROW(CheckGoalReachable(s, &map));
}

TEST(Sweep, BadInputStopsTheSweepBeforeAnyRun) {
  testing::TempDir dir;
  struct Case {
    std::string yaml, message;
  };
  const std::vector<Case> cases = {
      {"study: navigat\n", "study 'navigat' is not one of navigate, accuracy, uub"},
      {"study: navigate\ngird:\n  run.planner: [dwa]\n", "unknown key 'gird'"},
      {"study: navigate\ngrid:\n  run.planner: []\n", "grid.run.planner must be a non-empty list"},
      {"study: navigate\nrandom:\n  count: 2\n  uniform:\n    platform.max_speed: [0.4, 0.2]\n",
       "must be [low, high] with low <= high"},
      {"study: navigate\nargs: [--out, x]\n", "args must not contain --out"},
      {"study: navigate\ngrid:\n  closed_loop.max_order: [2, 9]\n",
       "point 1 ( closed_loop.max_order=9 ): scenario"},
      {"study: navigate\ngrid:\n  closed_loop.rtl: [1e-4]\n", "unknown key 'closed_loop.rtl'"},
      {"study: navigate\ngrid:\n  sonar.seed+: [1]\n", "grid key 'sonar.seed+' is not a key"},
      {"study: navigate\ngrid:\n  sonar..seed: [1]\n", "grid key 'sonar..seed' is not a key"},
      {"study: navigate\nrandom:\n  count: 1\n  integer:\n    +sonar.seed: [1, 9]\n",
       "random.integer key '+sonar.seed' is not a key"},
      {"study: navigate\ngrid:\n  sonar.seed+closed_loop.sed: [1]\n",
       "unknown key 'closed_loop.sed'"},
      {"study: navigate\ngrid:\n  a: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\n  b: [1, 2, 3, 4, 5, 6, 7, "
       "8, "
       "9, 10]\n  c: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\n  d: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\n  e: "
       "[1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11]\n",
       "more than 100000 points"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const std::string file = Write(dir, "s" + std::to_string(i) + ".yaml", cases[i].yaml);
    const testing::CommandResult r = testing::RunMobman(
        "sweep " + file + " --quiet --no-plots --out " + dir.file("r" + std::to_string(i)));
    EXPECT_EQ(r.status, 2) << "case " << i << ": " << r.out;
    EXPECT_THAT(r.out, HasSubstr(cases[i].message)) << "case " << i;
    EXPECT_FALSE(std::filesystem::exists(dir.file("r" + std::to_string(i)) + "/points/0"))
        << "case " << i;
  }
  const std::string ok = Write(dir, "ok.yaml", "study: navigate\n");
  for (const char* shard : {"0/2", "3/2", "1-2", "2"}) {
    const testing::CommandResult r =
        testing::RunMobman("sweep " + ok + " --shard " + std::string(shard));
    EXPECT_EQ(r.status, 2) << shard;
    EXPECT_THAT(r.out, HasSubstr("expected K/N with 1 <= K <= N")) << shard;
  }
}

}  // namespace
}  // namespace mobman

namespace mobman {
namespace {

TEST(Sweep, TheSlurmScriptQueuesTheShardsAndTheirMerge) {
  // A stand-in for sbatch that runs each job at once: the array's tasks one
  // by one with SLURM_ARRAY_TASK_ID set, then the dependent merge.
  testing::TempDir dir;
  const std::string bin = dir.file("bin");
  std::filesystem::create_directory(bin);
  testing::WriteText(bin + "/sbatch", R"(#!/usr/bin/env bash
array=""; wrap=""
for a in "$@"; do
  case "$a" in
    --array=*) array="${a#--array=}" ;;
    --wrap=*) wrap="${a#--wrap=}" ;;
  esac
done
if [ -n "$array" ]; then
  for k in $(seq "${array%-*}" "${array#*-}"); do SLURM_ARRAY_TASK_ID=$k bash -c "$wrap" >/dev/null; done
else
  bash -c "$wrap" >/dev/null
fi
echo 42
)");
  std::filesystem::permissions(bin + "/sbatch", std::filesystem::perms::owner_all);
  const std::string sweep = Write(dir, "s.yaml", NavigateSweep(dir));
  const std::string out = dir.file("cluster");
  const std::string cmd = "PATH=" + bin + ":$PATH MOBMAN=" + MOBMAN_BINARY + " bash " +
                          MOBMAN_SOURCE_DIR + "/scripts/slurm-sweep.sh " + sweep + " " + out +
                          " 3 1 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string text;
  char buf[4096];
  for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) text.append(buf, n);
  ASSERT_EQ(pclose(p), 0) << text;
  // Three shards of four points (one shard holds two), merged: the whole sweep.
  ASSERT_EQ(testing::RunMobman("sweep " + sweep + " --quiet --no-plots --out " + dir.file("whole"))
                .status,
            0);
  EXPECT_EQ(testing::ReadText(out + "/merged/results.csv"),
            testing::ReadText(dir.file("whole") + "/results.csv"));
  EXPECT_FALSE(std::filesystem::exists(out + "/check"));
}

}  // namespace
}  // namespace mobman
