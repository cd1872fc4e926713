// `mobman accuracy`: accuracy study of the stiff coupled plant (work-precision
// of every integrator against a reference, stiffness, inductance sweep).
#ifndef MOBMAN_STUDIES_ACCURACY_H_
#define MOBMAN_STUDIES_ACCURACY_H_

#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mobman/integrators/trajectory.h"
#include "mobman/integrators/work_precision.h"
#include "mobman/model/robot_description.h"

namespace mobman {

class YamlConfig;

/// The study's configuration; maps one-to-one onto studies/configs/accuracy.yaml.
struct AccuracyConfig {
  double duration = 10.0;         ///< simulated time [s], > 0
  double sample_interval = 0.05;  ///< error sampling [s], 0 < dt <= duration
  int seed = 0;                   ///< unused by this deterministic study
  // scenario
  std::vector<double> q0 = {0.0, 0.0, 0.0, 0.0, 0.2, 1.2, 0.5, 0.0};  ///< x, y, theta, arm [m, rad]
  std::vector<double> arm_goal = {1.2, 0.8, 0.4, -0.6, 1.0};          ///< [rad]
  double kp = 40.0;                                                   ///< [V/rad], >= 0
  double kd = 4.0;                                                    ///< [V s/rad], >= 0
  double wheel_right_volts = 8.0;                                     ///< [V]
  double wheel_left_volts = 5.0;                                      ///< [V]
  double payload = 0.0;                                               ///< [kg], >= 0
  /// The plant's viscous and smooth Coulomb joint friction (false: none,
  /// to see what the friction's steep zero-speed region costs the integrators).
  bool friction = true;
  bool joint_stops = true;  ///< the arm's joint stops (false: none)
  /// The further scenarios (AccuracyScenarioNames()), each its own adaptive
  /// sweep and proportionality verdict after the study's own scenario.
  std::vector<std::string> scenario_names = {"arm_into_stop", "turn_near_saturation"};
  double scenario_duration = 3.0;  ///< each further scenario's run [s], > 0
  /// The integrators swept on the further scenarios (adaptive ones).
  std::vector<std::string> scenario_adaptive = {"cvode", "rk-merson", "cpodes"};
  // reference
  double reference_rtol = 1e-10;  ///< 0 < rtol < 1
  // sweep
  std::vector<std::string> adaptive = {"cvode", "rk-merson", "cpodes", "semi-explicit-euler2"};
  std::vector<double> tolerances = {1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8};
  std::vector<std::string> fixed = {"euler", "rk4"};
  std::vector<double> steps = {4e-4, 2e-4, 1e-4};
  long max_steps = 300000;
  /// The tolerance-proportionality verdict's constant: an adaptive run's
  /// error at most this times its tolerance, > 0.
  double proportionality = 30.0;
  /// CVODE's Newton convergence coefficient in every run of the study
  /// (IntegratorOptions::newton_coefficient; CVODE's default 0.1), > 0.
  double cvode_newton_coefficient = 0.001;
  /// Every run of an integrator that can (CVODE) locates the plant's
  /// switching functions' zeros and restarts at each kink
  /// (Plant::switchingFunctions; false: steps straddle them).
  bool locate_events = true;
  // inductance sweep
  std::vector<double> l_values = {2e-2, 2e-3, 2e-4, 2e-5, 2e-6};
  double l_duration = 0.2;
  double l_rtol = 1e-6;
  std::vector<std::string> l_integrators = {"cvode", "rk-merson", "rk4"};
  double l_rk4_step = 1e-4;
  // rotor models (docs/model.md#rotor-models) against the robot's own
  std::vector<std::string> rotor_models = {"bodies", "armature"};  ///< bodies, armature, gyrostat
  std::vector<std::string> rotor_integrators = {"cvode"};  ///< adaptive, each on both models
  double rotor_rtol = 1e-6;  ///< the cost comparison's tolerance, 0 < rtol < 1

