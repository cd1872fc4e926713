// `mobman navigate`: the paper's navigation experiment (Section 5) on the
// high-fidelity plant: see navigation.h and docs/navigation.md.
#include "navigate.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "commands.h"
#include "navigation.h"
#include "output.h"
#include "paper_checks.h"

namespace mobman {

namespace {

// A one-line progress bar on stderr, redrawn at most five times a second.
class ProgressBar {
 public:
  ProgressBar(bool enabled, double total) : enabled_(enabled), total_(total) {}
  ~ProgressBar() {
    if (enabled_ && drawn_) std::fputs("\n", stderr);
  }
  void update(double t, const std::string& state) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (drawn_ && now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    drawn_ = true;
    const int width = 30;
    const int fill = int(std::lround(width * std::min(1.0, t / total_)));
    std::fprintf(stderr, "\r[%s%s] t = %6.1f s of at most %.0f s  %-10s",
                 std::string(fill, '#').c_str(), std::string(width - fill, ' ').c_str(), t, total_,
                 state.c_str());
    std::fflush(stderr);
  }

 private:
  bool enabled_;
  double total_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point last_;
};

}  // namespace

PreparedNavigation PrepareNavigation(const NavigateArgs& a) {
  PreparedNavigation p;
  Scenario& s = p.scenario;
  s = LoadScenario(a.scenario.empty() ? DefaultNavigationScenarioPath() : a.scenario);
  if (a.seed >= 0) {
    s.closed_loop.seed = int(a.seed);
    s.sonar.seed = unsigned(a.seed);
    s.run.sonar.seed = unsigned(a.seed);
  }
  if (a.t_max > 0) s.run.t_max = a.t_max;
  if (!a.planner.empty()) s.planner = a.planner;
  s.validate();
  p.robot = LoadRobotDescription(a.files.urdfPath(), a.files.actuationPath());
  RequirePlatform(p.robot, "navigate");
  p.footprint = PlatformFootprint(p.robot, s.footprint_margin);
  ResolveTaskGoal(&s, p.robot, p.footprint);  // the goal for closed_loop.task_point, if given
  CheckQuery(s, p.footprint);
  CheckNavigationScenario(s, p.robot);
  return p;
}

NavigateOutcome RunNavigate(const NavigateArgs& a) {
  const ResourceMeter meter;
  PreparedNavigation prepared = PrepareNavigation(a);
  Scenario& s = prepared.scenario;
  const RobotDescription& robot = prepared.robot;
  const Polygon& footprint = prepared.footprint;
  // The roadmap before the run directory: a goal it cannot reach is bad
  // input, refused before anything is written.
  const auto tl = std::chrono::steady_clock::now();
  LearnSummary learn;
  Roadmap map = a.roadmap.empty() ? Roadmap::Learn(s.scene, footprint, s.roadmap, s.labels, &learn)
                                  : Roadmap::Load(a.roadmap, s.scene);
  const double learn_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - tl).count();
  CheckGoalReachable(s, &map);
  const std::string dir = PrepareRunDirectory(a.out, a.out_given, a.force);
  nlohmann::ordered_json config = {{"study", "navigate"},
                                   {"robot", robot.urdf_path},
                                   {"actuation", a.files.actuationPath()},
                                   {"roadmap_file", a.roadmap},
                                   {"negative_controls", a.negative_controls}};
  config["scenario"] = ScenarioJson(s);
  config["libraries"] = RuntimeLibrariesJson();
  WriteJson(dir + "/config.json", WithProvenance(config));

  map.save(dir + "/roadmap.json");
  if (a.roadmap.empty() && !learn.complete) {
    std::cerr << "mobman: warning: " << learn.message
              << ": the roadmap, and so the results, depend on this machine's speed "
                 "(roadmap.max_learning_time; docs/reliability.md#reproducibility)\n";
  }

