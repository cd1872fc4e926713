// `mobman uub`: the study's phases and verdicts (uub.h, docs/uub.md). The
// runs are uub_run.cc's, the measures and procedures control/'s
// (uub_monitor.h, uub_verification.h), the files uub_report.cc's.
#include "uub.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "uub_internal.h"

namespace mobman {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::vector<UubRunMeasures> Measures(const std::vector<UubRun>& runs) {
  std::vector<UubRunMeasures> m;
  for (const UubRun& r : runs) m.push_back(r.measures);
  return m;
}

bool Wants(const UubConfig& c, const char* subsystem) {
  return std::count(c.subsystems.begin(), c.subsystems.end(), subsystem) > 0;
}

// Phase 1: the pilot trials, then the bounds' constants and the bounds.
void RunPilots(UubResult* out, const RobotDescription& robot, const NominalArmModel& nominal,
               const UubRunOptions& o) {
  const UubConfig& c = out->config;
  std::vector<UubRunSpec> pilots;
  for (int i = 0; i < c.pilot_trials; ++i) {
    UubRunSpec s;
    s.kind = UubRunKind::kPilot;
    s.index = i;
    s.kd = c.controller.kd;
    s.initial_error = c.pilot_initial_error;
    pilots.push_back(s);
  }
  const auto t0 = Clock::now();
  out->pilots = RunUubPhase(pilots, c, robot, nominal, out->envelope_source, o, "pilot");
  out->wall_s.pilots = SecondsSince(t0);
  UubEstimateOptions eo;
  // tau_d's bound: the drawn disturbance and the damping probe on every joint.
  eo.disturbance = c.disturbance + c.probe;
  eo.hidden = c.controller.menn.hidden;
  eo.lambda = c.controller.lambda;
  eo.current_kp = c.controller.current.kp;
  eo.current_eps2 = c.controller.current.eps2;
  eo.margin = c.margin;
  eo.reference_bound = ArmReferenceBound(UubArmReference(c), c.duration, eo.hidden);
  eo.epsilon_n = c.epsilon_n;
  eo.z_m = c.z_m;
  eo.r_x = c.r_x;
  std::vector<Eigen::MatrixXd> initial_v;
  for (const UubRun& p : out->pilots) initial_v.push_back(p.initial_v);
  out->estimate = EstimateUubConstants(Measures(out->pilots), initial_v, nominal, eo);
  const UubConstants& K = out->estimate.constants;
  const double k_emod = c.controller.menn.e_modification;
  out->bounds = ComputeUubBounds(K, c.controller.kd, c.controller.kz, k_emod);
  for (double kd : c.kd_sweep)
    out->kd_sweep_bounds.push_back(ComputeUubBounds(K, kd, c.controller.kz, k_emod));
  out->warnings = out->bounds.warnings;
  if (c.controller.z_max < K.z_m) {
    out->warnings.push_back("controller z_max = " + FormatNumber(c.controller.z_max) +
                            " is below the estimated Z_M = " + FormatNumber(K.z_m) +
                            ": the robust term of eq. (38) is sized for smaller ideal weights");
  }
  if (c.initial_error_scale > 1.0) {
    out->warnings.push_back("initial_error.scale = " + FormatNumber(c.initial_error_scale) +
                            " > 1: initial errors outside the admissible ball (eq. 36), where "
                            "the theorem does not apply");
  }
  out->admissible_ball = std::max(0.0, out->bounds.initial_ball);
  out->weight_bound = K.z_m + out->bounds.bound_z;  // ||Z_hat|| <= Z_M + ||Z_tilde||
}

// The trials of one plant: initial errors uniform in the admissible ball
// (times initial_error.scale), judged against the bound on ||a||.
std::vector<UubRunSpec> TrialSpecs(const UubResult& r, const RobotDescription& robot, int n,
                                   UubPlant plant) {
  const UubConfig& c = r.config;
  std::vector<UubRunSpec> trials;
  for (int i = 0; i < c.trials; ++i) {
    UubRunSpec s;
    s.plant = plant;
    s.index = i;
    s.kd = c.controller.kd;
    s.initial_error =
        c.initial_error_scale * r.admissible_ball * UubErrorRadiusFraction(c, robot, n, plant, i);
    s.bound = r.bounds.bound_a;
    trials.push_back(s);
  }
  return trials;
}

// Phase 2: the MENN trials on the fixed base, the baselines on the same
// draws, the K_D sweep on the first trials.
void RunFixedBase(UubResult* out, const std::vector<UubRunSpec>& trials,
                  const RobotDescription& robot, const NominalArmModel& nominal,
                  const UubRunOptions& o) {
  const UubConfig& c = out->config;
  std::vector<UubRunSpec> base_runs, sweep_runs;
  for (const UubRunSpec& s : trials) {
    for (ArmLaw law : out->baselines) {
      UubRunSpec b = s;
      b.law = law;
      b.bound = kInf;
      base_runs.push_back(b);
    }
  }
  for (size_t g = 0; g < c.kd_sweep.size(); ++g) {
    for (int i = 0; i < std::min(c.kd_sweep_trials, c.trials); ++i) {
      UubRunSpec s = trials[i];
      s.kind = UubRunKind::kSweep;
      s.kd = c.kd_sweep[g];
      s.bound = out->kd_sweep_bounds[g].bound_a;
      sweep_runs.push_back(s);
    }
  }
  auto t0 = Clock::now();
  out->trials = RunUubPhase(trials, c, robot, nominal, out->envelope_source, o, "trials");
  out->wall_s.trials = SecondsSince(t0);
  t0 = Clock::now();
  out->baseline_runs =
      RunUubPhase(base_runs, c, robot, nominal, out->envelope_source, o, "baselines");
  out->wall_s.baselines = SecondsSince(t0);
  t0 = Clock::now();
  out->kd_sweep_runs =
      RunUubPhase(sweep_runs, c, robot, nominal, out->envelope_source, o, "kd_sweep");
  out->wall_s.kd_sweep = SecondsSince(t0);
}

// Phase 3: the whole robot (pilots, then trials): the arm on the moving
// platform and the platform controller, each against its tight bound.
void RunWholeRobot(UubResult* out, const std::vector<UubRunSpec>& mobile_trials,
                   const RobotDescription& robot, const NominalArmModel& nominal,
                   const UubRunOptions& o) {
  std::vector<UubRunSpec> mobile_pilots;
  for (const UubRun& p : out->pilots) {
    UubRunSpec m = p.spec;
    m.plant = UubPlant::kMobile;
    mobile_pilots.push_back(m);
  }
  const auto t0 = Clock::now();
  out->mobile_pilots = RunUubPhase(mobile_pilots, out->config, robot, nominal, out->envelope_source,
                                   o, "whole-robot pilots");
  out->mobile_trials = RunUubPhase(mobile_trials, out->config, robot, nominal, out->envelope_source,
                                   o, "whole-robot trials");
  for (const UubRun& r : out->mobile_trials) out->envelope_covered.Merge(r.envelope);
  out->wall_s.whole_robot = SecondsSince(t0);
}

// Breaks the run as the negative control `name` says.
void ApplyNegativeControl(const std::string& name, const UubConfig& c, UubRunSpec* s) {
  if (name == "adaptation_off") {
    s->adaptation = false;
    s->payload = c.payload_max;
  } else if (name == "robust_sign_as_printed") {
    s->robust_sign_as_printed = true;
  } else if (name == "kd_hundredth") {
    s->kd = c.controller.kd / 100.0;
  } else if (name == "disturbance_beyond_bound") {
    s->disturbance_scale = 20.0;
  } else if (name == "platform_gains_hundredth") {
    s->platform_gain_scale = 0.01;
  } else {
    throw InputError("uub: unknown negative control '" + name + "'");
  }
}

// The damping verdict's power: the design with its arm damping K_D + K_z
// z_max lowered by each damping.losses entry (through K_D), on the negative
// controls' plants, judged against the design's.
void RunDampingPower(UubResult* out, const std::vector<UubRunSpec>& trials,
                     const RobotDescription& robot, const NominalArmModel& nominal,
                     const UubRunOptions& o) {
  const UubConfig& c = out->config;
  if (!(c.probe > 0)) return;
  std::vector<UubRunSpec> runs;
  const double damping = c.controller.kd + c.controller.kz * c.controller.z_max;
  for (double loss : c.damping_losses) {
    for (int i = 0; i < out->negativeControlTrials(); ++i) {
      UubRunSpec s = trials[i];
      s.kind = UubRunKind::kPower;
      s.bound = kInf;
      s.design_kd = c.controller.kd;
      s.kd = c.controller.kd - loss * damping;
      runs.push_back(s);
    }
  }
  const auto t0 = Clock::now();
  out->power_runs = RunUubPhase(runs, c, robot, nominal, out->envelope_source, o, "damping power");
  out->wall_s.negative_controls += SecondsSince(t0);
}

// Phase 4: the negative controls, on the first trials' plants.
void RunNegatives(UubResult* out, const std::vector<UubRunSpec>& trials,
                  const std::vector<UubRunSpec>& mobile_trials, const RobotDescription& robot,
                  const NominalArmModel& nominal, const UubRunOptions& o) {
  const UubConfig& c = out->config;
  std::vector<UubRunSpec> runs;
  for (const std::string& name : c.negative_controls) {
    for (int i = 0; i < out->negativeControlTrials(); ++i) {
      UubRunSpec s = IsPlatformNegativeControl(name) ? mobile_trials[i] : trials[i];
      s.kind = UubRunKind::kNegative;
      s.negative_control = name;
      s.bound = kInf;
      s.design_kd = c.controller.kd;
      ApplyNegativeControl(name, c, &s);
      runs.push_back(s);
    }
  }
  const auto t0 = Clock::now();
  out->negative_runs =
      RunUubPhase(runs, c, robot, nominal, out->envelope_source, o, "negative controls");
  out->wall_s.negative_controls = SecondsSince(t0);
}

// The tight bound of every subsystem and negative control (docs/control.md,
// Section 4b); a negative control is judged against the design's bound: the
// disturbance bound of the design's pilots and the design's damping.
void EvaluateTightBounds(UubResult* out) {
  const UubConfig& c = out->config;
  const double arm_damping = c.controller.kd + c.controller.kz * c.controller.z_max;
  const std::vector<UubRunMeasures> pilots = Measures(out->pilots);
  const std::vector<UubRunMeasures> mobile_pilots = Measures(out->mobile_pilots);
  out->subsystems.push_back(EvaluateTightBound("arm_fixed_base", pilots, Measures(out->trials),
                                               c.margin, c.transient, arm_damping, false));
  const std::vector<UubRunMeasures> mobile = Measures(out->mobile_trials);
  for (const char* name : {"arm_on_platform", "platform"}) {
    if (!Wants(c, name)) continue;
    const bool platform = std::string(name) == "platform";
    out->subsystems.push_back(EvaluateTightBound(name, mobile_pilots, mobile, c.margin, c.transient,
                                                 arm_damping, platform));
  }
  const int per = out->negativeControlTrials();
  for (size_t k = 0; k < c.negative_controls.size(); ++k) {
    const std::vector<UubRun> rs(out->negative_runs.begin() + k * per,
                                 out->negative_runs.begin() + (k + 1) * per);
    const bool platform = IsPlatformNegativeControl(c.negative_controls[k]);
    out->negative_controls.push_back(
        EvaluateTightBound(c.negative_controls[k], platform ? mobile_pilots : pilots, Measures(rs),
                           c.margin, c.transient, arm_damping, platform));
  }
}

// The damping verdict (docs/uub.md, "The damping verdict") of every subsystem, of
// every negative control (paired with the design's trials on its plants) and
// of the power runs.
void EvaluateDampingVerdicts(UubResult* out) {
  const UubConfig& c = out->config;
  const double tol = c.damping_tolerance;
  // The premise: the window from t_w on holds two periods of the probe's
  // frequency spacing (0.1 f), so that the instruments of the joints are
  // apart and the disturbance's band leaks into them by a few per cent.
  const double window = c.duration - 0.5 * c.transient, needed = 20.0 / c.probe_frequency;
  const std::string premise = window >= needed
                                  ? ""
                                  : "the window from transient / 2 on is " + FormatNumber(window) +
                                        " s, shorter than the " + FormatNumber(needed) +
                                        " s (20 / probe_frequency) the probe needs";
  const auto judge = [&](DampingEvaluation d) {
    if (!premise.empty() && d.verdict != UubVerdict::kNotApplicable) {
      d.verdict = UubVerdict::kNotApplicable;
      d.reason = premise;
    }
    return d;
  };
  const std::vector<UubRunMeasures> fixed = Measures(out->trials);
  const std::vector<UubRunMeasures> mobile = Measures(out->mobile_trials);
  for (const TightBoundEvaluation& t : out->subsystems) {
    const bool platform = t.name == "platform";
    out->subsystem_damping.push_back(
        judge(EvaluateDamping(t.name, t.name == "arm_fixed_base" ? fixed : mobile, platform, tol)));
  }
  const size_t per = out->negativeControlTrials();
  const auto paired = [&](const std::string& name, const std::vector<UubRun>& runs, size_t k,
                          bool platform) {
    const std::vector<UubRun> rs(runs.begin() + k * per, runs.begin() + (k + 1) * per);
    const std::vector<UubRunMeasures>& design = platform ? mobile : fixed;
    const std::vector<UubRunMeasures> pairs(design.begin(), design.begin() + per);
    return judge(EvaluateDamping(name, Measures(rs), platform, tol, &pairs));
  };
  for (size_t k = 0; k < c.negative_controls.size(); ++k) {
    const std::string& name = c.negative_controls[k];
    out->negative_damping.push_back(
        paired(name, out->negative_runs, k, IsPlatformNegativeControl(name)));
  }
  for (size_t k = 0; k < out->power_runs.size() / per; ++k) {
    out->damping_power.push_back(
        paired("loss " + FormatNumber(c.damping_losses[k]), out->power_runs, k, false));
  }
}

// The theorem's verdict from its premises, measured on the trials: rho_2 >=
// ||f2_tilde|| (eq. 41), ||x_1|| <= r_x (the approximation ball), ||a(0)|| in
// the ball (eq. 36).
void EvaluateTheorem(UubResult* out) {
  const UubConfig& c = out->config;
  const UubConstants& K = out->estimate.constants;
  UubAssumptionChecks& a = out->assumptions;
  double initial_max = 0.0;
  std::vector<UubTrialOutcome> outcomes;
  for (const UubRun& run : out->trials) {
    const UubRunMeasures& r = run.measures;
    outcomes.push_back({r.ok, r.ultimate_error, r.weight_norm_ultimate});
    initial_max = std::max(initial_max, r.initial_error);
    if (!r.ok) continue;
    a.rho2_max = std::max(a.rho2_max, r.rho2_measured);
    a.x1_max = std::max(a.x1_max, r.x1_norm_max);
    a.rho2_exceeded += r.rho2_measured > c.controller.current.rho2;
    a.x1_outside += r.x1_norm_max > K.r_x;
  }
  const UubBounds& b = out->bounds;
  out->theorem = EvaluateUubTheorem(
      {{"kd", "K_D >= K_D,min (eq. 37)", b.kd_min, c.controller.kd, true},
       {"kz", "K_z >= C_2 (eq. 38)", b.c2, c.controller.kz, true},
       {"z_max", "z_max >= Z_M, the ideal weights' bound (eq. 38)", K.z_m, c.controller.z_max,
        true},
       {"rho2", "rho_2 >= the measured ||f2 - f2_hat|| (eq. 41)", a.rho2_max,
        c.controller.current.rho2, true},
       {"x1_ball", "||x_1|| <= r_x, where the MENN approximates (measured maximum)", K.r_x,
        a.x1_max, false},
       {"initial_ball", "||a(0)|| inside the admissible ball (eq. 36, largest trial)",
        out->admissible_ball, initial_max, false}},
      outcomes, b.bound_a, out->weight_bound);
  for (size_t i = 0; i < out->trials.size(); ++i) {
    const UubRunMeasures& r = out->trials[i].measures;
    if (r.ok && !(r.initial_error < out->admissible_ball)) {
      out->trial_warnings.push_back(
          "trial " + std::to_string(i) + ": initial error " + FormatNumber(r.initial_error) +
          " outside the admissible ball " + FormatNumber(out->admissible_ball) +
          " (eq. 36): the theorem does not apply");
    }
  }
}

// The warnings of the verdicts: undetected negative controls, premises the
// trials broke, tight bounds that do not apply or whose disturbance bound
// the trials exceeded.
void AddVerdictWarnings(UubResult* out) {
  const UubConfig& c = out->config;
  for (size_t k = 0; k < out->negative_controls.size(); ++k) {
    if (out->negativeControlDetected(k)) continue;
    const TightBoundEvaluation& t = out->negative_controls[k];
    const DampingEvaluation& d = out->negative_damping[k];
    out->warnings.push_back(
        "negative control '" + t.name + "' (" + UubNegativeControlDescription(t.name) +
        ") was not found violated (tight bound " + ToString(t.result.verdict) +
        ", largest error / bound " + FormatNumber(t.tightness_max, 3) + "; damping " +
        ToString(d.verdict) + ", delivered " + FormatNumber(d.delivered, 3) +
        " of the design's): the verification cannot tell this broken loop from the design");
  }
  for (const DampingEvaluation& d : out->subsystem_damping) {
    if (d.verdict == UubVerdict::kNotApplicable)
      out->warnings.push_back(d.name + ": the damping verdict does not apply (" + d.reason + ")");
    if (d.verdict == UubVerdict::kInconclusive)
      out->warnings.push_back(d.name + ": the damping verdict is inconclusive (" + d.reason + ")");
  }
  const UubAssumptionChecks& a = out->assumptions;
  if (a.rho2_exceeded > 0) {
    out->warnings.push_back("measured ||f2 - f2_hat|| reaches " + FormatNumber(a.rho2_max) +
                            " V > rho_2 = " + FormatNumber(c.controller.current.rho2) +
                            " V (eq. 41) in " + std::to_string(a.rho2_exceeded) + " trial(s)");
  }
  if (a.x1_outside > 0) {
    out->warnings.push_back("||x_1|| reaches " + FormatNumber(a.x1_max) +
                            " > r_x = " + FormatNumber(out->estimate.constants.r_x) + " in " +
                            std::to_string(a.x1_outside) +
                            " trial(s): outside the approximation ball");
  }
  for (const TightBoundEvaluation& t : out->subsystems) {
    if (t.result.verdict == UubVerdict::kNotApplicable) {
      std::string why;
      for (const std::string& f : t.result.failed_premises) why += (why.empty() ? "" : "; ") + f;
      out->warnings.push_back(t.name + ": the tight bound does not apply (" + why + ")");
    }
    if (t.beyond_disturbance_bound == 0) continue;
    // The estimate W_bar is what these trials test.
    out->warnings.push_back(
        t.name + ": the lumped disturbance ||w||_{M^-1} exceeded its bound W_bar = " +
        FormatNumber(t.disturbance_bound, 4) + " (estimated on the pilots) in " +
        std::to_string(t.beyond_disturbance_bound) + " of " + std::to_string(t.result.trials) +
        " trials");
  }
}

}  // namespace

