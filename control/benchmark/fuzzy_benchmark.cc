// Cost of one fuzzy evaluation for a rule base of the platform planner's
// size (Section 3.2): inputs of 6, 5 and 3 sets (shoulders at the ends,
// triangles inside), all 90 rules, outputs of 13 and 3 singletons. The
// planner's own rule table is not this one; its size and shapes are.
// Run: build/control/mobman_control_benchmark
#include <benchmark/benchmark.h>

#include <random>
#include <sstream>

#include "mobman/control/fuzzy.h"

namespace mobman {
namespace {

// Sets evenly over [-1, 1]: a falling ramp, triangles, a rising ramp.
void Input(std::ostringstream& f, const char* name, int sets) {
  f << "InputVariable: " << name << "\n  range: -1 1\n";
  const double h = 2.0 / (sets - 1);
  for (int k = 0; k < sets; ++k) {
    const double c = -1.0 + k * h;
    f << "  term: S" << k << " ";
    if (k == 0) {
      f << "Ramp " << c + h << " " << c << "\n";
    } else if (k == sets - 1) {
      f << "Ramp " << c - h << " " << c << "\n";
    } else {
      f << "Triangle " << c - h << " " << c << " " << c + h << "\n";
    }
  }
}

FuzzyEngine PlatformSized() {
  std::ostringstream f;
  f << "Engine: platform_sized\n";
  Input(f, "d_v", 6);
  Input(f, "e_v", 5);
  Input(f, "q_s", 3);
  f << "OutputVariable: F_v\n  range: -1 1\n  default: 0\n";
  for (int k = 0; k < 13; ++k) f << "  term: F" << k << " Constant " << -1.0 + k / 6.0 << "\n";
  f << "OutputVariable: X_G\n  range: -1 1\n  default: 0\n";
  for (int k = 0; k < 3; ++k) f << "  term: X" << k << " Constant " << -1.0 + k << "\n";
  f << "RuleBlock: rules\n  conjunction: AlgebraicProduct\n";
  for (int d = 0; d < 6; ++d)
    for (int e = 0; e < 5; ++e)
      for (int q = 0; q < 3; ++q)
        f << "  rule: if d_v is S" << d << " and e_v is S" << e << " and q_s is S" << q
          << " then F_v is F" << (d + 2 * e) % 13 << " and X_G is X" << (q + d) % 3 << "\n";
  return FuzzyEngine::Parse(f.str(), "platform_sized");
}

void BM_FuzzyEvaluateFast(benchmark::State& st) {
  const FuzzyEngine e = PlatformSized();
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> x(3 * 1024);
  for (double& v : x) v = u(rng);
  double out[2];
  size_t k = 0;
  for (auto _ : st) {
    e.EvaluateFast(&x[3 * (k++ % 1024)], out);
    benchmark::DoNotOptimize(out);
  }
  st.counters["rules"] = static_cast<double>(e.rules().size());
}
BENCHMARK(BM_FuzzyEvaluateFast);

void BM_FuzzyEvaluateChecked(benchmark::State& st) {
  const FuzzyEngine e = PlatformSized();
  const std::vector<double> x = {0.3, -0.2, 0.1};
  for (auto _ : st) benchmark::DoNotOptimize(e.Evaluate(x).outputs.data());
}
BENCHMARK(BM_FuzzyEvaluateChecked);

}  // namespace
}  // namespace mobman

BENCHMARK_MAIN();
