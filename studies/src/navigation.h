// The closed loop of the paper's navigation scheme on the high-fidelity
// plant (Section 5): sensing and the planners at the planner rate (the
// roadmap route, the fuzzy elastic band or the DWA, the cooperative planner
// of Fig. 7), the MENN controllers of Section 4 continuous (or sampled), and
// the Simbody plant with its motor electrics integrated by CVODE. Used by
// `mobman navigate` and the sweeps; see docs/navigation.md.
#ifndef MOBMAN_STUDIES_NAVIGATION_H_
#define MOBMAN_STUDIES_NAVIGATION_H_

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mobman/control/arm_controller.h"
#include "mobman/control/operating_envelope.h"
#include "mobman/control/platform_controller.h"
#include "mobman/integrators/cvode_core.h"
#include "mobman/model/nominal_model.h"
#include "mobman/model/robot_description.h"
#include "mobman/planning/cooperative.h"
#include "mobman/planning/navigator.h"
#include "scenario.h"

namespace mobman {

/// One recorded instant of a navigation run (a row of trajectory.csv).
struct NavigationSample {
  double t = 0.0;
  Pose2 pose;
  double v = 0.0, omega = 0.0;         ///< measured [m/s, rad/s]
  double v_d = 0.0, omega_d = 0.0;     ///< the controller's reference
  Eigen::VectorXd q_arm, q_arm_d;      ///< arm joints and their reference [rad]
  Eigen::VectorXd currents, voltages;  ///< per motor (Plant::motorNames order) [A, V]
  double zmp_margin = 0.0;             ///< the plant's ZMP stability margin [m]
  double clearance = 0.0;              ///< true clearance of the footprint [m]
  /// True clearance of the arm's links (capsules, arm_clearance.h) to the
  /// arm obstacles [m] (inf: none in the scene).
  double arm_clearance = 0.0;
  double weight_arm = 0.0, weight_platform = 0.0;  ///< ||Z_hat||_F of the MENNs
  LocalOutput fuzzy;                               ///< the local planner's last inputs and outputs
  std::string arm_mode;                            ///< travel, narrow or task
};

/// The closed-loop navigation run: its outcome, trajectory, events and numbers.
struct NavigationResult {
  /// How the run ended (`docs/reliability.md#fault-injection`).
  enum class Status {
    kTimeout,             ///< run.t_max reached first
    kArrived,             ///< the navigator arrived at the goal
    kFailed,              ///< the navigator gave up
    kIntegratorFailed,    ///< CVODE failed
    kControllerDiverged,  ///< past a closed_loop.divergence_* limit
    kSensorFailed,        ///< no valid sonar scan for closed_loop.sensor_timeout
    kCollision,           ///< the platform or the arm touched an obstacle: the run ends there
  };
  Status status = Status::kTimeout;  ///< summary.json's status (ToString)
  std::string message;               ///< what ended the run and when
  Navigator::State final_state = Navigator::State::kIdle;
  bool reached_goal = false;
  int collisions = 0;  ///< recorded instants in contact with an obstacle
  double min_clearance = 0.0, min_stability_margin = 0.0;
  double time = 0.0, time_to_goal = 0.0, path_length = 0.0;
  /// The routes the robot was sent along [m] (Navigator::routeLength).
  double route_length = 0.0;
  /// Mean speed over the recorded instants the platform drove (|v| >= 0.01
  /// m/s) up to the goal [m/s], and the distance it drove backwards [m].
  double mean_driving_speed = 0.0, reverse_distance = 0.0;
  int replans = 0;
  std::vector<NavigationEvent> events;
  std::vector<RoadmapQuery> routes;
  cvode::Statistics statistics;              ///< summed over the planner periods
  Eigen::VectorXd travel_pose, narrow_pose;  ///< the arm's poses (the cooperative planner's)
  long planner_cycles = 0;
  double planner_wall_s = 0.0;  ///< wall time in sensing and planning [s]
  std::string nominal_model;    ///< the arm's nominal model used (file or "robot")
  std::string rotor_model;      ///< the plant's (RotorModelName of the actuation file's)
  /// Tracking RMS over the recorded instants: ||q_d - q|| of the arm [rad],
  /// ||v_d - v|| of the platform ([v, omega], eq. 46).
  double arm_tracking_rms = 0.0, platform_tracking_rms = 0.0;
  /// The arm's smallest clearance to an arm obstacle over the run, measured
  /// on its links' capsules at the plant's joint angles [m] (NaN: none in
  /// the scene), and the recorded instants with a link inside one.
  double arm_min_clearance = 0.0;
  int arm_collisions = 0;  ///< records with a link inside an arm obstacle
  /// The arm's reactive planner (Section 3.1): the smallest distance of the
  /// arm's control points to an arm obstacle it saw [m] (NaN: none) and the
  /// largest ||F_art|| it fed to the arm controller [N m].
  double arm_control_point_clearance = 0.0, artificial_force_max = 0.0;
  /// F_art as planned (before its bound and rate limit, arm_planner's
  /// max_torque_fraction and force_rise_time): its largest norm [N m]; the
  /// largest |F_art_j| fed per joint [N m] and the bound per joint [N m];
  /// the planner ticks at which the limits changed it.
  double planned_force_max = 0.0;
  Eigen::VectorXd artificial_force_joint_max, artificial_force_bound;
  long force_limited_ticks = 0;
  /// The references and F_art the controllers were driven with, at every
  /// record (summary.json's `envelope`, docs/uub.md, "Operating envelope").
  OperatingEnvelope envelope;
  /// The monitor of the envelope a uub study certified
  /// (closed_loop.certified_envelope): a warning, never a stop.
  struct EnvelopeMonitor {
    std::string certified;  ///< the file checked against (empty: none asked)
    /// checked, none (not asked) or not_applicable (why: another robot or
    /// arm than the study's).
    std::string status = "none";
    std::string reason;          ///< why not applicable
    long records_outside = 0;    ///< records with a quantity beyond it
    int departures = 0;          ///< times the run left it (events left_certified_envelope)
    double first_left_at = NAN;  ///< [s] (NaN: never)
    /// Per quantity that went beyond: its largest value and the limit.
    std::vector<EnvelopeExcess> excesses;
  };
  EnvelopeMonitor envelope_monitor;  ///< summary.json's envelope_monitor
  /// The goal task (Fig. 19, closed_loop.task_pose): the arm moves the
  /// payload to the task pose with the platform at rest at the goal.
  struct GoalTask {
    bool asked = false;                 ///< a task pose was given
    bool done = false;                  ///< within closed_loop.task_tolerance and at rest
    double time = NAN;                  ///< when it was done [s] (NaN: not done)
    double final_error = NAN;           ///< max |q - task_pose| at the end [rad]
    double min_stability_margin = NAN;  ///< over the task [m]
    /// With closed_loop.task_point: the payload's distance from it at the end [m].
    double tool_point_error = NAN;
  } goal_task;
  /// The cooperative planner's stability model (cooperative.stability_model)
  /// and both models' errors against the plant's ZMP margin (the referee) at
  /// every planner cycle, each given the measured state and the plant's
  /// actual accelerations [m] (error = model - plant).
  struct StabilityComparison {
    std::string model;
    long samples = 0;
    double lumped_max_abs = NAN, lumped_rms = NAN;
    double multibody_max_abs = NAN, multibody_rms = NAN;
  } stability;
};

/// Called once with trajectory.csv's columns when the plant is built, with
/// every recorded sample (in time order), and with the time reached after
/// every planner period (for a progress bar).
struct NavigationCallbacks {
  std::function<void(const std::vector<std::string>& columns)> columns;
  std::function<void(const NavigationSample&)> sample;
  std::function<void(double t)> progress;
};

/// With closed_loop.task_point: sets query.goal's x and y (its heading
/// kept) so that closed_loop.task_pose puts the payload (the tool point) on
/// the task point, and returns true. Throws InputError naming
/// closed_loop.task_point if that pose holds the payload more than 0.05 m
/// above or below it (the platform cannot change the height) or the goal it
/// gives puts the platform into an obstacle.
bool ResolveTaskGoal(Scenario* sc, const RobotDescription& robot, const Polygon& footprint);

/// Throws InputError naming query.goal (and query.via) if the roadmap finds
/// no route to it from query.start in the known map (the static world: a
/// goal walled in, or beyond a passage the roadmap does not cross).
void CheckGoalReachable(const Scenario& sc, Roadmap* map);

/// The payload's point in the arm's last link frame (the tool point of the
/// arm's control points, as the arm planner takes it); zero when the payload
/// hangs on another link [m].
Eigen::Vector3d ArmToolPoint(const RobotDescription& robot, const ArmStructure& arm);

/// The controllers' nominal robot: `robot` with every link's mass and
/// inertia times closed_loop.nominal_mass_scale (the stated mismatch).
RobotDescription NominalRobot(const ClosedLoopScenario& cl, const RobotDescription& robot);

/// The arm controller's nominal model of closed_loop.nominal_model
/// ("identified": the shipped file, "robot": NominalRobot's, or a file);
/// `source` is set to what was used (the resolved file or "robot").
/// Throws InputError naming the file for a bad or foreign model file.
NominalArmModel NavigationNominalArm(const ClosedLoopScenario& cl, const RobotDescription& robot,
                                     std::string* source);

/// Runs the scenario's query on the plant built from `robot`, with the
/// roadmap `map` (changed: blocked edges are invalidated). Numerical
/// failure of the integrator ends the run with status integrator_failed
/// (what was recorded stays valid). Throws InputError for bad options.
NavigationResult RunNavigation(const Scenario& scenario, const RobotDescription& robot,
                               Roadmap* map, const NavigationCallbacks& callbacks);

/// Throws InputError naming the scenario for navigation options that do
/// not fit the robot (arm poses of the wrong size) or each other
/// (record_interval must divide run.dt). RunNavigation calls it first.
void CheckNavigationScenario(const Scenario& scenario, const RobotDescription& robot);

/// The column names of trajectory.csv for a plant's arm joints and motors
/// (named as in the URDF: Plant::armJointNames, Plant::motorNames).
std::vector<std::string> TrajectoryColumns(const std::vector<std::string>& joints,
                                           const std::vector<std::string>& motors);
/// A sample as a row in TrajectoryColumns order.
std::vector<double> TrajectoryRow(const NavigationSample& s);

/// summary.json's name of a status: arrived, failed, integrator_failed,
/// timeout, controller_diverged, sensor_failed.
const char* ToString(NavigationResult::Status status);

}  // namespace mobman

#endif  // MOBMAN_STUDIES_NAVIGATION_H_
