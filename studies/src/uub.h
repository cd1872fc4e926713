// `mobman uub`: Monte Carlo verification of the UUB claim of Section 4.1 of
// the paper on the high-fidelity plant, with baselines and a K_D sweep.
#ifndef MOBMAN_STUDIES_UUB_H_
#define MOBMAN_STUDIES_UUB_H_

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "mobman/control/arm_controller.h"
#include "mobman/control/operating_envelope.h"
#include "mobman/control/platform_controller.h"
#include "mobman/control/uub_bounds.h"
#include "mobman/control/uub_monitor.h"
#include "mobman/control/uub_verification.h"
#include "mobman/model/nominal_model.h"
#include "mobman/model/robot_description.h"

namespace mobman {

class YamlConfig;

/// The study's configuration; maps one-to-one onto studies/configs/uub.yaml.
struct UubConfig {
  int trials = 100;               ///< Monte Carlo trials, >= 1
  int seed = 1;                   ///< every random draw derives from it
  double duration = 10.0;         ///< per trial [s], > 0
  double transient = 5.0;         ///< the ultimate error is the sup of ||a|| after it [s]
  double record_interval = 0.01;  ///< [s]
  std::vector<std::string> baselines = {"pd_gravity", "computed_torque"};
  int series_trials = 6;  ///< trials whose ||a(t)|| is written to series.csv
  // plant (truth) draws
  double payload_min = 0.0;                ///< [kg]
  double payload_max = 1.2;                ///< [kg] (Table 1's maximum payload)
  double mismatch = 0.3;                   ///< true = nominal * U(1 - m, 1 + m), 0 <= m < 1
  double disturbance = 0.5;                ///< amplitude bound per joint [N m], >= 0
  double disturbance_frequency_min = 0.2;  ///< [Hz]
  double disturbance_frequency_max = 2.0;  ///< [Hz]
  /// The damping probe's amplitude on every motor (DampingProbe; not scaled
  /// by a negative control's disturbance) [N m], >= 0; 0: no damping verdict.
  double probe = 0.1;
  double probe_frequency = 8.0;  ///< the probe's frequency on motor 0 [Hz], > 0
  /// The damping verdict: a loop holds if it delivers at least 1 - this of
  /// the design's damping (pooled over its trials), in (0, 1).
  double damping_tolerance = 0.1;
  /// The verdict's power: the design with its arm damping K_D + K_z z_max
  /// lowered by each of these fractions, on the negative controls' plants.
  std::vector<double> damping_losses = {0.05, 0.1, 0.15, 0.2, 0.3};
  // initial errors
  double initial_error_scale = 0.9;  ///< ||a(0)|| <= scale * admissible ball (> 1 allowed, warned)
  double pilot_initial_error = 0.5;  ///< ||a(0)|| of the pilot trials [rad/s], > 0
  // reference
  std::vector<double> reference_start = {0.0, 0.0, 0.0, 0.0, 0.0};
  std::vector<double> reference_goal = {0.8, 0.5, 0.6, -0.5, 0.8};
  double move_time = 3.0;
  std::vector<double> sine_amplitude = {0.15, 0.15, 0.15, 0.15, 0.15};
  double sine_frequency = 0.4;
  /// The arm controller's nominal model: "robot" (the robot files' values,
  /// no payload: each trial's plant differs from it by the random mismatch),
  /// "identified" (studies/models/rv-m1-identified.yaml, identified by the
  /// idloop pipeline) or an identified model file (relative paths from the
  /// configuration file's directory).
  std::string nominal_model = "robot";
  // controller
  ArmControllerOptions controller;  ///< law is ignored: MENN, then each baseline
  double sample_rate = 0.0;         ///< 0: continuous controller states; > 0: sampled [Hz]
  // integrator
  double rtol = 1e-4;
  double atol_q = 1e-6, atol_u = 1e-5, atol_z = 1e-4, atol_controller = 1e-4;
  /// BDF order limit of the whole robot's runs (2: A-stable; the whole robot
  /// has lightly damped modes that orders 3-5 resolve with tiny steps).
  int whole_robot_max_order = 2;
  long max_jacobian_age = 51;     ///< CVODE's msbj (navigate's closed_loop.max_jacobian_age)
  int max_newton_iterations = 3;  ///< CVODE's maxcor (closed_loop.max_newton_iterations)
  // subsystems: "arm_fixed_base", "arm_on_platform", "platform" (the last two
  // come from the same runs of the whole robot)
  std::vector<std::string> subsystems = {"arm_fixed_base", "arm_on_platform", "platform"};
  // the platform's velocity reference: segment i holds [v_i, omega_i] from times_i
  std::vector<double> platform_times = {0.0, 3.0, 6.0};
  std::vector<double> platform_v = {0.3, 0.4, 0.2};       ///< [m/s]
  std::vector<double> platform_omega = {0.0, 0.3, -0.2};  ///< [rad/s]
  double platform_ramp_time = 1.0;                        ///< [s]
  /// The whole robot's runs draw their references (EnvelopeReference) from
  /// this navigation scenario's planner limits: "section5" (the shipped
  /// studies/scenarios/section5.yaml), a scenario file (relative paths from
  /// the configuration file's directory) or "none" (platform.reference and
  /// reference.* for every run).
  std::string envelope_scenario = "section5";
  /// The arm's targets: per joint the range of the scenario's arm poses
  /// (travel, narrow, task) widened by this, within the joint limits [rad].
  double envelope_arm_margin = 0.2;
  /// The trials drive this fraction beyond the scenario's limits (speeds,
  /// yaw rate, accelerations, arm speed, F_art's bound and rate; the ramps
  /// and the shortest arm move shorter by it): navigation's references
  /// overshoot their planner's limits by a few per cent (the shapers, the
  /// planner's clamp about the measured velocity), >= 0.
  double envelope_limit_margin = 0.1;
  /// A directory of recorded navigate runs (a run, a directory of runs, a
  /// sweep): the whole robot's trials replay their references (`mobman uub
  /// --from-runs`); empty: none. Relative paths from the configuration
  /// file's directory.
  std::string envelope_from_runs;
  double wheel_disturbance = 0.5;  ///< amplitude bound on each wheel joint [N m], >= 0
  PlatformControllerOptions platform_controller;
  /// The whole robot's acceleration estimates (the MENNs' qddot inputs) are
  /// first-order filters of the speeds with this time constant [s], > 0.
  double acceleration_filter_time_constant = 0.005;
  // negative controls: deliberately broken loops the verification must find violated
  /// Default: every one the study knows (UubNegativeControlNames).
  std::vector<std::string> negative_controls;
  int negative_control_trials = 3;  ///< the first trials' plants, per control
  // bound constants: absent (nullopt) = estimated from pilot trials
  int pilot_trials = 8;
  double margin = 1.2;  ///< safety factor on the estimated constants, >= 1
  std::optional<double> epsilon_n, z_m, r_x;
  // K_D sweep
  std::vector<double> kd_sweep = {2.5, 5.0, 10.0, 20.0, 40.0};
  int kd_sweep_trials = 8;

