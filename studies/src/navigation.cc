#include "navigation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <set>

#include "mobman/control/closed_loop.h"
#include "mobman/model/input_limits.h"
#include "mobman/model/nominal_model.h"
#include "mobman/model/plant.h"
#include "mobman/planning/multibody_stability.h"
#include "output.h"

namespace mobman {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Quintic segments per channel, each from the present value and its first
// two derivatives to a target reached at rest (zero first and second
// derivative) after `duration`, then held: a reference that a planner
// retargets at its rate stays C2 (a jump in a lower derivative would excite
// the controllers' fast filters at every planner tick and cost the
// integrator a burst of short steps each time: docs/navigation.md).
class QuinticShaper {
 public:
  explicit QuinticShaper(const Eigen::VectorXd& p0) : c_(Eigen::MatrixXd::Zero(p0.size(), 6)) {
    c_.col(0) = p0;
    target_ = p0;
  }
  void Retarget(double t, const Eigen::VectorXd& target, double duration) {
    Eigen::VectorXd p0, v0, a0;
    Evaluate(t, &p0, &v0, &a0);
    const Eigen::VectorXd h = target - p0;
    const double T = duration;
    // p(0) = p0, p'(0) = v0, p''(0) = a0, p(T) = target, p'(T) = p''(T) = 0.
    c_.col(0) = p0;
    c_.col(1) = v0;
    c_.col(2) = 0.5 * a0;
    c_.col(3) = (20 * h - 12 * v0 * T - 3 * a0 * T * T) / (2 * std::pow(T, 3));
    c_.col(4) = (-30 * h + 16 * v0 * T + 3 * a0 * T * T) / (2 * std::pow(T, 4));
    c_.col(5) = (12 * h - 6 * v0 * T - a0 * T * T) / (2 * std::pow(T, 5));
    t0_ = t;
    duration_ = T;
    target_ = target;
  }
  const Eigen::VectorXd& target() const { return target_; }
  void Evaluate(double t, Eigen::VectorXd* p, Eigen::VectorXd* v, Eigen::VectorXd* a) const {
    if (t - t0_ >= duration_) {
      *p = target_;
      v->setZero(p->size());
      a->setZero(p->size());
      return;
    }
    const double s = std::max(0.0, t - t0_);
    *p = c_.col(0) +
         s * (c_.col(1) + s * (c_.col(2) + s * (c_.col(3) + s * (c_.col(4) + s * c_.col(5)))));
    *v = c_.col(1) +
         s * (2 * c_.col(2) + s * (3 * c_.col(3) + s * (4 * c_.col(4) + s * 5 * c_.col(5))));
    *a = 2 * c_.col(2) + s * (6 * c_.col(3) + s * (12 * c_.col(4) + s * 20 * c_.col(5)));
  }

 private:
  Eigen::MatrixXd c_;  // coefficients of s^0..s^5 per channel
  Eigen::VectorXd target_;
  double t0_ = 0.0, duration_ = 0.0;
};

// The arm's joint reference toward the cooperative planner's target; a
// move's duration keeps the peak joint speed (1.875 |h| / T for a
// rest-to-rest quintic) under max_speed.
class ArmShaper {
 public:
  ArmShaper(const Eigen::VectorXd& q0, double max_speed, double min_time)
      : q_(q0), max_speed_(max_speed), min_time_(min_time) {}
  void Retarget(double t, const Eigen::VectorXd& target) {
    // 1e-9 rad: a target the planner repeats is not a new move.
    if ((target - q_.target()).lpNorm<Eigen::Infinity>() < 1e-9) return;
    Eigen::VectorXd p0, v0, a0;
    q_.Evaluate(t, &p0, &v0, &a0);
    const double h = (target - p0).lpNorm<Eigen::Infinity>();
    q_.Retarget(t, target, std::max(min_time_, 1.875 * h / max_speed_));
  }
  void Evaluate(double t, Eigen::VectorXd* q, Eigen::VectorXd* qd, Eigen::VectorXd* qdd) const {
    q_.Evaluate(t, q, qd, qdd);
  }

 private:
  QuinticShaper q_;
  double max_speed_, min_time_;
};

// The platform's velocity reference [v_d, omega_d]: the planner's command
// reached in `ramp` seconds (C2 in v_d, so dv_d/dt of the feedforward is C1).
class VelocityShaper {
 public:
  explicit VelocityShaper(double ramp) : v_(Eigen::VectorXd::Zero(2)), ramp_(ramp) {}
  void Retarget(double t, const Eigen::Vector2d& command) {
    if ((command - Eigen::Vector2d(v_.target())).lpNorm<Eigen::Infinity>() < 1e-12) return;
    v_.Retarget(t, command, ramp_);
  }
  void Evaluate(double t, Eigen::Vector2d* v, Eigen::Vector2d* vdot) const {
    Eigen::VectorXd p, d, dd;
    v_.Evaluate(t, &p, &d, &dd);
    *v = p;
    *vdot = d;
  }

 private:
  QuinticShaper v_;
  double ramp_;
};

Eigen::VectorXd Vec(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), Eigen::Index(v.size()));
}

// The payload's point in the last link's frame (the tool point of the arm's
// control points), as the arm planner takes it.
Eigen::Vector3d ToolPoint(const RobotDescription& robot, const ArmStructure& arm) {
  return robot.payload.link == arm.link_names.back() ? robot.payload.position
                                                     : Eigen::Vector3d::Zero();
}

