// The shipped platform rule base (studies/rules/platform.fll, Section 3.2).
#include <gtest/gtest.h>

#include "mobman/control/fuzzy.h"
#include "mobman/planning/local_planner.h"

namespace mobman {
namespace {

// Sums of a handful of products of exact decimals.
constexpr double kTol = 1e-12;

const FuzzyEngine& Rules() {
  static const FuzzyEngine e = FuzzyEngine::Load(DefaultPlatformRules());
  return e;
}

double Out(const FuzzyResult& r, const char* name) { return r.outputs[Rules().output(name)]; }

std::vector<double> At(double d_v, double e_v, double q_s) {
  std::vector<double> x(3);
  x[Rules().input("d_v")] = d_v;
  x[Rules().input("e_v")] = e_v;
  x[Rules().input("q_s")] = q_s;
  return x;
}

TEST(PlatformRules, HaveTheSetsOfSection32) {
  const auto& e = Rules();
  EXPECT_EQ(e.inputs()[e.input("d_v")].terms.size(), 6u);
  EXPECT_EQ(e.inputs()[e.input("e_v")].terms.size(), 5u);
  EXPECT_EQ(e.inputs()[e.input("q_s")].terms.size(), 3u);
  EXPECT_EQ(e.outputs()[e.output("F_v")].terms.size(), 13u);
  EXPECT_EQ(e.outputs()[e.output("X_G")].terms.size(), 3u);
  EXPECT_EQ(e.rules().size(), 6u * 5u * 3u);  // complete
}

TEST(PlatformRules, PaperExampleRuleFiresAloneAtItsCores) {
  // e_v BP, d_v FF, q_s MR -> F_v FSVB (1.0) and X_G Z (0), Section 3.2.
  const FuzzyResult r = Rules().Evaluate(At(0.8, 0.9, 0.0));
  EXPECT_NEAR(Out(r, "F_v"), 1.0, kTol);
  EXPECT_NEAR(Out(r, "X_G"), 0.0, kTol);
  int firing = 0;
  for (size_t i = 0; i < r.activation.size(); ++i) {
    if (r.activation[i] > 0) {
      ++firing;
      EXPECT_EQ(Rules().rules()[i].text,
                "if e_v is BP and d_v is FF and q_s is MR then F_v is FSVB and X_G is Z");
    }
  }
  EXPECT_EQ(firing, 1);
}

TEST(PlatformRules, HandComputedBlends) {
  // d_v = 0.2: CR 0.5 (Trapezoid 0 0 0.1 0.3), MR 0.5 (Triangle 0.1 0.3 0.6).
  // e_v = 0.9: BP 1. q_s = 0: MR 1. Rules: (BP, CR, MR) -> level 4-2 = S
  // (0.4); (BP, MR, MR) -> 4-1 = B (0.7). F_v = 0.5 * 0.4 + 0.5 * 0.7.
  FuzzyResult r = Rules().Evaluate(At(0.2, 0.9, 0.0));
  EXPECT_NEAR(Out(r, "F_v"), 0.55, kTol);
  EXPECT_NEAR(Out(r, "X_G"), 0.0, kTol);
  // q_s = -0.4: LF 0.25 (Ramp -0.3 -0.7), MR 0.2 (Triangle -0.5 0 0.5).
  // d_v = 0.9 (FF), e_v = 0.9 (BP): (LF) -> 4-0-1 = B 0.7 with X_G RG (+1);
  // (MR) -> VB 1.0 with X_G Z. F_v = (0.25*0.7 + 0.2*1)/0.45, X_G = 0.25/0.45.
  r = Rules().Evaluate(At(0.9, 0.9, -0.4));
  EXPECT_NEAR(Out(r, "F_v"), (0.25 * 0.7 + 0.2 * 1.0) / 0.45, kTol);
  EXPECT_NEAR(Out(r, "X_G"), 0.25 / 0.45, kTol);
  // At the node (e_v = 0): every rule says Z.
  r = Rules().Evaluate(At(-0.5, 0.0, 0.3));
  EXPECT_NEAR(Out(r, "F_v"), 0.0, kTol);
}

TEST(PlatformRules, EveryInputCombinationFiresARule) {
  // A grid over the whole input space, steps well below the sets' widths.
  for (double d = -1.0; d <= 1.0; d += 0.05) {
    for (double e = -1.0; e <= 1.0; e += 0.05) {
      for (double q = -1.0; q <= 1.0; q += 0.1) {
        const FuzzyResult r = Rules().Evaluate(At(d, e, q));
        double total = 0.0;
        for (double a : r.activation) total += a;
        ASSERT_GT(total, 0.0) << "d_v " << d << " e_v " << e << " q_s " << q;
        const double f = Out(r, "F_v");
        EXPECT_GE(f, 0.0);
        EXPECT_LE(f, 1.0);
      }
    }
  }
}

TEST(PlatformRules, SpeedFallsAsTheObstacleComesCloser) {
  double previous = 2.0;
  for (double d = 1.0; d >= 0.0; d -= 0.05) {
    const double f = Out(Rules().Evaluate(At(d, 0.9, 0.0)), "F_v");
    EXPECT_LE(f, previous + kTol) << "d_v " << d;
    previous = f;
  }
}

TEST(PlatformRules, NormalisedDvSignsFollowTheSensorsSide) {
  UltrasonicScan scan;
  scan.angle_B = {0.0, M_PI / 2, M_PI, -M_PI / 2};
  scan.mount_B.resize(4);
  scan.range = {3.0, 1.3, 3.0, 3.0};  // obstacle on the left, 1.3 m
  EXPECT_NEAR(NormalisedDv(&scan, 3.0, 0.3), -1.0 / 3.0, kTol);
  scan.range = {3.0, 3.0, 3.0, 0.9};  // right
  EXPECT_NEAR(NormalisedDv(&scan, 3.0, 0.3), 0.2, kTol);
  scan.range = {3.0, 3.0, 0.6, 3.0};  // behind
  EXPECT_NEAR(NormalisedDv(&scan, 3.0, 0.3), -0.1, kTol);
  scan.range = {3.0, 3.0, 3.0, 3.0};  // nothing: far front
  EXPECT_NEAR(NormalisedDv(&scan, 3.0, 0.3), 0.9, kTol);
}

}  // namespace
}  // namespace mobman
