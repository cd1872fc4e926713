// `mobman plan`: builds (or loads) the roadmap of a scenario, answers its
// query and writes the node path, the smoothed Reeds-Shepp path and a plot;
// with --simulate it also drives the route on a kinematic platform with the
// scenario's local planner (fuzzy elastic band or dynamic window).
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>

#include "commands.h"
#include "mobman/model/input_limits.h"
#include "mobman/planning/navigator.h"
#include "navigation.h"
#include "output.h"
#include "scenario.h"

namespace mobman {

namespace {

struct PlanArgs {
  RobotFiles files;
  std::string scenario;
  std::string out = "runs/plan";
  bool out_given = false;
  bool force = false;
  std::string roadmap;  // load instead of learning
  bool no_plots = false;
  bool simulate = false;
  std::string planner;  // overrides run.planner
  int nodes = -1;
  long seed = -1;
};

}  // namespace

void RunPlan(const PlanArgs& a) {
  const ResourceMeter meter;
  Scenario s = LoadScenario(a.scenario.empty() ? DefaultScenarioPath() : a.scenario);
  if (a.nodes >= 0) s.roadmap.nodes = a.nodes;
  if (a.seed >= 0) s.roadmap.seed = unsigned(a.seed);
  if (!a.planner.empty()) s.planner = a.planner;
  s.validate();
  const RobotDescription robot = LoadRobotDescription(a.files.urdfPath(), a.files.actuationPath());
  RequirePlatform(robot, "plan");
  const Polygon footprint = PlatformFootprint(robot, s.footprint_margin);
  CheckQuery(s, footprint);  // before anything runs
  // The local planner (and its rule file) is built before anything runs, so
  // a bad rule file stops the command even without --simulate.
  std::unique_ptr<LocalPlanner> planner;
  if (s.planner == "dwa") {
    planner = std::make_unique<DwaPlanner>(s.dwa, s.platform, footprint);
  } else {
    planner = std::make_unique<FuzzyBandPlanner>(s.band, s.platform, footprint);
  }
  const std::string dir = PrepareRunDirectory(a.out, a.out_given, a.force);
  nlohmann::ordered_json config = {{"study", "plan"},
                                   {"robot", robot.urdf_path},
                                   {"actuation", a.files.actuationPath()},
                                   {"roadmap_file", a.roadmap},
                                   {"simulate", a.simulate}};
  config["scenario"] = ScenarioJson(s);
  WriteJson(dir + "/config.json", WithProvenance(config));

  LearnSummary learn;
  const auto tl = std::chrono::steady_clock::now();
  Roadmap map = a.roadmap.empty() ? Roadmap::Learn(s.scene, footprint, s.roadmap, s.labels, &learn)
                                  : Roadmap::Load(a.roadmap, s.scene);
  const double learn_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - tl).count();
  map.save(dir + "/roadmap.json");
  const auto tq = std::chrono::steady_clock::now();
  const std::vector<int> via = ViaNodes(s, map);
  const RoadmapQuery q = QueryVia(&map, s.scene, s.start, via, s.goal);
  const double query_ms =
      1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - tq).count();
  {
    CsvWriter nodes(dir + "/nodes.csv", {"node", "label", "x", "y", "theta"});
    for (size_t k = 0; k < q.nodes.size(); ++k) {
      const int n = q.nodes[k];
      const std::string label = n == RoadmapQuery::kStart  ? "start"
                                : n == RoadmapQuery::kGoal ? "goal"
                                                           : map.nodes()[n].label;
      nodes.rowText({std::to_string(n), label.empty() ? "-" : label},
                    {q.waypoints[k].x, q.waypoints[k].y, q.waypoints[k].theta});
    }
    nodes.commit();
  }
  double smooth_length = 0.0;
  {
    CsvWriter path(dir + "/path.csv", {"s", "x", "y", "theta", "direction"});
    for (const auto& p : map.smooth(s.scene, q.waypoints, 0.05)) {
      path.row({p.s, p.pose.x, p.pose.y, p.pose.theta, double(p.direction)});
      smooth_length = p.s;
    }
    path.commit();
  }
  nlohmann::ordered_json summary = {{"status", ToString(q.status)},
                                    {"message", q.message},
                                    {"nodes_in_path", q.solved() ? q.nodes.size() - 2 : 0},
                                    {"path_length", q.length},
                                    {"smoothed_length", smooth_length},
                                    {"astar_expansions", q.expanded}};
  nlohmann::ordered_json timings = {{"learning_s", learn_s}, {"query_ms", query_ms}};
  summary["roadmap"] = {{"source", a.roadmap.empty() ? "learned" : a.roadmap},
                        {"nodes", map.nodes().size()},
                        {"edges", map.edges().size()}};
  if (a.roadmap.empty()) {
    summary["roadmap"]["components"] = learn.components;
    summary["roadmap"]["complete"] = learn.complete;
    summary["roadmap"]["message"] = learn.message;
    if (!learn.complete) {
      std::cerr << "mobman: warning: " << learn.message
                << ": the roadmap, and so the results, depend on this machine's speed "
                   "(roadmap.max_learning_time; docs/reliability.md#reproducibility)\n";
    }
  }
  std::vector<RoadmapQuery> routes{q};
  double t_end = 0.0;
  for (const auto& m : s.scene.moving) t_end = std::max(t_end, m.times.back());
  if (a.simulate && q.solved()) {
    const auto ts = std::chrono::steady_clock::now();
    const KinematicRun run =
        RunKinematic(&map, s.scene, planner.get(), s.navigator, s.run, s.start, s.goal, via);
    const double sim_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count();
    CsvWriter traj(dir + "/trajectory.csv", {"t", "x", "y", "theta", "v", "omega", "clearance",
                                             "d_v", "e_v", "q_s", "F_v", "X_G"});
    for (const auto& k : run.samples) {
      traj.row({k.t, k.pose.x, k.pose.y, k.pose.theta, k.v, k.omega, k.clearance, k.out.d_v,
                k.out.e_v, k.out.q_s, k.out.f_v, k.out.x_g});
    }
    traj.commit();
    WriteEvents(dir + "/events.csv", run.events);
    routes = run.routes;
    t_end = run.time;
    int replans = 0;
    for (const auto& e : run.events) replans += e.kind == "replanned";
    summary["simulation"] = {
        {"planner", planner->name()},         {"state", ToString(run.final_state)},
        {"reached_goal", run.reached_goal},   {"collisions", run.collisions},
        {"min_clearance", run.min_clearance}, {"time_to_goal", run.reached_goal ? run.time : NAN},
        {"path_length", run.path_length},     {"replans", replans}};
    timings["simulation_wall_s"] = sim_s;
    timings["simulation_realtime_factor"] = sim_s > 0 ? run.time / sim_s : NAN;
  }
  WriteJson(dir + "/scene.json", SceneJson(s, footprint, map, routes, t_end));
  summary["plots"] = a.no_plots ? "skipped (--no-plots)" : RunPlotScript("plot_plan.py", dir);
  WriteJson(dir + "/summary.json", summary);
  WriteResources(dir, meter, timings);
  std::cout << "plan: " << ToString(q.status) << ": " << q.message << "\n";
  if (summary.contains("simulation")) {
    std::cout << "simulation (" << summary["simulation"]["planner"].get<std::string>()
              << "): " << summary["simulation"]["state"].get<std::string>() << "\n";
  }
  std::cout << "peak memory " << FormatNumber(PeakRssMib(), 3) << " MiB; results in " << dir
            << std::endl;
  // An unreachable goal is a result (written out), not an input error:
  // status 1, as for a study whose checks fail.
  const bool sim_failed =
      summary.contains("simulation") && !summary["simulation"]["reached_goal"].get<bool>();
  if (!q.solved() || sim_failed) CommandStatus() = 1;
}

