// Cost of integration beyond the right-hand side. Run:
//   build/integrators/mobman_integrators_benchmark
// BM_Rhs: one realization of the full robot to Acceleration (the RHS).
// BM_CvodeRun: 0.2 s of the plant-demo voltage step with CVODE at rtol 1e-6;
// counter overhead_fraction = 1 - rhs_evals * t_rhs / t_run, the share of
// the run spent outside Simbody's realization (CVODE's linear algebra,
// projection bookkeeping, copies).
// BM_Jacobian/0, /1: one Newton matrix of the full robot's Y = [q, u, z]
// (41 columns) by differences of the whole right-hand side, and structured
// (docs/integrators.md#newton-matrix); counter rhs_equivalents = its time
// over one right-hand side's.
#include <benchmark/benchmark.h>

#include <chrono>

#include "mobman/integrators/integrator.h"
#include "mobman/integrators/simbody_cvode.h"
#include "mobman/model/plant.h"

namespace mobman {
namespace {

const RobotDescription& Robot() {
  static const RobotDescription r =
      LoadRobotDescription(MOBMAN_DATA_DIR "/robots/rv_m1_platform.urdf",
                           MOBMAN_DATA_DIR "/robots/rv_m1_actuation.yaml");
  return r;
}

SimTK::State StepState(const Plant& plant) {
  SimTK::State s = plant.defaultState();
  Eigen::VectorXd q(8);
  q << 0.0, 0.0, 0.0, 0.0, 0.2, 1.4, 0.8, 0.0;
  plant.setConfiguration(s, q);
  Eigen::VectorXd u = Eigen::VectorXd::Constant(7, 3.0);
  u.tail(2).setConstant(6.0);
  plant.setHeldVoltages(s, u);
  return s;
}

double RhsSeconds(const Plant& plant, SimTK::State s) {
  const int n = 2000;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) {
    s.updY()[0] += 1e-12;  // invalidate every stage, as the integrator does
    plant.system().realize(s, SimTK::Stage::Acceleration);
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / n;
}

void BM_Rhs(benchmark::State& st) {
  Plant plant(Robot());
  SimTK::State s = StepState(plant);
  for (auto _ : st) {
    s.updY()[0] += 1e-12;
    plant.system().realize(s, SimTK::Stage::Acceleration);
    benchmark::DoNotOptimize(s.getYDot()[0]);
  }
}
BENCHMARK(BM_Rhs);

void BM_CvodeRun(benchmark::State& st) {
  Plant plant(Robot());
  const SimTK::State s0 = StepState(plant);
  const double t_rhs = RhsSeconds(plant, s0);
  IntegratorOptions o;
  o.rtol = 1e-6;
  long rhs = 0;
  double seconds = 0.0;
  for (auto _ : st) {
    auto integ = MakeIntegrator(plant.system(), o);
    const auto t0 = std::chrono::steady_clock::now();
    integ->initialize(s0);
    if (!integ->stepTo(0.2).ok) st.SkipWithError("CVODE failed");
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rhs += integ->statistics().rhs_evals;
  }
  st.counters["rhs_evals"] = double(rhs) / st.iterations();
  st.counters["rhs_us"] = 1e6 * t_rhs;
  st.counters["overhead_fraction"] = 1.0 - double(rhs) * t_rhs / seconds;
}
BENCHMARK(BM_CvodeRun)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_Jacobian(benchmark::State& st) {
  Plant plant(Robot());
  const SimTK::State s0 = StepState(plant);
  const double t_rhs = RhsSeconds(plant, s0);
  CvodeOptions o;
  o.rtol = 1e-6;
  o.jacobian =
      st.range(0) ? CvodeOptions::Jacobian::kStructured : CvodeOptions::Jacobian::kDifferences;
  if (st.range(0)) o.ignorable_q = plant.ignorablePositions(s0);
  CvodeSimbodyIntegrator cv(plant.system(), o);
  cv.initialize(s0);
  const SimTK::Vector& Y = cv.state().getY();
  const std::vector<double> y(&Y[0], &Y[0] + Y.size());
  double seconds = 0.0;
  for (auto _ : st) {
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(cv.jacobianAt(cv.state().getTime(), y));
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  // jacobianAt evaluates f once besides the Jacobian.
  st.counters["rhs_equivalents"] = seconds / st.iterations() / t_rhs - 1.0;
  st.SetLabel(st.range(0) ? "structured" : "differences");
}
BENCHMARK(BM_Jacobian)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mobman

BENCHMARK_MAIN();
