// `mobman accuracy`: how accurately, and at what cost, each integrator
// solves the stiff coupled mechanics + armature currents (eq. 4). The runs
// and their errors here; the files are accuracy_report.cc's, the command
// accuracy_command.cc's. docs/accuracy.md.
#include "accuracy.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <sstream>

#include "mobman/model/input_limits.h"
#include "mobman/model/plant.h"
#include "parallel.h"
#include "vectors.h"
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

RobotDescription WithInductance(RobotDescription r, double L) {
  if (L > 0)
    for (Motor& m : r.motors) m.inductance = L;
  return r;
}

// "" keeps the robot's own.
RobotDescription WithRotorModel(RobotDescription r, const std::string& m) {
  if (!m.empty() && !ParseRotorModel(m, &r.rotor_model)) {
    throw InputError("accuracy: unknown rotor model '" + m + "'");  // Validate() names it first
  }
  return r;
}

PlantOptions PayloadOptions(const AccuracyConfig& c) {
  PlantOptions o;
  o.payload_mass = c.payload;
  o.enable_friction = c.friction;
  o.enable_joint_stops = c.joint_stops;
  return o;
}

// The study's plant and its initial state (one per run: plants are not
// shared between threads).
struct AccuracyPlant {
  AccuracyPlant(const RobotDescription& robot, const AccuracyConfig& c, double inductance,
                const std::string& rotor_model = "")
      : description(WithRotorModel(WithInductance(robot, inductance), rotor_model)),
        plant(description, PayloadOptions(c)),
        law(c, plant.numArmJoints()) {
    plant.setVoltageLaw(&law);
    initial = plant.defaultState();
    plant.setConfiguration(initial, ToVector(c.q0));
  }
  RobotDescription description;
  Plant plant;
  PdVoltageLaw law;
  SimTK::State initial;
};

