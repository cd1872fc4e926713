// The navigation supervisor: what a robot running the paper's navigation
// scheme (Section 3, Fig. 3 and Fig. 7) does at every planner tick, shared
// by the closed loop on the high-fidelity plant (studies' navigate) and the
// kinematic platform (RunKinematic):
//   - sensing: the ultrasonic ring at its rate, with an injectable sensor
//     fault; a scan with a reading that is not a range is not used, the
//     platform stops, and the run fails after a sensor timeout;
//   - the planner tick: the navigator and its local planner (Section 3.2),
//     through the cooperative planner (Section 3.3) when there is an arm;
//   - the arm's reactive planner (Section 3.1): F_art of eq. (15) at the
//     arm's control points toward the tool point of its reference;
//   - the goal task (Fig. 19): at the goal the arm carries the payload to a
//     task pose with the platform at rest;
//   - the outcome, the events, and the metrics of the footprint's clearance.
// The supervisor commands references; whoever drives the robot follows them.
#ifndef MOBMAN_PLANNING_NAVIGATION_SUPERVISOR_H_
#define MOBMAN_PLANNING_NAVIGATION_SUPERVISOR_H_

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "mobman/planning/arm_planner.h"
#include "mobman/planning/cooperative.h"
#include "mobman/planning/navigator.h"

namespace mobman {

/// How the supervisor senses and what it does at the goal.
struct NavigationSupervisorOptions {
  double dt = 0.05;         ///< the planner period [s], > 0
  UltrasonicOptions sonar;  ///< the ring
  /// No valid scan for this long: the run fails (sensor_failed) [s].
  double sensor_timeout = std::numeric_limits<double>::infinity();
  /// Fault injection: from this time on every reading is garbage (NaN,
  /// infinite, negative, huge) [s].
  double sonar_garbage_at = std::numeric_limits<double>::infinity();
  /// The goal task: the arm's joint goal once the platform has arrived
  /// (empty: none; the run ends at the goal).
  Eigen::VectorXd task_pose;
  double task_tolerance = 0.02;  ///< max |q - task_pose| for done [rad]
  double task_timeout = 20.0;    ///< after the task started [s]
  /// With a task: the point the payload should reach (W) for the tool
  /// point's error (empty: not measured).
  std::vector<double> task_point;
  /// The safety governor: every command is held for one period, then the
  /// platform comes to rest within stop_time (its velocity reference's
  /// ramp and the tracking; 0: at once); if the footprint would come within
  /// safety_margin of the map or a sonar echo, closer than it is, the
  /// platform is stopped instead [m], >= 0.
  double safety_margin = 0.02;
  double stop_time = 0.0;  ///< [s], >= 0
  /// Stopped by the governor this long: the way ahead is blocked (the
  /// navigator returns or holds, as for a band that separates) [s], > 0.
  double safety_stall_time = 5.0;
  /// The governor remembers the sonar's unknown echoes this long [s], >= 0,
  /// each grown by obstacle_speed times its age (an obstacle seen there may
  /// have come that much closer): the part of an obstacle the beams no
  /// longer see (a trolley's corner passing between two beams, close by) is
  /// still kept clear of. The default 0 m/s keeps each echo where it was
  /// seen: at 0.3 m/s the grown echoes of the Section 5 trolley stop the
  /// platform beside it for tens of seconds (2 of the 100 runs of the
  /// robustness sweep then gave up), and 1.5 s of memory is what a trolley
  /// at 0.15 m/s takes to pass half the platform's width.
  double echo_memory = 1.5;
  double obstacle_speed = 0.0;  ///< the fastest obstacle's speed it assumes [m/s], >= 0
};

/// The robot's arm as the supervisor plans it (all of it optional: no arm
/// without a cooperative planner).
struct SupervisedArm {
  ArmStructure structure;                                      ///< the arm's joints and links
  Eigen::Vector3d tool_B = Eigen::Vector3d::Zero();            ///< the tool point in the last link
  Eigen::Isometry3d X_B_base = Eigen::Isometry3d::Identity();  ///< the arm base in the platform
  const ArmReactivePlanner* reactive = nullptr;  ///< Section 3.1's planner (null: off)
  ArtificialForceLimits force_limits;            ///< F_art's bound and rate (empty: none)
};

/// What the robot measures at a planner tick.
struct SupervisorInput {
  double t = 0.0;          ///< the tick's time [s]
  Pose2 pose;              ///< the platform [m, rad]
  double v = 0.0;          ///< measured forward speed [m/s]
  double omega = 0.0;      ///< measured turn rate [rad/s]
  Eigen::VectorXd q_arm;   ///< the arm's joints (empty: no arm) [rad]
  Eigen::VectorXd qd_arm;  ///< their speeds [rad/s]
  /// The arm's present reference and its accelerations (F_art's goal, the
  /// cooperative planner's dynamic margin) [rad, rad/s^2].
  Eigen::VectorXd q_arm_d;
  Eigen::VectorXd qdd_arm_d;  ///< the reference's accelerations [rad/s^2]
};

/// What the supervisor commands after a tick. The references are to be
/// retargeted from the tick's time on.
struct SupervisorCommand {
  bool platform = false;  ///< retarget the platform's velocity reference
  Eigen::Vector2d platform_velocity = Eigen::Vector2d::Zero();  ///< [v, omega]
  bool arm = false;                  ///< retarget the arm's joint reference
  Eigen::VectorXd arm_target;        ///< [rad]
  bool f_art = false;                ///< the arm planner's new F_art (over the next period)
  Eigen::VectorXd artificial_force;  ///< F_art of eq. (15) [N m]
};

/// How the supervised run ends.
enum class SupervisorOutcome {
  kRunning,       ///< not yet
  kArrived,       ///< at the goal (and the task done, if there is one)
  kFailed,        ///< the navigator gave up
  kSensorFailed,  ///< no valid scan for sensor_timeout
  kTaskTimeout,   ///< the goal task was not done within task_timeout
  kStopped,       ///< stop() was called (by whoever drives the robot)
};

/// The goal task's outcome (Fig. 19).
struct SupervisedTask {
  bool asked = false;                                      ///< a task pose was given
  bool done = false;                                       ///< within task_tolerance and at rest
  double time = std::numeric_limits<double>::quiet_NaN();  ///< when [s]
  double final_error = std::numeric_limits<double>::quiet_NaN();  ///< max |q - task_pose| [rad]
  double tool_point_error = std::numeric_limits<double>::quiet_NaN();  ///< [m]
  double started = 0.0;                                                ///< when the task began [s]
};

/// Sensing, planning, the arm planner and the goal task at the planner rate.
class NavigationSupervisor {
 public:
  /// The roadmap is changed (blocked edges invalidated); it and the
  /// planners must outlive this. `scene` is the world as it is (moving
  /// obstacles too): the sonar and the arm planner see it; the navigator
  /// knows its static part. With `arm`, the cooperative planner of
  /// Section 3.3 runs the navigator (stability from `stability`).
  NavigationSupervisor(Roadmap* roadmap, const Scene& scene, LocalPlanner* local,
                       const NavigatorOptions& navigator, NavigationSupervisorOptions options,
                       const SupervisedArm* arm = nullptr,
                       const StabilityModel* stability = nullptr,
                       const CooperativeOptions& cooperative = {});

