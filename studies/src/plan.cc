// `mobman plan`: builds (or loads) the roadmap of a scenario, answers its
// query and writes the node path, the smoothed Reeds-Shepp path and a plot;
// with --simulate it also drives the route on a kinematic platform with the
// scenario's local planner (fuzzy elastic band or dynamic window).
#include "plan.h"

#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>

#include "commands.h"
#include "mobman/model/input_limits.h"
#include "mobman/planning/navigator.h"
#include "navigate_report.h"
#include "navigation.h"
#include "output.h"
#include "scenario.h"

namespace mobman {

namespace {

double MsSince(std::chrono::steady_clock::time_point t0) {
  return 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

PlanResult RunPlan(const Scenario& s, Roadmap* map, LocalPlanner* planner, const PlanOptions& o) {
  PlanResult r;
  const auto tq = std::chrono::steady_clock::now();
  const std::vector<int> via = ViaNodes(s, *map);
  r.query = QueryVia(map, s.scene, s.start, via, s.goal);
  const RoadmapQuery& q = r.query;
  const double query_ms = MsSince(tq);
  r.path = map->smooth(s.scene, q.waypoints, 0.05);
  const double smooth_length = r.path.empty() ? 0.0 : r.path.back().s;
  r.summary = {{"status", ToString(q.status)},
               {"message", q.message},
               {"nodes_in_path", q.solved() ? q.nodes.size() - 2 : 0},
               {"path_length", q.length},
               {"smoothed_length", smooth_length},
               {"astar_expansions", q.expanded}};
  r.timings = {{"query_ms", query_ms}};
  r.summary["roadmap"] = {
      {"source", o.roadmap_source}, {"nodes", map->nodes().size()}, {"edges", map->edges().size()}};
  if (o.learn) {
    r.summary["roadmap"]["components"] = o.learn->components;
    r.summary["roadmap"]["complete"] = o.learn->complete;
    r.summary["roadmap"]["message"] = o.learn->message;
  }
  r.routes = {q};
  for (const auto& m : s.scene.moving) r.t_end = std::max(r.t_end, m.times.back());
  if (o.simulate && q.solved()) {
    const auto ts = std::chrono::steady_clock::now();
    r.run = RunKinematic(map, s.scene, planner, s.navigator, s.run, s.start, s.goal, via);
    const double sim_s = MsSince(ts) / 1e3;
    const KinematicRun& run = *r.run;
    r.routes = run.routes;
    r.t_end = run.time;
    int replans = 0;
    for (const auto& e : run.events) replans += e.kind == "replanned";
    r.summary["simulation"] = {
        {"planner", planner->name()},         {"state", ToString(run.final_state)},
        {"reached_goal", run.reached_goal},   {"collisions", run.collisions},
        {"min_clearance", run.min_clearance}, {"time_to_goal", run.reached_goal ? run.time : NAN},
        {"path_length", run.path_length},     {"replans", replans}};
    r.timings["simulation_wall_s"] = sim_s;
    r.timings["simulation_realtime_factor"] = sim_s > 0 ? run.time / sim_s : NAN;
  }
  return r;
}

PlanTables MakePlanTables(const PlanResult& r, const Roadmap& map) {
  PlanTables t;
  const RoadmapQuery& q = r.query;
  t.nodes.columns = {"node", "label", "x", "y", "theta"};
  for (size_t k = 0; k < q.nodes.size(); ++k) {
    const int n = q.nodes[k];
    const std::string label = n == RoadmapQuery::kStart  ? "start"
                              : n == RoadmapQuery::kGoal ? "goal"
                                                         : map.nodes()[n].label;
    t.nodes.rowText({std::to_string(n), label.empty() ? "-" : label},
                    {q.waypoints[k].x, q.waypoints[k].y, q.waypoints[k].theta});
  }
  t.path.columns = {"s", "x", "y", "theta", "direction"};
  for (const auto& p : r.path)
    t.path.row({p.s, p.pose.x, p.pose.y, p.pose.theta, double(p.direction)});
  if (r.run) {
    t.trajectory.columns = {"t",         "x",   "y",   "theta", "v",   "omega",
                            "clearance", "d_v", "e_v", "q_s",   "F_v", "X_G"};
    for (const auto& k : r.run->samples) {
      t.trajectory.row({k.t, k.pose.x, k.pose.y, k.pose.theta, k.v, k.omega, k.clearance, k.out.d_v,
                        k.out.e_v, k.out.q_s, k.out.f_v, k.out.x_g});
    }
  }
  return t;
}

void WritePlan(const PlanResult& r, const Scenario& s, const Polygon& footprint, const Roadmap& map,
               const std::string& dir) {
  const PlanTables t = MakePlanTables(r, map);
  WriteCsv(dir + "/nodes.csv", t.nodes);
  WriteCsv(dir + "/path.csv", t.path);
  if (r.run) {
    WriteCsv(dir + "/trajectory.csv", t.trajectory);
    WriteEvents(dir + "/events.csv", r.run->events);
  }
  WriteJson(dir + "/scene.json", SceneJson(s, footprint, map, r.routes, r.t_end));
}

PreparedPlan PreparePlan(const PlanArgs& a) {
  PreparedPlan p;
  Scenario& s = p.scenario;
  s = LoadScenario(a.scenario.empty() ? DefaultScenarioPath() : a.scenario);
  if (a.nodes >= 0) s.roadmap.nodes = a.nodes;
  if (a.seed >= 0) s.roadmap.seed = unsigned(a.seed);
  if (!a.planner.empty()) s.planner = a.planner;
  s.validate();
  p.robot = LoadRobotDescription(a.files.urdfPath(), a.files.actuationPath());
  RequirePlatform(p.robot, "plan");
  p.footprint = PlatformFootprint(p.robot, s.footprint_margin);
  CheckQuery(s, p.footprint);  // before anything runs
  // The local planner (and its rule file) is built before anything runs, so
  // a bad rule file stops the command even without --simulate.
  if (s.planner == "dwa") {
    p.planner = std::make_unique<DwaPlanner>(s.dwa, s.platform, p.footprint);
  } else {
    p.planner = std::make_unique<FuzzyBandPlanner>(s.band, s.platform, p.footprint);
  }
  return p;
}

namespace {

void RunPlanCommand(const PlanArgs& a) {
  const ResourceMeter meter;
  PreparedPlan p = PreparePlan(a);
  const Scenario& s = p.scenario;
  const RobotDescription& robot = p.robot;
  const Polygon& footprint = p.footprint;
  // A roadmap file is input: read (and refused) before anything is written.
  const auto tl = std::chrono::steady_clock::now();
  std::optional<Roadmap> loaded;
  if (!a.roadmap.empty()) loaded = Roadmap::Load(a.roadmap, s.scene);
  const double load_s = MsSince(tl) / 1e3;
  const std::string dir = PrepareRunDirectory(a.out, a.out_given, a.force);
  nlohmann::ordered_json config = {{"study", "plan"},
                                   {"robot", robot.urdf_path},
                                   {"actuation", a.files.actuationPath()},
                                   {"roadmap_file", a.roadmap},
                                   {"simulate", a.simulate}};
  config["scenario"] = ScenarioJson(s);
  WriteJson(dir + "/config.json", WithProvenance(config));

  LearnSummary learn;
  const auto tn = std::chrono::steady_clock::now();
  Roadmap map =
      loaded ? std::move(*loaded) : Roadmap::Learn(s.scene, footprint, s.roadmap, s.labels, &learn);
  const double learn_s = loaded ? load_s : MsSince(tn) / 1e3;
  WriteOrRecordFailure(dir, [&] { map.save(dir + "/roadmap.json"); });
  if (a.roadmap.empty() && !learn.complete) {
    std::cerr << "mobman: warning: " << learn.message
              << ": the roadmap, and so the results, depend on this machine's speed "
                 "(roadmap.max_learning_time; docs/reliability.md#reproducibility)\n";
  }
  PlanOptions o;
  o.simulate = a.simulate;
  o.roadmap_source = a.roadmap.empty() ? "learned" : a.roadmap;
  if (a.roadmap.empty()) o.learn = learn;
  const PlanResult r = RunPlan(s, &map, p.planner.get(), o);
  WritePlan(r, s, footprint, map, dir);
  nlohmann::ordered_json summary = r.summary;
  nlohmann::ordered_json timings = {{"learning_s", learn_s}};
  timings.update(r.timings);
  summary["plots"] = a.no_plots ? "skipped (--no-plots)" : RunPlotScript("plot_plan.py", dir);
  WriteJson(dir + "/summary.json", summary);
  WriteResources(dir, meter, timings);
  std::cout << "plan: " << ToString(r.query.status) << ": " << r.query.message << "\n";
  if (summary.contains("simulation")) {
    std::cout << "simulation (" << summary["simulation"]["planner"].get<std::string>()
              << "): " << summary["simulation"]["state"].get<std::string>() << "\n";
  }
  std::cout << "peak memory " << FormatNumber(PeakRssMib(), 3) << " MiB; results in " << dir
            << std::endl;
  // An unreachable goal is a result (written out), not an input error:
  // status 1, as for a study whose checks fail; so is a simulated run
  // that touched anything.
  const bool sim_failed = r.run && (!r.run->reached_goal || r.run->collisions > 0);
  if (!r.query.solved() || sim_failed) CommandStatus() = 1;
}

}  // namespace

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
    RunPlanCommand(args);
  });
}

}  // namespace mobman
