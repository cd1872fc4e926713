// `mobman navigate`: the paper's navigation experiment (Section 5) on the
// high-fidelity plant: see navigation.h and docs/navigation.md.
#include "navigate.h"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "commands.h"
#include "mobman/model/input_limits.h"
#include "navigate_report.h"
#include "navigation.h"
#include "output.h"
#include "paper_checks.h"
#include "parallel.h"
#include "replay.h"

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
  // -1 (the default) keeps run.t_max; any other value, NaN included, replaces
  // it and is validated with the scenario.
  if (a.t_max != -1.0) s.run.t_max = a.t_max;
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

namespace {

// One paper check on the variant designed to break it, on its own copy of
// the roadmap as the study was given it.
NavigateNegativeControl RunNegativeControl(PaperCheckVariant v, const RobotDescription& robot,
                                           const Polygon& footprint, Roadmap map) {
  if (!v.rules_text.empty()) {
    // The variant's rules from memory; the name is the file WriteNavigate
    // gives them in the run directory.
    v.scenario.band.rules = "negative_controls/" + v.variant + ".fll";
    v.scenario.band.rules_text = v.rules_text;
  }
  NavigateNegativeControl out;
  std::vector<NavigationSample> vs;
  NavigationCallbacks vcb;
  vcb.sample = [&](const NavigationSample& smp) { vs.push_back(smp); };
  out.run = RunNavigation(v.scenario, robot, &map, vcb);
  out.checks = EvaluatePaperChecks(v.scenario, footprint, out.run, vs);
  out.detected = !out.checks.pass(v.check);
  out.variant = std::move(v);
  return out;
}

// The negative controls on `jobs` threads, in the variants' order; the
// first exception (in that order) is rethrown.
std::vector<NavigateNegativeControl> RunNegativeControls(const Scenario& s,
                                                         const RobotDescription& robot,
                                                         const Polygon& footprint,
                                                         const Roadmap& pristine,
                                                         const NavigateRunOptions& o) {
  std::vector<PaperCheckVariant> variants = PaperCheckVariants(s);
  std::vector<NavigateNegativeControl> out(variants.size());
  std::mutex log;
  ParallelFor(variants.size(), std::max(1, o.jobs), [&](size_t i) {
    if (o.log) {
      std::lock_guard<std::mutex> lock(log);
      o.log("negative control for " + variants[i].check + ": " + variants[i].variant);
    }
    out[i] = RunNegativeControl(variants[i], robot, footprint, pristine);
  });
  return out;
}

double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

std::vector<std::string> NavigateResult::failures() const {
  std::vector<std::string> f;
  if (!run.reached_goal)
    f.push_back(std::string("the goal was not reached (") + ToString(run.status) + ")");
  if (run.collisions > 0)
    f.push_back("the platform touched an obstacle at " + std::to_string(run.collisions) +
                " recorded instants");
  if (run.arm_collisions > 0)
    f.push_back("the arm entered an arm obstacle at " + std::to_string(run.arm_collisions) +
                " recorded instants");
  for (const std::string& name : PaperChecksResult::Names())
    if (!checks.pass(name)) f.push_back("the paper check " + name + " failed");
  for (const NavigateNegativeControl& c : negative_controls)
    if (!c.detected) f.push_back("the negative control " + c.variant.variant + " passed its check");
  return f;
}

NavigateResult RunNavigate(const PreparedNavigation& prepared, Roadmap* map,
                           const NavigateRunOptions& o) {
  const Scenario& s = prepared.scenario;
  NavigateResult out;
  // The negative controls run on the roadmap as given (the main run's
  // replanning blocks edges of *map).
  std::optional<Roadmap> pristine;
  if (o.negative_controls) pristine.emplace(*map);

  NavigationCallbacks cb;
  cb.columns = [&](const std::vector<std::string>& c) {
    out.columns = c;
    if (o.columns) o.columns(c);
  };
  cb.sample = [&](const NavigationSample& smp) {
    if (o.sample) o.sample(smp);
    out.samples.push_back(smp);
  };
  if (o.progress) cb.progress = o.progress;
  const auto ts = std::chrono::steady_clock::now();
  out.run = RunNavigation(s, prepared.robot, map, cb);
  out.closed_loop_wall_s = SecondsSince(ts);

  out.checks = EvaluatePaperChecks(s, prepared.footprint, out.run, out.samples);
  const NavigationResult::EnvelopeMonitor& em = out.run.envelope_monitor;
  if (em.departures > 0) {
    out.warnings.push_back("the run left the envelope certified by " + em.certified + " " +
                           std::to_string(em.departures) +
                           " time(s), first at t = " + FormatNumber(em.first_left_at) + " s, for " +
                           std::to_string(em.records_outside) +
                           " records (summary.json envelope_monitor, events "
                           "left_certified_envelope): the UUB verdict does not cover those");
  } else if (em.status == "not_applicable") {
    out.warnings.push_back("closed_loop.certified_envelope " + em.certified +
                           " not checked: " + em.reason);
  }
  out.negative_controls_run = o.negative_controls;
  if (o.negative_controls) {
    const auto tn = std::chrono::steady_clock::now();
    out.negative_controls =
        RunNegativeControls(s, prepared.robot, prepared.footprint, *pristine, o);
    out.negative_controls_wall_s = SecondsSince(tn);
    for (const NavigateNegativeControl& c : out.negative_controls) {
      if (c.detected) continue;
      out.warnings.push_back("the paper check " + c.variant.check +
                             " passed on its negative control " + c.variant.variant +
                             ": it cannot tell that variant from the experiment");
    }
  }
  out.roadmap_source = o.roadmap_source;
  out.learn = o.learn;
  out.roadmap_nodes = map->nodes().size();
  out.roadmap_edges = map->edges().size();
  return out;
}

NavigateOutcome RunNavigateCommand(const NavigateArgs& a) {
  const ResourceMeter meter;
  PreparedNavigation prepared = PrepareNavigation(a);
  const Scenario& s = prepared.scenario;
  const RobotDescription& robot = prepared.robot;
  // The roadmap before the run directory: a goal it cannot reach is bad
  // input, refused before anything is written.
  const auto tl = std::chrono::steady_clock::now();
  LearnSummary learn;
  Roadmap map = a.roadmap.empty()
                    ? Roadmap::Learn(s.scene, prepared.footprint, s.roadmap, s.labels, &learn)
                    : Roadmap::Load(a.roadmap, s.scene);
  const double learn_s = SecondsSince(tl);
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

  WriteOrRecordFailure(dir, [&] { map.save(dir + "/roadmap.json"); });
  if (a.roadmap.empty() && !learn.complete) {
    std::cerr << "mobman: warning: " << learn.message
              << ": the roadmap, and so the results, depend on this machine's speed "
                 "(roadmap.max_learning_time; docs/reliability.md#reproducibility)\n";
  }

  ProgressBar bar(!a.quiet && isatty(STDERR_FILENO), s.run.t_max);
  std::optional<CsvWriter> traj;
  double last_t = 0.0;
  std::string arm_mode;
  NavigateRunOptions o;
  o.negative_controls = a.negative_controls;
  o.jobs = a.jobs > 0 ? a.jobs : int(std::max(1u, std::thread::hardware_concurrency()));
  o.roadmap_source = a.roadmap.empty() ? "learned" : a.roadmap;
  if (a.roadmap.empty()) o.learn = learn;
  o.columns = [&](const std::vector<std::string>& c) { traj.emplace(dir + "/trajectory.csv", c); };
  o.sample = [&](const NavigationSample& smp) {
    traj->row(TrajectoryRow(smp));
    last_t = smp.t;
    arm_mode = smp.arm_mode;
  };
  o.progress = [&](double t) { bar.update(t, arm_mode); };
  if (!a.quiet) o.log = [](const std::string& line) { std::cout << line << std::endl; };
  NavigateResult r;
  try {
    r = RunNavigate(prepared, &map, o);
  } catch (const OutputError& e) {
    // The disk refused a write (trajectory.csv stays under its .partial
    // name): the summary says so if it can still be written; exit status 4.
    nlohmann::ordered_json failed = {
        {"status", "output_failed"},
        {"message", std::string("at t = ") + FormatNumber(last_t) + " s: " + e.what()},
        {"reached_goal", false},
        {"time_simulated", last_t}};
    try {
      WriteJson(dir + "/summary.json", failed);
    } catch (const OutputError&) {
    }
    throw;
  }
  bar.update(r.run.time, ToString(r.run.status));
  if (traj) traj->commit();
  for (const std::string& w : r.warnings) std::cerr << "mobman: warning: " << w << "\n";
  // The figures read the summary (the paper checks' windows); it is written
  // again with the plots' outcome.
  WriteNavigate(r, prepared, map, dir, a.no_plots ? "skipped (--no-plots)" : "pending");
  nlohmann::ordered_json summary = NavigateSummaryJson(r);
  summary["plots"] = a.no_plots ? "skipped (--no-plots)" : "pending";
  summary["replay"] = a.no_plots ? "skipped (--no-plots)" : "pending";
  if (!a.no_plots) {
    summary["plots"] = RunPlotScript("plot_navigate.py", dir);
    summary["replay"] = WriteReplayOutcome(dir);
    WriteJson(dir + "/summary.json", summary);
  }
  NavigateOutcome out;
  const nlohmann::ordered_json timings = {
      {"learning_s", learn_s},
      {"closed_loop_wall_s", r.closed_loop_wall_s},
      {"realtime_factor", r.closed_loop_wall_s > 0 ? r.run.time / r.closed_loop_wall_s : NAN},
      {"planner_wall_s", r.run.planner_wall_s}};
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
  cmd->add_option("--jobs", a->jobs,
                  "negative controls in parallel (threads); default: one per core")
      ->check(Count(1, limits::kMaxJobs));
  cmd->add_flag("--quiet", a->quiet, "no progress bar");
  cmd->add_flag("--force", a->force, "write into an existing non-empty --out directory");
  cmd->callback([a, cmd] {
    NavigateArgs args = *a;
    args.out_given = cmd->count("--out") > 0;
    const NavigateOutcome o = RunNavigateCommand(args);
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
    for (const auto& f : sm["failures"])
      std::cout << "not a success: " << f.get<std::string>() << "\n";
    std::cout << "results and figures in " << o.dir << std::endl;
    if (sm.contains("replay") && sm["replay"] == "written")
      std::cout << "the run in 3-D: " << o.dir << "/replay.html (open it in a browser)"
                << std::endl;
    if (!sm["success"].get<bool>()) CommandStatus() = 1;
  });
}

}  // namespace mobman
