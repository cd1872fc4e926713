// `mobman accuracy` on the command line: the files in, RunAccuracy, the
// files out, the report (accuracy.h, docs/accuracy.md).
#include <algorithm>
#include <filesystem>
#include <iostream>

#include "accuracy.h"
#include "accuracy_report.h"
#include "commands.h"
#include "mobman/model/input_limits.h"
#include "output.h"

namespace mobman {

namespace {

struct AccuracyArgs {
  RobotFiles files;
  std::string config;
  std::string out = "runs/accuracy";
  bool out_given = false;
  bool force = false;
  bool no_plots = false;
  bool quiet = false;
  int jobs = 1;
  long scenario_seed = -1;  ///< -1: the configuration's own scenario
};

// The command: the files in, RunAccuracy, the files out, the report.
// One line on the reference's located events and how the CVODE sweep
// found them (summary.json's events).
void PrintEvents(const nlohmann::ordered_json& e) {
  if (!e["reference_located"].get<bool>()) return;
  std::cout << "events: the reference located " << e["reference"]["events"] << " (";
  std::string sep;
  for (const auto& [kind, n] : e["reference"]["by_kind"].items()) {
    if (n.get<int>() == 0) continue;
    std::cout << sep << n << " " << kind;
    sep = ", ";
  }
  std::cout << "), restarting at " << e["reference"]["restarts"];
  double worst = 0.0;
  int missed = 0, kinks_missed = 0;
  for (const auto& run : e["sweep"]) {
    missed += run["missed"].get<int>();
    kinks_missed += run["kinks_missed"].get<int>();
    worst = std::max(worst, run["kinks_max_time_error_s"].get<double>());
  }
  std::cout << "; CVODE's sweep missed " << missed << " (kinks: " << kinks_missed
            << "), its kinks within " << FormatNumber(worst, 2) << " s of the reference's\n";
}

void RunAccuracyCommand(const AccuracyArgs& a) {
  AccuracyConfig c = a.config.empty() ? AccuracyConfig{} : LoadAccuracyConfig(a.config);
  c.Validate();
  if (a.jobs < 1) throw InputError("--jobs = " + std::to_string(a.jobs) + ", expected >= 1");
  const RobotDescription robot = LoadRobotDescription(a.files.urdfPath(), a.files.actuationPath());
  if (a.scenario_seed >= 0) c = DrawAccuracyScenario(c, unsigned(a.scenario_seed), robot);
  CheckAccuracyConfig(c, robot);
  const ResourceMeter meter;
  const std::string dir = PrepareRunDirectory(a.out, a.out_given, a.force);

  nlohmann::ordered_json config = {{"study", "accuracy"},
                                   {"robot_urdf", robot.urdf_path},
                                   {"actuation", robot.actuation_path},
                                   {"config_file", a.config.empty() ? "(defaults)" : a.config}};
  // The drawn scenario is in the configuration's scenario section below.
  if (a.scenario_seed >= 0) config["scenario_seed"] = a.scenario_seed;
  config.update(AccuracyConfigJson(c));
  WriteJson(dir + "/config.json", WithProvenance(config));
  std::cout << "mobman accuracy: " << AccuracyRunCount(c, robot) << " runs on " << a.jobs
            << " thread(s), " << c.duration << " s scenario (robot " << robot.name << ")\n";
  AccuracyRunOptions options;
  options.jobs = a.jobs;
  if (!a.quiet) options.progress = [](const std::string& line) { std::cout << line << std::endl; };
  const AccuracyResult r = RunAccuracy(c, robot, options);
  const AccuracyReport report = MakeAccuracyReport(r);
  const std::string plots = WriteAccuracy(report, r.complete, dir, !a.no_plots);
  WriteResources(dir, meter, report.timing);
  if (!r.complete) {
    std::cerr << "mobman: " << r.failure << "\n";
    CommandStatus() = 1;
    return;
  }
  std::cout << "reference: CVODE rtol " << c.reference_rtol << ", agreement with CPodes "
            << r.check().error.relative << " (relative)\n";
  PrintEvents(report.summary["events"]);
  const nlohmann::ordered_json& targets = report.summary["targets"];
  if (targets.contains("rhs_ratio_rk_merson_over_cvode")) {
    std::cout << "at error 1e-6: RK-Merson / CVODE = " << targets["rhs_ratio_rk_merson_over_cvode"]
              << " in RHS evaluations, " << report.timing["wall_ratio_rk_merson_over_cvode"]
              << " in wall time\n";
  }
  const int failed = report.summary["failed_runs"].get<int>();
  if (failed > 0) std::cout << failed << " run(s) failed; see summary.json\n";
  for (const auto& [method, v] : r.proportionality) {
    std::cout << "tolerance proportionality of " << method << ": " << v.verdict
              << (v.reason.empty() ? "" : " (" + v.reason + ")") << "\n";
  }
  for (const AccuracyScenarioOutcome& s : r.scenarios) {
    for (const auto& [method, v] : s.proportionality) {
      std::cout << "  scenario " << s.name << ", " << method << ": " << v.verdict
                << (v.reason.empty() ? "" : " (" + v.reason + ")") << "\n";
    }
    if (!s.complete) std::cout << "  scenario " << s.name << ": " << s.failure << "\n";
  }
  std::cout << "results in " << std::filesystem::absolute(dir).string()
            << "/: work_precision.csv, error_history.csv, inductance_sweep.csv, timing.csv, "
               "config.json, summary.json, rotor_models.csv, scenarios.csv, events.csv, "
               "resources.json (peak "
               "memory "
            << FormatNumber(PeakRssMib(), 3) << " MiB)"
            << (plots == "written" ? ", work_precision.png, inductance_sweep.png, error_history.png"
                                   : "")
            << "\n";
}

}  // namespace

void RegisterAccuracy(CLI::App& app) {
  auto a = std::make_shared<AccuracyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "accuracy",
      "Accuracy study of the stiff coupled plant: every integrator against a reference, "
      "work-precision, stiffness and an inductance sweep.");
  a->files.add(*cmd);
  cmd->add_option(
      "--config", a->config,
      "study configuration (YAML; default: the values of studies/configs/accuracy.yaml)");
  cmd->add_option("--out", a->out,
                  "run directory (default: runs/accuracy, or the next free runs/accuracy-N)");
  cmd->add_flag("--force", a->force, "write into an existing non-empty --out directory");
  cmd->add_flag("--no-plots", a->no_plots, "skip the figures");
  cmd->add_flag("--quiet", a->quiet, "no progress lines");
  cmd->add_option("--jobs", a->jobs, "runs in parallel (threads), default 1")
      ->check(Count(1, limits::kMaxJobs));
  cmd->add_option("--scenario-seed", a->scenario_seed,
                  "draw the study's own scenario at random with this seed (the arm's goal within "
                  "its joint limits, the wheels' voltages, the payload; config.json has it)")
      ->check(CLI::Range(0L, 4294967295L));
  cmd->callback([a, cmd] {
    AccuracyArgs args = *a;
    args.out_given = cmd->count("--out") > 0;
    RunAccuracyCommand(args);
  });
}

}  // namespace mobman
