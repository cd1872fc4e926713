#include "excite.h"

#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <random>

#include "commands.h"
#include "mobman/control/closed_loop.h"
#include "mobman/identification/base_parameters.h"
#include "mobman/model/model_file.h"
#include "mobman/model/nominal_model.h"
#include "mobman/model/parametric_model.h"
#include "mobman/model/plant.h"
#include "output.h"
#include "yaml_config.h"

namespace mobman {

void ExciteConfig::Validate() const {
  auto bad = [](const std::string& what) { throw InputError("excite configuration: " + what); };
  if (harmonics < 1) bad("excitation.harmonics = " + std::to_string(harmonics) + ", need >= 1");
  if (!(base_frequency > 0)) bad("excitation.base_frequency must be > 0 [Hz]");
  if (!(range_margin >= 0)) bad("excitation.range_margin must be >= 0 [rad]");
  if (!(speed_fraction > 0 && speed_fraction <= 1))
    bad("excitation.speed_fraction = " + FormatNumber(speed_fraction) + ", need (0, 1]");
  if (!(acceleration_limit > 0)) bad("excitation.acceleration_limit must be > 0 [rad/s^2]");
  if (samples < 2) bad("excitation.samples = " + std::to_string(samples) + ", need >= 2");
  if (evaluations < 1) bad("excitation.evaluations must be >= 1");
  if (!(ramp_time > 0)) bad("run.ramp_time must be > 0 [s]");
  if (!(duration > ramp_time))
    bad("run.duration = " + FormatNumber(duration) +
        " s, need > run.ramp_time = " + FormatNumber(ramp_time) + " s");
  if (!(rate > 0) || !std::isfinite(rate)) bad("run.rate must be > 0 [Hz]");
  if (duration * rate > 1e7) bad("run.duration * run.rate > 1e7 samples (the log limit)");
  if (!(payload >= 0)) bad("run.payload must be >= 0 [kg]");
  ParseArmLaw(controller);
  if (!(rtol > 0 && rtol < 1)) bad("run.rtol = " + FormatNumber(rtol) + ", need (0, 1)");
  if (!(encoder_counts == 0 || encoder_counts >= 1))
    bad("sensors.encoder_counts = " + FormatNumber(encoder_counts) + ", need 0 or >= 1");
  if (!(current_noise >= 0)) bad("sensors.current_noise must be >= 0 [A]");
}

static ExciteConfig LoadExciteConfigUnguarded(const std::string& path);

ExciteConfig LoadExciteConfig(const std::string& path) {
  return YamlConfig::Guarded("excite configuration '" + path + "'",
                             [&] { return LoadExciteConfigUnguarded(path); });
}

static ExciteConfig LoadExciteConfigUnguarded(const std::string& path) {
  const YamlConfig file("excite configuration", path);
  ExciteConfig c;
  SchemaReader(file, file.root(), "").run([&](SchemaReader& r) { VisitExciteConfig(r, c); });
  return c;
}

nlohmann::ordered_json ExciteConfigJson(const ExciteConfig& c) {
  SchemaJson j;
  VisitExciteConfig(j, c);
  return j.json();
}

namespace {

std::vector<double> Vec(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

// The Fourier trajectory faded in from rest at q0 by a minimum-jerk window
// w(t) over the ramp: q = q0 + w (q_F - q0), with its derivatives.
ArmReference::Trajectory FadedIn(const FourierTrajectory& f, double ramp) {
  return [f, ramp](double t, Eigen::VectorXd* q, Eigen::VectorXd* qd, Eigen::VectorXd* qdd) {
    Eigen::VectorXd qf, qdf, qddf;
    f.Evaluate(t, &qf, &qdf, &qddf);
    const double tau = std::clamp(t / ramp, 0.0, 1.0);
    const bool ramping = t > 0.0 && t < ramp;
    const double w = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
    const double dw = ramping ? 30 * tau * tau * (1 - tau) * (1 - tau) / ramp : 0.0;
    const double ddw = ramping ? 60 * tau * (1 - tau) * (1 - 2 * tau) / (ramp * ramp) : 0.0;
    const Eigen::VectorXd p = qf - f.q0;
    *q = f.q0 + w * p;
    *qd = w * qdf + dw * p;
    *qdd = w * qddf + 2 * dw * qdf + ddw * p;
  };
}

}  // namespace

ExciteConfig ResolveExciteConfig(const std::string& path, long seed, double duration) {
  ExciteConfig c = path.empty() ? ExciteConfig{} : LoadExciteConfig(path);
  if (seed >= 0) {
    c.seed = seed;
    c.sensor_seed = seed + 1;
  }
  if (duration != -1.0) c.duration = duration;  // -1: the file's; NaN is refused by Validate
  c.Validate();
  return c;
}

namespace {

// The excitation's design options: the joints' ranges inside their limits
// by range_margin, speed_fraction of their velocity limits.
ExcitationOptions DesignOptions(const ExciteConfig& c, const RobotDescription& robot,
                                const ArmStructure& arm) {
  const int n = arm.n();
  ExcitationOptions eo;
  eo.harmonics = c.harmonics;
  eo.base_frequency = c.base_frequency;
  eo.samples = c.samples;
  eo.evaluations = c.evaluations;
  eo.seed = static_cast<std::uint64_t>(c.seed);
  eo.lower.resize(n);
  eo.upper.resize(n);
  eo.speed_limit.resize(n);
  eo.acceleration_limit = Eigen::VectorXd::Constant(n, c.acceleration_limit);
  for (int i = 0; i < n; ++i) {
    const Joint& j = robot.joint(arm.joint_names[i]);
    eo.lower[i] = arm.q_lower[i] + c.range_margin;
    eo.upper[i] = arm.q_upper[i] - c.range_margin;
    if (!(eo.lower[i] < eo.upper[i])) {
      throw InputError("excite configuration: excitation.range_margin = " +
                       FormatNumber(c.range_margin) + " rad leaves no range for joint '" + j.name +
                       "' (limits " + FormatNumber(j.lower) + " .. " + FormatNumber(j.upper) + ")");
    }
    if (!(j.velocity_limit > 0)) {
      throw InputError("robot '" + robot.urdf_path + "': joint '" + j.name +
                       "' has no velocity limit; the excitation needs one");
    }
    eo.speed_limit[i] = c.speed_fraction * j.velocity_limit;
  }
  return eo;
}

// The sensors of the run: encoders on the motor shafts (resolution
// 2 pi / (counts N) at the joint), current sensors with Gaussian noise
// (seeded); and what the run used of the limits.
class ExcitationSensors {
 public:
  ExcitationSensors(const ExciteConfig& c, const RobotDescription& robot, const ArmStructure& arm,
                    const Eigen::VectorXd& speed_limit)
      : c_(c), robot_(robot), arm_(arm), speed_limit_(speed_limit), rng_(c.sensor_seed) {
    const int n = arm.n();
    resolution_.resize(n);
    k1_.resize(n);
    effort_limit_.resize(n);
    for (int i = 0; i < n; ++i) {
      const Motor& m = robot.motorFor(arm.joint_names[i]);
      resolution_[i] = c.encoder_counts > 0 ? 2 * M_PI / (c.encoder_counts * m.gear_ratio) : 0.0;
      k1_[i] = m.gear_ratio * m.torque_constant;
      // The URDF's effort limits (0: none given): the motor torque N K_T i.
      effort_limit_[i] = robot.joint(arm.joint_names[i]).effort_limit;
    }
    t_.reserve(static_cast<long>(std::floor(c.duration * c.rate)) + 1);
  }
  void Record(const ClosedLoopSample& smp);
  void Log(MotionLog* log) const;
  Eigen::VectorXd noiseFloor() const { return k1_ * c_.current_noise; }
  const Eigen::VectorXd& resolution() const { return resolution_; }
  double sum_e2 = 0.0, max_e = 0.0, saturated = 0.0, max_speed_use = 0.0, max_effort_use = 0.0;
  long count = 0;

