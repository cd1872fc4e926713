// The mobman program as a user runs it: exit status and messages.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "output.h"
#include "provenance.h"
#include "support/test_support.h"

namespace mobman {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

using testing::RunMobman;
using Result = testing::CommandResult;

TEST(Cli, InspectJsonHasStableKeys) {
  const Result r =
      RunMobman("model inspect --fixed-base --q 0,0.3,0.5,0.2,0 --qdot 0.1,0,0,0,0 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"joints", "mass_matrix", "bias", "gravity", "zmp", "stability_margin"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["joints"].size(), 5u);
  EXPECT_EQ(j["joints"][0], "waist");
  EXPECT_EQ(j["mass_matrix"].size(), 5u);
  EXPECT_GT(j["stability_margin"].get<double>(), 0.0);
}

TEST(Cli, InspectTextMobileBase) {
  const Result r = RunMobman("model inspect --q 0,0,0,0,0.3,0.5,0.2,0");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, AllOf(HasSubstr("mass matrix"), HasSubstr("omega"),
                           HasSubstr("stability margin"), HasSubstr("[m/s]")));
}

TEST(Cli, WrongVectorLength) {
  const Result r = RunMobman("model inspect --fixed-base --q 0,0.3");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out,
              AllOf(HasSubstr("--q: expected 5 values"), HasSubstr("waist"), HasSubstr("got 2")));
}

TEST(Cli, NotANumber) {
  const Result r = RunMobman("model inspect --fixed-base --q 0,abc,0,0,0");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("'abc' (item 2) is not a finite number"));
}

TEST(Cli, MissingRobotFileIsOneClearLine) {
  const Result r = RunMobman("model inspect --robot /nonexistent/robot.urdf --q 0");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out,
              HasSubstr("mobman: error: robot file '/nonexistent/robot.urdf': cannot be opened"));
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
}

TEST(Cli, InvalidUrdfDiagnosticsAreOurs) {
  testing::TempDir dir;
  std::string urdf = testing::ReadText(testing::RobotUrdf());
  urdf = testing::ReplaceOnce(
      urdf, R"(<limit lower="0.0" upper="1.9198622" effort="42.0" velocity="1.9024089"/>)", "");
  testing::WriteText(dir.file("r.urdf"), urdf);
  const Result r = RunMobman("model inspect --robot " + dir.file("r.urdf") + " --q 0");
  EXPECT_EQ(r.status, 2);
  // urdfdom's own console output is captured into the one message.
  EXPECT_THAT(r.out, AllOf(HasSubstr("mobman: error: robot file"), HasSubstr("not a valid URDF"),
                           HasSubstr("elbow")));
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
}

TEST(Cli, PlantDemoWritesResultsAndRefusesToOverwrite) {
  testing::TempDir dir;
  const std::string out = dir.file("demo");
  const std::string args =
      "plant-demo --no-plots --fall-duration 0.05 --step-duration 0.01 --out " + out;
  const Result r = RunMobman(args);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("results in"));
  for (const char* f : {"fall.csv", "step.csv", "config.json", "summary.json"})
    EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
  const auto summary = nlohmann::json::parse(testing::ReadText(out + "/summary.json"));
  EXPECT_TRUE(summary["complete"].get<bool>());
  // Provenance: the program's version and commit, as --version gives them,
  // right after the study's name.
  const auto config = nlohmann::ordered_json::parse(testing::ReadText(out + "/config.json"));
  auto key = config.items().begin();
  EXPECT_EQ(key.key(), "study");
  EXPECT_EQ((++key).key(), "version");
  EXPECT_EQ((++key).key(), "commit");
  EXPECT_EQ(config["version"], MOBMAN_PROJECT_VERSION);
  EXPECT_THAT(RunMobman("--version").out,
              HasSubstr("commit " + config["commit"].get<std::string>() + "\n"));
  // The header names every column; 0.05 s at 1 ms is 51 rows.
  const std::string csv = testing::ReadText(out + "/fall.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 52);
  EXPECT_THAT(csv.substr(0, csv.find('\n')),
              AllOf(HasSubstr("q_shoulder"), HasSubstr("i_wheel_left_joint"),
                    HasSubstr("stability_margin")));
  const Result again = RunMobman(args);
  EXPECT_EQ(again.status, 2);
  EXPECT_THAT(again.out, AllOf(HasSubstr("already exists"), HasSubstr("--force")));
  EXPECT_EQ(RunMobman(args + " --force").status, 0);
}