Eigen::Isometry3d PlatformFrame(const Pose2& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << p.x, p.y, 0.0;
  X.linear() = Eigen::AngleAxisd(p.theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X;
}

}  // namespace

std::vector<std::string> TrajectoryColumns(const std::vector<std::string>& joints,
                                           const std::vector<std::string>& motors) {
  std::vector<std::string> c = {"t", "x", "y", "theta", "v", "omega", "v_d", "omega_d"};
  for (const auto& j : joints) c.push_back(j);
  for (const auto& j : joints) c.push_back(j + "_d");
  for (const auto& m : motors) c.push_back("i_" + m);
  for (const auto& m : motors) c.push_back("u_" + m);
  for (const char* k : {"zmp_margin", "clearance", "track_v", "track_omega"}) c.push_back(k);
  for (const auto& j : joints) c.push_back("track_" + j);
  for (const char* k : {"weight_norm_arm", "weight_norm_platform", "d_v", "e_v", "q_s", "F_v",
                        "X_G", "arm_travel"}) {
    c.push_back(k);
  }
  return c;
}

std::vector<double> TrajectoryRow(const NavigationSample& s) {
  std::vector<double> r = {s.t, s.pose.x, s.pose.y, s.pose.theta, s.v, s.omega, s.v_d, s.omega_d};
  for (int i = 0; i < s.q_arm.size(); ++i) r.push_back(s.q_arm[i]);
  for (int i = 0; i < s.q_arm_d.size(); ++i) r.push_back(s.q_arm_d[i]);
  for (int i = 0; i < s.currents.size(); ++i) r.push_back(s.currents[i]);
  for (int i = 0; i < s.voltages.size(); ++i) r.push_back(s.voltages[i]);
  r.push_back(s.zmp_margin);
  r.push_back(s.clearance);
  r.push_back(s.v_d - s.v);
  r.push_back(s.omega_d - s.omega);
  for (int i = 0; i < s.q_arm.size(); ++i) r.push_back(s.q_arm_d[i] - s.q_arm[i]);
  for (double v : {s.weight_arm, s.weight_platform, s.fuzzy.d_v, s.fuzzy.e_v, s.fuzzy.q_s,
                   s.fuzzy.f_v, s.fuzzy.x_g}) {
    r.push_back(v);
  }
  r.push_back(s.arm_mode == "travel" ? 0.0 : s.arm_mode == "narrow" ? 1.0 : 2.0);
  return r;
}

void CheckNavigationScenario(const Scenario& sc, const RobotDescription& robot) {
  const ClosedLoopScenario& cl = sc.closed_loop;
  try {
    std::string source;
    NavigationNominalArm(cl, robot, &source);
  } catch (const InputError& e) {
    throw InputError("scenario '" + sc.source + "': closed_loop.nominal_model: " + e.what());
  }
  const double dt = sc.run.dt;
  const long records_per_cycle = std::lround(dt / cl.record_interval);
  if (records_per_cycle < 1 ||
      std::abs(double(records_per_cycle) * cl.record_interval - dt) > 1e-9 * dt) {
    throw InputError("scenario '" + sc.source +
                     "': closed_loop.record_interval = " + FormatNumber(cl.record_interval) +
                     " must divide run.dt = " + FormatNumber(dt));
  }
  // Every recorded instant is kept for the paper checks: bounded memory.
  const double records = sc.run.t_max / cl.record_interval;
  if (!(records <= double(limits::kMaxNavigationRecords))) {
    throw InputError("scenario '" + sc.source + "': run.t_max / closed_loop.record_interval = " +
                     FormatNumber(records) + " recorded instants, more than the limit of " +
                     std::to_string(limits::kMaxNavigationRecords) +
                     " (docs/reliability.md#input-limits); record less often");
  }
  const int n = int(robot.armJoints().size());
  try {
    sc.cooperative.validate(n);
  } catch (const InputError& e) {
    throw InputError("scenario '" + sc.source + "': " + e.what());
  }
  if (!cl.task_pose.empty() && int(cl.task_pose.size()) != n) {
    throw InputError("scenario '" + sc.source + "': closed_loop.task_pose has " +
                     std::to_string(cl.task_pose.size()) + " angles, the arm has " +
                     std::to_string(n) + " joints");
  }
  // The task pose inside the arm's workspace: every angle within its joint's
  // limits (continuous joints have none).
  for (size_t i = 0; i < cl.task_pose.size(); ++i) {
    const Joint& j = robot.joint(robot.armJoints()[i]);
    if (j.type == JointType::kRevolute &&
        !(cl.task_pose[i] >= j.lower && cl.task_pose[i] <= j.upper)) {
      throw InputError("scenario '" + sc.source + "': closed_loop.task_pose[" + std::to_string(i) +
                       "] = " + FormatNumber(cl.task_pose[i]) + " rad is outside joint '" + j.name +
                       "''s limits [" + FormatNumber(j.lower) + ", " + FormatNumber(j.upper) +
                       "]: not in the arm's workspace");
    }
  }
  if (sc.arm_planner_enabled) {
    try {
      ArmReactivePlanner probe(sc.arm_planner);  // the rule file, before the run
    } catch (const InputError& e) {
      throw InputError("scenario '" + sc.source + "': arm_planner: " + e.what());
    }
  }
  // An arm obstacle may not overlap the robot at the start: the arm's
  // control points (travel pose) and the corners and centre of the platform
  // link's collision box, before the run.
  const Eigen::Isometry3d X_W_start = PlatformFrame(sc.start);
  {
    const StabilityModel stability(robot);
    const Eigen::VectorXd travel_pose =
        CooperativePlanner(stability, sc.cooperative, nullptr).options().travel_pose;
    const ArmStructure arm_structure = BuildArmStructure(robot);
    std::vector<Eigen::Vector3d> points =
        ComputeArmControlPoints(arm_structure, X_W_start * stability.armBase(), travel_pose,
                                Eigen::Vector3d::Zero())
            .p_W;
    const Link& base = robot.link(robot.platform.root_link);
    if (base.has_box) {
      const Eigen::Vector3d h = 0.5 * base.box_size;
      points.push_back(X_W_start * base.box_pose.translation());
      for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d corner((c & 1 ? 1 : -1) * h.x(), (c & 2 ? 1 : -1) * h.y(),
                                     (c & 4 ? 1 : -1) * h.z());
        points.push_back(X_W_start * (base.box_pose * corner));
      }
    }
    for (const ArmObstacle& o : sc.scene.arm_obstacles) {
      for (const Eigen::Vector3d& pt : points) {
        if (o.distance(pt, nullptr) < 0.0) {
          throw InputError("scenario '" + sc.source + "': world.arm_obstacles." + o.name +
                           " overlaps the robot at the start (query.start; the point (" +
                           FormatNumber(pt.x(), 4) + ", " + FormatNumber(pt.y(), 4) + ", " +
                           FormatNumber(pt.z(), 4) + ") m is inside it)");
        }
      }
    }
  }
}