  UubConfig();
  /// Throws InputError naming the field, its value and the bound.
  void Validate() const;
};

/// The second half of VisitUubConfig's schema: the subsystems, the
/// platform, the envelope, the negative controls and the damping verdict.
template <class Visitor, class Config>
void VisitUubWholeRobotConfig(Visitor& v, Config& c) {
  v.field("subsystems", c.subsystems);
  v.section("platform", [&] {
    v.section("reference", [&] {
      v.field("times", c.platform_times);
      v.field("v", c.platform_v);
      v.field("omega", c.platform_omega);
      v.field("ramp_time", c.platform_ramp_time);
    });
    v.field("disturbance", c.wheel_disturbance);
    v.field("acceleration_filter_time_constant", c.acceleration_filter_time_constant);
    v.section("controller", [&] {
      v.field("k_v", c.platform_controller.k_v);
      v.field("k_omega", c.platform_controller.k_omega);
      v.field("kz", c.platform_controller.kz);
      v.field("z_max", c.platform_controller.z_max);
    });
  });
  v.section("envelope", [&] {
    v.field("scenario", c.envelope_scenario);
    v.field("arm_margin", c.envelope_arm_margin);
    v.field("limit_margin", c.envelope_limit_margin);
    v.field("from_runs", c.envelope_from_runs);
  });
  v.section("negative_controls", [&] {
    v.field("names", c.negative_controls);
    v.field("trials", c.negative_control_trials);
  });
  v.section("damping", [&] {
    v.field("tolerance", c.damping_tolerance);
    v.field("losses", c.damping_losses);
  });
}

/// The schema of UubConfig (yaml_config.h), in the order of
/// studies/configs/uub.yaml: the reader, the unknown-key check, the
/// config.json echo and the defaults test all use it.
template <class Visitor, class Config>
void VisitUubConfig(Visitor& v, Config& c) {
  v.field("trials", c.trials);
  v.field("seed", c.seed);
  v.field("duration", c.duration);
  v.field("transient", c.transient);
  v.field("record_interval", c.record_interval);
  v.field("baselines", c.baselines);
  v.field("series_trials", c.series_trials);
  v.field("nominal_model", c.nominal_model);
  v.section("plant", [&] {
    v.field("payload_min", c.payload_min);
    v.field("payload_max", c.payload_max);
    v.field("mismatch", c.mismatch);
    v.field("disturbance", c.disturbance);
    v.range("disturbance_frequency", c.disturbance_frequency_min, c.disturbance_frequency_max);
    v.field("probe", c.probe);
    v.field("probe_frequency", c.probe_frequency);
  });
  v.section("initial_error", [&] {
    v.field("scale", c.initial_error_scale);
    v.field("pilot", c.pilot_initial_error);
  });
  v.section("reference", [&] {
    v.field("start", c.reference_start);
    v.field("goal", c.reference_goal);
    v.field("move_time", c.move_time);
    v.field("sine_amplitude", c.sine_amplitude);
    v.field("sine_frequency", c.sine_frequency);
  });
  v.section("controller", [&] {
    auto& o = c.controller;
    v.field("kd", o.kd);
    v.field("lambda", o.lambda);
    v.field("kz", o.kz);
    v.field("z_max", o.z_max);
    v.field("nominal_feedforward", o.nominal_feedforward);
    v.field("sample_rate", c.sample_rate);
    v.section("current", [&] {
      v.field("kp", o.current.kp);
      v.field("rho2", o.current.rho2);
      v.field("eps2", o.current.eps2);
      v.field("derivative_time_constant", o.current.derivative_time_constant);
    });
    v.section("menn", [&] {
      v.field("hidden", o.menn.hidden);
      v.field("context_time_constant", o.menn.context_time_constant);
      v.field("gain_w", o.menn.gain_w);
      v.field("gain_v", o.menn.gain_v);
      v.field("e_modification", o.menn.e_modification);
      v.field("initial_v_scale", o.menn.initial_v_scale);
    });
  });
  v.section("integrator", [&] {
    v.field("rtol", c.rtol);
    v.field("atol_q", c.atol_q);
    v.field("atol_u", c.atol_u);
    v.field("atol_z", c.atol_z);
    v.field("atol_controller", c.atol_controller);
    v.field("whole_robot_max_order", c.whole_robot_max_order);
    v.field("max_jacobian_age", c.max_jacobian_age);
    v.field("max_newton_iterations", c.max_newton_iterations);
  });
  v.section("bounds", [&] {
    v.field("pilot_trials", c.pilot_trials);
    v.field("margin", c.margin);
    v.field("epsilon_n", c.epsilon_n);
    v.field("z_m", c.z_m);
    v.field("r_x", c.r_x);
  });
  v.section("kd_sweep", [&] {
    v.field("values", c.kd_sweep);
    v.field("trials", c.kd_sweep_trials);
  });
  VisitUubWholeRobotConfig(v, c);
}

/// The configuration as config.json echoes it (every key of the schema).
nlohmann::ordered_json UubConfigJson(const UubConfig& c);

/// Reads a configuration file (keys as in studies/configs/uub.yaml; missing
/// keys keep their defaults). Throws InputError naming the file, the line
/// and the key, including for an unknown key.
UubConfig LoadUubConfig(const std::string& path);
/// LoadUubConfig of a file already parsed (a sweep point built in memory).
UubConfig LoadUubConfigFrom(const YamlConfig& file);

/// The arm's joint reference of the configuration (reference.*).
ArmReference UubArmReference(const UubConfig& c);
/// The platform's velocity reference of the configuration (platform.reference.*).
VelocityReference UubPlatformReference(const UubConfig& c);

/// A recorded navigate run's references (its trajectory.csv).
struct RecordedRun {
  std::string path;          ///< the trajectory.csv
  Eigen::VectorXd t;         ///< the records' times [s], increasing
  Eigen::MatrixXd platform;  ///< [v_d; omega_d] per record [m/s, rad/s]
  Eigen::MatrixXd arm;       ///< the arm's joint references per record [rad]
};

/// The trajectory.csv files of `dir` (its own, its subdirectories', a
/// sweep's points/*/), sorted, each read for t, v_d, omega_d and
/// `JOINT_d` of `joints`. Throws InputError naming the directory (no file)
/// or the file, its line and its column.
std::vector<RecordedRun> LoadRecordedRuns(const std::string& dir,
                                          const std::vector<std::string>& joints);

/// Where the whole robot's references come from (envelope.*).
struct UubEnvelopeSource {
  bool enabled = false;   ///< false: platform.reference and reference.* (envelope.scenario none)
  std::string scenario;   ///< the scenario file the limits were read from
  EnvelopeLimits limits;  ///< its planners' limits and shaping, F_art's bound and rate
  /// The references start at rest at the scenario's travel pose [rad].
  Eigen::VectorXd arm_start;
  /// With envelope.from_runs: the runs the whole robot's trials replay (and
  /// its pilots, without envelope.scenario).
  std::vector<RecordedRun> runs;
};

/// What a replaying run replays: run `run` of the source from `offset`.
struct UubReplay {
  size_t run = 0;       ///< index in UubEnvelopeSource::runs (index mod their number)
  double offset = 0.0;  ///< the recording's time the run starts at [s]
};
/// Run `index`'s replay: run index mod N, from an offset drawn (seed) so
/// that duration fits in the recording (0 when it does not: held after).
UubReplay UubReplayOf(const UubEnvelopeSource& e, const UubConfig& c, int index,
                      std::uint64_t seed);
/// The envelope.scenario's limits for the nominal model's arm, F_art's
/// bound as that scenario's navigation takes it (from the motors of its
/// closed_loop.nominal_model). Throws InputError naming the scenario file
/// for one that cannot be read or does not fit the arm.
UubEnvelopeSource UubEnvelopeFrom(const UubConfig& c, const RobotDescription& robot,
                                  const NominalArmModel& nominal);

/// The nominal model the configuration names: "robot", or the file of
/// "identified" (the shipped model) or of a path.
std::string UubNominalSource(const UubConfig& c);
/// Builds (robot) or reads (a file) the arm controller's nominal model.
/// Throws InputError naming the file.
NominalArmModel LoadUubNominalModel(const UubConfig& c, const RobotDescription& robot);
/// Validates the configuration and checks it against the robot: the
/// subsystems it has, the reference's sizes. Throws InputError.
void CheckUubConfig(const UubConfig& c, const RobotDescription& robot,
                    const NominalArmModel& nominal);

/// The negative controls the study knows, in the order of the shipped
/// configuration: deliberately broken loops the verification must find
/// violated (UubNegativeControlDescription says how each breaks the loop).
const std::vector<std::string>& UubNegativeControlNames();
/// What the negative control `name` breaks (summary.json's description).
std::string UubNegativeControlDescription(const std::string& name);
/// True for the control of the platform controller's bound (judged on the
/// whole robot's runs); the others break the fixed-base arm.
bool IsPlatformNegativeControl(const std::string& name);

/// How RunUub runs.
struct UubRunOptions {
  int jobs = 1;  ///< runs in parallel (threads), >= 1; results do not depend on it
  /// Called after each run, one call at a time, with a line describing it
  /// (empty: nothing reported).
  std::function<void(const std::string& line)> progress;
};

/// What a run of the study is for.
enum class UubRunKind { kPilot, kTrial, kSweep, kNegative, kPower };
/// pilot, trial, kd_sweep, negative_control or damping_power (the damping
/// verdict's power: the design with less damping).
const char* ToString(UubRunKind kind);

/// Which plant a run simulates: the arm on a fixed base, or the whole robot
/// (arm and platform controllers together; its runs give the
/// arm_on_platform and the platform subsystems).
enum class UubPlant { kFixedBase, kMobile };

/// One closed-loop run of the study, as designed (or deliberately broken).
struct UubRunSpec {
  UubRunKind kind = UubRunKind::kTrial;   ///< what the run is for
  UubPlant plant = UubPlant::kFixedBase;  ///< the plant it simulates
  int index = 0;                          ///< trial (or pilot) number: its plant's random draw
  ArmLaw law = ArmLaw::kMenn;             ///< the arm's control law
  double kd = 0.0;                        ///< K_D [N m s/rad]
  /// The K_D the damping verdict judges the run against (NaN: kd): the
  /// design's, for a run whose K_D is deliberately lowered.
  double design_kd = std::numeric_limits<double>::quiet_NaN();
  double initial_error = 0.0;  ///< ||a(0)|| [rad/s]
  /// The ultimate bound on ||a|| the run's entered_at refers to (inf: none).
  double bound = std::numeric_limits<double>::infinity();
  // Deliberate breakage (negative controls); the defaults are the design.
  bool adaptation = true;               ///< the tuning laws (39)-(40) on
  bool robust_sign_as_printed = false;  ///< the robust term's sign as printed in eq. (15)
  double disturbance_scale = 1.0;       ///< multiplies the drawn joint disturbances
  double platform_gain_scale = 1.0;     ///< multiplies the platform controller's k_v, k_omega
  std::optional<double> payload;        ///< replaces the drawn payload [kg]
  std::string negative_control;         ///< its name, empty for the design
};

/// One run's outcome: its plant's draw, what the monitor measured, and the
/// integrator's work.
struct UubRun {
  UubRunSpec spec;            ///< the run as designed (or broken)
  UubRunMeasures measures;    ///< what its monitor measured
  double payload = 0.0;       ///< [kg]
  double mismatch = 0.0;      ///< the largest relative parameter mismatch of the draw
  double disturbance = 0.0;   ///< ||amplitudes|| of the joints' disturbance [N m]
  Eigen::MatrixXd initial_v;  ///< V_0 of the network (fixed-base MENN pilots)
  double wall_s = 0.0;        ///< wall time [s]
  /// The references and F_art the run was driven with (the whole robot's runs).
  OperatingEnvelope envelope;
  /// The segments of its drawn platform reference (EnvelopeReference::segments).
  std::vector<std::string> segments;
  /// A replaying run: the trajectory.csv and the offset it started at.
  std::string replay_path;
  double replay_offset = 0.0;              ///< [s]
  double t_end = 0.0;                      ///< time reached [s]
  long steps = 0;                          ///< the integrator's steps
  long rhs_evals = 0;                      ///< its right-hand sides
  bool ok() const { return measures.ok; }  ///< reached its end with finite signals
  /// At the file boundary: "ok" or "failed: <why>".
  std::string status() const;
};

/// The phases' wall times [s]: what the machine measured, the only part of
/// a result that differs from run to run.
struct UubPhaseTimes {
  double total = 0.0;              ///< the whole study
  double pilots = 0.0;             ///< the fixed-base pilots
  double trials = 0.0;             ///< the MENN trials
  double baselines = 0.0;          ///< the baselines' runs
  double kd_sweep = 0.0;           ///< the K_D sweep
  double whole_robot = 0.0;        ///< the whole robot's pilots and trials
  double negative_controls = 0.0;  ///< the negative controls
};

/// The premises the trials measure against the values the design assumes.
struct UubAssumptionChecks {
  double rho2_max = 0.0;  ///< the largest measured ||f2 - f2_hat|| [V]
  double x1_max = 0.0;    ///< the largest ||x_1||
  int rho2_exceeded = 0;  ///< trials beyond rho_2
  int x1_outside = 0;     ///< trials outside the approximation ball r_x
};

/// What the study found, as values (uub_report.h turns it into its files).
struct UubResult {
  UubConfig config;               ///< as run
  std::string robot;              ///< the robot description's name
  std::vector<ArmLaw> baselines;  ///< the baselines' laws, in the configuration's order
  /// The runs of each phase, in their specs' order: the fixed-base pilots and
  /// MENN trials, the baselines (per trial, each baseline in turn), the K_D
  /// sweep (per gain, its trials), the whole robot's pilots and trials, the
  /// negative controls (per control, its trials).
  std::vector<UubRun> pilots;
  std::vector<UubRun> trials;         ///< the MENN trials on the fixed base
  std::vector<UubRun> baseline_runs;  ///< the baselines, per trial each in turn
  std::vector<UubRun> kd_sweep_runs;  ///< per gain of the K_D sweep, its trials
  std::vector<UubRun> mobile_pilots;  ///< the whole robot's pilots
  std::vector<UubRun> mobile_trials;  ///< the whole robot's trials
  std::vector<UubRun> negative_runs;  ///< per negative control, its trials
  /// Per damping.losses entry, the design with that loss of its arm damping
  /// on the negative controls' plants.
  std::vector<UubRun> power_runs;
  UubEnvelopeSource envelope_source;  ///< where the whole robot's references came from
  /// The envelope the whole robot's trials covered (their runs' merged).
  OperatingEnvelope envelope_covered;
  UubConstantsEstimate estimate;           ///< the bounds' constants, from the pilots
  UubBounds bounds;                        ///< eqs. (35)-(37) with them
  std::vector<UubBounds> kd_sweep_bounds;  ///< per K_D of the sweep
  double admissible_ball = 0.0;            ///< the initial errors' ball of eq. (36) [rad/s]
  double weight_bound = 0.0;               ///< ||Z_hat|| <= Z_M + ||Z_tilde||
  UubTheoremResult theorem;                ///< the paper's theorem on the fixed-base arm
  UubAssumptionChecks assumptions;         ///< rho_2 and r_x against the trials
  /// Each subsystem's tight bound, arm_fixed_base first, then the
  /// configuration's mobile subsystems.
  std::vector<TightBoundEvaluation> subsystems;
  /// Each negative control judged against the design's bound, in the
  /// configuration's order.
  std::vector<TightBoundEvaluation> negative_controls;
  /// Each subsystem's damping verdict, in the order of `subsystems`.
  std::vector<DampingEvaluation> subsystem_damping;
  /// Each negative control's damping verdict, paired with the design's
  /// trials on its plants, in the order of `negative_controls`.
  std::vector<DampingEvaluation> negative_damping;
  /// The damping verdict of each damping.losses entry's runs, paired.
  std::vector<DampingEvaluation> damping_power;
  std::vector<std::string> warnings;        ///< summary.json's warnings
  std::vector<std::string> trial_warnings;  ///< per trial: outside the admissible ball
  UubPhaseTimes wall_s;                     ///< what the machine measured