  ProgressBar bar(!a.quiet && isatty(STDERR_FILENO), s.run.t_max);
  std::optional<CsvWriter> traj;
  std::vector<NavigationSample> samples;
  NavigationCallbacks cb;
  cb.columns = [&](const std::vector<std::string>& c) { traj.emplace(dir + "/trajectory.csv", c); };
  cb.sample = [&](const NavigationSample& smp) {
    traj->row(TrajectoryRow(smp));
    samples.push_back(smp);
  };
  cb.progress = [&](double t) { bar.update(t, samples.empty() ? "" : samples.back().arm_mode); };
  const auto ts = std::chrono::steady_clock::now();
  NavigationResult r;
  try {
    r = RunNavigation(s, robot, &map, cb);
  } catch (const OutputError& e) {
    // The disk refused a write (trajectory.csv stays under its .partial
    // name): the summary says so if it can still be written; exit status 4.
    nlohmann::ordered_json failed = {
        {"status", "output_failed"},
        {"message", std::string("at t = ") +
                        FormatNumber(samples.empty() ? 0.0 : samples.back().t) + " s: " + e.what()},
        {"reached_goal", false},
        {"time_simulated", samples.empty() ? 0.0 : samples.back().t}};
    try {
      WriteJson(dir + "/summary.json", failed);
    } catch (const OutputError&) {
    }
    throw;
  }
  const double sim_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count();
  bar.update(r.time, ToString(r.status));
  if (traj) traj->commit();
  WriteEvents(dir + "/events.csv", r.events);
  WriteJson(dir + "/scene.json", SceneJson(s, footprint, map, r.routes, r.time));

  nlohmann::ordered_json summary = NavigationSummaryJson(r);
  summary["paper_checks"] = PaperChecks(s, r, samples);
  if (a.negative_controls) {
    // Each paper check on the variant designed to break it: the same
    // roadmap (reloaded: a run invalidates blocked edges), the same length.
    nlohmann::ordered_json controls = nlohmann::ordered_json::object();
    int detected = 0;
    std::filesystem::create_directories(dir + "/negative_controls");
    for (PaperCheckVariant& v : PaperCheckVariants(s)) {
      if (!v.rules_text.empty()) {
        const std::string rules = dir + "/negative_controls/" + v.variant + ".fll";
        AtomicFile f(rules);
        f.stream() << v.rules_text;
        f.commit();
        v.scenario.band.rules = rules;
      }
      if (!a.quiet)
        std::cout << "negative control for " << v.check << ": " << v.variant << std::endl;
      Roadmap variant_map = Roadmap::Load(dir + "/roadmap.json", v.scenario.scene);
      std::vector<NavigationSample> vs;
      NavigationCallbacks vcb;
      vcb.sample = [&](const NavigationSample& smp) { vs.push_back(smp); };
      const NavigationResult vr = RunNavigation(v.scenario, robot, &variant_map, vcb);
      nlohmann::ordered_json entry = {{"variant", v.variant}, {"description", v.description}};
      const nlohmann::ordered_json check = PaperChecks(v.scenario, vr, vs)[v.check];
      entry["pass"] = check["pass"];
      entry["status"] = vr.status;
      entry["time_simulated"] = vr.time;
      for (const auto& [key, value] : check.items()) {
        if (key != "pass" && key != "paper") entry[key] = value;
      }
      const bool broke = check["pass"] == false;
      detected += broke;
      if (!broke) {
        std::cerr << "mobman: warning: the paper check " << v.check << " passed on its negative "
                  << "control " << v.variant
                  << ": it cannot tell that variant from the experiment\n";
      }
      controls[v.check] = entry;
    }
    summary["negative_controls"] = controls;
    summary["negative_controls_detected"] = detected;
  }
  summary["roadmap"] = {{"source", a.roadmap.empty() ? "learned" : a.roadmap},
                        {"nodes", map.nodes().size()},
                        {"edges", map.edges().size()}};
  if (a.roadmap.empty()) {
    summary["roadmap"]["complete"] = learn.complete;  // false: stopped by max_learning_time
    summary["roadmap"]["message"] = learn.message;
  }
  // The figures read the summary (the paper checks' windows); it is written
  // again with the plots' outcome.
  summary["plots"] = a.no_plots ? "skipped (--no-plots)" : "pending";
  WriteJson(dir + "/summary.json", summary);
  if (!a.no_plots) {
    summary["plots"] = RunPlotScript("plot_navigate.py", dir);
    WriteJson(dir + "/summary.json", summary);
  }
  NavigateOutcome out;
  const nlohmann::ordered_json timings = {{"learning_s", learn_s},
                                          {"closed_loop_wall_s", sim_s},
                                          {"realtime_factor", sim_s > 0 ? r.time / sim_s : NAN},
                                          {"planner_wall_s", r.planner_wall_s}};
  WriteResources(dir, meter, timings);
  out.resources = meter.json();
  out.resources.update(timings);
  out.dir = dir;
  out.summary = summary;
  return out;
}