// The version is the CMake project's; the commit the source tree's at build
// time: 40 hex digits, "-dirty" if tracked files had changes, or "unknown"
// outside a git checkout.
TEST(Cli, VersionNamesTheVersionAndTheCommit) {
  const Result r = RunMobman("--version");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out,
              ::testing::MatchesRegex("mobman " MOBMAN_PROJECT_VERSION
                                      "\ncommit ([0-9a-f]{40}(-dirty)?|unknown)\ndata .+\n"));
  // In the build tree the data is the source tree's (the test's own
  // environment sets no MOBMAN_DATA_DIR), and it is not an installed tree's.
  EXPECT_THAT(r.out, HasSubstr("\ndata " + testing::DataDir() + "\n"));
  EXPECT_EQ(InstalledDataDirectory(), "");
}

// MOBMAN_DATA_DIR names the data directory; an empty one counts as unset.
TEST(Cli, DataDirectoryFollowsTheEnvironment) {
  const char* before = std::getenv("MOBMAN_DATA_DIR");
  const std::string saved = before ? before : "";
  setenv("MOBMAN_DATA_DIR", "/some/where", 1);
  EXPECT_EQ(DataDirectory(), "/some/where");
  EXPECT_EQ(DefaultUrdfPath(), "/some/where/robots/rv_m1_platform.urdf");
  setenv("MOBMAN_DATA_DIR", "", 1);
  EXPECT_EQ(DataDirectory(), testing::DataDir());
  if (before) {
    setenv("MOBMAN_DATA_DIR", saved.c_str(), 1);
  } else {
    unsetenv("MOBMAN_DATA_DIR");
  }
}

// A configuration that carries keys named version or commit (a scenario
// echoed from an older run) gets the program's own, once, after "study".
TEST(Cli, ProvenanceReplacesStaleKeys) {
  nlohmann::ordered_json c = {{"commit", "old"}, {"study", "x"}, {"a", 1}, {"version", "0.0.1"}};
  const nlohmann::ordered_json p = WithProvenance(c);
  ASSERT_EQ(p.size(), 4u) << p.dump();
  auto key = p.items().begin();
  EXPECT_EQ(key.key(), "study");
  EXPECT_EQ((++key).key(), "version");
  EXPECT_EQ((++key).key(), "commit");
  EXPECT_EQ((++key).key(), "a");
  EXPECT_EQ(p["version"], MobmanVersion());
  EXPECT_EQ(p["commit"], MobmanCommit());
  // Without a study key they come first.
  EXPECT_EQ(WithProvenance({{"b", 2}}).items().begin().key(), "version");
}

// CITATION.cff gives the program's version and the paper's title as its
// text gives it.
TEST(Cli, CitationFileMatchesTheProject) {
  const std::string cff = testing::ReadText(MOBMAN_SOURCE_DIR "/CITATION.cff");
  EXPECT_THAT(cff, HasSubstr("\nversion: " MOBMAN_PROJECT_VERSION "\n"));
  EXPECT_THAT(cff, HasSubstr("title: \"Intelligent mobile manipulator navigation using adaptive "
                             "neuro-fuzzy systems\""));
  EXPECT_THAT(cff, HasSubstr("license: Apache-2.0"));
  EXPECT_THAT(cff, ::testing::Not(HasSubstr("doi:")));
}

TEST(Cli, BadOptionValue) {
  const Result r = RunMobman("plant-demo --accuracy -1 --no-plots --out /tmp/never");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("--accuracy"));
  EXPECT_FALSE(std::filesystem::exists("/tmp/never"));
  // A duration that never ends (the sample count was lround(inf)) or a
  // voltage that is no number: refused before anything is written.
  for (const char* bad : {"--fall-duration inf", "--step-duration 1e9", "--step-arm-volts nan"}) {
    const Result b = RunMobman(std::string("plant-demo --no-plots --out /tmp/never ") + bad);
    EXPECT_EQ(b.status, 2) << bad;
    EXPECT_THAT(b.out, HasSubstr(std::string(bad).substr(0, std::string(bad).find(' '))));
    EXPECT_FALSE(std::filesystem::exists("/tmp/never"));
  }
}

TEST(Cli, UnknownCommand) {
  const Result r = RunMobman("frobnicate");
  EXPECT_NE(r.status, 0);
}

}  // namespace
}  // namespace mobman
