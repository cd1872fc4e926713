// `mobman accuracy`: how accurately, and at what cost, each integrator
// solves the stiff coupled mechanics + armature currents (eq. 4).
#include "accuracy.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "commands.h"
#include "mobman/integrators/trajectory.h"
#include "mobman/model/input_limits.h"
#include "mobman/model/plant.h"
#include "output.h"
#include "yaml_config.h"

namespace mobman {
namespace {

// The scenario's controller: voltage-level PD on the arm joints and held
// wheel voltages (the platform turns while the arm reaches).
class PdVoltageLaw : public VoltageLaw {
 public:
  PdVoltageLaw(const AccuracyConfig& c, int n_arm) : c_(c), goal_(n_arm) {
    for (int i = 0; i < n_arm; ++i) goal_[i] = c.arm_goal[i];
  }
  void Compute(const Plant& plant, const SimTK::State& s, Eigen::VectorXd* u) const override {
    const Eigen::VectorXd q = plant.configuration(s).tail(goal_.size());
    const Eigen::VectorXd qd = plant.speeds(s).tail(goal_.size());
    u->head(goal_.size()) = c_.kp * (goal_ - q) - c_.kd * qd;
    (*u)[goal_.size()] = c_.wheel_right_volts;
    (*u)[goal_.size() + 1] = c_.wheel_left_volts;
  }