 private:
  const ExciteConfig& c_;
  const RobotDescription& robot_;
  const ArmStructure& arm_;
  Eigen::VectorXd speed_limit_, resolution_, k1_, effort_limit_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_;
  std::vector<double> t_;
  std::vector<Eigen::VectorXd> q_, cur_, u_;
};

void ExcitationSensors::Record(const ClosedLoopSample& smp) {
  const int n = arm_.n();
  Eigen::VectorXd qm = smp.q.head(n), im = smp.currents.head(n);
  for (int i = 0; i < n; ++i) {
    if (resolution_[i] > 0) qm[i] = std::round(qm[i] / resolution_[i]) * resolution_[i];
    im[i] += c_.current_noise * normal_(rng_);
    const Motor& m = robot_.motorFor(arm_.joint_names[i]);
    if (std::abs(smp.voltages[i]) >= m.voltage_limit * (1 - 1e-9)) saturated += 1;
    max_speed_use = std::max(max_speed_use, std::abs(smp.nu[i]) / speed_limit_[i]);
    if (effort_limit_[i] > 0) {
      max_effort_use =
          std::max(max_effort_use, std::abs(k1_[i] * smp.currents[i]) / effort_limit_[i]);
    }
  }
  t_.push_back(smp.t);
  q_.push_back(qm);
  cur_.push_back(im);
  u_.push_back(smp.voltages.head(n));
  const double e = smp.arm.e.norm();
  sum_e2 += e * e;
  max_e = std::max(max_e, e);
  ++count;
}

void ExcitationSensors::Log(MotionLog* log) const {
  const int n = arm_.n();
  log->path = "excitation";
  log->joints = arm_.joint_names;
  log->effort = EffortKind::kCurrent;
  const int rows = static_cast<int>(t_.size());
  log->t = Eigen::Map<const Eigen::VectorXd>(t_.data(), rows);
  log->q.resize(rows, n);
  log->current.resize(rows, n);
  log->voltage.resize(rows, n);
  for (int k = 0; k < rows; ++k) {
    log->q.row(k) = q_[k].transpose();
    log->current.row(k) = cur_[k].transpose();
    log->voltage.row(k) = u_[k].transpose();
  }
}

nlohmann::ordered_json ExcitationSummary(const ExcitationRun& run, const ExcitationSensors& sn,
                                         const ClosedLoopSummary& summary, int n) {
  const long count = sn.count;
  return {{"condition_number", run.design.condition_number},
          {"condition_number_random_start", run.design.initial_condition_number},
          {"design_evaluations", run.design.evaluations},
          {"limit_use",
           {{"range", run.design.range_use},
            {"speed", run.design.speed_use},
            {"acceleration", run.design.acceleration_use},
            {"measured_speed", sn.max_speed_use},
            {"measured_effort", sn.max_effort_use}}},
          {"rows", run.log.rows()},
          {"tracking_error_rms", count ? std::sqrt(sn.sum_e2 / count) : 0.0},
          {"tracking_error_max", sn.max_e},
          {"voltage_saturated_fraction", count ? sn.saturated / (count * n) : 0.0},
          {"torque_noise_floor", Vec(run.noise_floor)},
          {"encoder_resolution", Vec(sn.resolution())},
          {"integrator",
           {{"ok", summary.ok},
            {"message", summary.message},
            {"t_end", summary.t_end},
            {"steps", summary.statistics.steps},
            {"rhs_evals", summary.statistics.rhs_evals_total()},
            {"newton_failures", summary.statistics.newton_failures},
            {"error_test_failures", summary.statistics.error_test_failures}}}};
}

}  // namespace

ExcitationRun RunExcitation(const ExciteConfig& c, const RobotDescription& robot) {
  c.Validate();
  ExcitationRun run;
  const ArmStructure arm = BuildArmStructure(robot);
  const ExcitationOptions eo = DesignOptions(c, robot, arm);
  const BaseParameters base = ComputeBaseParameters(arm, arm.q_lower, arm.q_upper);
  run.design = DesignExcitation(arm, base, eo);
  run.true_pi = StandardParameters(robot, arm, c.payload);
  PlantOptions po;
  po.fixed_base = true;
  po.payload_mass = c.payload;
  Plant plant(robot, po);
  ArmControllerOptions co;
  co.law = ParseArmLaw(c.controller);
  ArmReference ref;
  ref.trajectory = FadedIn(run.design.trajectory, c.ramp_time);
  const ArmController ctrl(MakeNominalArmModel(robot, 0.0), co, ref, false);
  ClosedLoopOptions lo;
  lo.integrator.rtol = c.rtol;
  lo.record_interval = 1.0 / c.rate;
  ClosedLoop loop(plant, &ctrl, nullptr, lo);
  SimTK::State s = plant.defaultState();
  plant.setConfiguration(s, run.design.trajectory.q0);
  plant.system().realize(s, SimTK::Stage::Velocity);
  // Start holding q0: currents at the controller's I_ad(0).
  const Eigen::VectorXd x0 = loop.restingStart(s, static_cast<std::uint64_t>(c.seed));
  ExcitationSensors sensors(c, robot, arm, eo.speed_limit);
  run.noise_floor = sensors.noiseFloor();
  const auto start = std::chrono::steady_clock::now();
  const ClosedLoopSummary summary = loop.Run(s, x0, c.duration, [&](const ClosedLoopSample& smp) {
    sensors.Record(smp);
    return true;
  });
  run.simulation_wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.ok = summary.ok;
  run.message = summary.message;
  sensors.Log(&run.log);
  run.summary = ExcitationSummary(run, sensors, summary, arm.n());
  return run;
}

CsvTable CurrentLogTable(const MotionLog& log) {
  CsvTable table;
  table.columns = {"t"};
  for (const char* p : {"q_", "i_", "u_"})
    for (const std::string& j : log.joints) table.columns.push_back(p + j);
  const int n = static_cast<int>(log.joints.size());
  std::vector<double> row(table.columns.size());
  for (int k = 0; k < log.rows(); ++k) {
    row[0] = log.t[k];
    for (int j = 0; j < n; ++j) {
      row[1 + j] = log.q(k, j);
      row[1 + n + j] = log.current(k, j);
      row[1 + 2 * n + j] = log.voltage(k, j);
    }
    table.row(row);
  }
  return table;
}

void WriteCurrentLog(const MotionLog& log, const std::string& path) {
  WriteCsv(path, CurrentLogTable(log));
}

std::string TruthModelText(const ExcitationRun& run, const RobotDescription& robot) {
  const ArmStructure arm = BuildArmStructure(robot);
  ArmModelFileWriter w("mobman: the true arm of an excitation run (docs/identification.md)");
  w.scalar("robot", robot.urdf_path);
  w.scalar("method", "truth");
  w.joints(arm.joint_names);
  w.list("parameter_names", arm.parameterNames());
  w.standardParameters(run.true_pi);
  w.list("torque_noise_floor", run.noise_floor);
  return w.text();
}

void WriteTruthModel(const ExcitationRun& run, const RobotDescription& robot,
                     const std::string& path) {
  AtomicFile file(path);
  file.stream() << TruthModelText(run, robot);
  file.commit();
}

namespace {

struct ExciteArgs {
  RobotFiles files;
  std::string config;
  std::string out = "runs/excite";
  bool out_given = false;
  bool force = false;
  long seed = -1;
  double duration = -1;
};

void RunExcite(const ExciteArgs& a) {
  const ResourceMeter meter;
  const ExciteConfig c = ResolveExciteConfig(a.config, a.seed, a.duration);
  const RobotDescription robot = LoadRobotDescription(a.files.urdfPath(), a.files.actuationPath());
  const std::string dir = PrepareRunDirectory(a.out, a.out_given, a.force);
  nlohmann::ordered_json config = {
      {"study", "excite"}, {"robot", robot.urdf_path}, {"actuation", a.files.actuationPath()}};
  config.update(ExciteConfigJson(c));
  WriteJson(dir + "/config.json", WithProvenance(config));
  const ExcitationRun run = RunExcitation(c, robot);
  WriteCurrentLog(run.log, dir + "/log.csv");
  WriteTruthModel(run, robot, dir + "/truth.yaml");
  const FourierTrajectory& f = run.design.trajectory;
  nlohmann::ordered_json traj = {{"base_frequency", f.base_frequency}, {"q0", Vec(f.q0)}};
  for (const char* which : {"a", "b"}) {
    const Eigen::MatrixXd& m = which[0] == 'a' ? f.a : f.b;
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    for (int i = 0; i < m.rows(); ++i) rows.push_back(Vec(m.row(i).transpose()));
    traj[which] = rows;
  }
  nlohmann::ordered_json summary = {
      {"status", run.ok ? "ok" : "failed"}, {"message", run.message}, {"trajectory", traj}};
  summary.update(run.summary);
  WriteJson(dir + "/summary.json", summary);
  WriteResources(dir, meter, {{"simulation_wall_s", run.simulation_wall_s}});
  std::cout << "mobman excite: condition number " << FormatNumber(run.design.condition_number)
            << " (best random start " << FormatNumber(run.design.initial_condition_number) << "), "
            << run.log.rows() << " samples at " << FormatNumber(c.rate) << " Hz, "
            << (run.ok ? "ok" : "failed: " + run.message) << ", peak memory "
            << FormatNumber(PeakRssMib(), 3) << " MiB\n"
            << dir << std::endl;
  if (!run.ok) throw InputError("the excitation run failed: " + run.message);
}

}  // namespace

void RegisterExcite(CLI::App& app) {
  auto a = std::make_shared<ExciteArgs>();
  CLI::App* cmd = app.add_subcommand(
      "excite",
      "Design an excitation trajectory (Fourier series, minimum condition number), run it on "
      "the plant with sensor effects and write a motion log whose truth is known.");
  a->files.add(*cmd);
  cmd->add_option("--config", a->config, "excite configuration (YAML; default: built in)");
  cmd->add_option("--out", a->out,
                  "run directory (default: runs/excite, or the next free "
                  "runs/excite-N)");
  cmd->add_option("--seed", a->seed, "excitation seed (the sensors use seed + 1)")->check(Seed());
  cmd->add_option("--duration", a->duration, "run duration [s]")->check(FinitePositive());
  cmd->add_flag("--force", a->force, "write into an existing non-empty --out directory");
  cmd->callback([a, cmd] {
    ExciteArgs args = *a;
    args.out_given = cmd->count("--out") > 0;
    RunExcite(args);
  });
}

}  // namespace mobman