IntegratorOptions OptionsFor(const AccuracyRun& j, const AccuracyConfig& c) {
  IntegratorOptions o;
  o.method = j.method;
  o.max_steps = c.max_steps;
  o.newton_coefficient = c.cvode_newton_coefficient;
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

AccuracyRun Run(AccuracyRunKind kind, const std::string& method, double tolerance, double step,
                double inductance, double duration, const std::string& rotor_model = "") {
  AccuracyRun r;
  r.kind = kind;
  r.method = method;
  r.tolerance = tolerance;
  r.step = step;
  r.inductance = inductance;
  r.duration = duration;
  r.rotor_model = rotor_model;
  return r;
}

std::vector<AccuracyRun> MakeRuns(const AccuracyConfig& c) {
  using K = AccuracyRunKind;
  std::vector<AccuracyRun> runs;
  runs.push_back(Run(K::kReference, "cvode", c.reference_rtol, 0, 0, c.duration));
  runs.push_back(Run(K::kCheck, "cpodes", c.reference_rtol, 0, 0, c.duration));
  for (const std::string& m : c.adaptive)
    for (double tol : c.tolerances) runs.push_back(Run(K::kSweep, m, tol, 0, 0, c.duration));
  for (const std::string& m : c.fixed)
    for (double h : c.steps) runs.push_back(Run(K::kSweep, m, 0, h, 0, c.duration));
  for (double L : c.l_values) {
    runs.push_back(Run(K::kInductanceReference, "cvode", c.reference_rtol, 0, L, c.l_duration));
    for (const std::string& m : c.l_integrators) {
      const bool fixed = m == "euler" || m == "rk4";
      runs.push_back(
          Run(K::kInductanceSweep, m, c.l_rtol, fixed ? c.l_rk4_step : 0, L, c.l_duration));
    }
  }
  // The rotor models: each against the reference at the reference's
  // tolerance (the model's error), and at rotor_rtol with each integrator
  // (the cost), the robot's own model too unless the sweep has that run.
  for (const std::string& m : c.rotor_integrators) {
    const bool swept = std::count(c.adaptive.begin(), c.adaptive.end(), m) > 0 &&
                       std::count(c.tolerances.begin(), c.tolerances.end(), c.rotor_rtol) > 0;
    if (!swept) runs.push_back(Run(K::kRotorSweep, m, c.rotor_rtol, 0, 0, c.duration));
  }
  for (const std::string& r : c.rotor_models) {
    runs.push_back(Run(K::kRotorReference, "cvode", c.reference_rtol, 0, 0, c.duration, r));
    for (const std::string& m : c.rotor_integrators)
      runs.push_back(Run(K::kRotorSweep, m, c.rotor_rtol, 0, 0, c.duration, r));
  }
  return runs;
}

std::string ProgressLine(size_t i, size_t count, const AccuracyRun& j) {
  std::ostringstream line;
  line << "  [" << i + 1 << "/" << count << "] " << ToString(j.kind) << " " << j.method
       << (j.step > 0 ? " step " + FormatNumber(j.step) : " tol " + FormatNumber(j.tolerance))
       << (j.inductance > 0 ? " L " + FormatNumber(j.inductance) : "")
       << (j.rotor_model.empty() ? "" : " rotors " + j.rotor_model) << ": "
       << j.result.statistics.rhs_evals << " rhs, " << j.result.wall_s << " s"
       << (j.result.events_located ? ", " + std::to_string(j.result.events.size()) + " events" : "")
       << (j.result.complete ? "" : "  FAILED: " + j.result.failure);
  return line.str();
}

void RunAll(std::vector<AccuracyRun>* runs, const RobotDescription& robot, const AccuracyConfig& c,
            const AccuracyRunOptions& o) {
  std::mutex io;
  ParallelFor(runs->size(), o.jobs, [&](size_t i) {
    AccuracyRun& j = (*runs)[i];
    AccuracyPlant sc(robot, c, j.inductance, j.rotor_model);
    j.result = SampleTrajectory(sc.plant, sc.initial, OptionsFor(j, c), j.duration,
                                std::min(c.sample_interval, j.duration), c.locate_events);
    if (!o.progress) return;
    const std::string line = ProgressLine(i, runs->size(), j);
    std::lock_guard<std::mutex> lock(io);
    o.progress(line);
  });
}

// A run's events, and its kinks alone, against its reference's, when both
// located them (a rotor model's run against the robot's own reference: its
// functions are the same, its events the model's).
void AgreeOnEvents(AccuracyRun* j, const AccuracyRun& ref, double window) {
  if (!j->result.events_located || !ref.result.events_located) return;
  j->event_agreement = CompareEvents(j->result.events, ref.result.events, window);
  auto kinks = [](const std::vector<LocatedEvent>& all) {
    std::vector<LocatedEvent> out;
    for (const LocatedEvent& e : all)
      if (e.restarted) out.push_back(e);
    return out;
  };
  j->kink_agreement = CompareEvents(kinks(j->result.events), kinks(ref.result.events), window);
}

// Every run's global error against its reference; events matched within
// `window` [s].
void MeasureErrors(std::vector<AccuracyRun>* runs, double window) {
  const Trajectory& ref = runs->front().result;
  for (AccuracyRun& j : *runs) {
    switch (j.kind) {
      case AccuracyRunKind::kReference:
      case AccuracyRunKind::kInductanceReference:
        break;
      case AccuracyRunKind::kInductanceSweep: {
        const AccuracyRun* lref = nullptr;
        for (const AccuracyRun& r : *runs)
          if (r.kind == AccuracyRunKind::kInductanceReference && r.inductance == j.inductance)
            lref = &r;
        const bool ok = j.result.complete && lref && lref->result.complete;
        if (ok) j.error = CompareTrajectories(j.result, lref->result);
        if (ok) AgreeOnEvents(&j, *lref, window);
        if (!ok) j.error.relative = std::numeric_limits<double>::quiet_NaN();
        break;
      }
      default:
        j.error = CompareTrajectories(j.result, ref);
        AgreeOnEvents(&j, runs->front(), window);
        if (j.kind == AccuracyRunKind::kSweep) j.history = TrajectoryErrorHistory(j.result, ref);
    }
  }
}

// Each adaptive sweep run's reference-free error estimate (the difference to
// its integrator's run at a tenth of its tolerance) and, per integrator,
// whether it comes within 10x of the true error on every run.
void EstimateErrors(AccuracyResult* out) {
  for (const std::string& m : out->config.adaptive) {
    std::vector<double> truth, estimate;
    for (AccuracyRun& j : out->runs) {
      if (j.kind != AccuracyRunKind::kSweep || j.method != m || j.step > 0) continue;
      for (const AccuracyRun& k : out->runs) {
        if (k.kind != AccuracyRunKind::kSweep || k.method != m || k.step > 0) continue;
        if (std::abs(k.tolerance - 0.1 * j.tolerance) > 1e-6 * j.tolerance) continue;
        if (j.result.complete && k.result.complete)
          j.estimated_error = CompareTrajectories(j.result, k.result).relative;
      }
      truth.push_back(j.error.relative);
      estimate.push_back(j.estimated_error);
    }
    out->estimate_verdicts.emplace_back(m, JudgeErrorEstimates(truth, estimate, 10.0));
  }
}

// Each adaptive integrator's tolerance-proportionality verdict.
void JudgeProportionality(AccuracyResult* out) {
  for (const std::string& m : out->config.adaptive) {
    std::vector<WorkPrecisionPoint> sweep;
    std::vector<double> tolerances;
    for (const AccuracyRun& j : out->runs) {
      if (j.kind != AccuracyRunKind::kSweep || j.method != m || j.step > 0) continue;
      sweep.push_back({j.result.complete, j.error.relative, double(j.result.statistics.rhs_evals),
                       j.result.wall_s});
      tolerances.push_back(j.tolerance);
    }
    out->proportionality.emplace_back(
        m, EvaluateProportionality(sweep, tolerances, out->config.proportionality));
  }
}

// The stiffness of the linearised plant at the start and at the end, and
// the motors' electrical and mechanical time constants.
void MeasurePlant(const RobotDescription& robot, const AccuracyConfig& c, AccuracyResult* out) {
  AccuracyPlant sc(robot, c, 0.0);
  out->stiffness.push_back(Stiffness(sc.plant.system(), sc.initial));
  {
    IntegratorOptions io;
    io.rtol = 1e-8;
    io.atol_q = io.atol_u = io.atol_z = 1e-8;
    auto integ = MakeIntegrator(sc.plant.system(), io);
    integ->initialize(sc.initial);
    if (integ->stepTo(c.duration).ok)
      out->stiffness.push_back(Stiffness(sc.plant.system(), integ->state()));
  }
  sc.plant.system().realize(sc.initial, SimTK::Stage::Position);
  const Eigen::MatrixXd M = sc.plant.massMatrix(sc.initial);
  for (int k = 0; k < sc.plant.numMotors(); ++k) {
    const Motor& m = sc.plant.motors()[k];
    out->electrical_time_constants.push_back({m.joint, m.inductance / m.resistance});
    if (k < sc.plant.numArmJoints()) {
      // Back-EMF damping (N K)^2 / r against the joint's own inertia M_ii.
      const double NK2 = m.gear_ratio * m.gear_ratio * m.torque_constant * m.back_emf_constant;
      out->mechanical_time_constants.push_back({m.joint, M(2 + k, 2 + k) * m.resistance / NK2});
    }
  }
}

// The further scenarios' keys (scenarios.*): known names, each once, a
// positive duration, adaptive integrators.
void ValidateScenarios(const AccuracyConfig& c) {
  auto bad = [](const std::string& m) { throw InputError("Invalid option: accuracy." + m); };
  for (size_t i = 0; i < c.scenario_names.size(); ++i) {
    const std::string& n = c.scenario_names[i];
    const auto& known = AccuracyScenarioNames();
    if (std::none_of(known.begin(), known.end(), [&](const auto& k) { return k.first == n; })) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k.first;
      bad("scenarios.names: unknown scenario '" + n + "'; expected one of " + list);
    }
    if (std::find(c.scenario_names.begin(), c.scenario_names.begin() + i, n) !=
        c.scenario_names.begin() + i)
      bad("scenarios.names lists '" + n + "' twice");
  }
  if (!(c.scenario_duration > 0) || !std::isfinite(c.scenario_duration))
    bad("scenarios.duration = " + FormatNumber(c.scenario_duration) + ", must be > 0");
  const std::vector<std::string> names = IntegratorNames();
  for (const std::string& m : c.scenario_adaptive) {
    if (std::find(names.begin(), names.end(), m) == names.end() || m == "euler" || m == "rk4")
      bad("scenarios.adaptive: '" + m + "' is not an adaptive integrator");
  }
}

