// `mobman idloop`: identification closing the loop (issue 5). The RV-M1 on
// the high-fidelity plant (carrying a payload its prior model does not know)
// is excited, identified from the measured log, and the identified model is
// fed to the arm controller as its nominal model (M_a0, C_a10, G, friction of
// eq. 10); tracking on fresh references is compared with the prior nominal
// model and with the true one (docs/identification.md).
#include "idloop.h"

#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <random>
#include <sstream>

#include "commands.h"
#include "excite.h"
#include "identify.h"
#include "identify_report.h"
#include "mobman/control/closed_loop.h"
#include "mobman/model/nominal_model.h"
#include "mobman/model/plant.h"
#include "output.h"
#include "yaml_config.h"

namespace mobman {

void IdloopConfig::Validate() const {
  excite.Validate();
  identify.Validate();
  auto bad = [](const std::string& w) { throw InputError("idloop configuration: " + w); };
  if (trials < 1) bad("tracking.trials = " + std::to_string(trials) + ", need >= 1");
  if (!(duration > transient && transient >= 0))
    bad("tracking.duration must exceed tracking.transient >= 0");
  if (!(move_time > 0)) bad("tracking.move_time must be > 0");
  if (!(sine_amplitude >= 0) || !(sine_frequency > 0))
    bad("tracking.sine_amplitude must be >= 0 and sine_frequency > 0");
  if (!(range_margin >= 0)) bad("tracking.range_margin must be >= 0");
  if (!(rtol > 0 && rtol < 1)) bad("tracking.rtol must be in (0, 1)");
  if (laws.empty()) bad("tracking.laws is empty");
  for (const std::string& l : laws) ParseArmLaw(l);
}

static IdloopConfig LoadIdloopConfigUnguarded(const std::string& path);

IdloopConfig LoadIdloopConfig(const std::string& path) {
  return YamlConfig::Guarded("idloop configuration '" + path + "'",
                             [&] { return LoadIdloopConfigUnguarded(path); });
}

static IdloopConfig LoadIdloopConfigUnguarded(const std::string& path) {
  const YamlConfig file("idloop configuration", path);
  IdloopConfig c;
  SchemaReader(file, file.root(), "").run([&](SchemaReader& r) { VisitIdloopConfig(r, c); });
  return c;
}

nlohmann::ordered_json IdloopConfigJson(const IdloopConfig& c) {
  SchemaJson j;
  VisitIdloopConfig(j, c);
  return j.json();
}

namespace {

struct Tracking {
  bool ok = true;       // the run reached its end
  std::string failure;  // why not
  // At the file boundary: "ok" or "failed: <why>".
  std::string status() const { return ok ? "ok" : "failed: " + failure; }
  double rms = 0.0, max = 0.0, voltage_rms = 0.0;
};

// One tracking run of the true plant under `law` with nominal model `model`.
Tracking Track(const IdloopConfig& c, const RobotDescription& robot, const NominalArmModel& model,
               ArmLaw law, const ArmReference& ref) {
  PlantOptions po;
  po.fixed_base = true;
  po.payload_mass = c.excite.payload;
  Plant plant(robot, po);
  ArmControllerOptions co;
  co.law = law;
  const ArmController ctrl(model, co, ref, false);
  ClosedLoopOptions lo;
  lo.integrator.rtol = c.rtol;
  lo.record_interval = 0.01;
  ClosedLoop loop(plant, &ctrl, nullptr, lo);
  const int n = model.n();
  Eigen::VectorXd q0, qd0, qdd0;
  ref.Evaluate(0.0, &q0, &qd0, &qdd0);
  SimTK::State s = plant.defaultState();
  plant.setConfiguration(s, q0);
  plant.system().realize(s, SimTK::Stage::Velocity);
  const Eigen::VectorXd x0 = loop.restingStart(s, static_cast<std::uint64_t>(c.seed));
  Tracking r;
  double sum_e2 = 0.0, sum_u2 = 0.0;
  long count = 0;
  const ClosedLoopSummary summary = loop.Run(s, x0, c.duration, [&](const ClosedLoopSample& smp) {
    if (smp.t < c.transient) return true;
    const double e = smp.arm.e.norm();
    if (!std::isfinite(e)) return false;
    sum_e2 += e * e;
    sum_u2 += smp.voltages.head(n).squaredNorm();
    r.max = std::max(r.max, e);
    ++count;
    return true;
  });
  if (!summary.ok) {
    r.ok = false;
    r.failure = summary.message;
  }
  if (count > 0) {
    r.rms = std::sqrt(sum_e2 / count);
    r.voltage_rms = std::sqrt(sum_u2 / count);
  }
  return r;
}

struct IdloopArgs {
  RobotFiles files;
  std::string config;
  std::string out = "runs/idloop";
  bool out_given = false;
  bool force = false;
  bool quiet = false;
};

}  // namespace

namespace {

// Per law: each model's mean tracking RMS, and the identified model's
// against the prior and the true model.
nlohmann::ordered_json TrackingSummary(
    const std::map<std::string, std::map<std::string, std::vector<double>>>& rms) {
  auto mean = [](const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x;
    return v.empty() ? NAN : s / v.size();
  };
  nlohmann::ordered_json tracking = nlohmann::ordered_json::object();
  for (const auto& [law, by_model] : rms) {
    nlohmann::ordered_json j;
    for (const auto& [name, v] : by_model) j[name + "_error_rms"] = mean(v);
    const double prior =
        mean(by_model.count("prior") ? by_model.at("prior") : std::vector<double>{});
    const double ident =
        mean(by_model.count("identified") ? by_model.at("identified") : std::vector<double>{});
    const double truth =
        mean(by_model.count("truth") ? by_model.at("truth") : std::vector<double>{});
    j["identified_over_prior"] = ident / prior;
    j["identified_over_truth"] = ident / truth;
    tracking[law] = j;
  }
  return tracking;
}

}  // namespace

IdloopResult RunIdloop(const IdloopConfig& c, const RobotDescription& robot,
                       const IdloopRunOptions& o) {
  c.Validate();
  IdloopResult out;
  // 1. Excitation on the plant, its log and truth.
  if (o.progress) o.progress("mobman idloop: excitation run");
  out.excitation = RunExcitation(c.excite, robot);
  const ExcitationRun& run = out.excitation;
  if (!run.ok) throw InputError("idloop: the excitation run failed: " + run.message);
  out.log = CsvText(CurrentLogTable(run.log));
  out.truth_model = TruthModelText(run, robot);
  // 2. Identification from the log's text, exactly as a user would run it
  // on the file.
  const std::vector<std::string> joints = BuildArmStructure(robot).joint_names;
  const LogReader read_log = [&](const LogOptions& lo, int min_rows) {
    std::istringstream in(out.log);
    return ReadMotionLog(in, o.log_name, joints, lo, min_rows);
  };
  const IdentifyResult id = IdentifyLog(robot, o.log_name, read_log, "", nullptr, c.identify);
  out.identified_model = IdentifiedModelText(id);
  out.identify_report = IdentifyReportText(id) + "\n" + o.model_name + "\n";
  if (o.progress) o.progress(out.identify_report);
  const Eigen::VectorXd theta_true = id.base.FromStandard(run.true_pi);
  int within3 = 0;
  for (int k = 0; k < id.base.rank; ++k)
    within3 += std::abs(id.theta[k] - theta_true[k]) <= 3.0 * id.std_dev[k];

  // 3. Tracking with the prior, identified and true nominal models.
  const std::vector<std::pair<std::string, NominalArmModel>> models = {
      {"prior", MakeNominalArmModel(robot, 0.0)},
      {"identified", ParseNominalArmModel(out.identified_model, o.model_name, robot)},
      {"truth", MakeNominalArmModel(robot, c.excite.payload)}};
  const ArmStructure arm = BuildArmStructure(robot);
  const int n = arm.n();
  CsvTable& csv = out.trials;
  csv.columns = {"trial", "law", "model", "status", "error_rms", "error_max", "voltage_rms"};
  std::map<std::string, std::map<std::string, std::vector<double>>> rms;  // law -> model -> runs
  int failures = 0;
  for (int trial = 0; trial < c.trials; ++trial) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(c.seed) * 1000003u + trial);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    ArmReference ref;
    ref.start.resize(n);
    ref.goal.resize(n);
    for (int i = 0; i < n; ++i) {
      const Joint& j = robot.joint(arm.joint_names[i]);
      const double lo = j.lower + c.range_margin, hi = j.upper - c.range_margin;
      ref.start[i] = lo + (hi - lo) * unit(rng);
      ref.goal[i] = lo + (hi - lo) * unit(rng);
    }
    ref.move_time = c.move_time;
    ref.sine_amplitude = Eigen::VectorXd::Constant(n, c.sine_amplitude);
    ref.sine_frequency = c.sine_frequency;
    for (const std::string& law : c.laws) {
      for (const auto& [name, model] : models) {
        const Tracking t = Track(c, robot, model, ParseArmLaw(law), ref);
        if (!t.ok) ++failures;
        csv.rowText({std::to_string(trial), law, name, t.status()}, {t.rms, t.max, t.voltage_rms});
        if (t.ok) rms[law][name].push_back(t.rms);
        if (o.progress) {
          o.progress("  trial " + std::to_string(trial) + " " + law + " " + name + ": error RMS " +
                     FormatNumber(t.rms) + " rad" + (t.ok ? "" : " " + t.status()));
        }
      }
    }
  }

  const nlohmann::ordered_json tracking = TrackingSummary(rms);
  out.summary = {
      {"status", failures == 0 ? "ok" : "some runs failed"},
      {"failed_runs", failures},
      {"excitation",
       {{"condition_number", run.design.condition_number},
        {"rows", run.log.rows()},
        {"torque_noise_floor",
         std::vector<double>(run.noise_floor.data(), run.noise_floor.data() + n)}}},
      {"identification",
       {{"method", c.identify.consistent ? "ceres-consistent" : c.identify.method},
        {"rank", id.base.rank},
        {"condition_number", id.condition_number},
        {"residual_rms", std::vector<double>(id.residual_rms.data(), id.residual_rms.data() + n)},
        {"true_base_parameters_within_3_std_dev", within3},
        {"true_base_parameters_within_3_std_dev_fraction",
         static_cast<double>(within3) / id.base.rank}}},
      {"tracking", tracking}};
  out.timing = {{"excitation_wall_s", run.simulation_wall_s}};
  return out;
}

