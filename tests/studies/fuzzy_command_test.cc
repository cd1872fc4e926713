// `mobman fuzzy eval` end to end.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace mobman {
namespace {

using ::testing::HasSubstr;

const char* kRules =
    "Engine: tiny\n"
    "InputVariable: d\n  range: 0 2\n  term: NEAR Ramp 1 0\n  term: FAR Ramp 1 2\n"
    "OutputVariable: v\n  range: 0 1\n  default: 0\n"
    "  term: SLOW Constant 0.1\n  term: FAST Constant 0.9\n"
    "RuleBlock: r\n  conjunction: Minimum\n"
    "  rule: if d is NEAR then v is SLOW\n  rule: if d is FAR then v is FAST\n";

TEST(FuzzyCommand, PrintsOutputsAndActivations) {
  testing::TempDir dir;
  testing::WriteText(dir.file("r.fll"), kRules);
  // d = 1.5: NEAR 0, FAR 0.5 -> v = 0.9.
  testing::CommandResult r =
      testing::RunMobman("fuzzy eval --rules " + dir.file("r.fll") + " --set d=1.5");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("v = 0.9"));
  EXPECT_THAT(r.out, HasSubstr("0.5  line 14: if d is FAR then v is FAST"));
  // d = 0.75: NEAR 0.25, FAR 0 -> v = 0.1; as JSON.
  r = testing::RunMobman("fuzzy eval --rules " + dir.file("r.fll") + " --set d=0.75 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(j["outputs"]["v"].get<double>(), 0.1);
  EXPECT_DOUBLE_EQ(j["rules"][0]["activation"].get<double>(), 0.25);
  EXPECT_EQ(j["rules"][1]["line"], 14);
}

TEST(FuzzyCommand, BadInputIsOneLine) {
  testing::TempDir dir;
  testing::WriteText(dir.file("r.fll"), kRules);
  const std::string cmd = "fuzzy eval --rules " + dir.file("r.fll");
  testing::CommandResult r = testing::RunMobman(cmd + " --set d=3");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("input d = 3 is outside its range [0, 2]"));
  r = testing::RunMobman(cmd + " --set e=1");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("have no input 'e' (inputs: d)"));
  r = testing::RunMobman(cmd);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("input 'd' is not given"));
  testing::WriteText(dir.file("bad.fll"), testing::ReplaceOnce(kRules, "v is FAST", "v is FASTER"));
  r = testing::RunMobman("fuzzy eval --rules " + dir.file("bad.fll") + " --set d=1");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("line 14: rule: unknown term 'FASTER' of variable 'v'"));
}

}  // namespace
}  // namespace mobman
