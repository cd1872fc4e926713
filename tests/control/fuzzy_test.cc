#include "mobman/control/fuzzy.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mobman/model/robot_description.h"
#include "support/test_support.h"

namespace mobman {
namespace {

using ::testing::HasSubstr;

// A small platform-like rule base with the paper's example rule (Section
// 3.2: e_v BP, d_v FF, q_s MR gives F_v FSVB and X_G Z).
const char* kRules = R"(Engine: example
InputVariable: e_v
  enabled: true
  range: -4.000 4.000
  lock-range: false
  term: Z Triangle -2.0 0.0 2.0
  term: BP Ramp 1.0 4.0
InputVariable: d_v   # signed distance to the obstacle
  range: -3 3
  term: CF Triangle 0.0 0.5 1.5
  term: FF Trapezoid 1.0 2.0 3.0 3.0
InputVariable: q_s
  range: -1 1
  term: MR Triangle -0.5 0 0.5
  term: RG Ramp 0 1
OutputVariable: F_v
  enabled: true
  range: -10 10
  lock-range: false
  aggregation: none
  defuzzifier: WeightedAverage TakagiSugeno
  default: nan
  lock-previous: false
  term: Z Constant 0.0
  term: FSS Constant 3.0
  term: FSVB Constant 9.0
OutputVariable: X_G
  range: -1 1
  default: 0.25
  term: Z Constant 0.0
  term: RG Constant 0.8
RuleBlock: rules
  enabled: true
  conjunction: AlgebraicProduct
  disjunction: none
  implication: none
  activation: General
  rule: if e_v is BP and d_v is FF and q_s is MR then F_v is FSVB and X_G is Z
  rule: if e_v is Z and d_v is FF then F_v is FSS
  rule: if d_v is CF then F_v is Z and X_G is RG with 0.5
)";

TEST(Fuzzy, MembershipShapes) {
  Membership tri{MembershipShape::kTriangle, {0, 1, 3, 0}};
  EXPECT_DOUBLE_EQ(tri(0.5), 0.5);
  EXPECT_DOUBLE_EQ(tri(1.0), 1.0);
  EXPECT_DOUBLE_EQ(tri(2.0), 0.5);
  EXPECT_DOUBLE_EQ(tri(3.0), 0.0);
  EXPECT_DOUBLE_EQ(tri(-1.0), 0.0);
  Membership trap{MembershipShape::kTrapezoid, {0, 1, 2, 4}};
  EXPECT_DOUBLE_EQ(trap(1.5), 1.0);
  EXPECT_DOUBLE_EQ(trap(3.0), 0.5);
  // Shoulders: rising and falling ramps (asymmetric sets at the range ends).
  Membership up{MembershipShape::kRamp, {1, 3, 0, 0}}, down{MembershipShape::kRamp, {3, 1, 0, 0}};
  EXPECT_DOUBLE_EQ(up(2.0), 0.5);
  EXPECT_DOUBLE_EQ(up(5.0), 1.0);
  EXPECT_DOUBLE_EQ(down(2.5), 0.25);
  EXPECT_DOUBLE_EQ(down(0.0), 1.0);
  // A vertical edge: a trapezoid with a == b is 1 from a on.
  Membership edge{MembershipShape::kTrapezoid, {2, 2, 3, 3}};
  EXPECT_DOUBLE_EQ(edge(2.0), 1.0);
  EXPECT_DOUBLE_EQ(edge(3.0), 1.0);
}

TEST(Fuzzy, ThePapersExampleRuleByHand) {
  const FuzzyEngine e = FuzzyEngine::Parse(kRules, "example.fll");
  ASSERT_EQ(e.rules().size(), 3u);
  // e_v = 3: BP 2/3, Z 0. d_v = 2.5: FF 1, CF 0. q_s = 0.1: MR 0.8.
  FuzzyResult r = e.Evaluate({3.0, 2.5, 0.1});
  EXPECT_DOUBLE_EQ(r.activation[0], 2.0 / 3.0 * 1.0 * 0.8);
  EXPECT_DOUBLE_EQ(r.activation[1], 0.0);
  EXPECT_DOUBLE_EQ(r.activation[2], 0.0);
  // Eq. (6) with one fired rule: the singletons themselves.
  EXPECT_DOUBLE_EQ(r.outputs[0], 9.0);  // FSVB
  EXPECT_DOUBLE_EQ(r.outputs[1], 0.0);  // Z

  // e_v = 1.5: BP 1/6, Z 1/4; d_v = 1.2: FF 0.2, CF 0.3; q_s = 0: MR 1.
  r = e.Evaluate({1.5, 1.2, 0.0});
  const double w0 = 1.0 / 6.0 * 0.2 * 1.0, w1 = 0.25 * 0.2, w2 = 0.5 * 0.3;
  EXPECT_DOUBLE_EQ(r.activation[0], w0);
  EXPECT_DOUBLE_EQ(r.activation[1], w1);
  EXPECT_DOUBLE_EQ(r.activation[2], w2);
  EXPECT_NEAR(r.outputs[0], (9.0 * w0 + 3.0 * w1 + 0.0 * w2) / (w0 + w1 + w2), 1e-15);
  EXPECT_NEAR(r.outputs[1], (0.0 * w0 + 0.8 * w2) / (w0 + w2), 1e-15);
  // The fast path gives the same numbers.
  double fast[2];
  const double x[3] = {1.5, 1.2, 0.0};
  e.EvaluateFast(x, fast);
  EXPECT_DOUBLE_EQ(fast[0], r.outputs[0]);
  EXPECT_DOUBLE_EQ(fast[1], r.outputs[1]);

  // No rule fires: each output's default (NaN for F_v, 0.25 for X_G).
  r = e.Evaluate({-4.0, -3.0, -1.0});
  EXPECT_TRUE(std::isnan(r.outputs[0]));
  EXPECT_DOUBLE_EQ(r.outputs[1], 0.25);
}

TEST(Fuzzy, MinimumConjunction) {
  std::string text = kRules;
  text = testing::ReplaceOnce(text, "conjunction: AlgebraicProduct", "conjunction: Minimum");
  const FuzzyEngine e = FuzzyEngine::Parse(text, "min.fll");
  const FuzzyResult r = e.Evaluate({3.0, 2.5, 0.1});
  EXPECT_DOUBLE_EQ(r.activation[0], std::min({2.0 / 3.0, 1.0, 0.8}));
}

std::string ParseError(const std::string& text) {
  return testing::InputErrorOf([&] { FuzzyEngine::Parse(text, "bad.fll"); });
}

TEST(Fuzzy, BadRuleFilesNameTheLineAndTheTerm) {
  const std::string base = kRules;
  EXPECT_THAT(ParseError(testing::ReplaceOnce(base, "then F_v is FSVB", "then F_v is FSVX")),
              HasSubstr("bad.fll', line 38: rule: unknown term 'FSVX' of variable 'F_v' "
                        "(terms: Z, FSS, FSVB)"));
  EXPECT_THAT(ParseError(testing::ReplaceOnce(base, "if e_v is Z and", "if e_w is Z and")),
              HasSubstr("line 39: rule: unknown input variable 'e_w'"));
  EXPECT_THAT(ParseError(testing::ReplaceOnce(base, "if e_v is Z and", "if e_v Z and")),
              HasSubstr("line 39: rule: expected '<input> is <term>'"));
  EXPECT_THAT(ParseError(testing::ReplaceOnce(base, "d_v is FF then", "d_v is FF or")),
              HasSubstr("line 39: rule: no 'then'"));
  EXPECT_THAT(ParseError(testing::ReplaceOnce(base, "Triangle -0.5 0 0.5", "Triangle 0.5 0 -0.5")),
              HasSubstr("line 14: term 'MR': Triangle needs a <= b <= c"));
  EXPECT_THAT(ParseError(testing::ReplaceOnce(base, "Ramp 0 1", "Gaussian 0 1")),
              HasSubstr("line 15: term 'RG': unknown kind 'Gaussian'"));
  EXPECT_THAT(ParseError(testing::ReplaceOnce(base, "range: -3 3", "range: 3 -3")),
              HasSubstr("line 9: range of 'd_v': min must be below max"));
  EXPECT_THAT(ParseError(testing::ReplaceOnce(base, "Constant 9.0", "Constant nine")),
              HasSubstr("line 26: term 'FSVB' 'nine' is not a finite number"));
  EXPECT_THAT(ParseError(testing::ReplaceOnce(base, "activation: General", "activation: Highest")),
              HasSubstr("activation: 'Highest' is not supported"));
  EXPECT_THAT(ParseError(testing::ReplaceOnce(base, "  lock-range: false\n  term: Z Triangle",
                                              "  colour: red\n  term: Z Triangle")),
              HasSubstr("line 5: unknown key 'colour' in variable 'e_v'"));
  EXPECT_THAT(ParseError(testing::ReplaceOnce(base, "with 0.5", "with 1.5")),
              HasSubstr("rule weight must be in [0, 1]"));
  EXPECT_THAT(ParseError("Engine: x\n"), HasSubstr("needs at least one input and one output"));
  EXPECT_THAT(testing::InputErrorOf([] { FuzzyEngine::Load("/nonexistent/rules.fll"); }),
              HasSubstr("rules '/nonexistent/rules.fll': cannot be opened"));
}

TEST(Fuzzy, InputsOutsideTheirRangeAreErrors) {
  const FuzzyEngine e = FuzzyEngine::Parse(kRules, "example.fll");
  EXPECT_THAT(testing::InputErrorOf([&] {
                e.Evaluate({5.0, 0.0, 0.0});
              }),
              HasSubstr("input e_v = 5 is outside its range [-4, 4]"));
  EXPECT_THAT(testing::InputErrorOf([&] {
                e.Evaluate({0.0, NAN, 0.0});
              }),
              HasSubstr("input d_v = nan"));
  EXPECT_THAT(testing::InputErrorOf([&] {
                e.Evaluate({0.0, 0.0});
              }),
              HasSubstr("2 inputs given, 3 expected"));
}

}  // namespace
}  // namespace mobman
