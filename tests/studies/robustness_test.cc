// Robustness of the program around the readers (docs/reliability.md): no
// shell, no write through a planted symbolic link, no crash, bounded
// resources, the exit contract. Every test runs the mobman program as a user
// would and asserts the exit status, the one line it prints and what is left
// on disk. The payloads are this file's own.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "output.h"
#include "support/test_support.h"

namespace mobman {
namespace {

namespace fs = std::filesystem;
using testing::CommandResult;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::RunMobmanArgv;
using ::testing::StartsWith;

// The lines of the output that are not empty.
std::vector<std::string> Lines(const std::string& out) {
  std::vector<std::string> lines;
  std::string cur;
  for (char c : out) {
    if (c == '\n') {
      if (!cur.empty()) lines.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) lines.push_back(cur);
  return lines;
}

// Bad input: exit status 2 and exactly one line, "mobman: error: ...",
// which contains `names`.
void ExpectOneLineError(const CommandResult& r, const std::string& names) {
  EXPECT_EQ(r.status, 2) << r.out;
  const std::vector<std::string> lines = Lines(r.out);
  ASSERT_EQ(lines.size(), 1u) << r.out;
  EXPECT_THAT(lines[0], StartsWith("mobman: error: "));
  EXPECT_THAT(lines[0], HasSubstr(names));
}

// A short plant demonstration (about 0.5 s of simulated time) into `out`.
std::vector<std::string> ShortDemo(const std::string& out) {
  return {"plant-demo", "--fall-duration", "0.05", "--step-duration", "0.05", "--out", out};
}

std::string Edited(const std::string& path, const std::string& from, const std::string& to) {
  return testing::ReplaceOnce(testing::ReadText(path), from, to);
}

// `mobman model inspect` at the zero configuration with one robot file
// replaced (`flag`: --robot or --actuation).
CommandResult InspectWith(const std::string& flag, const std::string& file) {
  return RunMobmanArgv({"model", "inspect", flag, file, "--q", "0,0,0,0,0,0,0,0,0,0,0,0"});
}

// --- no shell ---------------------------------------------------------------

TEST(NoShell, AQuoteInTheRunDirectoryRunsNothingAndTheFiguresAreDrawn) {
  testing::TempDir dir;
  const std::string marker = dir.file("INJECTED");
  // Under the old `sh -c "python3 '<script>' '<dir>'"` this closed the
  // quote and ran touch.
  const std::string out = dir.file("x'; touch " + marker + "; echo '");
  const CommandResult r = RunMobmanArgv(ShortDemo(out));
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_FALSE(fs::exists(marker)) << "a command in --out was run";
  const auto summary = nlohmann::json::parse(testing::ReadText(out + "/summary.json"));
  EXPECT_EQ(summary["plot"], "written") << r.out;
  EXPECT_TRUE(fs::exists(out + "/plant_demo.png"));
}

TEST(NoShell, AFailingFigureIsReportedAsFailedInTheSummary) {
  testing::TempDir dir;
  // A data directory whose plot script fails; the robots are the shipped ones.
  const std::string data = dir.file("data");
  fs::create_directories(data + "/scripts");
  fs::create_directory_symlink(testing::DataDir() + "/robots", data + "/robots");
  testing::WriteText(data + "/scripts/plot_plant_demo.py", "import sys\nsys.exit(7)\n");
  const std::string out = dir.file("bob's run");
  const CommandResult r = RunMobmanArgv(ShortDemo(out), {"MOBMAN_DATA_DIR=" + data});
  EXPECT_EQ(r.status, 0) << r.out;
  const auto summary = nlohmann::json::parse(testing::ReadText(out + "/summary.json"));
  EXPECT_THAT(summary["plot"].get<std::string>(), StartsWith("failed: "));
  EXPECT_THAT(summary["plot"].get<std::string>(), HasSubstr("status 7"));
  EXPECT_THAT(r.out, HasSubstr("warning: figures not drawn"));
}

// --- output files created safely ---------------------------------------------

TEST(SafeOutput, APlantedSymlinkIsReplacedNotWrittenThrough) {
  testing::TempDir dir;
  const std::string out = dir.file("run");
  fs::create_directory(out);
  const std::string victim = dir.file("victim"), victim2 = dir.file("victim2");
  testing::WriteText(victim, "precious\n");
  testing::WriteText(victim2, "precious too\n");
  fs::create_symlink(victim, out + "/fall.csv.partial");  // the temporary's name
  fs::create_symlink(victim2, out + "/summary.json");     // a final name
  std::vector<std::string> args = ShortDemo(out);
  args.insert(args.end(), {"--force", "--no-plots"});
  const CommandResult r = RunMobmanArgv(args);
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(testing::ReadText(victim), "precious\n");
  EXPECT_EQ(testing::ReadText(victim2), "precious too\n");
  EXPECT_FALSE(fs::is_symlink(out + "/summary.json"));
  EXPECT_FALSE(fs::is_symlink(out + "/fall.csv"));
  EXPECT_TRUE(fs::is_regular_file(out + "/fall.csv"));
}

TEST(SafeOutput, TheRoadmapAndTheFiguresAreWrittenByTheSafeWriter) {
  // roadmap.json was opened O_CREAT | O_TRUNC under its temporary name, and
  // so was every figure (matplotlib): a planted link's target was overwritten.
  testing::TempDir dir;
  const std::string out = dir.file("run");
  fs::create_directory(out);
  std::vector<std::string> victims;
  for (const char* name : {"roadmap.json.partial", "plan.png.partial"}) {
    victims.push_back(dir.file(std::string("victim-") + name));
    testing::WriteText(victims.back(), "precious\n");
    fs::create_symlink(victims.back(), out + "/" + name);
  }
  // 150 nodes: the figure in under a second (the default 1000 take 4 s).
  const CommandResult r = RunMobmanArgv({"plan", "--nodes", "150", "--force", "--out", out});
  EXPECT_EQ(r.status, 0) << r.out;
  for (const std::string& v : victims) EXPECT_EQ(testing::ReadText(v), "precious\n") << v;
  for (const char* name : {"roadmap.json", "plan.png"}) {
    EXPECT_TRUE(fs::is_regular_file(out + "/" + name)) << name << "\n" << r.out;
    EXPECT_FALSE(fs::is_symlink(out + "/" + name)) << name;
    EXPECT_FALSE(fs::exists(out + "/" + name + std::string(".partial"))) << name;
  }
}

TEST(SafeOutput, AFileSizeLimitOnTheRoadmapLeavesASummarySayingSo) {
  // roadmap.json (580 KiB) over `ulimit -f` ended the run with no
  // summary.json, though the summary would fit.
  testing::TempDir dir;
  for (const char* command : {"plan", "navigate"}) {
    SCOPED_TRACE(command);
    const std::string out = dir.file(command);
    // dash's ulimit -f counts 512-byte blocks: 100 KiB.
    const std::string line = "ulimit -f 200 && " + std::string(MOBMAN_BINARY) + " " + command +
                             " --no-plots --out " + out + " > " + dir.file("log") + " 2>&1";
    const int st = std::system(line.c_str());
    ASSERT_TRUE(WIFEXITED(st)) << st;
    EXPECT_EQ(WEXITSTATUS(st), 4) << testing::ReadText(dir.file("log"));
    const auto summary = nlohmann::json::parse(testing::ReadText(out + "/summary.json"));
    EXPECT_EQ(summary["status"], "output_failed");
    EXPECT_THAT(summary["message"].get<std::string>(), HasSubstr("roadmap.json"));
    EXPECT_FALSE(fs::exists(out + "/roadmap.json"));
  }
}

TEST(SafeOutput, ARunDirectoryThatIsASymlinkIsRefused) {
  testing::TempDir dir;
  fs::create_directory(dir.file("elsewhere"));
  fs::create_directory_symlink(dir.file("elsewhere"), dir.file("link"));
  std::vector<std::string> args = ShortDemo(dir.file("link"));
  args.push_back("--force");
  ExpectOneLineError(RunMobmanArgv(args), "is a symbolic link");
  // With a trailing slash too, which makes the system follow the link.
  args = ShortDemo(dir.file("link") + "/");
  args.push_back("--force");
  ExpectOneLineError(RunMobmanArgv(args), "is a symbolic link");
  EXPECT_TRUE(fs::is_empty(dir.file("elsewhere")));
}

TEST(SafeOutput, ARunDirectoryInUseIsRefusedEvenWithForce) {
  testing::TempDir dir;
  const std::string out = dir.file("busy");
  fs::create_directory(out);
  // This process holds the lock a running mobman would hold.
  const int fd = open(out.c_str(), O_RDONLY | O_DIRECTORY);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(flock(fd, LOCK_EX | LOCK_NB), 0);
  std::vector<std::string> args = ShortDemo(out);
  args.push_back("--force");
  ExpectOneLineError(RunMobmanArgv(args), "is in use by another mobman run");
  EXPECT_TRUE(fs::is_empty(out));
  close(fd);
  // Released, the same command runs.
  EXPECT_EQ(RunMobmanArgv(args).status, 0);
}

// --- crashes become one line ---------------------------------------------------

TEST(NoCrash, AJointWhoseChildIsItsParentIsATreeError) {
  testing::TempDir dir;
  const std::string urdf = dir.file("loop.urdf");
  // urdfdom accepts a joint from the hand to the hand (the hand's parent
  // becomes the hand); building the bodies then recursed without end.
  testing::WriteText(urdf, testing::ReplaceOnce(testing::ReadText(testing::RobotUrdf()), "</robot>",
                                                "  <joint name=\"loop\" type=\"fixed\">\n"
                                                "    <parent link=\"hand\"/>\n"
                                                "    <child link=\"hand\"/>\n"
                                                "  </joint>\n</robot>"));
  ExpectOneLineError(InspectWith("--robot", urdf), "as both its parent and its child");
}

TEST(NoCrash, AHugeMassIsOutOfRange) {
  testing::TempDir dir;
  const std::string urdf = dir.file("heavy.urdf");
  const std::string text = testing::ReadText(testing::RobotUrdf());
  const size_t mass = text.find("<mass value=\"");
  ASSERT_NE(mass, std::string::npos);
  std::string edited = text;
  edited.replace(mass + 13, text.find('"', mass + 13) - mass - 13, "1e300");
  testing::WriteText(urdf, edited);
  std::vector<std::string> args = ShortDemo(dir.file("o"));
  args.insert(args.end(), {"--robot", urdf});
  ExpectOneLineError(RunMobmanArgv(args), "mass = 1e+300");
  EXPECT_FALSE(fs::exists(dir.file("o")));
}

TEST(SilentInput, AMassThatIsNotANumberNamesItsLink) {
  // urdfdom read each of these as a massless link and the run went on.
  testing::TempDir dir;
  const std::string text = testing::ReadText(testing::RobotUrdf());
  // The forearm's mass (the platform's is checked as its inertia anyway).
  const size_t mass = text.find("<mass value=\"", text.find("<link name=\"forearm\""));
  ASSERT_NE(mass, std::string::npos);
  const size_t value = mass + 13, end = text.find('"', value);
  const size_t tag_end = text.find("/>", mass) + 2;
  std::vector<std::string> payloads;
  for (const char* v : {"${m}", "nan", "inf", "4.97kg", ""}) {
    std::string edited = text;
    edited.replace(value, end - value, v);
    payloads.push_back(edited);
  }
  std::string no_mass = text;
  no_mass.erase(mass, tag_end - mass);
  payloads.push_back(no_mass);
  for (size_t k = 0; k < payloads.size(); ++k) {
    const std::string urdf = dir.file("m" + std::to_string(k) + ".urdf");
    testing::WriteText(urdf, payloads[k]);
    const std::string out = dir.file("o" + std::to_string(k));
    std::vector<std::string> args = ShortDemo(out);
    args.insert(args.end(), {"--robot", urdf});
    ExpectOneLineError(RunMobmanArgv(args), "link 'forearm'");
    EXPECT_FALSE(fs::exists(out)) << k;
  }
}

std::string TorqueLog(const std::vector<double>& times);

// The shipped scenario with one text replaced, written to dir/name.
std::string EditedScenario(const testing::TempDir& dir, const std::string& name,
                           const std::string& from, const std::string& to) {
  const std::string path = dir.file(name);
  testing::WriteText(path, Edited(testing::DataDir() + "/scenarios/section5.yaml", from, to));
  return path;
}

TEST(NoCrash, AHeadingOrTurningRadiusOMPLCannotMeasureIsRefused) {
  // Each ended in OMPL's ReedsSheppStateSpace.cpp assertion (exit 134).
  testing::TempDir dir;
  struct Case {
    std::string from, to, says;
  };
  const std::vector<Case> cases = {
      {"goal: [13.2, 3.6, 1.5708]", "goal: [13.2, 3.6, 1e10]", "query.goal: its heading 1e+10"},
      {"start: [0.8, 1.0, 0.0]", "start: [0.8, 1.0, -1e300]", "query.start: its heading"},
      {"A: [2.2, 1.6, 0.6]", "A: [2.2, 1.6, 1e10]", "roadmap.labels.A: its heading"},
      // Not a heading: a label nodes.csv could not tell from its markers.
      {"A: [2.2, 1.6, 0.6]", "\"-\": [2.2, 1.6, 0.6]", "cannot name a node '-'"},
      {"A: [2.2, 1.6, 0.6]", "start: [2.2, 1.6, 0.6]", "cannot name a node 'start'"},
      {"turning_radius: 0.5", "turning_radius: 1e-12", "roadmap.turning_radius = 1e-12"},
      // Row 2: these ran past a minute (the edges sampled in ~1e7 steps).
      {"turning_radius: 0.5", "turning_radius: 1e12", "roadmap.turning_radius = 1e+12"},
      {"turning_radius: 0.5", "turning_radius: 1e-6", "must be in [0.01, 100]"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.to);
    const std::string scenario = EditedScenario(dir, "s.yaml", c.from, c.to);
    for (const char* command : {"plan", "navigate"}) {
      ExpectOneLineError(
          RunMobmanArgv({command, "--scenario", scenario, "--no-plots", "--out", dir.file("o")}),
          c.says);
      EXPECT_FALSE(fs::exists(dir.file("o")));
    }
  }
}

TEST(NoCrash, ARoadmapFileWithAnUnmeasurablePoseOptionOrEdgeIsRefused) {
  testing::TempDir dir;
  ASSERT_EQ(RunMobmanArgv({"plan", "--no-plots", "--out", dir.file("base")}).status, 0);
  const std::string text = testing::ReadText(dir.file("base") + "/roadmap.json");
  auto edited = [&](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json j = nlohmann::json::parse(text);
    edit(j);
    const std::string path = dir.file("edited.json");
    testing::WriteText(path, j.dump());
    return path;
  };
  struct Case {
    std::function<void(nlohmann::json&)> edit;
    std::string says;
  };
  const std::vector<Case> cases = {
      {[](nlohmann::json& j) { j["nodes"][5]["pose"][2] = 1e10; }, "node 5: its heading 1e+10"},
      // The fuzzer's: a node at y = 1.8e17 failed OMPL's assertion (exit 134).
      {[](nlohmann::json& j) { j["nodes"][5]["pose"][1] = 1.76e17; },
       "1.76e+17) is not within +-10000 m"},
      {[](nlohmann::json& j) { j["options"]["turning_radius"] = 1e-12; }, "turning_radius = 1e-12"},
      // A zero-length edge between far nodes (through a wall) gave "solved".
      {[](nlohmann::json& j) { j["edges"][3][2] = 0.0; }, "the Reeds-Shepp distance of its nodes"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.says);
    const std::string file = edited(c.edit);
    ExpectOneLineError(
        RunMobmanArgv({"plan", "--roadmap", file, "--no-plots", "--out", dir.file("o")}), c.says);
    EXPECT_FALSE(fs::exists(dir.file("o")));
  }
}

TEST(SilentInput, AWorldListThatIsNotAListIsRefused) {
  // Each read as a world without its walls (or its trolley), exit 0.
  testing::TempDir dir;
  const std::string scenario = testing::ReadText(testing::DataDir() + "/scenarios/section5.yaml");
  const size_t obstacles = scenario.find("  obstacles:");
  const size_t arm = scenario.find("  arm_obstacles:");
  const size_t moving = scenario.find("  moving:");
  const size_t next = scenario.find("\nrobot:") + 1;  // the section after world
  ASSERT_NE(obstacles, std::string::npos);
  ASSERT_TRUE(obstacles < arm && arm < moving && moving < next);
  // Each list (up to the next key of world) replaced by a value.
  auto with = [&](size_t from, size_t to, const std::string& value) {
    std::string s = scenario;
    const std::string key = s.substr(from, s.find(':', from) + 1 - from);
    s.replace(from, to - from, key + value + "\n");
    return s;
  };
  struct Case {
    std::string text, says;
  };
  const std::vector<Case> cases = {
      {with(obstacles, arm, " 5"), "world.obstacles must be a list of obstacles"},
      {with(obstacles, arm, " walls"), "world.obstacles must be a list"},
      {with(obstacles, arm, ""), "world.obstacles must be a list"},
      {with(obstacles, arm, " {wall: 1}"), "world.obstacles must be a list"},
      {with(moving, next, " trolley"), "world.moving must be a list of moving obstacles"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.says);
    testing::WriteText(dir.file("s.yaml"), c.text);
    ExpectOneLineError(RunMobmanArgv({"plan", "--scenario", dir.file("s.yaml"), "--no-plots",
                                      "--out", dir.file("o")}),
                       c.says);
    EXPECT_FALSE(fs::exists(dir.file("o")));
  }
}

TEST(ExitContract, BytesThatAreNotUtf8AreBadInputNotAnInternalError) {
  // Each was exit 3 "internal error" (the JSON writer threw on the bytes)
  // with an empty config.json.partial left behind.
  testing::TempDir dir;
  const std::string label = EditedScenario(dir, "label.yaml", "A: [2.2", "\"A\xFF\xFE\": [2.2");
  const CommandResult r1 =
      RunMobmanArgv({"plan", "--scenario", label, "--no-plots", "--out", dir.file("o1")});
  ExpectOneLineError(r1, "line 41: not valid UTF-8");
  EXPECT_FALSE(fs::exists(dir.file("o1")));
  const std::string named = dir.file("s\xFF.yaml");
  fs::copy_file(testing::DataDir() + "/scenarios/section5.yaml", named);
  const CommandResult r2 =
      RunMobmanArgv({"plan", "--scenario", named, "--no-plots", "--out", dir.file("o2")});
  ExpectOneLineError(r2, "the path is not valid UTF-8");
  EXPECT_THAT(r2.out, HasSubstr("s\\xFF.yaml"));  // the byte shown, not sent to the terminal
  EXPECT_FALSE(fs::exists(dir.file("o2")));
  const CommandResult r3 =
      RunMobmanArgv({"identify", "--log", "/proc/self/mem", "--out", dir.file("m.yaml")});
  ExpectOneLineError(r3, "log '/proc/self/mem'");
  EXPECT_FALSE(fs::exists(dir.file("m.yaml")));
  EXPECT_FALSE(fs::exists(dir.file("m.yaml.partial")));
}

TEST(SilentInput, ANaNDiscCentreOrAnObstacleAtLightSpeedIsNamed) {
  // The NaN centre was reported as "radius 0.3 must be > 0"; the speed of
  // 1.7e308 m/s wrote null poses into scene.json, and the figures failed.
  testing::TempDir dir;
  const std::string disc =
      EditedScenario(dir, "disc.yaml", "  obstacles:\n",
                     "  obstacles:\n    - {name: d, disc: {center: [.nan, 1], radius: 0.3}}\n");
  ExpectOneLineError(
      RunMobmanArgv({"plan", "--scenario", disc, "--no-plots", "--out", dir.file("o")}),
      "obstacle 'd': the disc's center (nan, 1) is not finite");
  const std::string fast = EditedScenario(
      dir, "fast.yaml", "  moving:\n",
      "  moving:\n    - {name: f, radius: 0.2, waypoints: [[0, 1, 1]], velocity: [1.7e308, 0]}\n");
  ExpectOneLineError(
      RunMobmanArgv({"navigate", "--scenario", fast, "--no-plots", "--out", dir.file("o")}),
      "moving obstacle 'f' velocity 1.7e+308 m/s is beyond 100 m/s");
  EXPECT_FALSE(fs::exists(dir.file("o")));
}

TEST(ExitContract, ANulInALogFieldDoesNotCutTheMessage) {
  testing::TempDir dir;
  std::string log = TorqueLog({0.0, 0.01, 0.02, 0.03, 0.04, 0.05});
  const size_t at = log.find("\n0.02,") + 6;
  log.replace(at, 3, std::string("0.1\0evil", 8));
  testing::WriteText(dir.file("nul.csv"), log);
  ExpectOneLineError(
      RunMobmanArgv({"identify", "--log", dir.file("nul.csv"), "--out", dir.file("m.yaml")}),
      "'0.1\\x00evil' is not a number");
}

TEST(SilentInput, AnEffortColumnForSomeJointsOnlyIsRefused) {
  // Currents for every joint and a torque for one: the torque was ignored.
  testing::TempDir dir;
  const std::vector<std::string> joints = {"waist", "shoulder", "elbow", "wrist_pitch",
                                           "wrist_roll"};
  std::string text = "t";
  for (const auto& j : joints) text += ",q_" + j + ",i_" + j;
  text += ",tau_waist\n";
  for (int k = 0; k < 50; ++k) {
    text += FormatNumber(0.01 * k);
    for (size_t j = 0; j < joints.size(); ++j) text += ",0.1,0.2";
    text += ",0.3\n";
  }
  testing::WriteText(dir.file("log.csv"), text);
  ExpectOneLineError(
      RunMobmanArgv({"identify", "--log", dir.file("log.csv"), "--out", dir.file("m.yaml")}),
      "column 'tau_waist' is given but not for every joint");
  EXPECT_FALSE(fs::exists(dir.file("m.yaml")));
}

TEST(ExitContract, IdentifyOptionsOutOfTheirRangeAreParseErrors) {
  testing::TempDir dir;
  const std::string log = dir.file("log.csv"), out = dir.file("m.yaml");
  for (const auto& [flag, value] : std::vector<std::pair<std::string, std::string>>{
           {"--skip", "nan"},
           {"--skip", "-1"},
           {"--decimate", "-1"},
           {"--prior-weight", "nan"},
       }) {
    SCOPED_TRACE(flag + " " + value);
    ExpectOneLineError(RunMobmanArgv({"identify", "--log", log, "--out", out, flag, value}), flag);
  }
  // 1e308 printed 76 lines of Ceres' log; the weight is bounded.
  testing::WriteText(log, TorqueLog({0.0, 0.01, 0.02}));
  ExpectOneLineError(RunMobmanArgv({"identify", "--log", log, "--out", out, "--consistent",
                                    "--prior-weight", "1e308"}),
                     "prior weight 1e+308");
  EXPECT_FALSE(fs::exists(out));
}

TEST(NoCrash, ASmallStackLimitIsNotACrash) {
  // Under `ulimit -s 64` (KiB) the main thread's stack overflowed while
  // the robot was read (SIGSEGV); the program runs on a 16 MiB stack.
  testing::TempDir dir;
  const std::string out = dir.file("o");
  const std::string command = "ulimit -s 64 && " + std::string(MOBMAN_BINARY) +
                              " plan --no-plots --out " + out + " > " + dir.file("log") + " 2>&1";
  const int st = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(st)) << st;
  EXPECT_EQ(WEXITSTATUS(st), 0) << testing::ReadText(dir.file("log"));
  EXPECT_TRUE(fs::exists(out + "/summary.json"));
}

TEST(NoCrash, WorldBoundsBeyondTheLimitAreRefused) {
  testing::TempDir dir;
  const std::string scenario = dir.file("huge.yaml");
  testing::WriteText(scenario, Edited(testing::DataDir() + "/scenarios/section5.yaml",
                                      "bounds: [0, 0, 14, 6]", "bounds: [0, 0, 1e308, 6]"));
  ExpectOneLineError(
      RunMobmanArgv({"plan", "--scenario", scenario, "--no-plots", "--out", dir.file("o")}),
      "world.bounds reach beyond");
}

TEST(NoCrash, JobsBeyondTheLimitAreAParseError) {
  testing::TempDir dir;
  ExpectOneLineError(RunMobmanArgv({"uub", "--jobs", "100000", "--out", dir.file("o")}), "--jobs");
  EXPECT_FALSE(fs::exists(dir.file("o")));
}

// A torque log of the shipped arm's joints with the given times.
std::string TorqueLog(const std::vector<double>& times) {
  const std::vector<std::string> joints = {"waist", "shoulder", "elbow", "wrist_pitch",
                                           "wrist_roll"};
  std::string text = "t";
  for (const auto& j : joints) text += ",q_" + j + ",tau_" + j;
  text += "\n";
  for (size_t k = 0; k < times.size(); ++k) {
    text += FormatNumber(times[k], 17);
    for (size_t j = 0; j < joints.size(); ++j) text += ",0.1,0.2";
    text += "\n";
  }
  return text;
}

TEST(NoCrash, DegenerateLogTimesAreRefusedByName) {
  testing::TempDir dir;
  std::vector<double> tiny, gap;
  for (int k = 0; k < 50; ++k) tiny.push_back(1e-300 * k);
  for (int k = 0; k < 50; ++k) gap.push_back(0.001 * k);
  gap.push_back(1e7);  // one gap: the grid at the median step would be 1e10 samples
  for (const auto& [name, times, says] :
       {std::tuple<std::string, std::vector<double>, std::string>{"tiny.csv", tiny, "below 1e-6 s"},
        {"gap.csv", gap, "is there a gap in the time column"}}) {
    testing::WriteText(dir.file(name), TorqueLog(times));
    ExpectOneLineError(
        RunMobmanArgv({"identify", "--log", dir.file(name), "--out", dir.file(name + ".yaml")}),
        says);
    EXPECT_FALSE(fs::exists(dir.file(name + ".yaml")));
  }
}

// --- sizes a user controls -------------------------------------------------------

TEST(Limits, SizesInAConfigurationAreBounded) {
  testing::TempDir dir;
  const std::string uub = testing::DataDir() + "/configs/uub.yaml";
  const std::string scenario = testing::DataDir() + "/scenarios/section5.yaml";
  struct Case {
    std::string file, from, to, says, command;
  };
  const std::vector<Case> cases = {
      {scenario, "count: 16", "count: 100000000", "sonar.count", "plan"},
      {uub, "hidden: 8", "hidden: 100000000", "hidden", "uub"},
      {uub, "trials: 100 ", "trials: 1000000000 ", "trials", "uub"},
      {uub, "duration: 10.0 ", "duration: 1e9 ", "duration", "uub"},
      {uub, "record_interval: 0.01 ", "record_interval: 1e-12 ", "record_interval", "uub"},
      {uub, "sample_rate: 0.0 ", "sample_rate: 1e12 ", "sample_rate", "uub"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.to);
    const std::string file = dir.file("edited.yaml");
    testing::WriteText(file, Edited(c.file, c.from, c.to));
    const std::string flag = c.command == "plan" ? "--scenario" : "--config";
    std::vector<std::string> args = {c.command, flag, file, "--out", dir.file("o"), "--no-plots"};
    ExpectOneLineError(RunMobmanArgv(args), c.says);
    EXPECT_FALSE(fs::exists(dir.file("o")));
  }
}

TEST(Limits, InputsWhoseWorkGrowsWithTheirSizeAreBounded) {
  // Each ran for a minute or more: a URDF of 20 000 links (46 s, the tree
  // checks were quadratic), 5000 obstacles (56 s), roadmap.neighbours 1e8
  // (57 s), a log with one 9000 s gap (114 s, 426 MiB).
  testing::TempDir dir;
  std::string urdf = "<?xml version=\"1.0\"?>\n<robot name=\"big\">\n";
  for (int i = 0; i < 1200; ++i) {
    urdf += "<link name=\"l" + std::to_string(i) + "\"/>\n";
    if (i > 0) {
      urdf += "<joint name=\"j" + std::to_string(i) + "\" type=\"fixed\"><parent link=\"l" +
              std::to_string(i - 1) + "\"/><child link=\"l" + std::to_string(i) + "\"/></joint>\n";
    }
  }
  testing::WriteText(dir.file("big.urdf"), urdf + "</robot>\n");
  ExpectOneLineError(InspectWith("--robot", dir.file("big.urdf")),
                     "1200 links and 1199 joints, more than the limit of 1000");
  std::string boxes = "  obstacles:\n";
  for (int i = 0; i < 996; ++i) {  // and the 5 walls: 1001
    const double x = 0.01 * (i % 100), y = 0.01 * (i / 100);
    boxes += "    - {polygon: [[" + FormatNumber(x) + ", " + FormatNumber(y) + "], [" +
             FormatNumber(x + 0.005) + ", " + FormatNumber(y) + "], [" + FormatNumber(x) + ", " +
             FormatNumber(y + 0.005) + "]]}\n";
  }
  const std::string many = EditedScenario(dir, "many.yaml", "  obstacles:\n", boxes);
  ExpectOneLineError(
      RunMobmanArgv({"plan", "--scenario", many, "--no-plots", "--out", dir.file("o")}),
      "world.obstacles has 1001 entries, more than the limit of 1000");
  const std::string nb = EditedScenario(dir, "nb.yaml", "neighbours: 10", "neighbours: 100000000");
  ExpectOneLineError(
      RunMobmanArgv({"plan", "--scenario", nb, "--no-plots", "--out", dir.file("o")}),
      "roadmap.neighbours = 1e+08, must be <= 100");
  std::vector<double> times;
  for (int k = 0; k < 2000; ++k) times.push_back(0.005 * k + (k >= 1000 ? 9000.0 : 0.0));
  testing::WriteText(dir.file("gap.csv"), TorqueLog(times));
  ExpectOneLineError(
      RunMobmanArgv({"identify", "--log", dir.file("gap.csv"), "--out", dir.file("m.yaml")}),
      "the time column jumps by 9000 s after t = 4.995 s");
  EXPECT_FALSE(fs::exists(dir.file("o")));
  EXPECT_FALSE(fs::exists(dir.file("m.yaml")));
}

TEST(Limits, FixedStepMethodsStopAtMaxSteps) {
  testing::TempDir dir;
  const std::string config = dir.file("accuracy.yaml");
  // Explicit Euler at 1e-9 s over the sample interval: without the step
  // limit, 1e7 steps per sample.
  testing::WriteText(config,
                     "duration: 0.02\nsample_interval: 0.01\n"
                     "sweep:\n  adaptive: [cvode]\n  tolerances: [1e-4]\n  fixed: [euler]\n"
                     "  steps: [1e-9]\n  max_steps: 1000\n"
                     "inductance_sweep:\n  values: [2.0e-3]\n  duration: 0.001\n"
                     "  integrators: [cvode]\nscenarios:\n  names: []\n");
  const CommandResult r = RunMobmanArgv(
      {"accuracy", "--config", config, "--out", dir.file("o"), "--no-plots", "--quiet"});
  ASSERT_TRUE(fs::exists(dir.file("o") + "/summary.json")) << r.out;
  EXPECT_THAT(testing::ReadText(dir.file("o") + "/summary.json"),
              HasSubstr("the step limit (max_steps = 1000"));
}

// --- the exit contract ---------------------------------------------------------

TEST(ExitContract, ParseErrorsAreOneLineWithStatus2) {
  ExpectOneLineError(RunMobmanArgv({"navigate", "--bogus"}), "--bogus");
  ExpectOneLineError(RunMobmanArgv({"navigate", "--t-max", "abc"}), "--t-max");
  ExpectOneLineError(RunMobmanArgv({"frobnicate"}), "unknown command 'frobnicate'");
  // --help and --version still succeed.
  EXPECT_EQ(RunMobmanArgv({"--version"}).status, 0);
  EXPECT_EQ(RunMobmanArgv({"navigate", "--help"}).status, 0);
}

TEST(ExitContract, AnOverrideIsNeverReplacedByADefault) {
  testing::TempDir dir;
  const std::string o = dir.file("o");
  ExpectOneLineError(RunMobmanArgv({"navigate", "--t-max", "-1", "--out", o}), "--t-max");
  ExpectOneLineError(RunMobmanArgv({"navigate", "--t-max", "nan", "--out", o}), "--t-max");
  ExpectOneLineError(RunMobmanArgv({"navigate", "--seed", "-4", "--out", o}), "--seed");
  ExpectOneLineError(RunMobmanArgv({"uub", "--trials", "-3", "--out", o}), "--trials");
  ExpectOneLineError(RunMobmanArgv({"plan", "--nodes", "-5", "--out", o}), "--nodes");
  ExpectOneLineError(RunMobmanArgv({"excite", "--duration", "0", "--out", o}), "--duration");
  EXPECT_FALSE(fs::exists(o));
}

TEST(ExitContract, ADirectoryAsTheLogIsInputError) {
  testing::TempDir dir;
  ExpectOneLineError(RunMobmanArgv({"identify", "--log", dir.path(), "--out", dir.file("m.yaml")}),
                     "is a directory");
}

TEST(ExitContract, ControlCharactersInAMessageAreEscaped) {
  testing::TempDir dir;
  const std::string log = dir.file("esc.csv");
  testing::WriteText(log, "t,q_\x1b[31mred\n0,1\n");
  const CommandResult r = RunMobmanArgv({"identify", "--log", log, "--out", dir.file("m.yaml")});
  ExpectOneLineError(r, "\\x1B[31mred");
  EXPECT_EQ(r.out.find('\x1b'), std::string::npos) << "a raw escape reached the terminal";
}

// --- smaller defects -------------------------------------------------------------

TEST(Config, ADuplicateKeyIsAnError) {
  testing::TempDir dir;
  const std::string config = dir.file("dup.yaml");
  testing::WriteText(config, "trials: 3\nseed: 1\ntrials: 5\n");
  ExpectOneLineError(RunMobmanArgv({"uub", "--config", config, "--out", dir.file("o")}),
                     "line 3: key 'trials' is given twice");
  // In a robot's actuation file too (the model library's reader).
  const std::string act = dir.file("act.yaml");
  testing::WriteText(act, testing::ReadText(testing::RobotActuation()) + "\npayload:\n  mass: 1\n");
  ExpectOneLineError(InspectWith("--actuation", act), "key 'payload' is given twice");
}

// A key that is a list, a mapping or null (YAML allows them with "? "):
// the fuzzer's finding in an actuation file (tests/fuzz/regressions/
// actuation/), where the reader's as<std::string>() threw yaml-cpp's
// conversion error, reported as an internal error.
TEST(Config, AKeyThatIsNotANameIsAnError) {
  testing::TempDir dir;
  const std::string act = dir.file("act.yaml");
  const std::string shipped = testing::ReadText(testing::RobotActuation());
  const struct {
    const char* yaml;
    const char* what;
  } cases[] = {{"? [a]\n: 1\n", "not a list"},
               {"? {a: 1}\n: 1\n", "not a mapping"},
               {"~: 1\n", "not empty or null"}};
  for (const auto& c : cases) {
    SCOPED_TRACE(c.yaml);
    testing::WriteText(act, shipped + "\n" + c.yaml);
    ExpectOneLineError(InspectWith("--actuation", act),
                       "a key must be a name, " + std::string(c.what));
  }
  // In a nested mapping, and in a study's configuration (every reader of
  // YAML goes through one loader).
  testing::WriteText(act, "motors:\n  ? [j1]\n  : {}\n");
  ExpectOneLineError(InspectWith("--actuation", act), "line 2: a key must be a name, not a list");
  const std::string config = dir.file("uub.yaml");
  testing::WriteText(config, "trials: 3\n? [seed]\n: 1\n");
  ExpectOneLineError(RunMobmanArgv({"uub", "--config", config, "--out", dir.file("o")}),
                     "line 2: a key must be a name, not a list");
}

TEST(Config, AnEmptyConfigurationFileIsRefused) {
  testing::TempDir dir;
  const std::string config = dir.file("empty.yaml");
  testing::WriteText(config, "# nothing yet\n");
  ExpectOneLineError(RunMobmanArgv({"uub", "--config", config, "--out", dir.file("o")}),
                     "is empty");
  EXPECT_FALSE(fs::exists(dir.file("o")));
}

TEST(Config, ASweepCannotRepeatAReservedOption) {
  testing::TempDir dir;
  const std::string sweep = dir.file("sweep.yaml");
  testing::WriteText(sweep, "study: uub\nargs: [\"--out=elsewhere\"]\ngrid:\n  seed: [1, 2]\n");
  ExpectOneLineError(RunMobmanArgv({"sweep", sweep, "--out", dir.file("o")}),
                     "args must not contain --out");
}

TEST(Csv, ABomBeforeTheHeaderIsNotPartOfTheFirstName) {
  testing::TempDir dir;
  const std::string log = dir.file("bom.csv");
  // With the mark, the first column would be "\xEF\xBB\xBFt", an unknown
  // column; without it the header is accepted and the next check (too few
  // samples) speaks.
  testing::WriteText(log, "\xEF\xBB\xBFt,q_waist\n0,1\n");
  const CommandResult r = RunMobmanArgv({"identify", "--log", log, "--out", dir.file("m.yaml")});
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, Not(HasSubstr("unknown column")));
}

TEST(Csv, NamesAndTextCellsWithCommasOrQuotesAreQuoted) {
  EXPECT_EQ(CsvField("plain"), "plain");
  EXPECT_EQ(CsvField("a,b"), "\"a,b\"");
  EXPECT_EQ(CsvField("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(CsvField(" padded"), "\" padded\"");
  testing::TempDir dir;
  CsvWriter w(dir.file("t.csv"), {"label", "metric, with comma", "x"});
  w.rowText({"A, \"B\""}, {1.0, 2.0});
  w.commit();
  EXPECT_EQ(testing::ReadText(dir.file("t.csv")),
            "label,\"metric, with comma\",x\n\"A, \"\"B\"\"\",1,2\n");
}

}  // namespace
}  // namespace mobman
