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
#include "mobman/planning/navigator.h"
#include "mobman/planning/roadmap.h"

namespace mobman {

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
  /// 51; `docs/navigation.md#speed` measures larger ones).
  long max_jacobian_age = 51;
  /// Newton iterations per step before CVODE calls it a failure, > 0 (3).
  int max_newton_iterations = 3;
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
  /// Throws InputError naming the field (scene, options, start and goal finite).
  void validate() const;
};

/// Reads a scenario file. Throws InputError naming the file, line and key.
Scenario LoadScenario(const std::string& path);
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