void RegisterPlan(CLI::App& app) {
  auto a = std::make_shared<PlanArgs>();
  CLI::App* cmd = app.add_subcommand(
      "plan",
      "Build or load the probabilistic roadmap (Reeds-Shepp metric) of a scenario, answer its "
      "query, write the node path, the smoothed path and a plot; --simulate drives it.");
  a->files.add(*cmd);
  cmd->add_option("--scenario", a->scenario,
                  "scenario file (YAML; default: studies/scenarios/doorway.yaml)");
  cmd->add_option("--out", a->out,
                  "run directory (default: runs/plan, or the next free runs/plan-N)");
  cmd->add_option("--roadmap", a->roadmap, "load this roadmap file instead of learning one");
  cmd->add_option("--nodes", a->nodes, "roadmap nodes (overrides roadmap.nodes)")
      ->check(Count(1, limits::kMaxRoadmapNodes));
  cmd->add_option("--seed", a->seed, "roadmap sampling seed (overrides roadmap.seed)")
      ->check(Seed());
  cmd->add_option("--planner", a->planner, "local planner for --simulate: fuzzy-band or dwa");
  cmd->add_flag("--simulate", a->simulate,
                "drive the route on a kinematic platform with the local planner");
  cmd->add_flag("--no-plots", a->no_plots, "do not draw plan.png");
  cmd->add_flag("--force", a->force, "write into an existing non-empty --out directory");
  cmd->callback([a, cmd] {
    PlanArgs args = *a;
    args.out_given = cmd->count("--out") > 0;
    RunPlan(args);
  });
}

}  // namespace mobman
