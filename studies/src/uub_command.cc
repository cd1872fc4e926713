// `mobman uub` on the command line: the files in, RunUub, the files out,
// the report (uub.h, docs/uub.md).
#include <iostream>

#include "commands.h"
#include "mobman/model/input_limits.h"
#include "output.h"
#include "uub.h"
#include "uub_report.h"

namespace mobman {

namespace {

struct UubArgs {
  RobotFiles files;
  std::string config;
  std::string out = "runs/uub";
  bool out_given = false;
  bool force = false;
  bool no_plots = false;
  bool quiet = false;
  int jobs = 1;
  int trials = -1;
  std::string from_runs;  // --from-runs: replay these recorded navigate runs
};

// The verdicts on the terminal.
void PrintUubOutcome(const UubResult& r, const std::string& dir) {
  const UubTheoremResult& theorem = r.theorem;
  std::cout << "mobman uub: theorem " << ToString(theorem.verdict);
  if (theorem.verdict == UubVerdict::kNotApplicable) {
    std::cout << " (failed premises: ";
    for (size_t i = 0; i < theorem.failed_premises.size(); ++i)
      std::cout << (i ? "; " : "") << theorem.failed_premises[i];
    std::cout << ")";
  }
  std::cout << "; " << theorem.inside << "/" << r.config.trials << " trials entered and stayed in "
            << "the bound ||a|| <= " << FormatNumber(r.bounds.bound_a)
            << " (K_D,min = " << FormatNumber(r.bounds.kd_min) << ", admissible ||a(0)|| < "
            << FormatNumber(r.admissible_ball) << "); trials " << FormatNumber(r.wall_s.trials)
            << " s wall, total " << FormatNumber(r.wall_s.total) << " s, peak memory "
            << FormatNumber(PeakRssMib(), 3) << " MiB" << std::endl;
  for (size_t k = 0; k < r.subsystems.size(); ++k) {
    const TightBoundEvaluation& t = r.subsystems[k];
    std::cout << "mobman uub: " << t.name << ": tight bound " << ToString(t.result.verdict) << ", "
              << t.result.inside << "/" << t.result.trials
              << " trials inside, median error / bound " << FormatNumber(t.tightness_median, 3);
    if (k < r.subsystem_damping.size()) {
      const DampingEvaluation& d = r.subsystem_damping[k];
      std::cout << "; damping " << ToString(d.verdict) << ", delivered "
                << FormatNumber(d.delivered, 3) << " +- " << FormatNumber(d.standard_error, 2)
                << " of the design's (>= " << FormatNumber(1.0 - d.tolerance, 3) << " required)";
    }
    std::cout << std::endl;
  }
  std::cout << "mobman uub: negative controls found violated: " << r.negativeControlsDetected()
            << "/" << r.negative_controls.size();
  if (!r.damping_power.empty()) {
    const double power = r.dampingPowerDetected();
    std::cout << "; the damping verdict detects a loss of "
              << (std::isnan(power) ? "none of damping.losses"
                                    : ">= " + FormatNumber(100 * power) + " %")
              << " of the arm's damping";
  }
  std::cout << std::endl;
  std::cout << dir << std::endl;
}

// The command: the files in, RunUub, the files out, the report.
void RunUubCommand(const UubArgs& a) {
  UubConfig c = a.config.empty() ? UubConfig{} : LoadUubConfig(a.config);
  if (a.trials >= 0) c.trials = a.trials;
  if (!a.from_runs.empty()) c.envelope_from_runs = a.from_runs;
  c.Validate();
  if (a.jobs < 1) throw InputError("--jobs = " + std::to_string(a.jobs) + ", expected >= 1");
  const RobotDescription robot = LoadRobotDescription(a.files.urdfPath(), a.files.actuationPath());
  const NominalArmModel nominal = LoadUubNominalModel(c, robot);
  CheckUubConfig(c, robot, nominal);
  const ResourceMeter meter;
  const std::string dir = PrepareRunDirectory(a.out, a.out_given, a.force);
  nlohmann::ordered_json config = {{"study", "uub"},
                                   {"robot_urdf", robot.urdf_path},
                                   {"actuation", robot.actuation_path},
                                   {"config_file", a.config.empty() ? "(defaults)" : a.config}};
  config.update(UubConfigJson(c));
  config["nominal_model"] = UubNominalSource(c);
  WriteJson(dir + "/config.json", WithProvenance(config));
  if (!a.quiet) {
    std::cout << "mobman uub: " << c.trials << " trials of " << FormatNumber(c.duration)
              << " s (MENN"
              << (c.baselines.empty() ? ""
                                      : " and " + std::to_string(c.baselines.size()) + " baselines")
              << "), " << c.pilot_trials << " pilot trials, K_D sweep of " << c.kd_sweep.size()
              << " gains, on " << a.jobs << " thread(s) -> " << dir << std::endl;
  }
  UubRunOptions options;
  options.jobs = a.jobs;
  if (!a.quiet) options.progress = [](const std::string& line) { std::cout << line << std::endl; };
  const UubResult r = RunUub(c, robot, nominal, options);
  for (const std::string& w : r.warnings) std::cerr << "mobman uub: warning: " << w << "\n";
  if (!r.trial_warnings.empty()) {
    std::cerr << "mobman uub: warning: " << r.trial_warnings.size()
              << " trial(s) start outside the admissible ball (see summary.json)\n";
  }
  WriteUub(r, dir, !a.no_plots);
  nlohmann::ordered_json timings = {{"jobs", a.jobs}};  // how it ran, not what it computed
  timings.update(UubTimingJson(r));
  WriteResources(dir, meter, timings);
  if (r.failed()) CommandStatus() = 1;
  if (!a.quiet) PrintUubOutcome(r, dir);
}

}  // namespace

void RegisterUub(CLI::App& app) {
  auto a = std::make_shared<UubArgs>();
  CLI::App* cmd = app.add_subcommand(
      "uub",
      "Monte Carlo verification of the UUB claims of the robust MENN controllers on the "
      "high-fidelity plant: the paper's theorem from its premises, a tight bound for the arm on "
      "a fixed base, the arm on the moving platform and the platform, negative controls, "
      "baselines and a K_D sweep.");
  a->files.add(*cmd);
  cmd->add_option("--config", a->config,
                  "study configuration (YAML; default: the values of studies/configs/uub.yaml)");
  cmd->add_option("--out", a->out,
                  "run directory (default: runs/uub, or the next free runs/uub-N)");
  cmd->add_option("--trials", a->trials, "number of trials (overrides the configuration)")
      ->check(Count(1, limits::kMaxTrials));
  cmd->add_option("--from-runs", a->from_runs,
                  "the whole robot's trials replay the references of the navigate runs in this "
                  "directory (a run, a directory of runs, a sweep): envelope.from_runs");
  cmd->add_flag("--force", a->force, "write into an existing non-empty --out directory");
  cmd->add_flag("--no-plots", a->no_plots, "skip the figures");
  cmd->add_flag("--quiet", a->quiet, "no progress lines");
  cmd->add_option("--jobs", a->jobs, "runs in parallel (threads), default 1")
      ->check(Count(1, limits::kMaxJobs));
  cmd->callback([a, cmd] {
    UubArgs args = *a;
    args.out_given = cmd->count("--out") > 0;
    RunUubCommand(args);
  });
}

}  // namespace mobman