  /// The first scan at t = 0 and the first route (through `via`).
  void start(const Pose2& start, const Pose2& goal, const std::vector<int>& via);

  /// One planner tick at in.t: senses when a scan is due, then either stops
  /// the platform (no valid scan), runs the goal task or plans.
  SupervisorCommand tick(const SupervisorInput& in);

  /// Ends the run from outside (the controllers diverged), with an event.
  void stop(double t, const std::string& kind, const std::string& detail);

  SupervisorOutcome outcome() const { return outcome_; }  ///< how the run ended (so far)
  bool finished() const { return outcome_ != SupervisorOutcome::kRunning; }  ///< it has ended
  /// Why the run ended (the navigator's last event, the sensor's or the
  /// task's message); empty while running.
  const std::string& message() const { return message_; }
  bool reachedGoal() const { return reached_goal_; }    ///< the navigator arrived
  double timeToGoal() const { return time_to_goal_; }   ///< NaN before the goal
  bool inTask() const { return task_phase_; }           ///< the goal task is running
  const SupervisedTask& task() const { return task_; }  ///< the goal task's outcome
  /// The last cooperative (or navigator) step: the platform's command and
  /// the arm's goal and mode.
  const CooperativeStep& lastStep() const { return step_; }
  /// The arm planner's smallest control-point clearance to an arm obstacle
  /// [m] (inf: none seen) and its largest ||F_art|| [N m], as fed to the arm
  /// controller (SupervisedArm::force_limits applied).
  double armMinClearance() const { return arm_min_clearance_; }
  double artificialForceMax() const { return artificial_force_max_; }  ///< [N m]
  /// The largest |F_art_j| fed to the arm controller, per joint [N m] (empty: none fed).
  const Eigen::VectorXd& artificialForceJointMax() const { return artificial_force_joint_max_; }
  /// The largest ||F_art|| the arm planner computed, before the limits [N m].
  double plannedForceMax() const { return planned_force_max_; }
  /// Planner ticks at which the limits changed F_art.
  long forceLimitedTicks() const { return force_limited_ticks_; }
  long plannerCycles() const { return planner_cycles_; }  ///< planner ticks that planned
  /// Planner ticks the safety governor stopped the platform.
  long safetyStops() const { return safety_stops_; }
  double plannerWallSeconds() const { return planner_wall_s_; }  ///< in planning [s]
  const Navigator& navigator() const { return navigator_; }      ///< routes, events, replans
  /// The cooperative planner (null without an arm): its options, its margin function.
  CooperativePlanner* cooperative() { return cooperative_.get(); }
  /// Every event: the navigator's and the supervisor's, by time (stable).
  std::vector<NavigationEvent> events() const;

