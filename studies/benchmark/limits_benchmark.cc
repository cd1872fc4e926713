// Timing guards of the input limits (docs/reliability.md#input-limits): each
// class of large input that once ran for minutes is done, or refused, in
// seconds, and the readers are linear in its size. With the URDF reader's
// guard (model/benchmark, BM_ReadRobotFileOfNLinks) they cover the classes
// of the reliability round that found them: a sweep's points, a world's
// obstacles, the roadmap's neighbours, a log with a gap.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "commands.h"
#include "identify.h"
#include "mobman/identification/synthetic_log.h"
#include "mobman/model/errors.h"
#include "mobman/model/input_limits.h"
#include "mobman/model/parametric_model.h"
#include "mobman/planning/roadmap.h"
#include "scenario.h"

namespace mobman {
namespace {

namespace fs = std::filesystem;

// A private directory for one benchmark's files, removed afterwards.
struct ScratchDir {
  explicit ScratchDir(const std::string& name)
      : path(fs::temp_directory_path() / ("mobman_limits_benchmark_" + name)) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~ScratchDir() { fs::remove_all(path); }
  std::string path;
};

// `mobman sweep --dry-run` in this process over a grid of N points (two
// tied seeds x N / 16 speeds, the shipped scenario as the base): every
// configuration written and checked by the scenario reader. 99 856 points
// took 43 ms a point, then 1.5 ms; the bound is 10 s for 100 000.
void BM_SweepDryRunOfNPoints(benchmark::State& st) {
  const long n = st.range(0);
  const ScratchDir dir("sweep_" + std::to_string(n));
  std::string speeds;
  for (long i = 0; i < n / 16; ++i) {
    speeds += (i ? ", " : "") + std::to_string(0.1 + 0.3 * double(i) / double(n / 16));
  }
  const std::string sweep = dir.path + "/sweep.yaml";
  std::ofstream(sweep) << "study: navigate\ngrid:\n  platform.max_speed: [" << speeds
                       << "]\n  sonar.seed+closed_loop.seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, "
                          "11, 12, 13, 14, 15, 16]\n";
  std::streambuf* cout = std::cout.rdbuf(nullptr);  // the run's one line, not the table
  for (auto _ : st) {
    CLI::App app;
    RegisterSweep(app);
    const std::string out = dir.path + "/run";
    fs::remove_all(out);
    app.parse("sweep " + sweep + " --dry-run --out " + out, false);
  }
  std::cout.rdbuf(cout);
  st.SetComplexityN(n);
  st.counters["points"] = double(n);
}
BENCHMARK(BM_SweepDryRunOfNPoints)
    ->Arg(1024)
    ->Arg(8192)
    ->Arg(65536)
    ->Iterations(1)
    ->Complexity(benchmark::oN)
    ->Unit(benchmark::kMillisecond);

// The shipped scenario's roadmap learned with N obstacles: its own and boxes (1 cm squares
// along the south wall, where the platform never goes, so that the map and
// its routes stay those of the scenario while every collision query visits
// them). The obstacle limit is 1000: there `plan` took 7.6 s; 5000 took 41 s.
void BM_LearnRoadmapWithNBoxes(benchmark::State& st) {
  Scenario s = LoadScenario(DefaultNavigationScenarioPath());
  const int n = int(st.range(0)) - int(s.scene.obstacles.size());
  for (int i = 0; i < n; ++i) {
    const double x = 0.2 + 13.6 * double(i) / double(n), y = 0.02;
    s.scene.obstacles.push_back({"box" + std::to_string(i),
                                 {{x, y}, {x + 0.01, y}, {x + 0.01, y + 0.01}, {x, y + 0.01}},
                                 Eigen::Vector2d::Zero(),
                                 0});
  }
  const RobotDescription robot = LoadRobotDescription(DefaultUrdfPath(), DefaultActuationPath());
  const Polygon footprint = PlatformFootprint(robot, s.footprint_margin);
  for (auto _ : st) {
    benchmark::DoNotOptimize(Roadmap::Learn(s.scene, footprint, s.roadmap, s.labels));
  }
  st.counters["obstacles"] = double(s.scene.obstacles.size());
}
BENCHMARK(BM_LearnRoadmapWithNBoxes)
    ->Arg(5)
    ->Arg(250)
    ->Arg(limits::kMaxStaticObstacles)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

// The shipped scenario's roadmap learned with k neighbours, up to the limit
// of 100 (1e8 ran 57 s).
void BM_LearnRoadmapWithNeighbours(benchmark::State& st) {
  Scenario s = LoadScenario(DefaultNavigationScenarioPath());
  s.roadmap.neighbours = int(st.range(0));
  const RobotDescription robot = LoadRobotDescription(DefaultUrdfPath(), DefaultActuationPath());
  const Polygon footprint = PlatformFootprint(robot, s.footprint_margin);
  for (auto _ : st) {
    benchmark::DoNotOptimize(Roadmap::Learn(s.scene, footprint, s.roadmap, s.labels));
  }
}
BENCHMARK(BM_LearnRoadmapWithNeighbours)
    ->Arg(10)
    ->Arg(limits::kMaxRoadmapNeighbours)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

// `identify` on a 7-joint arm's 1 kHz log of the given seconds with one
// 9000 s gap in the middle: refused, naming the gap, before the uniform
// grid is built (it took 114 s and 426 MiB).
void BM_IdentifyRefusesALogWithAGap(benchmark::State& st) {
  const RobotDescription robot =
      LoadRobotDescription(std::string(MOBMAN_SOURCE_DIR) + "/tests/data/panda_arm.urdf", "");
  const ArmStructure arm = BuildArmStructure(robot);
  RealisticLogOptions o;
  o.seconds = double(st.range(0));
  o.rate = 1000.0;
  o.with_derivatives = false;
  MotionLog log = RealisticArmLog(arm, StandardParameters(robot, arm), o);
  for (Eigen::Index k = log.t.size() / 2; k < log.t.size(); ++k) log.t[k] += 9000.0;
  const ScratchDir dir("gap_" + std::to_string(st.range(0)));
  WriteTorqueLogCsv(log, dir.path + "/log.csv");
  bool refused = false;
  for (auto _ : st) {
    std::ostringstream report;
    try {
      IdentifyToFile(robot, dir.path + "/log.csv", "", IdentifyOptions{}, dir.path + "/m.yaml",
                     report);
    } catch (const InputError& e) {
      refused = std::string(e.what()).find("gap") != std::string::npos;
    }
  }
  if (!refused) st.SkipWithError("the log with a gap was not refused naming the gap");
  st.counters["samples"] = double(log.t.size());
}
BENCHMARK(BM_IdentifyRefusesALogWithAGap)->Arg(10)->Arg(40)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace mobman

BENCHMARK_MAIN();
