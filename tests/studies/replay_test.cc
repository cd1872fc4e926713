// replay.html (`mobman view`, and `mobman navigate` beside its figures): a
// page that needs nothing but itself, with every record of the run, the
// robot of its URDF, the scene, the events and the paper checks; bad input
// is one message.
#include "replay.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/test_support.h"

namespace mobman {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

// The data embedded in a page.
nlohmann::json PageData(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"data\">";
  const size_t from = html.find(open);
  const size_t to = html.find("</script>", from);
  EXPECT_NE(from, std::string::npos);
  return nlohmann::json::parse(html.substr(from + open.size(), to - from - open.size()));
}

size_t Lines(const std::string& text) { return size_t(std::count(text.begin(), text.end(), '\n')); }

TEST(Replay, ViewWritesASelfContainedPageWithEveryRecordOfTheRun) {
  testing::TempDir dir;
  const std::string run = dir.file("run");
  testing::CommandResult r =
      testing::RunMobman("navigate --t-max 6 --no-plots --quiet --out " + run);
  ASSERT_EQ(r.status, 1) << r.out;  // stopped before the goal: not a success
  // Without three.js where it is looked for: one message, no page.
  r = testing::RunMobmanArgv({"view", run}, {"MOBMAN_THREE_JS_DIR=" + dir.file("nothing")});
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("libjs-three"));
  EXPECT_THAT(r.out, Not(HasSubstr("terminate")));
  EXPECT_FALSE(std::filesystem::exists(run + "/replay.html"));
  r = testing::RunMobman("view " + run);
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string html = testing::ReadText(run + "/replay.html");
  // Nothing is fetched: no script, style or image from elsewhere, every
  // placeholder replaced; three.js and its OrbitControls are in the page.
  // (Searched, not matched: a failure must not print a 1.3 MB page.)
  const auto has = [&html](const char* s) { return html.find(s) != std::string::npos; };
  EXPECT_FALSE(has("<script src"));
  EXPECT_FALSE(has("<link"));
  EXPECT_FALSE(has("@@"));
  EXPECT_TRUE(has("var OrbitControls = function"));
  EXPECT_TRUE(has("var REVISION="));
  const nlohmann::json d = PageData(html);
  // Every record of trajectory.csv (none decimated: the panel shows them),
  // from its first time to its last.
  const std::string traj = testing::ReadText(run + "/trajectory.csv");
  ASSERT_EQ(d["records"].size(), Lines(traj) - 1);
  EXPECT_EQ(d["records"][0][0], 0.0);
  EXPECT_NEAR(d["records"].back()[0].get<double>(), 6.0, 0.05);  // a record every 0.05 s
  for (const char* c : {"x", "y", "theta", "v", "omega", "shoulder", "i_shoulder"})
    EXPECT_NE(std::find(d["columns"].begin(), d["columns"].end(), c), d["columns"].end()) << c;
  // The robot as its URDF has it: 14 joints (wheels, the arm's mount, five
  // arm joints, ...) rooted at the platform, the wheels and the payload.
  const RobotDescription robot =
      LoadRobotDescription(testing::RobotUrdf(), testing::RobotActuation());
  EXPECT_EQ(d["robot"]["joints"].size(), robot.joints.size());
  EXPECT_EQ(d["robot"]["root"], "platform");
  EXPECT_EQ(d["robot"]["wheel_joints"].size(), 2u);
  EXPECT_EQ(d["robot"]["arm_links"].size(), 5u);
  // Drawn from the URDF's geometry: the platform's and the base's boxes,
  // the five arm links' and the two wheels' cylinders.
  int boxes = 0, cylinders = 0;
  for (const auto& l : d["robot"]["links"]) {
    boxes += l.contains("box");
    cylinders += l.contains("cylinder");
  }
  EXPECT_EQ(boxes, 2);
  EXPECT_EQ(cylinders, 7);
  // The scene, the events and the paper checks of the run's own files.
  const auto scene = nlohmann::json::parse(testing::ReadText(run + "/scene.json"));
  EXPECT_EQ(d["scene"], scene);
  EXPECT_EQ(d["events"].size(), Lines(testing::ReadText(run + "/events.csv")) - 1);
  const auto summary = nlohmann::json::parse(testing::ReadText(run + "/summary.json"));
  EXPECT_EQ(d["summary"]["paper_checks"].size(), summary["paper_checks"].size());
  EXPECT_EQ(d["summary"]["status"], summary["status"]);
  // An existing page is kept unless --force.
  r = testing::RunMobman("view " + run);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("replay.html"));
  EXPECT_THAT(r.out, HasSubstr("--force"));
  EXPECT_EQ(testing::RunMobman("view " + run + " --force").status, 0);
}

TEST(Replay, BadInputIsOneMessageNamingWhatIsMissing) {
  testing::TempDir dir;
  testing::CommandResult r = testing::RunMobman("view " + dir.file("none"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("is not a directory"));
  std::filesystem::create_directory(dir.file("empty"));
  r = testing::RunMobman("view " + dir.file("empty"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("has no trajectory.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("empty/replay.html")));
  // A trajectory.csv that is not a navigate run's.
  testing::WriteText(dir.file("empty/trajectory.csv"), "t,a\n0,1\n");
  for (const char* f : {"scene.json", "summary.json", "config.json"})
    testing::WriteText(dir.file("empty") + "/" + f, "{}");
  r = testing::RunMobman("view " + dir.file("empty"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("names no robot"));
  testing::WriteText(dir.file("empty/config.json"), "{\"robot\": \"" + testing::RobotUrdf() +
                                                        "\", \"actuation\": \"" +
                                                        testing::RobotActuation() + "\"}");
  r = testing::RunMobman("view " + dir.file("empty"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("no column 'x'"));
  EXPECT_THAT(r.out, HasSubstr("trajectory.csv"));
}

TEST(Replay, NoTextOfTheRunEndsThePagesScriptEarly) {
  // A scene's name with "</script>" in it (a user's scenario) stays inside
  // the data: written "<\/script>", the same JSON.
  ReplayInputs in;
  in.title = "run</script><script>alert(1)";
  in.columns = {"t", "x", "y", "theta"};
  in.records = {{0.0, 0.0, 0.0, 0.0}, {0.05, 0.01, 0.0, 0.0}};
  in.scene = {{"obstacles", {{{"name", "wall</script>"}, {"polygon", nlohmann::json::array()}}}}};
  in.summary = {{"status", "arrived"}};
  const std::string html = ReplayHtml(in, "/* three */", "/* orbit */");
  EXPECT_EQ(html.find("wall</script>"), std::string::npos);
  EXPECT_EQ(html.find("run</script>"), std::string::npos);
  EXPECT_NE(html.find("<title>mobman replay: run&lt;/script&gt;"), std::string::npos);
  const nlohmann::json d = PageData(html);
  EXPECT_EQ(d["scene"]["obstacles"][0]["name"], "wall</script>");
  EXPECT_EQ(d["records"].size(), 2u);
  // A diverged run's non-finite numbers become null, still JSON.
  in.records[1][1] = std::nan("");
  EXPECT_TRUE(PageData(ReplayHtml(in, "", ""))["records"][1][1].is_null());
}

}  // namespace
}  // namespace mobman