 private:
  void sense(const SupervisorInput& in);
  void goalTask(const SupervisorInput& in, SupervisorCommand* cmd);
  void plan(const SupervisorInput& in, SupervisorCommand* cmd);
  void armPlanner(const SupervisorInput& in, SupervisorCommand* cmd);
  void govern(const SupervisorInput& in, SupervisorCommand* cmd);
  double knownClearance(const Pose2& pose, double t) const;
  void event(double t, const std::string& kind, const std::string& detail);

  const Scene& scene_;
  Scene known_;  // the map: moving obstacles are known only through the sonar
  NavigationSupervisorOptions options_;
  UltrasonicRing ring_;
  Navigator navigator_;
  const SupervisedArm* arm_;
  std::unique_ptr<CooperativePlanner> cooperative_;
  UltrasonicScan scan_;
  BandObstacles obstacles_;
  double tolerance_;  // echoes the map explains within this are left to the map [m]
  double last_valid_scan_ = 0.0;
  bool sensor_invalid_ = false;
  CooperativeStep step_;
  SupervisorOutcome outcome_ = SupervisorOutcome::kRunning;
  std::string message_;
  bool reached_goal_ = false;
  double time_to_goal_ = std::numeric_limits<double>::quiet_NaN();
  bool task_phase_ = false;
  SupervisedTask task_;
  double arm_min_clearance_ = std::numeric_limits<double>::infinity();
  double artificial_force_max_ = 0.0;
  double planned_force_max_ = 0.0;
  Eigen::VectorXd artificial_force_joint_max_;
  Eigen::VectorXd f_art_;  // the last F_art fed to the arm controller
  double f_art_t_ = std::numeric_limits<double>::quiet_NaN();
  long force_limited_ticks_ = 0;
  long planner_cycles_ = 0;
  Polygon footprint_;
  long safety_stops_ = 0;
  struct Echo {
    double t;
    Eigen::Vector2d p;
  };
  std::vector<Echo> echo_memory_;    // the unknown echoes of the last echo_memory seconds
  double safety_held_since_ = -1.0;  // when the governor's present stop began (< 0: none)
  double planner_wall_s_ = 0.0;
  std::vector<NavigationEvent> events_;  // the supervisor's own
};

/// The footprint's clearance and contacts along a run, recorded at each
/// instant of the truth (moving obstacles where they are then).
struct FootprintMetrics {
  int collisions = 0;  ///< recorded instants in contact with an obstacle
  double min_clearance = std::numeric_limits<double>::infinity();  ///< [m]
  /// The true clearance of `footprint_B` at `pose` and time t [m], counted.
  double record(const Scene& scene, const Polygon& footprint_B, const Pose2& pose, double t);
};

/// A kinematic differential-drive platform: the commanded (v, omega) is
/// followed exactly (the planners limit accelerations themselves).
struct KinematicRunOptions {
  double dt = 0.05;      ///< planning and integration step [s], > 0
  double t_max = 300.0;  ///< stop here [s], > 0
  UltrasonicOptions sonar;
  void validate() const;
};

/// One sample of a kinematic navigation run (RunKinematic).
struct KinematicSample {
  double t;
  Pose2 pose;
  double v, omega, clearance;
  LocalOutput out;
};

/// A navigation run on a kinematic platform (RunKinematic): samples, events, routes and its
/// outcome.
struct KinematicRun {
  Navigator::State final_state = Navigator::State::kIdle;
  std::vector<KinematicSample> samples;
  std::vector<NavigationEvent> events;
  std::vector<RoadmapQuery> routes;
  int collisions = 0;          ///< samples in contact with any obstacle
  double min_clearance = 0.0;  ///< true clearance, moving obstacles included [m]
  double path_length = 0.0;    ///< [m]
  double time = 0.0;           ///< when it stopped [s]
  bool reached_goal = false;
};

/// Runs the navigator on a kinematic platform from start to goal (the
/// first route through the roadmap nodes `via`, if given).
KinematicRun RunKinematic(Roadmap* roadmap, const Scene& scene, LocalPlanner* planner,
                          const NavigatorOptions& nav, const KinematicRunOptions& options,
                          const Pose2& start, const Pose2& goal, const std::vector<int>& via = {});

/// The platform's frame in W for a pose (z = 0).
Eigen::Isometry3d PlatformFrame(const Pose2& pose);

}  // namespace mobman

#endif  // MOBMAN_PLANNING_NAVIGATION_SUPERVISOR_H_
