// `mobman plant-demo`: the plant on its own. (1) The arm falls under gravity
// from a raised pose with its motors short-circuited (zero volts): the
// back-EMF (eq. 4) brakes it. (2) A voltage step on each of the seven
// motors: the stiff current rise (L/r ~ 0.2 ms) and the mechanical response.
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>

#include "commands.h"
#include "mobman/model/plant.h"
#include "output.h"

namespace mobman {
namespace {

struct DemoArgs {
  RobotFiles files;
  std::string out = "runs/plant-demo";
  bool out_given = false;
  bool force = false;
  bool no_plots = false;
  double accuracy = 1e-6;
  double fall_duration = 2.0;
  double step_duration = 1.0;
  double step_arm_volts = 3.0;
  double step_wheel_volts = 6.0;
};

struct ScenarioResult {
  int steps = 0;
  int realizations = 0;
  double wall_s = 0.0;
  double min_margin = 1e300;
  double max_constraint_error = 0.0;
  double final_energy = 0.0;
  double initial_energy = 0.0;
};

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

// Integrates with Simbody's CPodes (BDF) and writes one CSV row per sample.
ScenarioResult Run(const Plant& plant, SimTK::State s, double duration, double dt, double accuracy,
                   const std::string& csv_path) {
  CsvWriter csv(csv_path, Columns(plant));
  SimTK::CPodesIntegrator integ(plant.system(), SimTK::CPodes::BDF);
  integ.setAccuracy(accuracy);
  integ.setInternalStepLimit(1000000);  // ENVIRONMENT pitfall 7
  const auto t0 = std::chrono::steady_clock::now();
  integ.initialize(s);
  ScenarioResult r;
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
    csv.row(row);
    if (k == 0) r.initial_energy = e.total();
    r.final_energy = e.total();
    r.min_margin = std::min(r.min_margin, z.stability_margin);
    r.max_constraint_error = std::max(r.max_constraint_error, cerr);
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.steps = integ.getNumStepsTaken();
  r.realizations = integ.getNumRealizations();
  csv.commit();
  return r;
}

nlohmann::ordered_json Timing(const ScenarioResult& r, double duration) {
  return {{"wall_s", r.wall_s}, {"realtime_factor", duration / std::max(r.wall_s, 1e-12)}};
}

nlohmann::ordered_json Summary(const ScenarioResult& r, double duration) {
  return {{"duration_s", duration},
          {"integrator", "Simbody CPodes (BDF)"},
          {"steps", r.steps},
          {"realizations", r.realizations},
          {"initial_energy_J", r.initial_energy},
          {"final_energy_J", r.final_energy},
          {"min_stability_margin_m", r.min_margin},
          {"max_constraint_error", r.max_constraint_error}};
}

void RunDemo(const DemoArgs& a) {
  if (!(a.accuracy > 0.0) || !(a.accuracy < 1.0)) {
    throw InputError("--accuracy = " + std::to_string(a.accuracy) + ", expected 0 < accuracy < 1");
  }
  if (!(a.fall_duration > 0.0) || !(a.step_duration > 0.0)) {
    throw InputError("--fall-duration and --step-duration must be > 0 s");
  }
  const ResourceMeter meter;
  const RobotDescription robot = LoadRobotDescription(a.files.urdfPath(), a.files.actuationPath());
  const Plant plant(robot);
  const std::string dir = PrepareRunDirectory(a.out, a.out_given, a.force);
  std::cout << "mobman plant-demo: robot " << robot.name << " (" << robot.urdf_path << ", "
            << robot.actuation_path << ")\n";

  nlohmann::ordered_json config = {{"study", "plant-demo"},
                                   {"robot_urdf", robot.urdf_path},
                                   {"actuation", robot.actuation_path},
                                   {"integrator", "Simbody CPodes (BDF)"},
                                   {"accuracy", a.accuracy},
                                   {"fall",
                                    {{"duration_s", a.fall_duration},
                                     {"voltages_V", 0.0},
                                     {"q0", {0.0, 0.0, 0.0, 0.0, 0.3, 0.4, 0.6, 0.0}}}},
                                   {"step",
                                    {{"duration_s", a.step_duration},
                                     {"arm_volts", a.step_arm_volts},
                                     {"wheel_volts", a.step_wheel_volts},
                                     {"q0", {0.0, 0.0, 0.0, 0.0, 0.2, 1.4, 0.8, 0.0}}}}};
  WriteJson(dir + "/config.json", WithProvenance(config));

  // (1) Fall: motors shorted (0 V); the back-EMF current opposes the motion.
  SimTK::State fall = plant.defaultState();
  Eigen::VectorXd q0(8);
  q0 << 0.0, 0.0, 0.0, 0.0, 0.3, 0.4, 0.6, 0.0;
  plant.setConfiguration(fall, q0);
  std::cout << "  fall under gravity against back-EMF, " << a.fall_duration << " s ...\n";
  const ScenarioResult rf = Run(plant, fall, a.fall_duration, 1e-3, a.accuracy, dir + "/fall.csv");

  // (2) Voltage step on every motor at t = 0.
  SimTK::State step = plant.defaultState();
  Eigen::VectorXd q1(8);
  q1 << 0.0, 0.0, 0.0, 0.0, 0.2, 1.4, 0.8, 0.0;
  plant.setConfiguration(step, q1);
  Eigen::VectorXd volts = Eigen::VectorXd::Constant(plant.numMotors(), a.step_arm_volts);
  volts.tail(2).setConstant(a.step_wheel_volts);
  plant.setHeldVoltages(step, volts);
  std::cout << "  voltage step (" << a.step_arm_volts << " V arm, " << a.step_wheel_volts
            << " V wheels), " << a.step_duration << " s ...\n";
  const ScenarioResult rs = Run(plant, step, a.step_duration, 1e-4, a.accuracy, dir + "/step.csv");

  std::string plot_status = "skipped (--no-plots)";
  const std::string png = dir + "/plant_demo.png";
  if (!a.no_plots) {
    plot_status = RunPlotScript("plot_plant_demo.py", dir);
  }
  nlohmann::ordered_json summary = {{"study", "plant-demo"},
                                    {"complete", true},
                                    {"fall", Summary(rf, a.fall_duration)},
                                    {"step", Summary(rs, a.step_duration)},
                                    {"plot", plot_status}};
  WriteJson(dir + "/summary.json", summary);
  WriteResources(dir, meter,
                 {{"fall", Timing(rf, a.fall_duration)}, {"step", Timing(rs, a.step_duration)}});
  std::cout << "  fall: " << rf.steps << " steps, " << rf.wall_s << " s wall; step: " << rs.steps
            << " steps, " << rs.wall_s << " s wall; peak memory " << FormatNumber(PeakRssMib(), 3)
            << " MiB\n";
  std::cout << "results in " << std::filesystem::absolute(dir).string()
            << "/: fall.csv, step.csv, config.json, summary.json, resources.json"
            << (plot_status == "written" ? ", plant_demo.png" : "") << "\n";
}

}  // namespace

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
  cmd->add_option("--accuracy", a->accuracy, "integrator accuracy (relative), default 1e-6");
  cmd->add_option("--fall-duration", a->fall_duration, "seconds, default 2");
  cmd->add_option("--step-duration", a->step_duration, "seconds, default 1");
  cmd->add_option("--step-arm-volts", a->step_arm_volts, "V, default 3");
  cmd->add_option("--step-wheel-volts", a->step_wheel_volts, "V, default 6");
  cmd->callback([a, cmd] {
    DemoArgs args = *a;
    args.out_given = cmd->count("--out") > 0;
    RunDemo(args);
  });
}

}  // namespace mobman