namespace {

// A scan is used only if every reading is a range: a sensor returning
// garbage stops the platform, and the run after closed_loop.sensor_timeout.
bool ValidScan(const UltrasonicScan& scan, double max_range) {
  for (double r : scan.range) {
    if (!(r >= 0.0 && r <= max_range)) return false;
  }
  return true;
}

// Why the controllers are taken to have diverged at this sample, or "".
std::string Divergence(const ClosedLoopScenario& cl, const ClosedLoopSample& smp, int n) {
  const double e_arm = (smp.arm.q_d - smp.q.tail(n)).norm();
  const double e_v = std::abs(smp.platform.v_d[0] - smp.nu[0]);
  const double e_w = std::abs(smp.platform.v_d[1] - smp.nu[1]);
  auto beyond = [](const char* what, double e, const char* key, double limit, const char* unit) {
    return std::string(what) + " = " + FormatNumber(e, 3) + " " + unit + " exceeds closed_loop." +
           key + " = " + FormatNumber(limit) + " " + unit;
  };
  if (!(e_arm <= cl.divergence_arm_error)) {
    return beyond("the arm's tracking error |q_d - q|", e_arm, "divergence_arm_error",
                  cl.divergence_arm_error, "rad");
  }
  if (!(e_v <= cl.divergence_speed_error)) {
    return beyond("the platform's speed error |v_d - v|", e_v, "divergence_speed_error",
                  cl.divergence_speed_error, "m/s");
  }
  if (!(e_w <= cl.divergence_turn_error)) {
    return beyond("the platform's turn-rate error |omega_d - omega|", e_w, "divergence_turn_error",
                  cl.divergence_turn_error, "rad/s");
  }
  return "";
}

}  // namespace

bool ResolveTaskGoal(Scenario* sc, const RobotDescription& robot, const Polygon& footprint) {
  const ClosedLoopScenario& cl = sc->closed_loop;
  if (cl.task_point.empty()) return false;
  const StabilityModel stability(robot);
  const ArmStructure arm = BuildArmStructure(robot);
  // A task pose of the wrong size or outside the joint limits:
  // CheckNavigationScenario says so.
  if (int(cl.task_pose.size()) != arm.n()) return false;
  for (size_t i = 0; i < cl.task_pose.size(); ++i) {
    const Joint& j = robot.joint(arm.joint_names[i]);
    if (j.type == JointType::kRevolute &&
        !(cl.task_pose[i] >= j.lower && cl.task_pose[i] <= j.upper))
      return false;
  }
  // The tool point of the task pose in the platform frame B.
  const Eigen::Vector3d tool_B =
      ComputeArmControlPoints(arm, stability.armBase(), Vec(cl.task_pose), ToolPoint(robot, arm))
          .p_W.back();
  const Eigen::Vector3d task(cl.task_point[0], cl.task_point[1], cl.task_point[2]);
  const std::string where = "scenario '" + sc->source + "': closed_loop.task_point (" +
                            FormatNumber(task.x()) + ", " + FormatNumber(task.y()) + ", " +
                            FormatNumber(task.z()) + ")";
  if (std::abs(tool_B.z() - task.z()) > 0.05) {
    throw InputError(
        where + ": closed_loop.task_pose holds the payload at z = " + FormatNumber(tool_B.z(), 4) +
        " m; the platform cannot change the height, so the task point must be "
        "within 0.05 m of it (or give another task pose)");
  }
  const double c = std::cos(sc->goal.theta), s = std::sin(sc->goal.theta);
  sc->goal.x = task.x() - (c * tool_B.x() - s * tool_B.y());
  sc->goal.y = task.y() - (s * tool_B.x() + c * tool_B.y());
  if (sc->scene.staticCollision(Transform(footprint, sc->goal))) {
    throw InputError(where + ": the platform's goal that brings it there, (" +
                     FormatNumber(sc->goal.x, 4) + ", " + FormatNumber(sc->goal.y, 4) + ", " +
                     FormatNumber(sc->goal.theta, 4) +
                     "), puts the platform outside the world or into an obstacle");
  }
  return true;
}