  /// Runs per negative control: min(negative_controls.trials, trials).
  int negativeControlTrials() const;
  /// Negative controls found violated (their tight bound or their damping).
  int negativeControlsDetected() const;
  /// Negative control k found violated by its tight bound or its damping verdict.
  bool negativeControlDetected(size_t k) const;
  /// A subsystem's tight bound violated or inconclusive.
  bool tightViolated() const;
  /// A subsystem's damping verdict violated.
  bool dampingViolated() const;
  /// The smallest damping.losses entry the damping verdict detects (NaN: none).
  double dampingPowerDetected() const;
  /// The command's exit status 1: the theorem, a tight bound or a damping
  /// verdict violated (or inconclusive).
  bool failed() const;
};

/// The study (docs/uub.md): pilots, the bounds' constants, the MENN trials,
/// the baselines, the K_D sweep, the whole robot, the negative controls,
/// and every verdict from its premises. Opens no file and prints nothing
/// (but through options.progress). Throws InputError if the configuration
/// does not fit the robot; a run that fails numerically is a status in the
/// result.
UubResult RunUub(const UubConfig& c, const RobotDescription& robot, const NominalArmModel& nominal,
                 const UubRunOptions& options = {});

/// Writes trials.csv, negative_controls.csv, series.csv, kd_sweep.csv,
/// bounds.json and summary.json into dir (and the figures if plots).
void WriteUub(const UubResult& result, const std::string& dir, bool plots);

}  // namespace mobman

#endif  // MOBMAN_STUDIES_UUB_H_