void RegisterNavigate(CLI::App& app) {
  auto a = std::make_shared<NavigateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "navigate",
      "The paper's navigation experiment (Section 5) in closed loop on the high-fidelity plant: "
      "roadmap, fuzzy elastic band, cooperative planner, MENN controllers, motor electrics by "
      "CVODE; writes trajectory, events, scene, summary with the paper's checks, and figures.");
  a->files.add(*cmd);
  cmd->add_option("--scenario", a->scenario,
                  "scenario file (YAML; default: studies/scenarios/section5.yaml)");
  cmd->add_option("--out", a->out,
                  "run directory (default: runs/navigate, or the next free runs/navigate-N)");
  cmd->add_option("--roadmap", a->roadmap, "load this roadmap file instead of learning one");
  cmd->add_option("--seed", a->seed,
                  "seed of the sonar noise and the MENNs' initial weights (overrides the "
                  "scenario's sonar.seed and closed_loop.seed)")
      ->check(Seed());
  cmd->add_option("--t-max", a->t_max, "stop the run at this time [s] (overrides run.t_max)")
      ->check(FinitePositive());
  cmd->add_option("--planner", a->planner, "local planner: fuzzy-band or dwa");
  cmd->add_flag("--no-plots", a->no_plots, "do not draw the figures");
  cmd->add_flag("--negative-controls", a->negative_controls,
                "after the run, run for every paper check a variant designed to break it "
                "(summary.json negative_controls)");
  cmd->add_flag("--quiet", a->quiet, "no progress bar");
  cmd->add_flag("--force", a->force, "write into an existing non-empty --out directory");
  cmd->callback([a, cmd] {
    NavigateArgs args = *a;
    args.out_given = cmd->count("--out") > 0;
    const NavigateOutcome o = RunNavigate(args);
    const auto& sm = o.summary;
    std::cout << "navigate: " << sm["status"].get<std::string>();
    if (sm["reached_goal"].get<bool>()) {
      std::cout << ", goal at t = " << FormatNumber(sm["time_to_goal"].get<double>(), 4) << " s";
    }
    std::cout << ", " << sm["collisions"].get<int>() << " collisions, " << sm["replans"].get<int>()
              << " replans, " << FormatNumber(o.resources["realtime_factor"].get<double>(), 3)
              << "x real time, peak memory "
              << FormatNumber(o.resources["peak_rss_mib"].get<double>(), 3) << " MiB\n";
    int failed = 0;
    for (const auto& [name, c] : sm["paper_checks"].items()) {
      if (c.contains("pass") && !c["pass"].get<bool>()) ++failed;
    }
    std::cout << "paper checks: " << sm["paper_checks"].size() - failed << " of "
              << sm["paper_checks"].size() << " pass\n";
    std::cout << "results and figures in " << o.dir << std::endl;
    if (!sm["reached_goal"].get<bool>()) CommandStatus() = 1;
  });
}

}  // namespace mobman