void CheckGoalReachable(const Scenario& sc, Roadmap* map) {
  Scene known = sc.scene;  // what the map knows: no moving obstacles
  known.moving.clear();
  const std::vector<int> via = ViaNodes(sc, *map);
  const RoadmapQuery q = QueryVia(map, known, sc.start, via, sc.goal);
  if (q.solved()) return;
  std::string through;
  for (const auto& label : sc.via) through += (through.empty() ? "" : ", ") + label;
  throw InputError("scenario '" + sc.source + "': query.goal (" + FormatNumber(sc.goal.x) + ", " +
                   FormatNumber(sc.goal.y) + ", " + FormatNumber(sc.goal.theta) +
                   ") cannot be reached from query.start" +
                   (via.empty() ? std::string() : " through query.via [" + through + "]") +
                   " on the " + std::to_string(map->nodes().size()) +
                   "-node roadmap: " + q.message +
                   " (walled in, or beyond a passage the roadmap does not cross: more "
                   "roadmap.nodes can help there)");
}

RobotDescription NominalRobot(const ClosedLoopScenario& cl, const RobotDescription& robot) {
  RobotDescription r = robot;
  for (auto& link : r.links) {
    link.inertia.mass *= cl.nominal_mass_scale;
    link.inertia.inertia_com *= cl.nominal_mass_scale;
  }
  return r;
}

NominalArmModel NavigationNominalArm(const ClosedLoopScenario& cl, const RobotDescription& robot,
                                     std::string* source) {
  if (cl.nominal_model == "robot") {
    *source = "robot";
    return MakeNominalArmModel(NominalRobot(cl, robot));
  }
  *source = cl.nominal_model == "identified" ? DataDirectory() + "/models/rv-m1-identified.yaml"
                                             : cl.nominal_model;
  return LoadNominalArmModel(*source, robot);
}