// The further scenarios, each a study of its own (AccuracyScenarioConfig),
// after the study's own.
void RunScenarios(const AccuracyConfig& c, const RobotDescription& robot,
                  const AccuracyRunOptions& o, AccuracyResult* out) {
  for (const std::string& name : c.scenario_names) {
    AccuracyScenarioOutcome s;
    s.name = name;
    for (const auto& [n, what] : AccuracyScenarioNames())
      if (n == name) s.description = what;
    s.config = AccuracyScenarioConfig(c, name, robot);
    AccuracyRunOptions so = o;
    if (o.progress) so.progress = [&](const std::string& line) { o.progress(name + line); };
    AccuracyResult r = RunAccuracy(s.config, robot, so);
    s.complete = r.complete;
    s.failure = r.failure;
    s.runs = std::move(r.runs);
    s.switching_functions = std::move(r.switching_functions);
    s.proportionality = std::move(r.proportionality);
    s.estimate_verdicts = std::move(r.estimate_verdicts);
    out->scenarios.push_back(std::move(s));
  }
}

}  // namespace

const char* ToString(AccuracyRunKind k) {
  switch (k) {
    case AccuracyRunKind::kReference:
      return "reference";
    case AccuracyRunKind::kCheck:
      return "check";
    case AccuracyRunKind::kSweep:
      return "sweep";
    case AccuracyRunKind::kInductanceReference:
      return "l-reference";
    case AccuracyRunKind::kInductanceSweep:
      return "l-sweep";
    case AccuracyRunKind::kRotorReference:
      return "rotor-reference";
    case AccuracyRunKind::kRotorSweep:
      return "rotor-sweep";
  }
  return "?";
}

