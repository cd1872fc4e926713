// A planning scenario file (YAML): the world (static, moving and arm
// obstacles), the roadmap and its labelled nodes, the query, the sensors and
// the local planners' options. Read by `mobman plan` (and the navigation
// studies); every key maps onto an options struct of planning/, and an
// unknown key is an error naming the file, the line and the key.
#ifndef MOBMAN_STUDIES_SCENARIO_H_
#define MOBMAN_STUDIES_SCENARIO_H_

#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "mobman/model/robot_description.h"
#include "mobman/planning/arm_planner.h"
#include "mobman/planning/cooperative.h"
#include "mobman/planning/local_planner.h"
#include "mobman/planning/navigation_supervisor.h"
#include "mobman/planning/navigator.h"
#include "mobman/planning/roadmap.h"

namespace mobman {

class YamlConfig;

/// The closed loop of `mobman navigate` (section `closed_loop`): the
/// controllers, the integrator and what is recorded.
struct ClosedLoopScenario {
  std::string arm_law = "menn";  ///< menn | pd_gravity | computed_torque
  double sample_rate = 0.0;      ///< 0: continuous controllers; > 0: sampled [Hz]
  double rtol = 1e-4;            ///< CVODE relative tolerance, > 0
  /// BDF order limit, 1..5. 2 by default: BDF2 is A-stable, the higher
  /// orders are not near the imaginary axis, where the lightly damped
  /// electromechanical modes lie (docs/navigation.md has the measurements).
  int max_order = 2;
  /// The platform's velocity reference reaches each planner command in this
  /// long along a C2 quintic [s], > 0 (shorter: less lag, more steps).
  double velocity_ramp = 0.4;
  /// CVODE's internal steps between two recorded instants, > 0; more ends
  /// the run with status integrator_failed (a bound on a run's cost).
  long max_steps = 500000;
  /// Steps one Jacobian of the Newton matrix serves at most, > 0 (CVODE's
  /// is 51; with 5 Newton iterations 200 ran seeds 1-6 of the default
  /// scenario 8 % faster, all arriving: `docs/navigation.md#speed`).
  long max_jacobian_age = 200;
  /// Newton iterations per step before CVODE calls it a failure, > 0
  /// (CVODE's is 3).
  int max_newton_iterations = 5;
  /// The Newton matrix (CvodeOptions::Jacobian): "structured" (the u and z
  /// columns at Stage::Dynamics with G M^-1 G^T factored once, the
  /// ignorable positions' columns zero) or "differences" (every column by
  /// differences of the whole right-hand side: the reference the structured
  /// matrix is tested against).
  std::string jacobian = "structured";
  double record_interval = 0.05;   ///< trajectory.csv rows [s], a divisor of run.dt
  double arm_max_speed = 0.6;      ///< peak joint speed of the arm's reference moves [rad/s], > 0
  double arm_min_move_time = 0.6;  ///< shortest arm reference move [s], > 0
  double payload = -1.0;           ///< at the hand [kg]; negative: the actuation file's
  /// The controllers' nominal arm model (eq. 10's M_a0, C_a10, G_0, F_0, K_1):
  /// "identified" (the shipped RV-M1 model identified by the idloop
  /// pipeline, studies/models/rv-m1-identified.yaml), "robot" (the robot
  /// description's own values: the truth, up to nominal_mass_scale), or an
  /// identified model file (relative paths from the scenario's directory).
  std::string nominal_model = "identified";
  /// A stated mismatch: the nominal platform (always) and, with
  /// nominal_model "robot", the nominal arm take every link's mass and
  /// inertia times this factor, > 0. The plant keeps the truth.
  double nominal_mass_scale = 1.0;
  /// The operating envelope a `mobman uub` study certified (its summary.json
  /// or envelope.json): every record is checked against it and leaving it
  /// is a warning and an event (docs/uub.md, "Operating envelope"). "shipped"
  /// (studies/models/certified-envelope.json, the shipped study's), "none",
  /// or a file (relative paths from the scenario's directory).
  std::string certified_envelope = "shipped";
  std::vector<double> task_pose;  ///< arm goal once arrived [rad] (empty: stay in travel pose)
  /// Where the payload is to go (W, [m]; empty: none). With it the platform's
  /// goal is placed so that task_pose puts the payload there (the arm's
  /// preferred operating region, Fig. 19): query.goal's heading is kept, its
  /// x and y are computed (ResolveTaskGoal). Needs task_pose.
  std::vector<double> task_point;
  /// The goal task (Fig. 19) is done when every arm joint is within this of
  /// task_pose [rad] and slower than 0.01 rad/s; it is given up after
  /// task_timeout [s] from the arrival.
  double task_tolerance = 0.01, task_timeout = 30.0;
  int seed = 1;  ///< the MENNs' initial weights
  /// The run stops with status controller_diverged when a tracking error
  /// exceeds these (normal runs stay below 1% of them: docs/reliability.md).
  double divergence_arm_error = 0.2;    ///< |q_d - q| of the arm [rad], > 0
  double divergence_speed_error = 0.2;  ///< |v_d - v| [m/s], > 0
  double divergence_turn_error = 0.5;   ///< |omega_d - omega| [rad/s], > 0
  /// Sonar scans with a reading that is not a range (not finite, < 0 or
  /// beyond max_range) are not used: the platform stops; after this long
  /// without a valid scan the run stops with status sensor_failed [s], > 0.
  double sensor_timeout = 1.0;
  void validate(const std::string& source) const;
};

/// Faults injected on purpose (navigate only; docs/reliability.md): times
/// [s] from which each fault acts, infinity (the default) for never.
struct InjectedFaults {
  double plant_nan_at = std::numeric_limits<double>::infinity();             ///< RHS returns NaN
  double step_collapse_at = std::numeric_limits<double>::infinity();         ///< RHS noise
  double arm_voltage_reversed_at = std::numeric_limits<double>::infinity();  ///< diverges
  double sonar_garbage_at = std::numeric_limits<double>::infinity();         ///< NaN/inf/<0 ranges
  bool any() const;
  void validate(const std::string& source) const;
};

/// A navigation scenario as read from its file: scene, roadmap, query, planners, controllers.
struct Scenario {
  std::string source;  ///< the file it was read from ("built in" for the default)
  Scene scene;
  double footprint_margin = 0.0;  ///< grows the platform's box outline [m], >= 0
  RoadmapOptions roadmap;
  std::vector<std::pair<std::string, Pose2>> labels;  ///< labelled roadmap nodes, in file order
  Pose2 start, goal;
  std::vector<std::string> via;  ///< labels the first route passes through, in order
  UltrasonicOptions sonar;
  PlatformLimits platform;
  FuzzyBandOptions band;
  DwaOptions dwa;
  NavigatorOptions navigator;
  KinematicRunOptions run;
  std::string planner = "fuzzy-band";  ///< local planner: fuzzy-band | dwa
  CooperativeOptions cooperative;      ///< Fig. 7 (navigate only)
  /// The arm's reactive fuzzy planner, Section 3.1 (navigate only): F_art
  /// of eq. (15) in the closed loop, from world.arm_obstacles.
  ArmPlannerOptions arm_planner;
  bool arm_planner_enabled = true;
  ClosedLoopScenario closed_loop;  ///< navigate only
  InjectedFaults faults;           ///< navigate only
  /// The paper's checks (paper_checks.h): the doorway of Section 5 as the
  /// box of its opening [x_min, y_min, x_max, y_max] in W [m] (empty: the
  /// longest stretch driven in the narrow-passage mode stands for it).
  std::vector<double> doorway;
  /// Throws InputError naming the field (scene, options, start and goal finite).
  void validate() const;
};

/// The scenario's world, roadmap, query, sonar and platform sections of
/// VisitScenario, in the file's order.
template <class Visitor, class S>
void VisitScenarioSensing(Visitor& v, S& s) {
  v.external("world");
  v.section("robot", [&] { v.field("footprint_margin", s.footprint_margin); });
  v.section("roadmap", [&] {
    v.field("nodes", s.roadmap.nodes);
    v.field("neighbours", s.roadmap.neighbours);
    v.field("turning_radius", s.roadmap.turning_radius);
    v.field("resolution", s.roadmap.resolution);
    v.field("clearance", s.roadmap.clearance);
    v.field("seed", s.roadmap.seed);
    v.field("max_learning_time", s.roadmap.max_learning_time);
    v.external("labels");
  });
  v.external("query");
  v.section("sonar", [&] {
    v.field("count", s.sonar.count);
    v.list("mount_angles", s.sonar.mount_angles, 1, 1024);
    v.field("mount_radius", s.sonar.mount_radius);
    v.field("beam_width", s.sonar.beam_width);
    v.field("rays_per_beam", s.sonar.rays_per_beam);
    v.field("max_range", s.sonar.max_range);
    v.field("noise_sd", s.sonar.noise_sd);
    v.field("rate", s.sonar.rate);
    v.field("seed", s.sonar.seed);
  });
  v.section("platform", [&] {
    v.field("max_speed", s.platform.max_speed);
    v.field("min_speed", s.platform.min_speed);
    v.field("max_reverse_speed", s.platform.max_reverse_speed);
    v.field("max_yaw_rate", s.platform.max_yaw_rate);
    v.field("max_accel", s.platform.max_accel);
    v.field("max_yaw_accel", s.platform.max_yaw_accel);
    v.field("arrive_tolerance", s.platform.arrive_tolerance);
  });
}

/// The local planners', the navigator's and the run's sections of VisitScenario.
template <class Visitor, class S>
void VisitScenarioPlanners(Visitor& v, S& s) {
  v.section("band", [&] {
    v.field("rules", s.band.rules);
    v.field("approach_distance", s.band.approach_distance);
    v.field("longest_edge", s.band.longest_edge);
    v.field("lookahead", s.band.lookahead);
    v.field("safety_horizon", s.band.safety_horizon);
    v.field("safety_margin", s.band.safety_margin);
    v.field("max_off_band", s.band.max_off_band);
    v.field("stall_time", s.band.stall_time);
    v.field("turn_on_spot", s.band.turn_on_spot);
    v.field("spot_turn_tolerance", s.band.spot_turn_tolerance);
    v.field("contraction_gain", s.band.band.contraction_gain);
    v.field("repulsion_gain", s.band.band.repulsion_gain);
    v.field("influence_distance", s.band.band.influence_distance);
    v.field("max_move", s.band.band.max_move);
    v.field("min_radius", s.band.band.min_radius);
    v.field("spacing", s.band.band.spacing);
    v.field("max_bubbles", s.band.band.max_bubbles);
    v.field("cusp_tolerance", s.band.band.cusp_tolerance);
  });
  v.section("dwa", [&] {
    v.field("speed_samples", s.dwa.speed_samples);
    v.field("yaw_rate_samples", s.dwa.yaw_rate_samples);
    v.field("horizon", s.dwa.horizon);
    v.field("sim_step", s.dwa.sim_step);
    v.field("heading_weight", s.dwa.heading_weight);
    v.field("clearance_weight", s.dwa.clearance_weight);
    v.field("speed_weight", s.dwa.speed_weight);
    v.field("progress_weight", s.dwa.progress_weight);
    v.field("clearance_cap", s.dwa.clearance_cap);
    v.field("lookahead", s.dwa.lookahead);
    v.field("stall_time", s.dwa.stall_time);
  });
  v.section("navigator", [&] {
    v.field("max_replans", s.navigator.max_replans);
    v.field("hold_time", s.navigator.hold_time);
    v.field("max_return_retries", s.navigator.max_return_retries);
    v.field("shortcut", s.navigator.shortcut);
    v.field("free_headings", s.navigator.free_headings);
    v.field("pass_radius", s.navigator.pass_radius);
    v.field("label_snap_radius", s.navigator.label_snap_radius);
    v.field("memory_radius", s.navigator.memory_radius);
    v.field("heading_tolerance", s.navigator.heading_tolerance);
  });
  v.section("run", [&] {
    v.field("dt", s.run.dt);
    v.field("t_max", s.run.t_max);
    v.field("planner", s.planner);
  });
}

/// The arm planner's, the cooperative planner's, the closed loop's and the
/// faults' sections of VisitScenario.
template <class Visitor, class S>
void VisitScenarioControl(Visitor& v, S& s) {
  v.section("arm_planner", [&] {
    v.field("enabled", s.arm_planner_enabled);
    v.field("rules", s.arm_planner.rules);
    v.field("d_min", s.arm_planner.d_min);
    v.field("attraction_gain", s.arm_planner.attraction_gain);
    v.field("goal_radius", s.arm_planner.goal_radius);
    v.field("repulsion_gain", s.arm_planner.repulsion_gain);
    v.field("influence", s.arm_planner.influence);
    v.field("max_force", s.arm_planner.max_force);
    v.field("max_torque_fraction", s.arm_planner.max_torque_fraction);
    v.field("force_rise_time", s.arm_planner.force_rise_time);
  });
  v.section("cooperative", [&] {
    v.list("travel_pose", s.cooperative.travel_pose, 1, 32);
    v.list("narrow_pose", s.cooperative.narrow_pose, 1, 32);
    v.field("waist_correction", s.cooperative.waist_correction);
    v.field("shoulder_correction", s.cooperative.shoulder_correction);
    v.field("narrow_dv", s.cooperative.narrow_dv);
    v.field("min_margin", s.cooperative.min_margin);
    v.field("stability_model", s.cooperative.stability_model);
    v.field("arm_clearance", s.cooperative.arm_clearance);
    v.field("arm_link_radius", s.cooperative.arm_link_radius);
    v.field("arm_lookahead", s.cooperative.arm_lookahead);
    v.field("arm_stall_time", s.cooperative.arm_stall_time);
    v.field("arm_back_out", s.cooperative.arm_back_out);
  });
  v.section("closed_loop", [&] {
    auto& c = s.closed_loop;
    v.field("arm_law", c.arm_law);
    v.field("sample_rate", c.sample_rate);
    v.field("rtol", c.rtol);
    v.field("max_order", c.max_order);
    v.field("velocity_ramp", c.velocity_ramp);
    v.field("max_steps", c.max_steps);
    v.field("max_jacobian_age", c.max_jacobian_age);
    v.field("max_newton_iterations", c.max_newton_iterations);
    v.field("jacobian", c.jacobian);
    v.field("record_interval", c.record_interval);
    v.field("arm_max_speed", c.arm_max_speed);
    v.field("arm_min_move_time", c.arm_min_move_time);
    v.field("payload", c.payload);
    v.field("nominal_model", c.nominal_model);
    v.field("nominal_mass_scale", c.nominal_mass_scale);
    v.field("certified_envelope", c.certified_envelope);
    v.list("task_pose", c.task_pose, 1, 32);
    v.list("task_point", c.task_point, 3, 3);
    v.field("seed", c.seed);
    v.field("divergence_arm_error", c.divergence_arm_error);
    v.field("divergence_speed_error", c.divergence_speed_error);
    v.field("divergence_turn_error", c.divergence_turn_error);
    v.field("sensor_timeout", c.sensor_timeout);
    v.field("task_tolerance", c.task_tolerance);
    v.field("task_timeout", c.task_timeout);
  });
  v.section("paper_checks", [&] { v.list("doorway", s.doorway, 4, 4); });
  // The times are infinite (never) unless given; JSON writes infinity as null.
  v.section("faults", [&] {
    v.field("plant_nan_at", s.faults.plant_nan_at);
    v.field("step_collapse_at", s.faults.step_collapse_at);
    v.field("arm_voltage_reversed_at", s.faults.arm_voltage_reversed_at);
    v.field("sonar_garbage_at", s.faults.sonar_garbage_at);
  });
}

/// The schema of a scenario file (yaml_config.h): every options section,
/// each field under its key; `world`, `roadmap.labels` and `query` are the
/// scenario's data, read and echoed by LoadScenario and ScenarioJson. The
/// reader, the unknown-key check, the echo and the defaults test all use it.
template <class Visitor, class S>
void VisitScenario(Visitor& v, S& s) {
  VisitScenarioSensing(v, s);
  VisitScenarioPlanners(v, s);
  VisitScenarioControl(v, s);
}

/// Reads a scenario file and validates it. Throws InputError naming the
/// file, line and key.
Scenario LoadScenario(const std::string& path);
/// LoadScenario of a file already parsed (a sweep point built in memory).
Scenario LoadScenarioFrom(const YamlConfig& file);
/// Reads a scenario file without Scenario::validate (the file's form is
/// checked: keys, types, list lengths); for tools that vary one key.
Scenario ReadScenario(const std::string& path);
/// ReadScenario of a file already parsed.
Scenario ReadScenarioFrom(const YamlConfig& file);
/// The planning scenario shipped with mobman (studies/scenarios/doorway.yaml).
std::string DefaultScenarioPath();
/// The Section 5 scenario of `mobman navigate` (studies/scenarios/section5.yaml).
std::string DefaultNavigationScenarioPath();
/// The resolved scenario, every value, for config.json.
nlohmann::ordered_json ScenarioJson(const Scenario& s);
/// The platform's footprint from the robot description (the root link's
/// collision box), grown by the scenario's margin.
Polygon PlatformFootprint(const RobotDescription& robot, double margin);

/// The roadmap node indices of the scenario's query.via labels.
std::vector<int> ViaNodes(const Scenario& s, const Roadmap& map);
/// Throws InputError naming the scenario if a labelled node is closer than
/// roadmap.clearance to the static world, or the query's start or goal puts
/// the footprint outside the world or into a static obstacle.
void CheckQuery(const Scenario& s, const Polygon& footprint);

}  // namespace mobman

#endif  // MOBMAN_STUDIES_SCENARIO_H_