NavigationResult RunNavigation(const Scenario& sc, const RobotDescription& robot, Roadmap* map,
                               const NavigationCallbacks& cb) {
  CheckNavigationScenario(sc, robot);
  const ClosedLoopScenario& cl = sc.closed_loop;
  const double dt = sc.run.dt;
  const long records_per_cycle = std::lround(dt / cl.record_interval);
  // --- the plant and its controllers (Section 4) ---
  PlantOptions po;
  po.payload_mass = cl.payload;
  Plant plant(robot, po);
  const int n = plant.numArmJoints();
  StabilityModel stability(robot);
  const CooperativeOptions& co = sc.cooperative;
  const Scene known = [&] {
    Scene k = sc.scene;  // the map: moving obstacles are known only through the sonar
    k.moving.clear();
    return k;
  }();
  std::unique_ptr<LocalPlanner> local;
  const Polygon& footprint = map->footprint();
  if (sc.planner == "dwa") {
    local = std::make_unique<DwaPlanner>(sc.dwa, sc.platform, footprint);
  } else {
    local = std::make_unique<FuzzyBandPlanner>(sc.band, sc.platform, footprint);
  }
  Navigator nav(map, &known, local.get(), sc.navigator);
  CooperativePlanner coop(stability, co, &nav);
  const Eigen::VectorXd travel = coop.options().travel_pose;
  Eigen::VectorXd task = cl.task_pose.empty() ? travel : Vec(cl.task_pose);

  ArmShaper arm_ref(travel, cl.arm_max_speed, cl.arm_min_move_time);
  VelocityShaper vel_ref(cl.velocity_ramp);
  ArmReference ar;
  ar.start = ar.goal = travel;
  ar.trajectory = [&arm_ref](double t, Eigen::VectorXd* q, Eigen::VectorXd* qd,
                             Eigen::VectorXd* qdd) { arm_ref.Evaluate(t, q, qd, qdd); };
  ArmControllerOptions ao;
  ao.law = ParseArmLaw(cl.arm_law);
  std::string nominal_source;
  const NominalArmModel nominal_arm = NavigationNominalArm(cl, robot, &nominal_source);
  const ArmController arm(nominal_arm, ao, ar, true);
  // Section 3.3: the planner's multibody stability model is the robot as
  // the controllers know it: the nominal platform and the nominal or
  // identified arm (docs/planning.md#stability-models).
  std::unique_ptr<MultibodyStabilityModel> multibody;
  try {
    multibody = std::make_unique<MultibodyStabilityModel>(
        WithStandardParameters(NominalRobot(cl, robot), nominal_arm.arm, nominal_arm.parameters));
  } catch (const InputError& e) {
    if (co.stability_model == "multibody") {
      throw InputError("scenario '" + sc.source +
                       "': cooperative.stability_model = multibody: the controllers' model (" +
                       nominal_source + ") cannot be built as a multibody system: " + e.what() +
                       "; use cooperative.stability_model: lumped");
    }
  }
  if (co.stability_model == "multibody") coop.setMarginFunction(multibody->marginFunction());

  SimTK::State s = plant.defaultState();
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(plant.numCoordinates());
  q0.head<3>() << sc.start.x, sc.start.y, sc.start.theta;
  q0.tail(n) = travel;
  plant.setConfiguration(s, q0);
  plant.system().realize(s, SimTK::Stage::Velocity);
  VelocityReference vr;
  vr.trajectory = [&vel_ref](double t, Eigen::Vector2d* v, Eigen::Vector2d* vdot) {
    vel_ref.Evaluate(t, v, vdot);
  };
  // The nominal platform of the stated values at the start, not the plant's.
  const PlatformController platform(MakeNominalPlatformModel(NominalRobot(cl, robot), q0),
                                    PlatformControllerOptions{}, vr, n);
  // Section 3.1: the arm's reactive fuzzy planner. Every planner period it
  // computes F_art (eq. 15) at the arm's control points (its goal: the tool
  // point of the arm's present reference), and the arm controller takes it
  // as a known torque, reached smoothly over the period (the loop is not
  // restarted: it stays C2).
  const ArmStructure arm_structure = BuildArmStructure(robot);
  const Eigen::Vector3d tool_B = ToolPoint(robot, arm_structure);
  std::unique_ptr<ArmReactivePlanner> arm_planner;
  if (sc.arm_planner_enabled) arm_planner = std::make_unique<ArmReactivePlanner>(sc.arm_planner);
  QuinticShaper f_art(Eigen::VectorXd::Zero(n));
  ClosedLoopOptions lo;
  if (arm_planner) {
    lo.artificial_force = [&f_art](double t) {
      Eigen::VectorXd f, fd, fdd;
      f_art.Evaluate(t, &f, &fd, &fdd);
      return f;
    };
  }
  lo.integrator.rtol = cl.rtol;
  lo.integrator.atol_q = 1e-6;
  lo.integrator.atol_u = 1e-5;
  lo.integrator.atol_z = 1e-4;
  lo.atol_controller = 1e-4;
  lo.sample_rate = cl.sample_rate;
  lo.record_interval = cl.record_interval;
  lo.stop_at_records = true;
  lo.integrator.atol_scale = plant.toleranceScales(s);
  lo.integrator.max_order = cl.max_order;
  lo.integrator.max_steps = cl.max_steps;
  lo.integrator.max_jacobian_age = cl.max_jacobian_age;
  lo.integrator.max_newton_iterations = cl.max_newton_iterations;
  lo.integrator.jacobian = cl.jacobian == "differences" ? CvodeOptions::Jacobian::kDifferences
                                                        : CvodeOptions::Jacobian::kStructured;
  // Injected faults (docs/reliability.md#fault-injection).
  lo.integrator.faults.nan_from = sc.faults.plant_nan_at;
  lo.integrator.faults.noise_from = sc.faults.step_collapse_at;
  lo.arm_voltage_reversed_from = sc.faults.arm_voltage_reversed_at;
  ClosedLoop loop(plant, &arm, &platform, lo);
  if (cb.columns) cb.columns(TrajectoryColumns(plant.armJointNames(), plant.motorNames()));
  // Start at rest holding the travel pose: the currents at the controllers'
  // first desired currents.
  Eigen::VectorXd x = loop.restingStart(s, static_cast<std::uint64_t>(cl.seed));

  // --- sensing and the planners (Section 3) ---
  UltrasonicRing ring(sc.sonar, footprint);
  const double tolerance = 3.0 * sc.sonar.noise_sd + 0.05;  // as RunKinematic
  Pose2 pose = sc.start;
  UltrasonicScan scan = ring.measure(sc.scene, pose, 0.0);
  BandObstacles obstacles{&known, ring.unknownEchoes(scan, known, pose, tolerance)};

  NavigationResult res;
  res.nominal_model = nominal_source;
  res.rotor_model = RotorModelName(robot.rotor_model);
  double sum_arm2 = 0.0, sum_platform2 = 0.0;
  double driving_time = 0.0, driving_length = 0.0;
  long tracked = 0;
  res.travel_pose = coop.options().travel_pose;
  res.narrow_pose = coop.options().narrow_pose;
  res.min_clearance = kInf;
  res.min_stability_margin = kInf;
  res.arm_min_clearance = kInf;
  nav.start(sc.start, sc.goal, 0.0, obstacles, ViaNodes(sc, *map));
  CooperativeStep step;
  step.arm_target = travel;
  step.arm_mode = "travel";
  Pose2 last_pose = pose;
  res.status = NavigationResult::Status::kTimeout;
  res.message = "run.t_max = " + FormatNumber(sc.run.t_max) + " s reached before the goal";
  long record = 0;
  bool done = false;
  bool task_phase = false;
  double task_started = 0.0;
  res.goal_task.asked = !cl.task_pose.empty();
  std::vector<NavigationEvent> loop_events;  // the study's own, merged with the navigator's
  double last_valid_scan = 0.0;
  bool sensor_invalid = false;
  auto update_f_art = [&](double t, const Pose2& p, const ClosedLoopSample& smp) {
    if (!arm_planner) return;
    const Eigen::Isometry3d X_W_base = PlatformFrame(p) * stability.armBase();
    const ArmControlPoints points =
        ComputeArmControlPoints(arm_structure, X_W_base, smp.q.tail(n), tool_B);
    const Eigen::Vector3d goal =
        ComputeArmControlPoints(arm_structure, X_W_base, smp.arm.q_d, tool_B).p_W.back();
    const ArmPlan ap = arm_planner->plan(sc.scene, points, goal);
    f_art.Retarget(t, ap.f_art, dt);
    if (std::isfinite(ap.d_a)) res.arm_min_clearance = std::min(res.arm_min_clearance, ap.d_a);
    res.artificial_force_max = std::max(res.artificial_force_max, ap.f_art.norm());
  };
  // Both stability models against the plant's truth, each given the
  // measured state and the plant's actual accelerations.
  res.stability.model = co.stability_model;
  double sum_lumped2 = 0.0, sum_multibody2 = 0.0;
  double max_lumped = 0.0, max_multibody = 0.0;
  auto compare_stability = [&](const ClosedLoopSample& smp, double truth) {
    const Eigen::VectorXd nudot = plant.forwardDynamics(*smp.state);
    StabilityQuery query;
    query.q_arm = smp.q.tail(n);
    query.qd_arm = smp.nu.tail(n);
    query.qdd_arm = nudot.tail(n);
    query.v = smp.nu[0];
    query.omega = smp.nu[1];
    query.vdot = nudot[0];
    query.omegadot = nudot[1];
    const double el = stability.evaluate(query).margin - truth;
    sum_lumped2 += el * el;
    max_lumped = std::max(max_lumped, std::abs(el));
    if (multibody) {
      const double em = multibody->evaluate(query).margin - truth;
      sum_multibody2 += em * em;
      max_multibody = std::max(max_multibody, std::abs(em));
    }
    ++res.stability.samples;
  };
  // One integration over the whole run; the recorder is called every
  // record_interval and, every run.dt, senses and plans (Section 3) and
  // retargets the controllers' references from that instant on (they stay
  // C1, so the solver is not restarted: docs/navigation.md).
  const ClosedLoopSummary sum = loop.Run(s, x, sc.run.t_max, [&](const ClosedLoopSample& smp) {
    const double t = smp.t;
    const Pose2 p{smp.q[0], smp.q[1], WrapAngle(smp.q[2])};
    for (int i = 0; i < smp.q.size(); ++i) {
      if (!std::isfinite(smp.q[i])) {
        res.status = NavigationResult::Status::kIntegratorFailed;
        res.message = "at t = " + FormatNumber(t) + " s: the plant's state is not finite";
        return false;
      }
    }
    const bool plan_now = record++ % records_per_cycle == 0;
    // Divergence of the controllers (closed_loop.divergence_*).
    const std::string diverged = Divergence(cl, smp, n);
    if (!diverged.empty()) {
      res.status = NavigationResult::Status::kControllerDiverged;
      res.message = "at t = " + FormatNumber(t) + " s: " + diverged;
      loop_events.push_back({t, "controller_diverged", "", diverged});
      done = true;
    }
    if (!done && plan_now && ring.due(t)) {
      UltrasonicScan fresh = ring.measure(sc.scene, p, t);
      if (t >= sc.faults.sonar_garbage_at) {
        const double garbage[] = {NAN, INFINITY, -1.0, 1e300};
        for (size_t k = 0; k < fresh.range.size(); ++k) fresh.range[k] = garbage[k % 4];
      }
      if (ValidScan(fresh, sc.sonar.max_range)) {
        scan = fresh;
        obstacles.echoes_W = ring.unknownEchoes(scan, known, p, tolerance);
        last_valid_scan = t;
        if (sensor_invalid) {
          loop_events.push_back({t, "sensor_valid", "", "sonar readings are ranges again"});
        }
        sensor_invalid = false;
      } else if (!sensor_invalid) {
        loop_events.push_back({t, "sensor_invalid", "",
                               "a sonar reading is not a range in [0, max_range] (NaN, infinite "
                               "or negative): the scan is not used and the platform stops"});
        sensor_invalid = true;
      }
    }
    if (!done && plan_now && sensor_invalid) {
      if (t - last_valid_scan > cl.sensor_timeout) {
        res.status = NavigationResult::Status::kSensorFailed;
        res.message = "at t = " + FormatNumber(t) +
                      " s: no valid sonar scan since t = " + FormatNumber(last_valid_scan) +
                      " s (closed_loop.sensor_timeout = " + FormatNumber(cl.sensor_timeout) + " s)";
        loop_events.push_back({t, "sensor_failed", "", res.message});
        done = true;
      } else {
        vel_ref.Retarget(t, Eigen::Vector2d::Zero());  // stop, wait for valid readings
      }
      if (cb.progress) cb.progress(t);
    } else if (!done && plan_now && task_phase) {
      // The goal task (Fig. 19): the platform at rest, the arm carries the
      // payload to the task pose; done within task_tolerance and at rest.
      update_f_art(t, p, smp);
      const double err = (smp.q.tail(n) - task).lpNorm<Eigen::Infinity>();
      const double speed = smp.nu.tail(n).lpNorm<Eigen::Infinity>();
      res.goal_task.final_error = err;
      if (!cl.task_point.empty()) {
        const Eigen::Vector3d tool =
            ComputeArmControlPoints(arm_structure, PlatformFrame(p) * stability.armBase(),
                                    smp.q.tail(n), tool_B)
                .p_W.back();
        res.goal_task.tool_point_error =
            (tool - Eigen::Vector3d(cl.task_point[0], cl.task_point[1], cl.task_point[2])).norm();
      }
      if (err < cl.task_tolerance && speed < 0.01) {
        res.goal_task.done = true;
        res.goal_task.time = t;
        loop_events.push_back({t, "task_done", "", "the arm reached closed_loop.task_pose"});
        done = true;
      } else if (t - task_started > cl.task_timeout) {
        res.message = "the goal task was not done within closed_loop.task_timeout = " +
                      FormatNumber(cl.task_timeout) + " s (max |q - task_pose| " +
                      FormatNumber(err, 3) + " rad)";
        loop_events.push_back({t, "task_timeout", "", res.message});
        done = true;
      }
      if (cb.progress) cb.progress(t);
    } else if (!done && plan_now) {
      const auto tp = std::chrono::steady_clock::now();
      LocalInput in;
      in.t = t;
      in.pose = p;
      in.v = smp.nu[0];
      in.omega = smp.nu[1];
      in.scan = &scan;
      in.sonar_range = sc.sonar.max_range;
      {
        Eigen::VectorXd q_c, qd_c, qdd_c;  // the arm's commanded accelerations
        arm_ref.Evaluate(t, &q_c, &qd_c, &qdd_c);
        step = coop.step(in, obstacles, dt, smp.q.tail(n), task, smp.nu.tail(n), qdd_c);
      }
      update_f_art(t, p, smp);
      res.planner_wall_s +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - tp).count();
      ++res.planner_cycles;
      const Navigator::State ns = nav.state();
      if (ns == Navigator::State::kArrived || ns == Navigator::State::kFailed) {
        res.status = ns == Navigator::State::kArrived ? NavigationResult::Status::kArrived
                                                      : NavigationResult::Status::kFailed;
        res.message = nav.events().empty() ? "" : nav.events().back().detail;
        if (ns == Navigator::State::kArrived) {
          res.reached_goal = true;
          res.time_to_goal = t;
        }
        if (ns == Navigator::State::kArrived && !cl.task_pose.empty()) {
          task_phase = true;
          task_started = t;
          vel_ref.Retarget(t, Eigen::Vector2d::Zero());
          arm_ref.Retarget(t, task);
          step.arm_mode = "task";
          loop_events.push_back({t, "task_started", "",
                                 "at the goal the arm moves the payload to closed_loop.task_pose"});
        } else {
          done = true;
        }
      } else {
        vel_ref.Retarget(t, Eigen::Vector2d(step.platform.v, step.platform.omega));
        arm_ref.Retarget(t, step.arm_target);
      }
      if (cb.progress) cb.progress(t);
    }
    NavigationSample ns_;
    ns_.t = t;
    ns_.pose = p;
    ns_.v = smp.nu[0];
    ns_.omega = smp.nu[1];
    ns_.v_d = smp.platform.v_d[0];
    ns_.omega_d = smp.platform.v_d[1];
    ns_.q_arm = smp.q.tail(n);
    ns_.q_arm_d = smp.arm.q_d;
    ns_.currents = smp.currents;
    ns_.voltages = smp.voltages;
    ns_.zmp_margin = plant.zmp(*smp.state).stability_margin;
    if (plan_now) compare_stability(smp, ns_.zmp_margin);
    const Polygon fp = Transform(footprint, p);
    ns_.clearance = sc.scene.clearance(fp, t).distance;
    if (sc.scene.collision(fp, t)) ++res.collisions;
    ns_.weight_arm = smp.arm.weight_norm;
    ns_.weight_platform = smp.platform.weight_norm;
    ns_.fuzzy = step.platform;
    ns_.arm_mode = step.arm_mode;
    res.min_clearance = std::min(res.min_clearance, ns_.clearance);
    res.min_stability_margin = std::min(res.min_stability_margin, ns_.zmp_margin);
    if (task_phase) {
      res.goal_task.min_stability_margin =
          std::isnan(res.goal_task.min_stability_margin)
              ? ns_.zmp_margin
              : std::min(res.goal_task.min_stability_margin, ns_.zmp_margin);
    }
    const double stride = std::hypot(p.x - last_pose.x, p.y - last_pose.y);
    res.path_length += stride;
    if (!res.reached_goal && std::abs(ns_.v) >= 0.01) {
      driving_time += cl.record_interval;
      driving_length += stride;
    }
    if (ns_.v < -0.01) res.reverse_distance += stride;
    last_pose = p;
    res.time = t;
    sum_arm2 += (ns_.q_arm_d - ns_.q_arm).squaredNorm();
    sum_platform2 += (smp.platform.v_d - smp.nu.head<2>()).squaredNorm();
    ++tracked;
    if (cb.sample) cb.sample(ns_);
    return !done;
  });
  res.statistics = sum.statistics;
  if (res.stability.samples > 0) {
    const double k = static_cast<double>(res.stability.samples);
    res.stability.lumped_max_abs = max_lumped;
    res.stability.lumped_rms = std::sqrt(sum_lumped2 / k);
    if (multibody) {
      res.stability.multibody_max_abs = max_multibody;
      res.stability.multibody_rms = std::sqrt(sum_multibody2 / k);
    }
  }
  if (tracked > 0) {
    res.arm_tracking_rms = std::sqrt(sum_arm2 / tracked);
    res.platform_tracking_rms = std::sqrt(sum_platform2 / tracked);
  }
  if (!sum.ok) {
    res.status = NavigationResult::Status::kIntegratorFailed;
    res.message = "at t = " + FormatNumber(sum.t_end) + " s: " + sum.message;
  }
  res.final_state = nav.state();
  res.events = nav.events();
  res.events.insert(res.events.end(), loop_events.begin(), loop_events.end());
  std::stable_sort(res.events.begin(), res.events.end(),
                   [](const NavigationEvent& a, const NavigationEvent& b) { return a.t < b.t; });
  res.routes = nav.routes();
  res.replans = nav.replans();
  res.route_length = nav.routeLength();
  res.mean_driving_speed = driving_time > 0 ? driving_length / driving_time : 0.0;
  if (!std::isfinite(res.min_clearance)) res.min_clearance = NAN;
  if (!std::isfinite(res.arm_min_clearance)) res.arm_min_clearance = NAN;
  if (!std::isfinite(res.min_stability_margin)) res.min_stability_margin = NAN;
  if (!res.reached_goal) res.time_to_goal = NAN;
  return res;
}

