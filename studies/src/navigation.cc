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
#include "mobman/planning/navigation_supervisor.h"
#include "output.h"
#include "vectors.h"

namespace mobman {

Eigen::Vector3d ArmToolPoint(const RobotDescription& robot, const ArmStructure& arm) {
  return robot.payload.link == arm.link_names.back() ? robot.payload.position
                                                     : Eigen::Vector3d::Zero();
}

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
                        "X_G", "arm_travel", "arm_clearance"}) {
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
  r.push_back(s.arm_clearance);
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
      ComputeArmControlPoints(arm, stability.armBase(), ToVector(cl.task_pose),
                              ArmToolPoint(robot, arm))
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
    case NavigationResult::Status::kCollision:
      return "collision";
    case NavigationResult::Status::kSensorFailed:
      return "sensor_failed";
  }
  return "unknown";
}

}  // namespace mobman