  /// Throws InputError naming the field, its value and the bound.
  void Validate() const;
};

/// The schema of AccuracyConfig (yaml_config.h), in the order of
/// studies/configs/accuracy.yaml: the reader, the unknown-key check, the
/// config.json echo and the defaults test all use it.
template <class Visitor, class Config>
void VisitAccuracyConfig(Visitor& v, Config& c) {
  v.field("duration", c.duration);
  v.field("sample_interval", c.sample_interval);
  v.field("seed", c.seed);
  v.section("scenario", [&] {
    v.field("q0", c.q0);
    v.field("arm_goal", c.arm_goal);
    v.field("kp", c.kp);
    v.field("kd", c.kd);
    v.field("wheel_right_volts", c.wheel_right_volts);
    v.field("wheel_left_volts", c.wheel_left_volts);
    v.field("payload", c.payload);
    v.field("friction", c.friction);
    v.field("joint_stops", c.joint_stops);
  });
  v.section("scenarios", [&] {
    v.field("names", c.scenario_names);
    v.field("duration", c.scenario_duration);
    v.field("adaptive", c.scenario_adaptive);
  });
  v.section("reference", [&] { v.field("rtol", c.reference_rtol); });
  v.section("sweep", [&] {
    v.field("adaptive", c.adaptive);
    v.field("tolerances", c.tolerances);
    v.field("fixed", c.fixed);
    v.field("steps", c.steps);
    v.field("max_steps", c.max_steps);
    v.field("proportionality", c.proportionality);
    v.field("cvode_newton_coefficient", c.cvode_newton_coefficient);
    v.field("locate_events", c.locate_events);
  });
  v.section("inductance_sweep", [&] {
    v.field("values", c.l_values);
    v.field("duration", c.l_duration);
    v.field("rtol", c.l_rtol);
    v.field("integrators", c.l_integrators);
    v.field("rk4_step", c.l_rk4_step);
  });
  v.section("rotor_models", [&] {
    v.field("compare", c.rotor_models);
    v.field("integrators", c.rotor_integrators);
    v.field("rtol", c.rotor_rtol);
  });
}

/// The configuration as config.json echoes it (every key of the schema).
nlohmann::ordered_json AccuracyConfigJson(const AccuracyConfig& c);

/// Reads a configuration file (keys as in studies/configs/accuracy.yaml;
/// missing keys keep their defaults). Throws InputError naming the file,
/// the key and the problem, including for an unknown key.
AccuracyConfig LoadAccuracyConfig(const std::string& path);
/// LoadAccuracyConfig of a file already parsed (a sweep point built in memory).
AccuracyConfig LoadAccuracyConfigFrom(const YamlConfig& file);

/// The further scenarios a configuration may name (scenarios.names), each
/// with one line saying what it exercises.
const std::vector<std::pair<std::string, std::string>>& AccuracyScenarioNames();
/// The configuration of further scenario `name`: the study's own with its
/// scenario replaced (from the robot's joint and voltage limits), its
/// duration scenarios.duration, the adaptive sweep of scenarios.adaptive at
/// the study's tolerances and nothing else (no fixed steps, inductances,
/// rotor models or further scenarios). Throws InputError for an unknown name.
AccuracyConfig AccuracyScenarioConfig(const AccuracyConfig& c, const std::string& name,
                                      const RobotDescription& robot);
/// The study's own scenario drawn at random (`mobman accuracy
/// --scenario-seed N`): the arm's goal uniform within the joint limits less
/// 0.1 rad, each wheel's voltage uniform within 0.9 of its limit either way,
/// the payload uniform in [0, 1.2] kg (Table 1's); q0, the gains and the
/// rest as in c. The same seed gives the same scenario.
AccuracyConfig DrawAccuracyScenario(const AccuracyConfig& c, unsigned seed,
                                    const RobotDescription& robot);

/// The number of integrator runs the configuration asks for (the further
/// scenarios' not counted: AccuracyRunCount(c, robot) counts them).
size_t AccuracyRunCount(const AccuracyConfig& c);
/// All of them, the further scenarios' too.
size_t AccuracyRunCount(const AccuracyConfig& c, const RobotDescription& robot);
/// Validates the configuration and checks it against the robot (the
/// scenario's sizes, the steps against the duration). Throws InputError.
void CheckAccuracyConfig(const AccuracyConfig& c, const RobotDescription& robot);

/// How RunAccuracy runs.
struct AccuracyRunOptions {
  int jobs = 1;  ///< runs in parallel (threads), >= 1; results do not depend on it
  /// Called after each run, one call at a time, with a line describing it.
  std::function<void(const std::string& line)> progress;
};

/// What a run of the study is for.
enum class AccuracyRunKind {
  kReference,            ///< CVODE at reference_rtol: every error is measured against it
  kCheck,                ///< CPodes at reference_rtol: the reference's own accuracy
  kSweep,                ///< an integrator at one tolerance or step
  kInductanceReference,  ///< CVODE at reference_rtol with one inductance
  kInductanceSweep,      ///< an integrator with one inductance
  kRotorReference,       ///< CVODE at reference_rtol with a compared rotor model
  kRotorSweep,           ///< an integrator at rotor_rtol with a rotor model
};
/// timing.csv's name: reference, check, sweep, l-reference, l-sweep,
/// rotor-reference, rotor-sweep.
const char* ToString(AccuracyRunKind kind);

/// One integration of the study and its global error.
struct AccuracyRun {
  AccuracyRunKind kind = AccuracyRunKind::kSweep;  ///< what the run is for
  std::string method;                              ///< the integrator (integrator.h's names)
  double tolerance = 0.0;                          ///< adaptive methods
  double step = 0.0;                               ///< fixed-step methods [s]
  double inductance = 0.0;                         ///< 0: the robot's own [H]
  double duration = 0.0;                           ///< [s]
  std::string rotor_model;                         ///< empty: the robot's own
  Trajectory result;  ///< the sampled trajectory and the integrator's statistics
  /// The error along the run against its reference, per sample (the
  /// sweep's runs; empty for the others).
  std::vector<ErrorSample> history;
  /// The global error estimated without the reference: the relative
  /// difference to the same integrator's run at a tenth of the tolerance
  /// (adaptive sweep runs that have one and both complete; NaN otherwise).
  double estimated_error = std::numeric_limits<double>::quiet_NaN();
  /// Its located events against its reference's (both located: CVODE),
  /// matched within the sample interval; reference 0 and no match otherwise.
  EventAgreement event_agreement;
  /// The same of the kinks alone (the events it restarted at): the smooth
  /// zero-speed crossings near rest are ill-conditioned in time.
  EventAgreement kink_agreement;
  /// Against its reference (the reference for kCheck, kSweep and the rotor
  /// runs, its inductance's reference for kInductanceSweep: NaN relative if
  /// either is incomplete); none for the references.
  TrajectoryError error;
};

/// One further scenario of the study and what its sweep found.
struct AccuracyScenarioOutcome {
  std::string name;         ///< its name in scenarios.names
  std::string description;  ///< what it exercises
  AccuracyConfig config;    ///< as run (AccuracyScenarioConfig)
  /// The plant's switching functions (LocatedEvent::index's).
  std::vector<SwitchingFunction> switching_functions;
  bool complete = true;  ///< its reference reached the end
  std::string failure;   ///< why not
  /// Its runs: the reference, the check, the adaptive sweep.
  std::vector<AccuracyRun> runs;
  /// Per integrator its tolerance-proportionality verdict.
  std::vector<std::pair<std::string, ProportionalityVerdict>> proportionality;
  /// Per integrator the reference-free estimate's verdict and worst factor.
  std::vector<std::pair<std::string, std::pair<std::string, double>>> estimate_verdicts;
};

/// What the study found (docs/accuracy.md); accuracy_report.h makes its files.
struct AccuracyResult {
  AccuracyConfig config;          ///< as run
  std::string robot_rotor_model;  ///< the robot's own rotor model's name
  /// The plant's switching functions (LocatedEvent::index's).
  std::vector<SwitchingFunction> switching_functions;
  int jobs = 1;  ///< threads it ran on (how, not what)
  /// Every run, in the study's order: the reference, the check, the sweep
  /// (per adaptive method its tolerances, then the fixed-step methods'
  /// steps), per inductance its reference and sweep, the rotor models' runs.
  std::vector<AccuracyRun> runs;
  bool complete = true;  ///< the reference solution reached the end
  std::string failure;   ///< why not (then only the summary and the timing exist)
  /// The stiffness of the linearised plant at the start and, if the
  /// integration there succeeds, at the end.
  std::vector<LinearisedStiffness> stiffness;
  /// Per motor: L / r [s]; per arm motor: M_ii r / (N K)^2, its back-EMF's
  /// mechanical time constant [s] (motors' order).
  std::vector<std::pair<std::string, double>> electrical_time_constants;
  std::vector<std::pair<std::string, double>> mechanical_time_constants;  ///< see above [s]
  double runs_wall_s = 0.0;  ///< all runs' wall time [s]
  /// Per adaptive integrator of the sweep, its tolerance-proportionality
  /// verdict (EvaluateProportionality with sweep.proportionality).
  std::vector<std::pair<std::string, ProportionalityVerdict>> proportionality;
  /// Per adaptive integrator: does the reference-free estimate come within
  /// a factor 10 of the true error on every run that has one ("holds",
  /// "violated", "not_applicable": no run has one), and the worst factor.
  std::vector<std::pair<std::string, std::pair<std::string, double>>> estimate_verdicts;
  /// The further scenarios (scenarios.names), in that order.
  std::vector<AccuracyScenarioOutcome> scenarios;

  const AccuracyRun& reference() const { return runs[0]; }  ///< CVODE at reference_rtol
  const AccuracyRun& check() const { return runs[1]; }      ///< CPodes at reference_rtol
  int failedRuns() const;  ///< sweep and rotor runs that did not reach their end
};

/// Every integrator against the reference, the work-precision sweep, the
/// stiffness and the inductance sweep; opens no file and prints nothing
/// (but through options.progress). Throws InputError if the configuration
/// does not fit the robot; a failed run is reported in the result.
AccuracyResult RunAccuracy(const AccuracyConfig& c, const RobotDescription& robot,
                           const AccuracyRunOptions& options = {});

}  // namespace mobman

#endif  // MOBMAN_STUDIES_ACCURACY_H_