int UubResult::negativeControlTrials() const {
  return std::min(config.negative_control_trials, config.trials);
}

bool UubResult::negativeControlDetected(size_t k) const {
  return negative_controls[k].result.verdict == UubVerdict::kViolated ||
         (k < negative_damping.size() && negative_damping[k].verdict == UubVerdict::kViolated);
}

int UubResult::negativeControlsDetected() const {
  int detected = 0;
  for (size_t k = 0; k < negative_controls.size(); ++k) detected += negativeControlDetected(k);
  return detected;
}

bool UubResult::dampingViolated() const {
  for (const DampingEvaluation& d : subsystem_damping)
    if (d.verdict == UubVerdict::kViolated) return true;
  return false;
}

double UubResult::dampingPowerDetected() const {
  // The smallest loss from which on every larger one is detected.
  std::vector<size_t> order(damping_power.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return config.damping_losses[a] > config.damping_losses[b];
  });
  double smallest = std::numeric_limits<double>::quiet_NaN();
  for (size_t k : order) {
    if (damping_power[k].verdict != UubVerdict::kViolated) break;
    smallest = config.damping_losses[k];
  }
  return smallest;
}

bool UubResult::tightViolated() const {
  for (const TightBoundEvaluation& t : subsystems) {
    if (t.result.verdict == UubVerdict::kViolated || t.result.verdict == UubVerdict::kInconclusive)
      return true;
  }
  return false;
}