void WriteEvents(const std::string& path, const std::vector<NavigationEvent>& events) {
  AtomicFile f(path);
  f.stream() << "t,kind,node,detail\n";
  f.stream().precision(17);
  // RFC 4180: a node's label may hold commas or quotes; the detail is
  // always quoted (its quotes doubled).
  for (const auto& e : events) {
    f.stream() << e.t << ',' << CsvField(e.kind) << ',' << CsvField(e.node) << ','
               << CsvQuoted(e.detail) << '\n';
  }
  f.commit();
}

nlohmann::ordered_json SceneJson(const Scenario& s, const Polygon& footprint, const Roadmap& map,
                                 const std::vector<RoadmapQuery>& routes, double t_end) {
  using J = nlohmann::ordered_json;
  J scene = ScenarioJson(s)["world"];
  for (size_t i = 0; i < s.scene.moving.size(); ++i) {
    J poses = J::array();
    const int samples = int(std::floor(t_end / 0.5)) + 1;
    for (int k = 0; k < samples; ++k) {
      const Pose2 p = s.scene.moving[i].poseAt(0.5 * k);
      poses.push_back({0.5 * k, p.x, p.y, p.theta});
    }
    scene["moving"][i]["poses"] = poses;
  }
  J fp = J::array();
  for (const auto& v : footprint) fp.push_back({v.x(), v.y()});
  scene["robot_footprint"] = fp;
  std::set<int> used;
  std::set<std::pair<int, int>> edges;
  for (const auto& q : routes) {
    for (size_t k = 0; k < q.nodes.size(); ++k) {
      if (q.nodes[k] >= 0) used.insert(q.nodes[k]);
      if (k + 1 < q.nodes.size() && q.nodes[k] >= 0 && q.nodes[k + 1] >= 0) {
        edges.insert(std::minmax(q.nodes[k], q.nodes[k + 1]));
      }
    }
  }
  J nodes = J::array();
  for (size_t i = 0; i < map.nodes().size(); ++i) {
    const RoadmapNode& n = map.nodes()[i];
    if (n.label.empty() && !used.count(int(i))) continue;
    nodes.push_back(
        {{"index", i}, {"label", n.label}, {"pose", {n.pose.x, n.pose.y, n.pose.theta}}});
  }
  scene["roadmap_nodes"] = nodes;
  J used_edges = J::array();
  for (const auto& [a, b] : edges) {
    const int e = map.edge(a, b);
    used_edges.push_back({{"a", a}, {"b", b}, {"blocked", e >= 0 && map.edges()[e].blocked}});
  }
  scene["edges_used"] = used_edges;
  return scene;
}