 private:
  const AccuracyConfig& c_;
  Eigen::VectorXd goal_;
};

// One plant per run (plants are not shared between threads).
struct Scenario {
  Scenario(const RobotDescription& robot, const AccuracyConfig& c, double inductance,
           const std::string& rotor_model = "")
      : description(WithRotorModel(WithInductance(robot, inductance), rotor_model)),
        plant(description,
              [&] {
                PlantOptions o;
                o.payload_mass = c.payload;
                return o;
              }()),
        law(c, plant.numArmJoints()) {
    plant.setVoltageLaw(&law);
    initial = plant.defaultState();
    plant.setConfiguration(initial, Eigen::Map<const Eigen::VectorXd>(c.q0.data(), c.q0.size()));
  }
  static RobotDescription WithInductance(RobotDescription r, double L) {
    if (L > 0)
      for (Motor& m : r.motors) m.inductance = L;
    return r;
  }
  // "" keeps the robot's own.
  static RobotDescription WithRotorModel(RobotDescription r, const std::string& m) {
    if (!m.empty() && !ParseRotorModel(m, &r.rotor_model)) {
      throw InputError("accuracy: unknown rotor model '" + m + "'");  // Validate() names it first
    }
    return r;
  }
  RobotDescription description;
  Plant plant;
  PdVoltageLaw law;
  SimTK::State initial;
};

struct Job {
  // "reference", "check", "sweep", "l-reference", "l-sweep", "rotor-reference", "rotor-sweep"
  std::string kind;
  std::string method;
  double tolerance = 0.0;   // adaptive methods
  double step = 0.0;        // fixed-step methods
  double inductance = 0.0;  // 0: the robot's own
  double duration = 0.0;
  Trajectory result;
  std::string rotor_model;  // "": the robot's own
};

IntegratorOptions OptionsFor(const Job& j, long max_steps) {
  IntegratorOptions o;
  o.method = j.method;
  o.max_steps = max_steps;
  if (o.fixedStep()) {
    o.step = j.step;
  } else {
    o.rtol = j.tolerance;
    // Absolute tolerances at the scale of each group: positions ~1 rad,
    // speeds ~1 rad/s, currents ~1 A (CVODE only; Simbody's integrators
    // have a single accuracy).
    o.atol_q = o.atol_u = o.atol_z = j.tolerance;
  }
  return o;
}

void RunJobs(std::vector<Job>& jobs, const RobotDescription& robot, const AccuracyConfig& c,
             const AccuracyRunOptions& o) {
  std::atomic<size_t> next{0};
  std::mutex io;
  auto worker = [&] {
    for (size_t i; (i = next++) < jobs.size();) {
      Job& j = jobs[i];
      Scenario sc(robot, c, j.inductance, j.rotor_model);
      j.result = SampleTrajectory(sc.plant, sc.initial, OptionsFor(j, c.max_steps), j.duration,
                                  std::min(c.sample_interval, j.duration));
      if (o.progress) {
        std::ostringstream line;
        line << "  [" << i + 1 << "/" << jobs.size() << "] " << j.kind << " " << j.method
             << (j.step > 0 ? " step " + FormatNumber(j.step) : " tol " + FormatNumber(j.tolerance))
             << (j.inductance > 0 ? " L " + FormatNumber(j.inductance) : "")
             << (j.rotor_model.empty() ? "" : " rotors " + j.rotor_model) << ": "
             << j.result.statistics.rhs_evals << " rhs, " << j.result.wall_s << " s"
             << (j.result.complete ? "" : "  FAILED: " + j.result.failure);
        std::lock_guard<std::mutex> lock(io);
        o.progress(line.str());
      }
    }
  };
  std::vector<std::thread> threads;
  for (int k = 0; k < std::max(1, o.jobs); ++k) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
}

// Jacobian of the full right-hand side at a state (central differences) and
// its eigenvalues: the stiffness of the linearised system.
nlohmann::ordered_json Stiffness(const Plant& plant, SimTK::State s) {
  const SimTK::System& sys = plant.system();
  sys.realize(s, SimTK::Stage::Acceleration);
  const SimTK::Vector y0 = s.getY();
  const int n = y0.size();
  Eigen::MatrixXd J(n, n);
  for (int j = 0; j < n; ++j) {
    const double h =
        std::cbrt(std::numeric_limits<double>::epsilon()) * std::max(1.0, std::abs(y0[j]));
    SimTK::Vector yp = y0, ym = y0;
    yp[j] += h;
    ym[j] -= h;
    s.updY() = yp;
    sys.realize(s, SimTK::Stage::Acceleration);
    const SimTK::Vector fp = s.getYDot();
    s.updY() = ym;
    sys.realize(s, SimTK::Stage::Acceleration);
    const SimTK::Vector fm = s.getYDot();
    for (int i = 0; i < n; ++i) J(i, j) = (fp[i] - fm[i]) / (2 * h);
  }
  Eigen::EigenSolver<Eigen::MatrixXd> es(J, false);
  double fastest = 0.0, slowest = std::numeric_limits<double>::infinity();
  nlohmann::ordered_json eig = nlohmann::ordered_json::array();
  for (int i = 0; i < n; ++i) {
    const std::complex<double> l = es.eigenvalues()[i];
    eig.push_back({l.real(), l.imag()});
    // Decaying modes only; |Re| below 1e-3 1/s are the conserved directions
    // (positions along the constraint manifold, free rotor angles).
    if (l.real() < -1e-3) {
      fastest = std::max(fastest, -l.real());
      slowest = std::min(slowest, -l.real());
    }
  }
  return {{"time_s", s.getTime()},
          {"fastest_decay_rate_per_s", fastest},
          {"slowest_decay_rate_per_s", slowest},
          {"stiffness_ratio", fastest / slowest},
          {"eigenvalues_re_im", eig}};
}

// RHS evaluations and wall time at a given relative error, interpolated in
// log-log along an integrator's sweep (NaN if the sweep does not bracket it).
std::pair<double, double> CostAtError(const std::vector<const Job*>& runs,
                                      const std::vector<TrajectoryError>& errs, double target) {
  std::vector<std::tuple<double, double, double>> pts;  // error, rhs, wall
  for (size_t k = 0; k < runs.size(); ++k) {
    if (runs[k]->result.complete && std::isfinite(errs[k].relative) && errs[k].relative > 0) {
      pts.emplace_back(errs[k].relative, double(runs[k]->result.statistics.rhs_evals),
                       runs[k]->result.wall_s);
    }
  }
  std::sort(pts.begin(), pts.end());
  for (size_t k = 0; k + 1 < pts.size(); ++k) {
    const auto [e0, r0, w0] = pts[k];
    const auto [e1, r1, w1] = pts[k + 1];
    if (e0 <= target && target <= e1) {
      const double a = e1 > e0 ? std::log(target / e0) / std::log(e1 / e0) : 0.0;
      return {std::exp(std::log(r0) + a * (std::log(r1) - std::log(r0))),
              std::exp(std::log(w0) + a * (std::log(w1) - std::log(w0)))};
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  return {nan, nan};
}

double Json(double v) { return v; }

struct AccuracyArgs {
  RobotFiles files;
  std::string config;
  std::string out = "runs/accuracy";
  bool out_given = false;
  bool force = false;
  bool no_plots = false;
  bool quiet = false;
  int jobs = 1;
};

}  // namespace

namespace {

std::vector<Job> MakeJobs(const AccuracyConfig& c) {
  std::vector<Job> jobs;
  jobs.push_back({"reference", "cvode", c.reference_rtol, 0, 0, c.duration, {}, ""});
  jobs.push_back({"check", "cpodes", c.reference_rtol, 0, 0, c.duration, {}, ""});
  for (const std::string& m : c.adaptive)
    for (double tol : c.tolerances) jobs.push_back({"sweep", m, tol, 0, 0, c.duration, {}, ""});
  for (const std::string& m : c.fixed)
    for (double h : c.steps) jobs.push_back({"sweep", m, 0, h, 0, c.duration, {}, ""});
  for (double L : c.l_values) {
    jobs.push_back({"l-reference", "cvode", c.reference_rtol, 0, L, c.l_duration, {}, ""});
    for (const std::string& m : c.l_integrators) {
      Job j{"l-sweep", m, c.l_rtol, 0, L, c.l_duration, {}, ""};
      if (m == "euler" || m == "rk4") j.step = c.l_rk4_step;
      jobs.push_back(j);
    }
  }
  // The rotor models: each against the reference at the reference's
  // tolerance (the model's error), and at rotor_rtol with each integrator
  // (the cost), the robot's own model too unless the sweep has that run.
  for (const std::string& m : c.rotor_integrators) {
    const bool swept = std::count(c.adaptive.begin(), c.adaptive.end(), m) > 0 &&
                       std::count(c.tolerances.begin(), c.tolerances.end(), c.rotor_rtol) > 0;
    if (!swept) jobs.push_back({"rotor-sweep", m, c.rotor_rtol, 0, 0, c.duration, {}, ""});
  }
  for (const std::string& r : c.rotor_models) {
    jobs.push_back({"rotor-reference", "cvode", c.reference_rtol, 0, 0, c.duration, {}, r});
    for (const std::string& m : c.rotor_integrators)
      jobs.push_back({"rotor-sweep", m, c.rotor_rtol, 0, 0, c.duration, {}, r});
  }
  return jobs;
}

}  // namespace

size_t AccuracyRunCount(const AccuracyConfig& c) { return MakeJobs(c).size(); }

void CheckAccuracyConfig(const AccuracyConfig& c, const RobotDescription& robot) {
  c.Validate();
  {
    Scenario probe(robot, c, 0.0);  // sizes of the scenario against the robot
    if (static_cast<int>(c.q0.size()) != probe.plant.numCoordinates() ||
        static_cast<int>(c.arm_goal.size()) != probe.plant.numArmJoints()) {
      throw InputError(
          "accuracy configuration: scenario.q0 needs " +
          std::to_string(probe.plant.numCoordinates()) + " values and scenario.arm_goal " +
          std::to_string(probe.plant.numArmJoints()) + " for robot '" + robot.name + "'");
    }
  }
  for (double h : c.steps) {
    if (h > c.duration) {
      throw InputError("accuracy configuration: sweep.steps contains " + FormatNumber(h) +
                       " s, longer than the run (" + FormatNumber(c.duration) + " s)");
    }
  }
}

AccuracyResult RunAccuracy(const AccuracyConfig& c, const RobotDescription& robot,
                           const AccuracyRunOptions& o) {
  CheckAccuracyConfig(c, robot);
  if (o.jobs < 1)
    throw InputError("accuracy: jobs = " + std::to_string(o.jobs) + ", expected >= 1");
  AccuracyResult out;
  std::vector<Job> jobs = MakeJobs(c);
  const auto t0 = std::chrono::steady_clock::now();
  RunJobs(jobs, robot, c, o);
  const double total_wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Wall times are what the machine measured: timing.csv and resources.json,
  // never the result files (docs/reliability.md).
  {
    CsvTable& tm = out.timing_table;
    tm.columns = {"kind", "integrator", "tolerance", "step", "inductance", "rotor_model", "wall_s"};
    for (const Job& j : jobs) {
      tm.rowText({j.kind, j.method, j.step > 0 ? "" : FormatNumber(j.tolerance),
                  j.step > 0 ? FormatNumber(j.step) : "",
                  j.kind.rfind("l-", 0) == 0 ? FormatNumber(j.inductance) : "",
                  j.rotor_model.empty() ? RotorModelName(robot.rotor_model) : j.rotor_model},
                 {j.result.wall_s});
    }
  }
  // --jobs is how the study ran, not what it computed: here, not in config.json.
  nlohmann::ordered_json& timings = out.timing;
  timings = {
      {"jobs", o.jobs}, {"runs_wall_s", total_wall}, {"reference_wall_s", jobs[0].result.wall_s}};

  const Job& ref = jobs[0];
  const Job& check = jobs[1];
  if (!ref.result.complete) {
    // A numerical outcome, not bad input: the summary says what happened.
    out.complete = false;
    out.failure = "the reference solution failed at t = " + FormatNumber(ref.result.end_time) +
                  ": " + ref.result.failure;
    out.summary = {
        {"study", "accuracy"},
        {"complete", false},
        {"failure", "the reference solution (CVODE at rtol " + FormatNumber(c.reference_rtol) +
                        ") failed: " + ref.result.failure},
        {"reference_reached_s", ref.result.end_time}};
    return out;
  }
  const TrajectoryError agreement = CompareTrajectories(check.result, ref.result);

  // work_precision.csv
  CsvTable& wp = out.work_precision;
  wp.columns = {"integrator",    "tolerance",        "step",      "error", "error_q", "error_u",
                "error_current", "constraint_error", "rhs_evals", "steps"};
  nlohmann::ordered_json failures = nlohmann::ordered_json::array();
  std::map<std::string, std::vector<const Job*>> by_method;
  std::map<std::string, std::vector<TrajectoryError>> errs_by_method;
  for (const Job& j : jobs) {
    if (j.kind != "sweep") continue;
    const TrajectoryError e = CompareTrajectories(j.result, ref.result);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const bool ok = j.result.complete;
    wp.rowText({j.method, j.step > 0 ? "" : FormatNumber(j.tolerance),
                j.step > 0 ? FormatNumber(j.step) : ""},
               {ok ? e.relative : nan, ok ? e.q : nan, ok ? e.nu : nan, ok ? e.current : nan,
                ok ? e.constraint : nan, double(j.result.statistics.rhs_evals),
                double(j.result.statistics.steps)});
    if (!ok) {
      failures.push_back({{"integrator", j.method},
                          {"tolerance", j.tolerance},
                          {"step", j.step},
                          {"what", j.result.failure},
                          {"reached_s", j.result.end_time}});
    }
    by_method[j.method].push_back(&j);
    errs_by_method[j.method].push_back(e);
  }

  // Per integrator: observed vs requested accuracy, observed order.
  nlohmann::ordered_json per = nlohmann::ordered_json::object();
  for (const auto& [m, runs] : by_method) {
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    const auto& errs = errs_by_method[m];
    for (size_t k = 0; k < runs.size(); ++k) {
      nlohmann::ordered_json r = {
          {"requested", runs[k]->step > 0 ? runs[k]->step : runs[k]->tolerance},
          {"observed_error", runs[k]->result.complete ? Json(errs[k].relative) : Json(NAN)},
          {"complete", runs[k]->result.complete},
          {"rhs_evals", runs[k]->result.statistics.rhs_evals}};
      if (runs[k]->step > 0 && k > 0 && runs[k - 1]->result.complete && runs[k]->result.complete &&
          errs[k].relative > 0 && errs[k - 1].relative > 0) {
        r["observed_order"] = std::log(errs[k - 1].relative / errs[k].relative) /
                              std::log(runs[k - 1]->step / runs[k]->step);
      }
      rows.push_back(r);
    }
    per[m] = rows;
  }

  // The numbers to reach: CVODE vs RK-Merson at relative error 1e-6.
  nlohmann::ordered_json targets = nlohmann::ordered_json::object();
  if (by_method.count("cvode") && by_method.count("rk-merson")) {
    const auto cv = CostAtError(by_method["cvode"], errs_by_method["cvode"], 1e-6);
    const auto rk = CostAtError(by_method["rk-merson"], errs_by_method["rk-merson"], 1e-6);
    targets["at_error"] = 1e-6;
    targets["cvode_rhs_evals"] = cv.first;
    targets["rk_merson_rhs_evals"] = rk.first;
    targets["rhs_ratio_rk_merson_over_cvode"] = rk.first / cv.first;
    targets["goal_rhs_ratio_at_least"] = 20.0;
    timings["at_error"] = 1e-6;
    timings["wall_ratio_rk_merson_over_cvode"] = rk.second / cv.second;
    timings["goal_wall_ratio_at_least"] = 10.0;
    timings["note"] = o.jobs > 1 ? "wall times measured with runs sharing the cores (--jobs > 1)"
                                 : "wall times measured one run at a time";
  }
  for (const Job* j : by_method["cvode"]) {
    if (j->tolerance == 1e-6 && j->result.complete) {
      timings["cvode_rtol_1e-6_realtime_factor"] = c.duration / j->result.wall_s;
      timings["goal_realtime_factor_at_least"] = 50.0;
    }
  }

  // Inductance sweep.
  CsvTable& ls = out.inductance_sweep;
  ls.columns = {"inductance", "integrator", "tolerance", "step", "error", "rhs_evals", "steps"};
  nlohmann::ordered_json lsum = nlohmann::ordered_json::array();
  for (double L : c.l_values) {
    const Job* lref = nullptr;
    for (const Job& j : jobs)
      if (j.kind == "l-reference" && j.inductance == L) lref = &j;
    for (const Job& j : jobs) {
      if (j.kind != "l-sweep" || j.inductance != L) continue;
      const bool ok = j.result.complete && lref && lref->result.complete;
      const double err = ok ? CompareTrajectories(j.result, lref->result).relative
                            : std::numeric_limits<double>::quiet_NaN();
      ls.rowText({FormatNumber(L), j.method, j.step > 0 ? "" : FormatNumber(j.tolerance),
                  j.step > 0 ? FormatNumber(j.step) : ""},
                 {err, double(j.result.statistics.rhs_evals), double(j.result.statistics.steps)});
      lsum.push_back({{"inductance", L},
                      {"integrator", j.method},
                      {"error", ok ? Json(err) : Json(NAN)},
                      {"rhs_evals", j.result.statistics.rhs_evals},
                      {"complete", j.result.complete},
                      {"failure", j.result.failure}});
    }
  }

  // Rotor models: the error of each model's own accurate solution against
  // the reference (the model's error, the integration's being ~rtol 1e-10)
  // and the cost at rotor_rtol next to the robot's own model's.
  CsvTable& rm = out.rotor_models;
  rm.columns = {"rotor_model", "integrator",    "tolerance", "error", "error_q",
                "error_u",     "error_current", "rhs_evals", "steps"};
  nlohmann::ordered_json rsum = nlohmann::ordered_json::array();
  nlohmann::ordered_json rtiming = nlohmann::ordered_json::object();
  const std::string own = RotorModelName(robot.rotor_model);
  auto own_run = [&](const std::string& method) -> const Job* {
    for (const Job& j : jobs) {
      if ((j.kind == "sweep" || (j.kind == "rotor-sweep" && j.rotor_model.empty())) &&
          j.method == method && j.step == 0 && j.tolerance == c.rotor_rtol) {
        return &j;
      }
    }
    return nullptr;
  };
  auto row = [&](const std::string& model, const Job& j) {
    const TrajectoryError e = CompareTrajectories(j.result, ref.result);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const bool ok = j.result.complete;
    rm.rowText({model, j.method, FormatNumber(j.tolerance)},
               {ok ? e.relative : nan, ok ? e.q : nan, ok ? e.nu : nan, ok ? e.current : nan,
                double(j.result.statistics.rhs_evals), double(j.result.statistics.steps)});
    nlohmann::ordered_json r = {{"integrator", j.method},
                                {"rtol", j.tolerance},
                                {"complete", ok},
                                {"error_relative", ok ? Json(e.relative) : Json(NAN)},
                                {"error_q", ok ? Json(e.q) : Json(NAN)},
                                {"rhs_evals", j.result.statistics.rhs_evals},
                                {"steps", j.result.statistics.steps}};
    if (!ok) {
      r["failure"] = j.result.failure;
      failures.push_back({{"integrator", j.method},
                          {"tolerance", j.tolerance},
                          {"rotor_model", model},
                          {"what", j.result.failure},
                          {"reached_s", j.result.end_time}});
    }
    return r;
  };
  for (const std::string& m : c.rotor_integrators) {
    if (const Job* j = own_run(m)) row(own, *j);
  }
  for (const std::string& model : c.rotor_models) {
    // The robot's own model compared with itself: its "model error" is the
    // integration's, and the entry says so.
    nlohmann::ordered_json entry = {{"rotor_model", model}, {"same_as_robot", model == own}};
    nlohmann::ordered_json at = nlohmann::ordered_json::object();
    nlohmann::ordered_json wall = nlohmann::ordered_json::object();
    for (const Job& j : jobs) {
      if (j.rotor_model != model) continue;
      if (j.kind == "rotor-reference") {
        const TrajectoryError e = CompareTrajectories(j.result, ref.result);
        entry["model_error"] = {{"complete", j.result.complete},
                                {"relative", j.result.complete ? Json(e.relative) : Json(NAN)},
                                {"q", e.q},
                                {"u", e.nu},
                                {"current", e.current},
                                {"rhs_evals", j.result.statistics.rhs_evals}};
        if (!j.result.complete) entry["model_error"]["failure"] = j.result.failure;
        row(model, j);
      } else if (j.kind == "rotor-sweep") {
        nlohmann::ordered_json r = row(model, j);
        if (const Job* base = own_run(j.method)) {
          // The robot's own model at the same rtol (summary.json's
          // rotor_models.robot names it).
          r["robot_rhs_evals"] = base->result.statistics.rhs_evals;
          if (base->result.complete && j.result.complete && j.result.wall_s > 0) {
            wall[j.method] = base->result.wall_s / j.result.wall_s;
          }
        }
        at[j.method] = r;
      }
    }
    entry["at_rtol"] = at;
    rsum.push_back(entry);
    rtiming[model] = {{"wall_ratio_" + own + "_over_" + model, wall}};
  }
  timings["rotor_models"] = rtiming;

  // Stiffness of the linearised plant at the start and at the end.
  Scenario sc(robot, c, 0.0);
  nlohmann::ordered_json stiffness = nlohmann::ordered_json::array();
  stiffness.push_back(Stiffness(sc.plant, sc.initial));
  {
    IntegratorOptions io;
    io.rtol = 1e-8;
    io.atol_q = io.atol_u = io.atol_z = 1e-8;
    auto integ = MakeIntegrator(sc.plant.system(), io);
    integ->initialize(sc.initial);
    if (integ->stepTo(c.duration).ok) stiffness.push_back(Stiffness(sc.plant, integ->state()));
  }
  nlohmann::ordered_json electrical = nlohmann::ordered_json::object();
  nlohmann::ordered_json mechanical = nlohmann::ordered_json::object();
  sc.plant.system().realize(sc.initial, SimTK::Stage::Position);
  const Eigen::MatrixXd M = sc.plant.massMatrix(sc.initial);
  for (int k = 0; k < sc.plant.numMotors(); ++k) {
    const Motor& m = sc.plant.motors()[k];
    electrical[m.joint] = m.inductance / m.resistance;
    if (k < sc.plant.numArmJoints()) {
      // Back-EMF damping (N K)^2 / r against the joint's own inertia M_ii.
      const double NK2 = m.gear_ratio * m.gear_ratio * m.torque_constant * m.back_emf_constant;
      mechanical[m.joint] = M(2 + k, 2 + k) * m.resistance / NK2;
    }
  }

  out.summary = {
      {"study", "accuracy"},
      {"complete", true},
      {"runs", jobs.size()},
      {"failed_runs", failures.size()},
      {"reference",
       {{"integrator", "cvode"},
        {"rtol", c.reference_rtol},
        {"rhs_evals", ref.result.statistics.rhs_evals},
        {"check_integrator", "cpodes"},
        {"check_complete", check.result.complete},
        {"agreement_relative", check.result.complete ? Json(agreement.relative) : Json(NAN)},
        {"agreement_q", agreement.q},
        {"agreement_u", agreement.nu},
        {"agreement_current", agreement.current}}},
      {"integrators", per},
      {"targets", targets},
      {"stiffness",
       {{"linearised", stiffness},
        {"electrical_time_constants_s", electrical},
        {"mechanical_time_constants_s", mechanical}}},
      {"inductance_sweep", lsum},
      {"rotor_models", {{"robot", own}, {"rtol", c.rotor_rtol}, {"compared", rsum}}},
      {"failures", failures}};

  out.runs = int(jobs.size());
  out.failed_runs = int(failures.size());
  out.agreement_relative = agreement.relative;
  return out;
}

std::string WriteAccuracy(const AccuracyResult& r, const std::string& dir, bool plots) {
  WriteCsv(dir + "/timing.csv", r.timing_table);
  if (!r.complete) {
    WriteJson(dir + "/summary.json", r.summary);
    return "skipped (incomplete)";
  }
  WriteCsv(dir + "/work_precision.csv", r.work_precision);
  WriteCsv(dir + "/inductance_sweep.csv", r.inductance_sweep);
  WriteCsv(dir + "/rotor_models.csv", r.rotor_models);
  nlohmann::ordered_json summary = r.summary;
  const std::string status =
      plots ? RunPlotScript("plot_accuracy.py", dir) : "skipped (--no-plots)";
  summary["plots"] = status;
  WriteJson(dir + "/summary.json", summary);
  return status;
}

namespace {

// The command: the files in, RunAccuracy, the files out, the report.
void RunAccuracyCommand(const AccuracyArgs& a) {
  const AccuracyConfig c = a.config.empty() ? AccuracyConfig{} : LoadAccuracyConfig(a.config);
  c.Validate();
  if (a.jobs < 1) throw InputError("--jobs = " + std::to_string(a.jobs) + ", expected >= 1");
  const RobotDescription robot = LoadRobotDescription(a.files.urdfPath(), a.files.actuationPath());
  CheckAccuracyConfig(c, robot);
  const ResourceMeter meter;
  const std::string dir = PrepareRunDirectory(a.out, a.out_given, a.force);

  nlohmann::ordered_json config = {{"study", "accuracy"},
                                   {"robot_urdf", robot.urdf_path},
                                   {"actuation", robot.actuation_path},
                                   {"config_file", a.config.empty() ? "(defaults)" : a.config}};
  config.update(AccuracyConfigJson(c));
  WriteJson(dir + "/config.json", WithProvenance(config));
  std::cout << "mobman accuracy: " << AccuracyRunCount(c) << " runs on " << a.jobs << " thread(s), "
            << c.duration << " s scenario (robot " << robot.name << ")\n";
  AccuracyRunOptions options;
  options.jobs = a.jobs;
  if (!a.quiet) options.progress = [](const std::string& line) { std::cout << line << std::endl; };
  const AccuracyResult r = RunAccuracy(c, robot, options);
  const std::string plots = WriteAccuracy(r, dir, !a.no_plots);
  WriteResources(dir, meter, r.timing);
  if (!r.complete) {
    std::cerr << "mobman: " << r.failure << "\n";
    CommandStatus() = 1;
    return;
  }
  std::cout << "reference: CVODE rtol " << c.reference_rtol << ", agreement with CPodes "
            << r.agreement_relative << " (relative)\n";
  const nlohmann::ordered_json& targets = r.summary["targets"];
  if (targets.contains("rhs_ratio_rk_merson_over_cvode")) {
    std::cout << "at error 1e-6: RK-Merson / CVODE = " << targets["rhs_ratio_rk_merson_over_cvode"]
              << " in RHS evaluations, " << r.timing["wall_ratio_rk_merson_over_cvode"]
              << " in wall time\n";
  }
  if (r.failed_runs > 0) std::cout << r.failed_runs << " run(s) failed; see summary.json\n";
  std::cout
      << "results in " << std::filesystem::absolute(dir).string()
      << "/: work_precision.csv, inductance_sweep.csv, timing.csv, config.json, summary.json, "
         "rotor_models.csv, resources.json (peak memory "
      << FormatNumber(PeakRssMib(), 3) << " MiB)"
      << (plots == "written" ? ", work_precision.png, inductance_sweep.png" : "") << "\n";
}

}  // namespace

void AccuracyConfig::Validate() const {
  auto bad = [](const std::string& m) { throw InputError("Invalid option: accuracy." + m); };
  auto positive = [&](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v))
      bad(std::string(name) + " = " + FormatNumber(v) + ", must be > 0");
  };
  positive(duration, "duration");
  positive(sample_interval, "sample_interval");
  if (sample_interval > duration) {
    bad("sample_interval = " + FormatNumber(sample_interval) + ", must be <= duration (" +
        FormatNumber(duration) + ")");
  }
  if (!(kp >= 0) || !(kd >= 0)) bad("scenario.kp and scenario.kd must be >= 0");
  if (!(payload >= 0)) bad("scenario.payload = " + FormatNumber(payload) + ", must be >= 0 kg");
  for (double v : q0)
    if (!std::isfinite(v)) bad("scenario.q0 has a non-finite value");
  for (double v : arm_goal)
    if (!std::isfinite(v)) bad("scenario.arm_goal has a non-finite value");
  auto tol = [&](double v, const std::string& name) {
    if (!(v > 0) || !(v < 1)) bad(name + " = " + FormatNumber(v) + ", must be > 0 and < 1");
  };
  tol(reference_rtol, "reference.rtol");
  for (double v : tolerances) tol(v, "sweep.tolerances");
  for (double v : steps) positive(v, "sweep.steps");
  if (max_steps <= 0) bad("sweep.max_steps = " + std::to_string(max_steps) + ", must be > 0");
  auto known = [&](const std::string& m, const char* field) {
    for (const std::string& n : IntegratorNames())
      if (n == m) return;
    std::string list;
    for (const std::string& n : IntegratorNames()) list += (list.empty() ? "" : ", ") + n;
    bad(std::string(field) + ": unknown integrator '" + m + "'; expected one of " + list);
  };
  for (const auto& m : adaptive) {
    known(m, "sweep.adaptive");
    if (m == "euler" || m == "rk4")
      bad("sweep.adaptive: '" + m + "' is fixed-step; list it in sweep.fixed");
  }
  for (const auto& m : fixed) {
    known(m, "sweep.fixed");
    if (m != "euler" && m != "rk4")
      bad("sweep.fixed: '" + m + "' is adaptive; list it in sweep.adaptive");
  }
  for (const auto& m : l_integrators) known(m, "inductance_sweep.integrators");
  for (double v : l_values) positive(v, "inductance_sweep.values");
  positive(l_duration, "inductance_sweep.duration");
  tol(l_rtol, "inductance_sweep.rtol");
  positive(l_rk4_step, "inductance_sweep.rk4_step");
  if (l_rk4_step > l_duration)
    bad("inductance_sweep.rk4_step is longer than inductance_sweep.duration");
  for (size_t i = 0; i < rotor_models.size(); ++i) {
    const std::string& m = rotor_models[i];
    RotorModel parsed;
    if (!ParseRotorModel(m, &parsed))
      bad("rotor_models.compare: unknown rotor model '" + m +
          "'; expected bodies, armature or gyrostat");
    // Each model once: its runs are found by name.
    if (std::find(rotor_models.begin(), rotor_models.begin() + i, m) != rotor_models.begin() + i)
      bad("rotor_models.compare lists '" + m + "' twice");
  }
  for (const auto& m : rotor_integrators) {
    known(m, "rotor_models.integrators");
    if (m == "euler" || m == "rk4")
      bad("rotor_models.integrators: '" + m + "' is fixed-step; the comparison is at a tolerance");
  }
  tol(rotor_rtol, "rotor_models.rtol");
}

static AccuracyConfig LoadAccuracyConfigUnguarded(const std::string& path);

AccuracyConfig LoadAccuracyConfig(const std::string& path) {
  return YamlConfig::Guarded("accuracy configuration '" + path + "'",
                             [&] { return LoadAccuracyConfigUnguarded(path); });
}

static AccuracyConfig LoadAccuracyConfigUnguarded(const std::string& path) {
  const YamlConfig file("accuracy configuration", path);
  AccuracyConfig c;
  SchemaReader(file, file.root(), "").run([&](SchemaReader& r) { VisitAccuracyConfig(r, c); });
  return c;
}

nlohmann::ordered_json AccuracyConfigJson(const AccuracyConfig& c) {
  SchemaJson j;
  VisitAccuracyConfig(j, c);
  return j.json();
}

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
  cmd->callback([a, cmd] {
    AccuracyArgs args = *a;
    args.out_given = cmd->count("--out") > 0;
    RunAccuracyCommand(args);
  });
}

}  // namespace mobman