bool UubResult::failed() const {
  return theorem.verdict == UubVerdict::kViolated || theorem.verdict == UubVerdict::kInconclusive ||
         tightViolated() || dampingViolated();
}

UubResult RunUub(const UubConfig& c, const RobotDescription& robot, const NominalArmModel& nominal,
                 const UubRunOptions& o) {
  CheckUubConfig(c, robot, nominal);
  if (o.jobs < 1) throw InputError("uub: jobs = " + std::to_string(o.jobs) + ", expected >= 1");
  const auto start = Clock::now();
  UubResult out;
  out.config = c;
  out.robot = robot.name;
  if (Wants(c, "arm_on_platform") || Wants(c, "platform"))
    out.envelope_source = UubEnvelopeFrom(c, robot, nominal);
  for (const std::string& b : c.baselines) out.baselines.push_back(ParseArmLaw(b));
  RunPilots(&out, robot, nominal, o);
  const std::vector<UubRunSpec> trials = TrialSpecs(out, robot, nominal.n(), UubPlant::kFixedBase);
  RunFixedBase(&out, trials, robot, nominal, o);
  std::vector<UubRunSpec> mobile_trials;
  if (Wants(c, "arm_on_platform") || Wants(c, "platform")) {
    mobile_trials = TrialSpecs(out, robot, nominal.n(), UubPlant::kMobile);
    RunWholeRobot(&out, mobile_trials, robot, nominal, o);
  }
  RunNegatives(&out, trials, mobile_trials, robot, nominal, o);
  RunDampingPower(&out, trials, robot, nominal, o);
  EvaluateTightBounds(&out);
  EvaluateDampingVerdicts(&out);
  EvaluateTheorem(&out);
  AddVerdictWarnings(&out);
  out.wall_s.total = SecondsSince(start);
  return out;
}

}  // namespace mobman
