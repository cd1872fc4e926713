// Planning benchmarks (issue numbers: a roadmap query at most 15 ms median on
// a 1000-node roadmap; one elastic-band update at most 1 ms).
#include <benchmark/benchmark.h>

#include <array>
#include <random>

#include "mobman/control/fuzzy.h"
#include "mobman/model/robot_description.h"
#include "mobman/planning/cooperative.h"
#include "mobman/planning/elastic_band.h"
#include "mobman/planning/local_planner.h"
#include "mobman/planning/multibody_stability.h"
#include "mobman/planning/roadmap.h"

namespace mobman {
namespace {

// The doorway world of the tests (10 m x 6 m, a wall with a 1 m door, a pillar).
Scene BenchScene() {
  Scene s;
  s.bounds_min = {0, 0};
  s.bounds_max = {10, 6};
  s.obstacles.push_back(
      {"wall_south", {{4.9, 0}, {5.1, 0}, {5.1, 2.5}, {4.9, 2.5}}, Eigen::Vector2d::Zero(), 0});
  s.obstacles.push_back(
      {"wall_north", {{4.9, 3.5}, {5.1, 3.5}, {5.1, 6}, {4.9, 6}}, Eigen::Vector2d::Zero(), 0});
  StaticObstacle pillar;
  pillar.name = "pillar";
  pillar.center = {2.5, 4.5};
  pillar.radius = 0.3;
  s.obstacles.push_back(pillar);
  return s;
}

Roadmap& BenchRoadmap() {
  static Roadmap map = [] {
    RoadmapOptions o;
    o.nodes = 1000;
    return Roadmap::Learn(BenchScene(), RectangleFootprint(0.5, 0.34, {0, 0}, 0.0), o, {});
  }();
  return map;
}

// Queries between random free poses on both sides of the wall.
void BM_RoadmapQuery(benchmark::State& state) {
  const Scene scene = BenchScene();
  Roadmap& map = BenchRoadmap();
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> left(0.5, 4.4), right(5.6, 9.5), y(0.5, 5.5),
      th(-M_PI, M_PI);
  std::vector<std::pair<Pose2, Pose2>> pairs;
  while (pairs.size() < 64) {
    Pose2 a{left(gen), y(gen), th(gen)}, b{right(gen), y(gen), th(gen)};
    if (!scene.staticCollision(Transform(map.footprint(), a)) &&
        !scene.staticCollision(Transform(map.footprint(), b))) {
      pairs.emplace_back(a, b);
    }
  }
  size_t k = 0, solved = 0;
  for (auto _ : state) {
    const auto& [a, b] = pairs[k++ % pairs.size()];
    const RoadmapQuery q = map.query(scene, a, b);
    solved += q.solved();
    benchmark::DoNotOptimize(q.length);
  }
  state.counters["nodes"] = double(map.nodes().size());
  state.counters["edges"] = double(map.edges().size());
  state.counters["solved_fraction"] = double(solved) / double(state.iterations());
}
BENCHMARK(BM_RoadmapQuery)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);

// One update of a band laid through the doorway (about 3.5 m, the
// platform's footprint of Table 2), with the 16 echoes of a sonar scan.
void BM_ElasticBandUpdate(benchmark::State& state) {
  const Scene scene = BenchScene();
  const Polygon fp = RectangleFootprint(0.5, 0.34, {0, 0}, 0.0);
  UltrasonicOptions so;
  so.noise_sd = 0.0;
  UltrasonicRing ring(so, fp);
  const Pose2 robot{3.3, 2.6, 0.3};
  const UltrasonicScan scan = ring.measure(scene, robot, 0.0);
  BandObstacles obstacles{&scene, scan.echoPoints(robot, so.max_range)};
  ElasticBand band(ElasticBandOptions{}, fp, 0.5);
  band.reset(robot, {6.8, 3.2, 0.0}, obstacles);
  const ElasticBand fresh = band;
  size_t bubbles = 0;
  for (auto _ : state) {
    band = fresh;  // the same work every iteration
    benchmark::DoNotOptimize(band.update(robot, obstacles, 0.7));
    bubbles = band.bubbles().size();
  }
  state.counters["bubbles"] = double(bubbles);
  state.counters["echoes"] = double(obstacles.echoes_W.size());
}
BENCHMARK(BM_ElasticBandUpdate)->Unit(benchmark::kMicrosecond);

// One evaluation of the shipped platform rule base (90 rules, Section 3.2).
void BM_PlatformRules(benchmark::State& state) {
  const FuzzyEngine engine = FuzzyEngine::Load(DefaultPlatformRules());
  std::mt19937 gen(1);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<std::array<double, 3>> x(256);
  for (auto& xi : x) xi = {u(gen), u(gen), u(gen)};
  double out[2];
  size_t k = 0;
  for (auto _ : state) {
    engine.EvaluateFast(x[k++ % x.size()].data(), out);
    benchmark::DoNotOptimize(out[0]);
  }
}
BENCHMARK(BM_PlatformRules);

void BM_ReedsSheppDistance(benchmark::State& state) {
  ReedsShepp rs(0.5);
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> u(-3, 3);
  std::vector<Pose2> p(256);
  for (auto& x : p) x = {u(gen), u(gen), u(gen)};
  size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(rs.distance(p[k % 256], p[(k + 1) % 256]));
    ++k;
  }
}
BENCHMARK(BM_ReedsSheppDistance);

const RobotDescription& BenchRobot() {
  static const RobotDescription r =
      LoadRobotDescription(MOBMAN_DATA_DIR "/robots/rv_m1_platform.urdf",
                           MOBMAN_DATA_DIR "/robots/rv_m1_actuation.yaml");
  return r;
}

// One candidate command as the cooperative planner's bisection evaluates it:
// the configuration fixed over the cycle, the speeds and accelerations new.
StabilityQuery BenchQuery(int i) {
  StabilityQuery q;
  q.q_arm = Eigen::VectorXd::Zero(5);
  q.q_arm.head(3) << 0.1, 0.2, 1.2;
  q.qd_arm = Eigen::VectorXd::Constant(5, 0.1);
  q.qdd_arm = Eigen::VectorXd::Constant(5, 0.5);
  q.v = 0.3 + 1e-3 * (i % 7);
  q.omega = 0.2;
  q.vdot = 0.5;
  q.omegadot = 0.1;
  return q;
}

void BM_StabilityMarginLumped(benchmark::State& state) {
  const StabilityModel model(BenchRobot());
  int i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(model.evaluate(BenchQuery(i++)).margin);
}
BENCHMARK(BM_StabilityMarginLumped)->Unit(benchmark::kMicrosecond);

void BM_StabilityMarginMultibody(benchmark::State& state) {
  const MultibodyStabilityModel model(BenchRobot());
  int i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(model.evaluate(BenchQuery(i++)).margin);
}
BENCHMARK(BM_StabilityMarginMultibody)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mobman

BENCHMARK_MAIN();
