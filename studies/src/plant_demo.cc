// `mobman plant-demo`: the plant on its own. (1) The arm falls under gravity
// from a raised pose with its motors short-circuited (zero volts): the
// back-EMF (eq. 4) brakes it. (2) A voltage step on each of the seven
// motors: the stiff current rise (L/r ~ 0.2 ms) and the mechanical response.
#include "plant_demo.h"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <utility>

#include "commands.h"
#include "output.h"

namespace mobman {
namespace {

struct DemoArgs {
  RobotFiles files;
  std::string out = "runs/plant-demo";
  bool out_given = false;
  bool force = false;
  bool no_plots = false;
  PlantDemoConfig config;
};

// The two runs' start configurations (x, y, theta, waist, shoulder, elbow,
// wrist pitch, wrist roll): the run and config.json's echo read these.
const std::vector<double> kFallStart = {0.0, 0.0, 0.0, 0.0, 0.3, 0.4, 0.6, 0.0};
const std::vector<double> kStepStart = {0.0, 0.0, 0.0, 0.0, 0.2, 1.4, 0.8, 0.0};

Eigen::VectorXd Start(const std::vector<double>& q) {
  return Eigen::Map<const Eigen::VectorXd>(q.data(), Eigen::Index(q.size()));
}

std::vector<std::string> Columns(const Plant& p) {
  std::vector<std::string> c = {"t", "x", "y", "theta", "v", "omega"};
  for (const auto& n : p.armJointNames()) c.push_back("q_" + n);
  for (const auto& n : p.armJointNames()) c.push_back("dq_" + n);
  for (const auto& n : p.motorNames()) c.push_back("i_" + n);
  for (const auto& n : p.motorNames()) c.push_back("u_" + n);
  for (const char* e : {"energy_total", "energy_magnetic", "zmp_x", "zmp_y", "stability_margin",
                        "constraint_error", "lateral_speed"})
    c.push_back(e);
  return c;
}

// Integrates with Simbody's CPodes (BDF), one table row per sample.
PlantDemoRun Run(const Plant& plant, SimTK::State s, double duration, double dt, double accuracy) {
  PlantDemoRun r;
  r.samples.columns = Columns(plant);
  SimTK::CPodesIntegrator integ(plant.system(), SimTK::CPodes::BDF);
  integ.setAccuracy(accuracy);
  integ.setInternalStepLimit(1000000);  // ENVIRONMENT pitfall 7
  const auto t0 = std::chrono::steady_clock::now();
  integ.initialize(s);
  const int n = static_cast<int>(std::lround(duration / dt));
  for (int k = 0; k <= n; ++k) {
    if (k > 0) {
      // Simbody's integrators may return before the report time (the first
      // call only starts the continuous interval): step until there.
      const double target = k * dt;
      bool ended = false;
      while (integ.getTime() < target && !ended) {
        ended = integ.stepTo(target) == SimTK::Integrator::EndOfSimulation;
      }
      if (ended) break;
    }
    const SimTK::State& x = integ.getState();
    const Eigen::VectorXd q = plant.configuration(x);
    const Eigen::VectorXd nu = plant.speeds(x);
    const Eigen::VectorXd I = plant.currents(x);
    const Eigen::VectorXd u = plant.appliedVoltages(x);
    const EnergyReport e = plant.energy(x);
    const ZmpReport z = plant.zmp(x);
    std::vector<double> row = {x.getTime()};
    const int off_q = plant.fixedBase() ? 0 : 3;
    const int off_v = plant.fixedBase() ? 0 : 2;
    for (int i = 0; i < 3; ++i) row.push_back(plant.fixedBase() ? 0.0 : q[i]);
    for (int i = 0; i < 2; ++i) row.push_back(plant.fixedBase() ? 0.0 : nu[i]);
    for (int i = 0; i < plant.numArmJoints(); ++i) row.push_back(q[off_q + i]);
    for (int i = 0; i < plant.numArmJoints(); ++i) row.push_back(nu[off_v + i]);
    for (int i = 0; i < I.size(); ++i) row.push_back(I[i]);
    for (int i = 0; i < u.size(); ++i) row.push_back(u[i]);
    const double cerr = plant.constraintError(x);
    row.insert(row.end(), {e.total(), e.magnetic, z.zmp.x(), z.zmp.y(), z.stability_margin, cerr,
                           plant.lateralAxleSpeed(x)});
    r.samples.row(row);
    if (k == 0) r.initial_energy = e.total();
    r.final_energy = e.total();
    r.min_margin = std::min(r.min_margin, z.stability_margin);
    r.max_constraint_error = std::max(r.max_constraint_error, cerr);
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.steps = integ.getNumStepsTaken();
  r.realizations = integ.getNumRealizations();
  return r;
}

nlohmann::ordered_json Timing(const PlantDemoRun& r, double duration) {
  return {{"wall_s", r.wall_s}, {"realtime_factor", duration / std::max(r.wall_s, 1e-12)}};
}

nlohmann::ordered_json Summary(const PlantDemoRun& r, double duration) {
  return {{"duration_s", duration},
          {"integrator", "Simbody CPodes (BDF)"},
          {"steps", r.steps},
          {"realizations", r.realizations},
          {"initial_energy_J", r.initial_energy},
          {"final_energy_J", r.final_energy},
          {"min_stability_margin_m", r.min_margin},
          {"max_constraint_error", r.max_constraint_error}};
}

void RunDemoCommand(const DemoArgs& a) {
  const PlantDemoConfig& c = a.config;
  c.Validate();
  const ResourceMeter meter;
  const RobotDescription robot = LoadRobotDescription(a.files.urdfPath(), a.files.actuationPath());
  const Plant plant(robot);
  const std::string dir = PrepareRunDirectory(a.out, a.out_given, a.force);
  std::cout << "mobman plant-demo: robot " << robot.name << " (" << robot.urdf_path << ", "
            << robot.actuation_path << ")\n";
  nlohmann::ordered_json config = {{"study", "plant-demo"},
                                   {"robot_urdf", robot.urdf_path},
                                   {"actuation", robot.actuation_path}};
  config.update(PlantDemoConfigJson(c));
  WriteJson(dir + "/config.json", WithProvenance(config));
  PlantDemoOptions o;
  o.progress = [](const std::string& line) { std::cout << "  " << line << " ...\n"; };
  const PlantDemoResult r = RunPlantDemo(c, plant, o);
  WritePlantDemo(r, dir);
  std::string plot_status = "skipped (--no-plots)";
  if (!a.no_plots) plot_status = RunPlotScript("plot_plant_demo.py", dir);
  nlohmann::ordered_json summary = r.summary;
  summary["plot"] = plot_status;
  WriteJson(dir + "/summary.json", summary);
  WriteResources(
      dir, meter,
      {{"fall", Timing(r.fall, c.fall_duration)}, {"step", Timing(r.step, c.step_duration)}});
  std::cout << "  fall: " << r.fall.steps << " steps, " << r.fall.wall_s
            << " s wall; step: " << r.step.steps << " steps, " << r.step.wall_s
            << " s wall; peak memory " << FormatNumber(PeakRssMib(), 3) << " MiB\n";
  std::cout << "results in " << std::filesystem::absolute(dir).string()
            << "/: fall.csv, step.csv, config.json, summary.json, resources.json"
            << (plot_status == "written" ? ", plant_demo.png" : "") << "\n";
}

}  // namespace

void PlantDemoConfig::Validate() const {
  if (!(accuracy > 0.0) || !(accuracy < 1.0)) {
    throw InputError("--accuracy = " + FormatNumber(accuracy) + ", expected 0 < accuracy < 1");
  }
  for (const auto& [name, v] : {std::pair<const char*, double>{"--fall-duration", fall_duration},
                                {"--step-duration", step_duration}}) {
    if (!(v > 0.0) || !(v <= kMaxDuration)) {
      throw InputError(std::string(name) + " = " + FormatNumber(v) +
                       ", expected > 0 and <= " + FormatNumber(kMaxDuration) + " s");
    }
  }
  for (const auto& [name, v] : {std::pair<const char*, double>{"--step-arm-volts", step_arm_volts},
                                {"--step-wheel-volts", step_wheel_volts}}) {
    if (!std::isfinite(v))
      throw InputError(std::string(name) + " = " + FormatNumber(v) +
                       ", expected a finite voltage [V]");
  }
}

nlohmann::ordered_json PlantDemoConfigJson(const PlantDemoConfig& c) {
  return {{"integrator", "Simbody CPodes (BDF)"},
          {"accuracy", c.accuracy},
          {"fall", {{"duration_s", c.fall_duration}, {"voltages_V", 0.0}, {"q0", kFallStart}}},
          {"step",
           {{"duration_s", c.step_duration},
            {"arm_volts", c.step_arm_volts},
            {"wheel_volts", c.step_wheel_volts},
            {"q0", kStepStart}}}};
}

PlantDemoResult RunPlantDemo(const PlantDemoConfig& c, const Plant& plant,
                             const PlantDemoOptions& o) {
  c.Validate();
  PlantDemoResult r;
  // (1) Fall: motors shorted (0 V); the back-EMF current opposes the motion.
  SimTK::State fall = plant.defaultState();
  plant.setConfiguration(fall, Start(kFallStart));
  if (o.progress) {
    o.progress("fall under gravity against back-EMF, " + FormatNumber(c.fall_duration) + " s");
  }
  r.fall = Run(plant, fall, c.fall_duration, 1e-3, c.accuracy);

  // (2) Voltage step on every motor at t = 0.
  SimTK::State step = plant.defaultState();
  plant.setConfiguration(step, Start(kStepStart));
  Eigen::VectorXd volts = Eigen::VectorXd::Constant(plant.numMotors(), c.step_arm_volts);
  volts.tail(2).setConstant(c.step_wheel_volts);
  plant.setHeldVoltages(step, volts);
  if (o.progress) {
    o.progress("voltage step (" + FormatNumber(c.step_arm_volts) + " V arm, " +
               FormatNumber(c.step_wheel_volts) + " V wheels), " + FormatNumber(c.step_duration) +
               " s");
  }
  r.step = Run(plant, step, c.step_duration, 1e-4, c.accuracy);
  r.summary = {{"study", "plant-demo"},
               {"complete", true},
               {"fall", Summary(r.fall, c.fall_duration)},
               {"step", Summary(r.step, c.step_duration)}};
  return r;
}

void WritePlantDemo(const PlantDemoResult& r, const std::string& dir) {
  WriteCsv(dir + "/fall.csv", r.fall.samples);
  WriteCsv(dir + "/step.csv", r.step.samples);
}

void RegisterPlantDemo(CLI::App& app) {
  auto a = std::make_shared<DemoArgs>();
  CLI::App* cmd = app.add_subcommand(
      "plant-demo",
      "Plant demonstration: the arm falling against its motors' back-EMF, and a voltage step on "
      "each motor. Writes CSVs and a plot.");
  a->files.add(*cmd);
  cmd->add_option("--out", a->out,
                  "run directory (default: runs/plant-demo, or the next free "
                  "runs/plant-demo-N)");
  cmd->add_flag("--force", a->force, "write into an existing non-empty --out directory");
  cmd->add_flag("--no-plots", a->no_plots, "skip the figure");
  cmd->add_option("--accuracy", a->config.accuracy, "integrator accuracy (relative), default 1e-6");
  cmd->add_option("--fall-duration", a->config.fall_duration, "seconds, default 2, at most 100");
  cmd->add_option("--step-duration", a->config.step_duration, "seconds, default 1, at most 100");
  cmd->add_option("--step-arm-volts", a->config.step_arm_volts, "V, default 3");
  cmd->add_option("--step-wheel-volts", a->config.step_wheel_volts, "V, default 6");
  cmd->callback([a, cmd] {
    DemoArgs args = *a;
    args.out_given = cmd->count("--out") > 0;
    RunDemoCommand(args);
  });
}

}  // namespace mobman
