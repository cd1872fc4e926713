// Cost of identifying the arm from a log (issue 5's benchmark): regressor
// stacking plus the Ceres estimate (which runs OLS and WLS first), for logs
// of 5-40 s at 1 kHz of the five arm joints with 0.05 N m torque noise, and
// the physically consistent mode on top. Counters: the validation torque
// RMS on a second log of the same length over the noise floor (goal <= 1.1).
// Run: build/identification/mobman_identification_benchmark
#include <benchmark/benchmark.h>

#include "mobman/identification/base_parameters.h"
#include "mobman/identification/ceres_estimate.h"
#include "mobman/identification/synthetic_log.h"

namespace mobman {
namespace {

constexpr double kRate = 1000.0, kSigma = 0.05;

struct Setup {
  Setup()
      : robot(LoadRobotDescription(MOBMAN_DATA_DIR "/robots/rv_m1_platform.urdf",
                                   MOBMAN_DATA_DIR "/robots/rv_m1_actuation.yaml")),
        arm(BuildArmStructure(robot)) {
    pi = StandardParameters(robot, arm, 0.5);
    prior = StandardParameters(robot, arm, 0.0);
    base = ComputeBaseParameters(arm, arm.q_lower, arm.q_upper);
  }
  MotionLog Log(double seconds, std::uint64_t seed) const {
    return SyntheticArmLog(arm, arm.q_lower, arm.q_upper, pi, seconds, kRate,
                           Eigen::VectorXd::Constant(arm.n(), kSigma), seed);
  }
  RobotDescription robot;
  ArmStructure arm;
  Eigen::VectorXd pi, prior;
  BaseParameters base;
};

const Setup& S() {
  static const Setup s;
  return s;
}

void Report(benchmark::State& st, const CeresEstimate& e, double seconds) {
  const Regression v = StackRegression(S().arm, S().base, S().Log(seconds, 99));
  const Eigen::VectorXd err = v.tau - v.Y * e.theta;
  st.counters["val_rms_over_noise"] = std::sqrt(err.squaredNorm() / err.size()) / kSigma;
  st.counters["iterations"] = e.iterations;
  st.counters["samples"] = seconds * kRate;
}

void BM_IdentifyCeres(benchmark::State& st) {
  const double seconds = static_cast<double>(st.range(0));
  const MotionLog log = S().Log(seconds, 7);
  CeresEstimate e;
  for (auto _ : st) {
    const Regression d = StackRegression(S().arm, S().base, log);
    e = EstimateCeres(d, S().base, CeresOptions{}, "synthetic");
    benchmark::DoNotOptimize(e.theta.data());
  }
  Report(st, e, seconds);
}
BENCHMARK(BM_IdentifyCeres)->Arg(5)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMillisecond);

void BM_IdentifyConsistent(benchmark::State& st) {
  const double seconds = static_cast<double>(st.range(0));
  const MotionLog log = S().Log(seconds, 7);
  CeresEstimate e;
  for (auto _ : st) {
    const Regression d = StackRegression(S().arm, S().base, log);
    const CeresEstimate u = EstimateCeres(d, S().base, CeresOptions{}, "synthetic");
    e = EstimateConsistent(S().arm, S().base, d, u, S().prior, ConsistentOptions{}, "synthetic");
    benchmark::DoNotOptimize(e.theta.data());
  }
  Report(st, e, seconds);
}
BENCHMARK(BM_IdentifyConsistent)->Arg(20)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace mobman

BENCHMARK_MAIN();