size_t AccuracyRunCount(const AccuracyConfig& c) { return MakeRuns(c).size(); }

void CheckAccuracyConfig(const AccuracyConfig& c, const RobotDescription& robot) {
  c.Validate();
  {
    AccuracyPlant probe(robot, c, 0.0);  // sizes of the scenario against the robot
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
  out.config = c;
  out.robot_rotor_model = RotorModelName(robot.rotor_model);
  out.jobs = o.jobs;
  out.runs = MakeRuns(c);
  out.switching_functions = AccuracyPlant(robot, c, 0.0).plant.switchingFunctions();
  const auto t0 = std::chrono::steady_clock::now();
  RunAll(&out.runs, robot, c, o);
  out.runs_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const AccuracyRun& ref = out.reference();
  if (!ref.result.complete) {
    // A numerical outcome, not bad input: the summary says what happened.
    out.complete = false;
    out.failure = "the reference solution failed at t = " + FormatNumber(ref.result.end_time) +
                  ": " + ref.result.failure;
    return out;
  }
  MeasureErrors(&out.runs, c.sample_interval);
  JudgeProportionality(&out);
  EstimateErrors(&out);
  MeasurePlant(robot, c, &out);
  RunScenarios(c, robot, o, &out);
  return out;
}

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
  positive(proportionality, "sweep.proportionality");
  positive(cvode_newton_coefficient, "sweep.cvode_newton_coefficient");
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
  ValidateScenarios(*this);
}

AccuracyConfig LoadAccuracyConfig(const std::string& path) {
  return LoadAccuracyConfigFrom(YamlConfig("accuracy configuration", path));
}

AccuracyConfig LoadAccuracyConfigFrom(const YamlConfig& file) {
  return YamlConfig::Guarded(file.prefix(), [&] {
    AccuracyConfig c;
    SchemaReader(file, file.root(), "").run([&](SchemaReader& r) { VisitAccuracyConfig(r, c); });
    return c;
  });
}

nlohmann::ordered_json AccuracyConfigJson(const AccuracyConfig& c) {
  SchemaJson j;
  VisitAccuracyConfig(j, c);
  return j.json();
}

}  // namespace mobman
