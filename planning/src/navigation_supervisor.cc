#include "mobman/planning/navigation_supervisor.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "mobman/model/errors.h"
#include "mobman/model/format.h"
#include "mobman/model/input_limits.h"

namespace mobman {

namespace {

// A scan is used only if every reading is a range: a sensor returning
// garbage stops the platform, and the run after sensor_timeout.
bool ValidScan(const UltrasonicScan& scan, double max_range) {
  for (double r : scan.range) {
    if (!(r >= 0.0 && r <= max_range)) return false;
  }
  return true;
}

Scene KnownPart(const Scene& scene) {
  Scene known = scene;
  known.moving.clear();
  return known;
}

}  // namespace

Eigen::Isometry3d PlatformFrame(const Pose2& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << p.x, p.y, 0.0;
  X.linear() = Eigen::AngleAxisd(p.theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X;
}

NavigationSupervisor::NavigationSupervisor(Roadmap* roadmap, const Scene& scene,
                                           LocalPlanner* local, const NavigatorOptions& navigator,
                                           NavigationSupervisorOptions options,
                                           const SupervisedArm* arm,
                                           const StabilityModel* stability,
                                           const CooperativeOptions& cooperative)
    : scene_(scene),
      known_(KnownPart(scene)),
      options_(std::move(options)),
      ring_(options_.sonar, roadmap->footprint()),
      navigator_(roadmap, &known_, local, navigator),
      arm_(arm),
      // Echoes the map explains are left to the map (see unknownEchoes).
      tolerance_(3.0 * options_.sonar.noise_sd + 0.05) {
  if (!(options_.dt > 0) || !std::isfinite(options_.dt))
    throw InputError("NavigationSupervisor: dt = " + FormatNumber(options_.dt) + ", must be > 0");
  if (arm_) {
    if (!stability) throw InputError("NavigationSupervisor: an arm needs a stability model");
    cooperative_ = std::make_unique<CooperativePlanner>(*stability, cooperative, &navigator_);
  }
  task_.asked = options_.task_pose.size() > 0;
  footprint_ = roadmap->footprint();
  if (!(options_.safety_margin >= 0) || !(options_.stop_time >= 0) ||
      !(options_.safety_stall_time > 0) || !(options_.echo_memory >= 0) ||
      !(options_.obstacle_speed >= 0))
    throw InputError(
        "NavigationSupervisor: safety_margin, stop_time, echo_memory and obstacle_speed must be "
        ">= 0, safety_stall_time > 0");
}

double NavigationSupervisor::knownClearance(const Pose2& pose, double t) const {
  const Polygon fp = Transform(footprint_, pose);
  double c = known_.staticClearance(fp).distance;
  // The present scan's echoes are the memory's youngest (age 0); an older
  // one's reach grown by the obstacles' speed, signed (a disc grown over
  // the footprint is not a clearance of 0 that any move keeps).
  for (const Echo& e : echo_memory_) {
    c = std::min(c, PolygonDiscDistance(fp, e.p, 0.0) - options_.obstacle_speed * (t - e.t));
  }
  return c;
}

// The safety governor: the command held for one period (the next tick can
// stop it), at the larger of the measured and the commanded speeds (the
// platform ramps between them), then a stop in stop_time; stopped instead
// if the footprint would come within safety_margin of what the robot knows
// (the map and the sonar's echoes), closer than it is. Stopped for
// safety_stall_time: the way ahead is blocked.
void NavigationSupervisor::govern(const SupervisorInput& in, SupervisorCommand* cmd) {
  const double now = knownClearance(in.pose, in.t);
  const double v =
      std::abs(in.v) > std::abs(cmd->platform_velocity[0]) ? in.v : cmd->platform_velocity[0];
  const double w = std::abs(in.omega) > std::abs(cmd->platform_velocity[1])
                       ? in.omega
                       : cmd->platform_velocity[1];
  const double t1 = options_.dt, t2 = options_.stop_time, h = 0.025;
  // No point of the footprint travels farther along the arc than its speed
  // bound (|v| + |omega| times the farthest corner's radius) over the held
  // period and the stop's ramp (half of it, the speed falling linearly):
  // clear by more than that and the margin, the arc is safe unchecked.
  double radius = 0.0;
  for (const Eigen::Vector2d& c : footprint_) radius = std::max(radius, c.norm());
  const double travel = (std::abs(v) + std::abs(w) * radius) * (t1 + 0.5 * t2 + h);
  if (now - travel > options_.safety_margin) {
    safety_held_since_ = -1.0;
    return;
  }
  Pose2 p = in.pose;
  bool unsafe = false;
  for (double t = h; t <= t1 + t2 + 1e-9 && !unsafe; t += h) {
    const double f = t <= t1 || t2 <= 0 ? 1.0 : std::max(0.0, 1.0 - (t - t1) / t2);
    p.x += v * f * std::cos(p.theta) * h;
    p.y += v * f * std::sin(p.theta) * h;
    p.theta = WrapAngle(p.theta + w * f * h);
    const double c = knownClearance(p, in.t);
    unsafe = c < options_.safety_margin && c < now - 1e-9;
  }
  if (!unsafe) {
    safety_held_since_ = -1.0;
    return;
  }
  cmd->platform = true;
  cmd->platform_velocity.setZero();
  ++safety_stops_;
  if (safety_held_since_ < 0) {
    safety_held_since_ = in.t;
    event(in.t, "safety_stop",
          "the command would bring the footprint within safety_margin = " +
              FormatNumber(options_.safety_margin) + " m of what the robot knows (clearance " +
              FormatNumber(now, 3) + " m now)");
  } else if (in.t - safety_held_since_ > options_.safety_stall_time) {
    safety_held_since_ = -1.0;
    LocalInput li;
    li.t = in.t;
    li.pose = in.pose;
    li.v = in.v;
    li.omega = in.omega;
    navigator_.block(li, obstacles_,
                     "the safety governor stopped the platform for " +
                         FormatNumber(options_.safety_stall_time) + " s");
  }
}

void NavigationSupervisor::start(const Pose2& start, const Pose2& goal,
                                 const std::vector<int>& via) {
  scan_ = ring_.measure(scene_, start, 0.0);
  obstacles_ = BandObstacles{&known_, ring_.unknownEchoes(scan_, known_, start, tolerance_)};
  echo_memory_.clear();
  for (const Eigen::Vector2d& e : obstacles_.echoes_W) echo_memory_.push_back({0.0, e});
  navigator_.start(start, goal, 0.0, obstacles_, via);
  if (cooperative_) {
    step_.arm_target = cooperative_->options().travel_pose;
    step_.arm_mode = "travel";
  }
}

void NavigationSupervisor::event(double t, const std::string& kind, const std::string& detail) {
  events_.push_back({t, kind, "", detail});
}

void NavigationSupervisor::stop(double t, const std::string& kind, const std::string& detail) {
  event(t, kind, detail);
  outcome_ = SupervisorOutcome::kStopped;
  message_ = detail;
}

void NavigationSupervisor::sense(const SupervisorInput& in) {
  if (!ring_.due(in.t)) return;
  UltrasonicScan fresh = ring_.measure(scene_, in.pose, in.t);
  if (in.t >= options_.sonar_garbage_at) {
    const double garbage[] = {NAN, INFINITY, -1.0, 1e300};
    for (size_t k = 0; k < fresh.range.size(); ++k) fresh.range[k] = garbage[k % 4];
  }
  if (ValidScan(fresh, options_.sonar.max_range)) {
    scan_ = fresh;
    obstacles_.echoes_W = ring_.unknownEchoes(scan_, known_, in.pose, tolerance_);
    echo_memory_.erase(
        std::remove_if(echo_memory_.begin(), echo_memory_.end(),
                       [&](const Echo& e) { return e.t < in.t - options_.echo_memory; }),
        echo_memory_.end());
    for (const Eigen::Vector2d& e : obstacles_.echoes_W) echo_memory_.push_back({in.t, e});
    last_valid_scan_ = in.t;
    if (sensor_invalid_) event(in.t, "sensor_valid", "sonar readings are ranges again");
    sensor_invalid_ = false;
  } else if (!sensor_invalid_) {
    event(in.t, "sensor_invalid",
          "a sonar reading is not a range in [0, max_range] (NaN, infinite or negative): the "
          "scan is not used and the platform stops");
    sensor_invalid_ = true;
  }
}

SupervisorCommand NavigationSupervisor::tick(const SupervisorInput& in) {
  SupervisorCommand cmd;
  if (finished()) return cmd;
  sense(in);
  if (sensor_invalid_) {
    if (in.t - last_valid_scan_ > options_.sensor_timeout) {
      outcome_ = SupervisorOutcome::kSensorFailed;
      message_ = "at t = " + FormatNumber(in.t) +
                 " s: no valid sonar scan since t = " + FormatNumber(last_valid_scan_) +
                 " s (closed_loop.sensor_timeout = " + FormatNumber(options_.sensor_timeout) +
                 " s)";
      event(in.t, "sensor_failed", message_);
    } else {
      cmd.platform = true;  // stop, wait for valid readings
    }
  } else if (task_phase_) {
    goalTask(in, &cmd);
  } else {
    plan(in, &cmd);
  }
  if (!finished() && cmd.platform) govern(in, &cmd);
  return cmd;
}

void NavigationSupervisor::armPlanner(const SupervisorInput& in, SupervisorCommand* cmd) {
  if (!arm_ || !arm_->reactive) return;
  const Eigen::Isometry3d X_W_base = PlatformFrame(in.pose) * arm_->X_B_base;
  const ArmControlPoints points =
      ComputeArmControlPoints(arm_->structure, X_W_base, in.q_arm, arm_->tool_B);
  const Eigen::Vector3d goal =
      ComputeArmControlPoints(arm_->structure, X_W_base, in.q_arm_d, arm_->tool_B).p_W.back();
  const ArmPlan ap = arm_->reactive->plan(scene_, points, goal);
  // F_art within the bound and the rate the arm loop is verified for
  // (SupervisedArm::force_limits), from the last one fed to it.
  if (f_art_.size() != ap.f_art.size()) f_art_ = Eigen::VectorXd::Zero(ap.f_art.size());
  const double dt = std::isfinite(f_art_t_) ? in.t - f_art_t_ : 0.0;
  const Eigen::VectorXd f = LimitArtificialForce(ap.f_art, f_art_, dt, arm_->force_limits);
  if ((f - ap.f_art).lpNorm<Eigen::Infinity>() > 1e-12) ++force_limited_ticks_;
  f_art_ = f;
  f_art_t_ = in.t;
  cmd->f_art = true;
  cmd->artificial_force = f;
  if (std::isfinite(ap.d_a)) arm_min_clearance_ = std::min(arm_min_clearance_, ap.d_a);
  artificial_force_max_ = std::max(artificial_force_max_, f.norm());
  planned_force_max_ = std::max(planned_force_max_, ap.f_art.norm());
  if (artificial_force_joint_max_.size() != f.size())
    artificial_force_joint_max_ = Eigen::VectorXd::Zero(f.size());
  artificial_force_joint_max_ = artificial_force_joint_max_.cwiseMax(f.cwiseAbs());
}

// The goal task (Fig. 19): the platform at rest, the arm carries the
// payload to the task pose; done within task_tolerance and at rest.
void NavigationSupervisor::goalTask(const SupervisorInput& in, SupervisorCommand* cmd) {
  armPlanner(in, cmd);
  const double err = (in.q_arm - options_.task_pose).lpNorm<Eigen::Infinity>();
  const double speed = in.qd_arm.lpNorm<Eigen::Infinity>();
  task_.final_error = err;
  if (!options_.task_point.empty()) {
    const Eigen::Vector3d tool =
        ComputeArmControlPoints(arm_->structure, PlatformFrame(in.pose) * arm_->X_B_base, in.q_arm,
                                arm_->tool_B)
            .p_W.back();
    const std::vector<double>& p = options_.task_point;
    task_.tool_point_error = (tool - Eigen::Vector3d(p[0], p[1], p[2])).norm();
  }
  if (err < options_.task_tolerance && speed < 0.01) {
    task_.done = true;
    task_.time = in.t;
    event(in.t, "task_done", "the arm reached closed_loop.task_pose");
    outcome_ = SupervisorOutcome::kArrived;
  } else if (in.t - task_.started > options_.task_timeout) {
    message_ = "the goal task was not done within closed_loop.task_timeout = " +
               FormatNumber(options_.task_timeout) + " s (max |q - task_pose| " +
               FormatNumber(err, 3) + " rad)";
    event(in.t, "task_timeout", message_);
    outcome_ = SupervisorOutcome::kTaskTimeout;
  }
}

void NavigationSupervisor::plan(const SupervisorInput& in, SupervisorCommand* cmd) {
  const auto tp = std::chrono::steady_clock::now();
  LocalInput li;
  li.t = in.t;
  li.pose = in.pose;
  li.v = in.v;
  li.omega = in.omega;
  li.scan = &scan_;
  li.sonar_range = options_.sonar.max_range;
  if (cooperative_) {
    const Eigen::VectorXd& task =
        task_.asked ? options_.task_pose : cooperative_->options().travel_pose;
    step_ =
        cooperative_->step(li, obstacles_, options_.dt, in.q_arm, task, in.qd_arm, in.qdd_arm_d);
  } else {
    step_.platform = navigator_.step(li, obstacles_, options_.dt);
  }
  armPlanner(in, cmd);
  planner_wall_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - tp).count();
  ++planner_cycles_;
  const Navigator::State ns = navigator_.state();
  if (ns != Navigator::State::kArrived && ns != Navigator::State::kFailed) {
    cmd->platform = true;
    cmd->platform_velocity = Eigen::Vector2d(step_.platform.v, step_.platform.omega);
    if (cooperative_) {
      cmd->arm = true;
      cmd->arm_target = step_.arm_target;
    }
    return;
  }
  message_ = navigator_.events().empty() ? "" : navigator_.events().back().detail;
  if (ns == Navigator::State::kFailed) {
    outcome_ = SupervisorOutcome::kFailed;
    return;
  }
  reached_goal_ = true;
  time_to_goal_ = in.t;
  if (!task_.asked) {
    outcome_ = SupervisorOutcome::kArrived;
    return;
  }
  task_phase_ = true;
  task_.started = in.t;
  cmd->platform = true;  // at rest
  cmd->arm = true;
  cmd->arm_target = options_.task_pose;
  step_.arm_mode = "task";
  event(in.t, "task_started", "at the goal the arm moves the payload to closed_loop.task_pose");
}

std::vector<NavigationEvent> NavigationSupervisor::events() const {
  std::vector<NavigationEvent> all = navigator_.events();
  all.insert(all.end(), events_.begin(), events_.end());
  std::stable_sort(all.begin(), all.end(),
                   [](const NavigationEvent& a, const NavigationEvent& b) { return a.t < b.t; });
  return all;
}

double FootprintMetrics::record(const Scene& scene, const Polygon& footprint_B, const Pose2& pose,
                                double t) {
  const Polygon fp = Transform(footprint_B, pose);
  const double clearance = scene.clearance(fp, t).distance;
  if (scene.collision(fp, t)) ++collisions;
  min_clearance = std::min(min_clearance, clearance);
  return clearance;
}

void KinematicRunOptions::validate() const {
  if (!(dt > 0) || !std::isfinite(dt)) {
    throw InputError("Invalid option: run.dt = " + FormatNumber(dt) + ", must be > 0 [s]");
  }
  if (!(t_max > 0) || !(t_max <= limits::kMaxSimulatedSeconds)) {
    throw InputError("Invalid option: run.t_max = " + FormatNumber(t_max) +
                     ", must be > 0 and <= " + FormatNumber(limits::kMaxSimulatedSeconds) + " [s]");
  }
  if (!(t_max / dt <= double(limits::kMaxRecordedSamples))) {
    throw InputError("Invalid option: run.t_max / run.dt = " + FormatNumber(t_max / dt) +
                     " steps, more than the limit of " +
                     std::to_string(limits::kMaxRecordedSamples) +
                     " (docs/reliability.md#input-limits)");
  }
  sonar.validate();
}

KinematicRun RunKinematic(Roadmap* roadmap, const Scene& scene, LocalPlanner* planner,
                          const NavigatorOptions& nav_options, const KinematicRunOptions& options,
                          const Pose2& start, const Pose2& goal, const std::vector<int>& via) {
  options.validate();
  NavigationSupervisorOptions so;
  so.dt = options.dt;
  so.sonar = options.sonar;
  NavigationSupervisor sup(roadmap, scene, planner, nav_options, so);
  KinematicRun run;
  FootprintMetrics footprint;
  Pose2 pose = start;
  double v = 0.0, omega = 0.0;
  sup.start(start, goal, via);
  const int steps = int(std::ceil(options.t_max / options.dt));
  for (int k = 0; k <= steps; ++k) {
    const double t = k * options.dt;
    SupervisorInput in;
    in.t = t;
    in.pose = pose;
    in.v = v;
    in.omega = omega;
    const SupervisorCommand cmd = sup.tick(in);
    const double clearance = footprint.record(scene, roadmap->footprint(), pose, t);
    run.samples.push_back({t, pose, v, omega, clearance, sup.lastStep().platform});
    run.time = t;
    if (sup.finished()) break;
    // Exact integration of the unicycle over dt at constant (v, omega).
    v = cmd.platform_velocity[0];
    omega = cmd.platform_velocity[1];
    const double dth = omega * options.dt;
    if (std::abs(dth) < 1e-9) {
      pose.x += v * options.dt * std::cos(pose.theta);
      pose.y += v * options.dt * std::sin(pose.theta);
    } else {
      const double r = v / omega;
      pose.x += r * (std::sin(pose.theta + dth) - std::sin(pose.theta));
      pose.y -= r * (std::cos(pose.theta + dth) - std::cos(pose.theta));
    }
    pose.theta = WrapAngle(pose.theta + dth);
    run.path_length += std::abs(v) * options.dt;
  }
  run.collisions = footprint.collisions;
  run.min_clearance = footprint.min_clearance;
  const Navigator& nav = sup.navigator();
  run.final_state = nav.state();
  run.reached_goal = nav.state() == Navigator::State::kArrived;
  run.events = sup.events();
  run.routes = nav.routes();
  return run;
}

}  // namespace mobman
