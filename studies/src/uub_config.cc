// `mobman uub`'s configuration: defaults, validation, the file reader and
// its echo, the nominal model it names (uub.h, docs/uub.md).
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "commands.h"
#include "mobman/model/data_directory.h"
#include "mobman/model/input_limits.h"
#include "mobman/planning/arm_planner.h"
#include "navigation.h"
#include "scenario.h"
#include "uub.h"
#include "vectors.h"
#include "yaml_config.h"

namespace mobman {

namespace {

// The list as a message gives it: "a, b, c".
std::string Joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

[[noreturn]] void Bad(const std::string& m) { throw InputError("Invalid option: uub." + m); }

void Positive(double v, const std::string& name) {
  if (!(v > 0) || !std::isfinite(v)) Bad(name + " = " + FormatNumber(v) + ", must be > 0");
}

void CountIn(long v, long lo, long hi, const std::string& name) {
  if (v < lo || v > hi)
    Bad(name + " = " + std::to_string(v) + ", must be >= " + std::to_string(lo) +
        " and <= " + std::to_string(hi));
}

}  // namespace

const std::vector<std::string>& UubNegativeControlNames() {
  static const std::vector<std::string> names = {"adaptation_off", "robust_sign_as_printed",
                                                 "kd_hundredth", "disturbance_beyond_bound",
                                                 "platform_gains_hundredth"};
  return names;
}

bool IsPlatformNegativeControl(const std::string& name) {
  return name == "platform_gains_hundredth";
}

std::string UubNegativeControlDescription(const std::string& name) {
  if (name == "adaptation_off")
    return "the tuning laws (39)-(40) off (weights stay at W = 0) with the largest payload";
  if (name == "robust_sign_as_printed")
    return "the robust term with the sign printed in eq. (15) (+gamma_1: anti-damping)";
  if (name == "kd_hundredth") return "K_D a hundred times smaller than designed";
  if (name == "disturbance_beyond_bound")
    return "joint disturbances 20 times the assumed amplitude (plant.disturbance), beyond the "
           "disturbance bound W_bar";
  if (name == "platform_gains_hundredth")
    return "the platform controller's K (k_v, k_omega of eq. 49) a hundred times smaller than "
           "designed, judged against the platform's bound";
  return "?";
}

UubConfig::UubConfig() : negative_controls(UubNegativeControlNames()) {}

namespace {

// The run's length, sampling, trial counts and the plant's draws.
void ValidateTrials(const UubConfig& c) {
  CountIn(c.trials, 1, limits::kMaxTrials, "trials");
  Positive(c.duration, "duration");
  if (!(c.duration <= limits::kMaxSimulatedSeconds))
    Bad("duration = " + FormatNumber(c.duration) +
        ", must be <= " + FormatNumber(limits::kMaxSimulatedSeconds) + " [s]");
  if (!(c.transient >= 0) || !(c.transient < c.duration))
    Bad("transient = " + FormatNumber(c.transient) + ", must be >= 0 and < duration (" +
        FormatNumber(c.duration) + ")");
  Positive(c.record_interval, "record_interval");
  if (!(c.duration / c.record_interval <= double(limits::kMaxRecordedSamples)))
    Bad("duration / record_interval = " + FormatNumber(c.duration / c.record_interval) +
        " recorded instants per trial, more than the limit of " +
        std::to_string(limits::kMaxRecordedSamples) + " (docs/reliability.md#input-limits)");
  CountIn(c.series_trials, 0, limits::kMaxTrials, "series_trials");
  if (c.pilot_trials > limits::kMaxTrials)
    Bad("bounds.pilot_trials must be <= " + std::to_string(limits::kMaxTrials));
  if (!(c.payload_min >= 0) || !(c.payload_max >= c.payload_min))
    Bad("plant.payload_min/payload_max = " + FormatNumber(c.payload_min) + "/" +
        FormatNumber(c.payload_max) + ", need 0 <= min <= max");
  if (!(c.mismatch >= 0) || !(c.mismatch < 1))
    Bad("plant.mismatch = " + FormatNumber(c.mismatch) + ", must be in [0, 1)");
  if (!(c.disturbance >= 0))
    Bad("plant.disturbance = " + FormatNumber(c.disturbance) + ", must be >= 0");
  if (!(c.disturbance_frequency_min > 0) ||
      !(c.disturbance_frequency_max >= c.disturbance_frequency_min))
    Bad("plant.disturbance_frequency must be [min, max] with 0 < min <= max");
  if (!(c.probe >= 0) || !std::isfinite(c.probe))
    Bad("plant.probe = " + FormatNumber(c.probe) + ", must be >= 0 [N m]");
  Positive(c.probe_frequency, "plant.probe_frequency");
  // The probe's highest frequency (motor 6 of the whole robot) sampled at
  // least four times a period by the records.
  if (!(c.probe_frequency * 1.6 * c.record_interval <= 0.25))
    Bad("plant.probe_frequency = " + FormatNumber(c.probe_frequency) +
        " Hz: its highest motor frequency (1.6 times it) needs >= 4 records a period, at most " +
        FormatNumber(0.25 / (1.6 * c.record_interval)) + " Hz at record_interval " +
        FormatNumber(c.record_interval) + " s");
  if (!(c.damping_tolerance > 0) || !(c.damping_tolerance < 1))
    Bad("damping.tolerance = " + FormatNumber(c.damping_tolerance) + ", must be in (0, 1)");
  if (!(c.initial_error_scale >= 0)) Bad("initial_error.scale must be >= 0");
  Positive(c.pilot_initial_error, "initial_error.pilot");
  Positive(c.move_time, "reference.move_time");
  for (const auto* v : {&c.reference_start, &c.reference_goal, &c.sine_amplitude})
    for (double x : *v)
      if (!std::isfinite(x)) Bad("reference: a start, goal or sine_amplitude value is not finite");
  if (!(c.sine_frequency >= 0)) Bad("reference.sine_frequency must be >= 0");
}

// The arm controller, the integrator and the bounds' constants.
void ValidateControllerAndIntegrator(const UubConfig& c) {
  c.controller.Validate();
  MennOptions sized = c.controller.menn;  // sizes are the controller's
  sized.inputs = sized.outputs = 1;
  sized.Validate("controller.menn");
  if (!(c.controller.lambda > 0))
    Bad("controller.lambda = " + FormatNumber(c.controller.lambda) +
        ", must be > 0 for the bounds (c_x = 1 / lambda + 2)");
  if (!(c.sample_rate >= 0) || !(c.sample_rate <= limits::kMaxSampleRate))
    Bad("controller.sample_rate = " + FormatNumber(c.sample_rate) +
        ", must be >= 0 and <= " + FormatNumber(limits::kMaxSampleRate) + " [Hz]");
  for (double v : {c.rtol, c.atol_q, c.atol_u, c.atol_z, c.atol_controller})
    Positive(v, "integrator tolerances");
  if (c.whole_robot_max_order < 1 || c.whole_robot_max_order > 5)
    Bad("integrator.whole_robot_max_order = " + std::to_string(c.whole_robot_max_order) +
        ", must be 1..5");
  if (c.max_jacobian_age < 1)
    Bad("integrator.max_jacobian_age = " + std::to_string(c.max_jacobian_age) + ", must be >= 1");
  if (c.max_newton_iterations < 1 || c.max_newton_iterations > 100)
    Bad("integrator.max_newton_iterations = " + std::to_string(c.max_newton_iterations) +
        ", must be 1..100");
  if (c.pilot_trials < 1) Bad("bounds.pilot_trials must be >= 1");
  if (!(c.margin >= 1)) Bad("bounds.margin = " + FormatNumber(c.margin) + ", must be >= 1");
  if (c.epsilon_n && !(*c.epsilon_n >= 0)) Bad("bounds.epsilon_n must be >= 0");
  if (c.z_m && !(*c.z_m > 0)) Bad("bounds.z_m must be > 0");
  if (c.r_x && !(*c.r_x > 0)) Bad("bounds.r_x must be > 0");
  for (double kd : c.kd_sweep) Positive(kd, "kd_sweep.values");
  if (c.kd_sweep_trials < 0 || c.kd_sweep_trials > limits::kMaxTrials)
    Bad("kd_sweep.trials must be >= 0 and <= " + std::to_string(limits::kMaxTrials));
  if (long(c.kd_sweep.size()) > 1000) Bad("kd_sweep.values: more than 1000 values");
  for (const std::string& b : c.baselines) {
    if (ParseArmLaw(b) == ArmLaw::kMenn) Bad("baselines: 'menn' is the method under test");
  }
  if (c.nominal_model.empty()) Bad("nominal_model is empty; expected robot, identified or a file");
}

// The names of lists: each known and listed once.
void ValidateNames(const std::vector<std::string>& names, const std::vector<std::string>& known,
                   const std::string& key) {
  for (const std::string& name : names) {
    if (std::find(known.begin(), known.end(), name) == known.end())
      Bad(key + ": '" + name + "' is not one of " + Joined(known));
    if (std::count(names.begin(), names.end(), name) > 1)
      Bad(key + ": '" + name + "' is listed twice");
  }
}

// The subsystems, the platform's reference and controller, the negative controls.
void ValidateSubsystems(const UubConfig& c) {
  ValidateNames(c.subsystems, {"arm_fixed_base", "arm_on_platform", "platform"}, "subsystems");
  if (std::find(c.subsystems.begin(), c.subsystems.end(), "arm_fixed_base") == c.subsystems.end())
    Bad("subsystems must include arm_fixed_base: the theorem's verdict, the baselines and the "
        "negative controls are evaluated on it");
  if (c.platform_times.empty() || c.platform_times.size() != c.platform_v.size() ||
      c.platform_times.size() != c.platform_omega.size())
    Bad("platform.reference: times, v and omega must be non-empty lists of equal length");
  UubPlatformReference(c).Validate("Invalid option: uub.platform.reference.");
  Positive(c.acceleration_filter_time_constant, "platform.acceleration_filter_time_constant");
  if (!(c.wheel_disturbance >= 0) || !std::isfinite(c.wheel_disturbance))
    Bad("platform.disturbance = " + FormatNumber(c.wheel_disturbance) + ", must be >= 0");
  c.platform_controller.Validate();
  ValidateNames(c.negative_controls, UubNegativeControlNames(), "negative_controls.names");
  for (const std::string& name : c.negative_controls) {
    if (IsPlatformNegativeControl(name) &&
        std::find(c.subsystems.begin(), c.subsystems.end(), "platform") == c.subsystems.end())
      Bad("negative_controls.names: '" + name +
          "' breaks the platform controller, which needs 'platform' in subsystems");
  }
  CountIn(c.negative_control_trials, 1, limits::kMaxTrials, "negative_controls.trials");
  if (c.envelope_scenario.empty())
    Bad("envelope.scenario is empty; expected section5, none or a scenario file");
  if (!(c.envelope_limit_margin >= 0) || !(c.envelope_limit_margin <= 10))
    Bad("envelope.limit_margin = " + FormatNumber(c.envelope_limit_margin) +
        ", must be in [0, 10]");
  if (!(c.envelope_arm_margin >= 0) || !(c.envelope_arm_margin <= 2 * M_PI))
    Bad("envelope.arm_margin = " + FormatNumber(c.envelope_arm_margin) +
        ", must be in [0, 2 pi] [rad]");
}

}  // namespace

void UubConfig::Validate() const {
  ValidateTrials(*this);
  ValidateControllerAndIntegrator(*this);
  ValidateSubsystems(*this);
  // A loss is taken from K_D (validated > 0 above), which must stay >= 0.
  const double k = controller.kd, largest = k / (k + controller.kz * controller.z_max);
  for (double loss : damping_losses)
    if (!(loss > 0) || !(loss <= largest))
      Bad("damping.losses: " + FormatNumber(loss) + ", each must be in (0, " +
          FormatNumber(largest) + "]: the loss is taken from controller.kd, which must stay >= 0");
}

static UubConfig LoadUubConfigUnguarded(const YamlConfig& file);

UubConfig LoadUubConfig(const std::string& path) {
  return LoadUubConfigFrom(YamlConfig("uub configuration", path));
}

UubConfig LoadUubConfigFrom(const YamlConfig& file) {
  return YamlConfig::Guarded(file.prefix(), [&] { return LoadUubConfigUnguarded(file); });
}

static UubConfig LoadUubConfigUnguarded(const YamlConfig& file) {
  const std::string& path = file.path();
  UubConfig c;
  SchemaReader(file, file.root(), "").run([&](SchemaReader& r) { VisitUubConfig(r, c); });
  // A nominal model file is relative to the configuration's directory.
  if (c.nominal_model != "robot" && c.nominal_model != "identified" && !c.nominal_model.empty() &&
      c.nominal_model[0] != '/') {
    const std::string base = std::filesystem::path(path).parent_path().string();
    c.nominal_model = (base.empty() ? std::string(".") : base) + "/" + c.nominal_model;
  }
  // So are a scenario file of the envelope and a directory of runs.
  if (!c.envelope_from_runs.empty() && c.envelope_from_runs[0] != '/') {
    const std::string base = std::filesystem::path(path).parent_path().string();
    c.envelope_from_runs = (base.empty() ? std::string(".") : base) + "/" + c.envelope_from_runs;
  }
  if (c.envelope_scenario != "section5" && c.envelope_scenario != "none" &&
      !c.envelope_scenario.empty() && c.envelope_scenario[0] != '/') {
    const std::string base = std::filesystem::path(path).parent_path().string();
    c.envelope_scenario = (base.empty() ? std::string(".") : base) + "/" + c.envelope_scenario;
  }
  return c;
}

nlohmann::ordered_json UubConfigJson(const UubConfig& c) {
  SchemaJson j;
  VisitUubConfig(j, c);
  return j.json();
}

ArmReference UubArmReference(const UubConfig& c) {
  ArmReference r;
  r.start = ToVector(c.reference_start);
  r.goal = ToVector(c.reference_goal);
  r.move_time = c.move_time;
  r.sine_amplitude = ToVector(c.sine_amplitude);
  r.sine_frequency = c.sine_frequency;
  return r;
}

VelocityReference UubPlatformReference(const UubConfig& c) {
  VelocityReference r;
  r.times = c.platform_times;
  for (size_t i = 0; i < c.platform_v.size(); ++i)
    r.values.emplace_back(c.platform_v[i], c.platform_omega[i]);
  r.ramp_time = c.platform_ramp_time;
  return r;
}

std::string UubNominalSource(const UubConfig& c) {
  if (c.nominal_model == "robot") return "robot";
  return c.nominal_model == "identified" ? DataDirectory() + "/models/rv-m1-identified.yaml"
                                         : c.nominal_model;
}

UubEnvelopeSource UubEnvelopeFrom(const UubConfig& c, const RobotDescription& robot,
                                  const NominalArmModel& nominal) {
  UubEnvelopeSource e;
  if (!c.envelope_from_runs.empty())
    e.runs = LoadRecordedRuns(c.envelope_from_runs, nominal.arm.joint_names);
  if (c.envelope_scenario == "none") return e;
  e.enabled = true;
  e.scenario = c.envelope_scenario == "section5" ? DataDirectory() + "/scenarios/section5.yaml"
                                                 : c.envelope_scenario;
  const Scenario sc = LoadScenario(e.scenario);
  const int n = nominal.n();
  const auto refuse = [&](const std::string& what) {
    throw InputError("uub configuration: envelope.scenario '" + e.scenario + "': " + what);
  };
  EnvelopeLimits& L = e.limits;
  const double m = 1.0 + c.envelope_limit_margin;
  L.max_speed = m * sc.platform.max_speed;
  L.max_reverse_speed = m * sc.platform.max_reverse_speed;
  L.max_yaw_rate = m * sc.platform.max_yaw_rate;
  L.max_accel = m * sc.platform.max_accel;
  L.max_yaw_accel = m * sc.platform.max_yaw_accel;
  L.velocity_ramp = sc.closed_loop.velocity_ramp / m;
  L.planner_dt = sc.run.dt;
  L.arm_max_speed = m * sc.closed_loop.arm_max_speed;
  L.arm_min_move_time = sc.closed_loop.arm_min_move_time / m;
  // The arm's poses in navigation: travel, narrow (Fig. 7) and the task's.
  sc.cooperative.validate(n);
  const CooperativeOptions co = sc.cooperative.withBuiltInPoses(n);
  if (!sc.closed_loop.task_pose.empty() && int(sc.closed_loop.task_pose.size()) != n)
    refuse("closed_loop.task_pose has " + std::to_string(sc.closed_loop.task_pose.size()) +
           " angles, the arm has " + std::to_string(n));
  L.arm_low = co.travel_pose.cwiseMin(co.narrow_pose);
  L.arm_high = co.travel_pose.cwiseMax(co.narrow_pose);
  if (!sc.closed_loop.task_pose.empty()) {
    const Eigen::VectorXd task = ToVector(sc.closed_loop.task_pose);
    L.arm_low = L.arm_low.cwiseMin(task);
    L.arm_high = L.arm_high.cwiseMax(task);
  }
  L.arm_low = (L.arm_low.array() - c.envelope_arm_margin).matrix().cwiseMax(nominal.arm.q_lower);
  L.arm_high = (L.arm_high.array() + c.envelope_arm_margin).matrix().cwiseMin(nominal.arm.q_upper);
  e.arm_start = co.travel_pose.cwiseMax(L.arm_low).cwiseMin(L.arm_high);
  if (sc.arm_planner_enabled) {
    // The bound navigation gives the arm planner: from its controllers' motors.
    std::string source;
    const NominalArmModel nav = NavigationNominalArm(sc.closed_loop, robot, &source);
    const ArtificialForceLimits f = ArtificialForceLimitsOf(sc.arm_planner, nav.motors);
    L.force_bound = m * f.bound;
    L.force_rate = m * f.rate;
  }
  L.Validate("uub configuration: envelope.scenario '" + e.scenario + "': ");
  return e;
}

NominalArmModel LoadUubNominalModel(const UubConfig& c, const RobotDescription& robot) {
  const std::string source = UubNominalSource(c);
  return source == "robot" ? MakeNominalArmModel(robot, 0.0) : LoadNominalArmModel(source, robot);
}

void CheckUubConfig(const UubConfig& c, const RobotDescription& robot,
                    const NominalArmModel& nominal) {
  c.Validate();
  // A fixed-base arm has the arm subsystem only.
  for (const std::string& sub : c.subsystems) {
    if (!robot.has_platform && sub != "arm_fixed_base") {
      RequirePlatform(robot, "uub (subsystem " + sub + ")");
    }
  }
  const int n = nominal.n();
  auto sized = [&](const std::vector<double>& v, const char* name, bool optional) {
    if ((optional && v.empty()) || static_cast<int>(v.size()) == n) return;
    throw InputError("uub configuration: reference." + std::string(name) + " has " +
                     std::to_string(v.size()) + " values, the arm of robot '" + robot.name +
                     "' has " + std::to_string(n) + " joints");
  };
  sized(c.reference_start, "start", false);
  sized(c.reference_goal, "goal", false);
  sized(c.sine_amplitude, "sine_amplitude", true);
  // The envelope's scenario, read now: a bad file is refused before any run.
  const auto wants = [&](const char* s) {
    return std::find(c.subsystems.begin(), c.subsystems.end(), s) != c.subsystems.end();
  };
  if (wants("arm_on_platform") || wants("platform")) UubEnvelopeFrom(c, robot, nominal);
}

}  // namespace mobman