void WriteIdloop(const IdloopResult& r, const std::string& dir) {
  const std::vector<std::pair<std::string, const std::string*>> texts = {
      {"excitation_log.csv", &r.log},
      {"truth.yaml", &r.truth_model},
      {"identified_model.yaml", &r.identified_model},
      {"identify.txt", &r.identify_report}};
  for (const auto& [name, text] : texts) {
    AtomicFile f(dir + "/" + name);
    f.stream() << *text;
    f.commit();
  }
  WriteCsv(dir + "/trials.csv", r.trials);
  WriteJson(dir + "/summary.json", r.summary);
}

namespace {

// The command: the files in, RunIdloop, the files out, the report.
void RunIdloopCommand(const IdloopArgs& a) {
  const ResourceMeter meter;
  IdloopConfig c;
  if (!a.config.empty()) c = LoadIdloopConfig(a.config);
  c.Validate();
  const RobotDescription robot = LoadRobotDescription(a.files.urdfPath(), a.files.actuationPath());
  const std::string dir = PrepareRunDirectory(a.out, a.out_given, a.force);
  nlohmann::ordered_json config = {
      {"study", "idloop"},
      {"robot", robot.urdf_path},
      {"actuation", a.files.actuationPath()},
  };
  config.update(IdloopConfigJson(c));
  WriteJson(dir + "/config.json", WithProvenance(config));
  IdloopRunOptions options;
  options.log_name = dir + "/excitation_log.csv";
  options.model_name = dir + "/identified_model.yaml";
  if (!a.quiet) {
    options.progress = [](const std::string& text) {
      std::cout << text << (text.empty() || text.back() != '\n' ? "\n" : "") << std::flush;
    };
  }
  const IdloopResult r = RunIdloop(c, robot, options);
  WriteIdloop(r, dir);
  WriteResources(dir, meter, r.timing);
  std::cout << "mobman idloop: mean tracking error RMS [rad] (prior / identified / truth):";
  for (const auto& [law, j] : r.summary["tracking"].items()) {
    std::cout << "\n  " << law << ": " << FormatNumber(j["prior_error_rms"].get<double>()) << " / "
              << FormatNumber(j["identified_error_rms"].get<double>()) << " / "
              << FormatNumber(j["truth_error_rms"].get<double>());
  }
  std::cout << "\npeak memory " << FormatNumber(PeakRssMib(), 3) << " MiB\n" << dir << std::endl;
}

}  // namespace

void CheckIdloopConfig(const std::string& path) { LoadIdloopConfig(path).Validate(); }

void RegisterIdloop(CLI::App& app) {
  auto a = std::make_shared<IdloopArgs>();
  CLI::App* cmd = app.add_subcommand(
      "idloop",
      "Identification closing the loop: excite the plant, identify the arm from the log, "
      "and compare tracking with the identified, prior and true nominal models.");
  a->files.add(*cmd);
  cmd->add_option("--config", a->config,
                  "study configuration (YAML; default: the values of studies/configs/idloop.yaml)");
  cmd->add_option("--out", a->out,
                  "run directory (default: runs/idloop, or the next free "
                  "runs/idloop-N)");
  cmd->add_flag("--force", a->force, "write into an existing non-empty --out directory");
  cmd->add_flag("--quiet", a->quiet, "no progress lines");
  cmd->callback([a, cmd] {
    IdloopArgs args = *a;
    args.out_given = cmd->count("--out") > 0;
    RunIdloopCommand(args);
  });
}

}  // namespace mobman