const char* ToString(NavigationResult::Status status) {
  switch (status) {
    case NavigationResult::Status::kTimeout:
      return "timeout";
    case NavigationResult::Status::kArrived:
      return "arrived";
    case NavigationResult::Status::kFailed:
      return "failed";
    case NavigationResult::Status::kIntegratorFailed:
      return "integrator_failed";
    case NavigationResult::Status::kControllerDiverged:
      return "controller_diverged";
    case NavigationResult::Status::kSensorFailed:
      return "sensor_failed";
  }
  return "unknown";
}

nlohmann::ordered_json NavigationSummaryJson(const NavigationResult& r) {
  const cvode::Statistics& st = r.statistics;
  return {
      {"status", ToString(r.status)},
      {"message", r.message},
      {"navigator_state", ToString(r.final_state)},
      {"reached_goal", r.reached_goal},
      {"collisions", r.collisions},
      {"min_clearance", r.min_clearance},
      {"min_stability_margin", r.min_stability_margin},
      {"time_to_goal", r.time_to_goal},
      {"time_simulated", r.time},
      {"path_length", r.path_length},
      {"route_length", r.route_length},
      {"mean_driving_speed", r.mean_driving_speed},
      {"reverse_distance", r.reverse_distance},
      {"replans", r.replans},
      {"integrator",
       {{"steps", st.steps},
        {"rhs_evals", st.rhs_evals},
        {"rhs_evals_jacobian", st.rhs_evals_jacobian},
        {"jacobian_dynamics_evals", st.jacobian_dynamics_evals},
        {"jacobian_evals", st.jacobian_evals},
        {"newton_iterations", st.newton_iterations},
        {"newton_failures", st.newton_failures},
        {"error_test_failures", st.error_test_failures},
        {"projections", st.projections},
        {"last_step", st.last_step},
        {"last_order", st.last_order}}},
      {"planner_cycles", r.planner_cycles},
      {"nominal_model", r.nominal_model},
      {"rotor_model", r.rotor_model},
      {"arm_tracking_rms", r.arm_tracking_rms},
      {"platform_tracking_rms", r.platform_tracking_rms},
      {"arm",
       {{"min_clearance", r.arm_min_clearance}, {"artificial_force_max", r.artificial_force_max}}},
      {"stability_model", r.stability.model},
      {"stability_models_vs_plant",
       {{"samples", r.stability.samples},
        {"lumped",
         {{"max_abs_error", r.stability.lumped_max_abs}, {"rms_error", r.stability.lumped_rms}}},
        {"multibody",
         {{"max_abs_error", r.stability.multibody_max_abs},
          {"rms_error", r.stability.multibody_rms}}}}},
      {"goal_task",
       r.goal_task.asked
           ? nlohmann::ordered_json{{"done", r.goal_task.done},
                                    {"time", r.goal_task.time},
                                    {"final_error", r.goal_task.final_error},
                                    {"min_stability_margin", r.goal_task.min_stability_margin},
                                    {"tool_point_error", r.goal_task.tool_point_error}}
           : nlohmann::ordered_json(nullptr)}};
}

}  // namespace mobman
