#include "mobman/planning/cooperative.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "mobman/model/support_polygon.h"
#include "mobman/planning/arm_clearance.h"

namespace mobman {

StabilityModel::StabilityModel(const RobotDescription& robot, double gravity)
    : arm_(BuildArmStructure(robot, gravity)), gravity_(gravity) {
  // Pose of every link in its carrier's frame at q = 0: the carrier is the
  // platform root (-1) or the nearest arm link above it.
  std::map<std::string, int> arm_index;
  for (int k = 0; k < arm_.n(); ++k) arm_index[arm_.link_names[k]] = k;
  std::map<std::string, const Joint*> parent_joint;
  for (const auto& j : robot.joints) parent_joint[j.child] = &j;
  arm_mass_.assign(arm_.n(), 0.0);
  arm_com_link_.assign(arm_.n(), Eigen::Vector3d::Zero());
  std::vector<Eigen::Vector3d> arm_moment(arm_.n(), Eigen::Vector3d::Zero());
  Eigen::Vector3d platform_moment = Eigen::Vector3d::Zero();
  for (const auto& link : robot.links) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();  // carrier <- link
    std::string name = link.name;
    int carrier = -1;
    while (true) {
      auto a = arm_index.find(name);
      if (a != arm_index.end()) {
        carrier = a->second;
        break;
      }
      auto p = parent_joint.find(name);
      if (p == parent_joint.end()) break;  // the root
      X = p->second->origin * X;
      name = p->second->parent;
    }
    const double m = link.inertia.mass;
    const Eigen::Vector3d c = X * link.inertia.com;
    if (carrier < 0) {
      platform_mass_ += m;
      platform_moment += m * c;
    } else {
      arm_mass_[carrier] += m;
      arm_moment[carrier] += m * c;
    }
  }
  if (robot.payload.mass > 0) {
    auto a = arm_index.find(robot.payload.link);
    if (a != arm_index.end()) {
      arm_mass_[a->second] += robot.payload.mass;
      arm_moment[a->second] += robot.payload.mass * robot.payload.position;
    }
  }
  platform_com_B_ = platform_mass_ > 0 ? Eigen::Vector3d(platform_moment / platform_mass_)
                                       : Eigen::Vector3d::Zero();
  for (int k = 0; k < arm_.n(); ++k) {
    if (arm_mass_[k] > 0) arm_com_link_[k] = arm_moment[k] / arm_mass_[k];
  }
  // The arm base's pose in the platform frame (fixed joints from the root).
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  std::string name = robot.arm_base_link;
  while (parent_joint.count(name)) {
    X = parent_joint[name]->origin * X;
    name = parent_joint[name]->parent;
  }
  X_B_base_ = X;
  // The payload's point, carried or not (a closed loop may give the mass).
  if (arm_.n() > 0 && robot.payload.link == arm_.link_names.back())
    tool_B_ = robot.payload.position;
  // Support polygon: the wheel contacts (under the wheel joints) and casters.
  std::vector<Eigen::Vector2d> contacts = robot.platform.caster_points;
  for (const auto& wheel : {robot.platform.left_wheel_joint, robot.platform.right_wheel_joint}) {
    const Eigen::Vector3d o = robot.joint(wheel).origin.translation();
    contacts.emplace_back(o.x(), o.y());
  }
  support_B_ = ConvexHull(contacts);
  for (const auto& p : support_B_) support_center_B_ += p / double(support_B_.size());
}

Eigen::Vector3d StabilityModel::centerOfMass(const Eigen::VectorXd& q) const {
  Eigen::Vector3d moment = platform_mass_ * platform_com_B_;
  double mass = platform_mass_;
  Eigen::Isometry3d X = X_B_base_;
  for (int k = 0; k < arm_.n(); ++k) {
    X = X * arm_.X_parent_joint[k] * Eigen::Isometry3d(Eigen::AngleAxisd(q[k], arm_.axis[k]));
    moment += arm_mass_[k] * (X * arm_com_link_[k]);
    mass += arm_mass_[k];
  }
  return moment / mass;
}

double StabilityModel::margin(const Eigen::VectorXd& q, const Eigen::Vector2d& a_B,
                              Eigen::Vector2d* zmp_B) const {
  const Eigen::Vector3d c = centerOfMass(q);
  const Eigen::Vector2d zmp = c.head<2>() - (c.z() / gravity_) * a_B;
  if (zmp_B) *zmp_B = zmp;
  return SignedDistanceToConvexPolygon(support_B_, zmp);
}

StabilityEstimate StabilityModel::evaluate(const StabilityQuery& query) const {
  StabilityEstimate e;
  e.margin = margin(query.q_arm, Eigen::Vector2d(query.vdot, query.v * query.omega), &e.zmp_B);
  return e;
}

double StabilityModel::normalisedStability(const Eigen::VectorXd& q, const Eigen::Vector2d& a_B,
                                           double reference) const {
  StabilityEstimate e;
  e.margin = margin(q, a_B, &e.zmp_B);
  return normalisedStability(e, reference);
}

double StabilityModel::normalisedStability(const StabilityEstimate& e, double reference) const {
  const Eigen::Vector2d& zmp = e.zmp_B;
  const double magnitude = std::clamp(1.0 - e.margin / std::max(reference, 1e-9), 0.0, 1.0);
  Eigen::Vector2d half = Eigen::Vector2d::Zero();
  for (const auto& p : support_B_) half = half.cwiseMax((p - support_center_B_).cwiseAbs());
  const Eigen::Vector2d d = zmp - support_center_B_;
  // The side that dominates relative to the polygon's half extent decides:
  // left (+y) or back (-x) is negative, as the paper's LF/BC sets.
  const bool lateral = std::abs(d.y()) / half.y() >= std::abs(d.x()) / half.x();
  const double sign = lateral ? (d.y() > 0 ? -1.0 : 1.0) : (d.x() < 0 ? -1.0 : 1.0);
  return sign * magnitude;
}

void CooperativeOptions::validate(int joints) const {
  auto fail = [](const std::string& f, const std::string& what) {
    throw InputError("Invalid option: cooperative." + f + " " + what);
  };
  if (travel_pose.size() != 0 && travel_pose.size() != joints) {
    fail("travel_pose", "has " + std::to_string(travel_pose.size()) + " angles, expected " +
                            std::to_string(joints));
  }
  if (narrow_pose.size() != 0 && narrow_pose.size() != joints) {
    fail("narrow_pose", "has " + std::to_string(narrow_pose.size()) + " angles, expected " +
                            std::to_string(joints));
  }
  if (!(waist_correction >= 0))
    fail("waist_correction", "= " + FormatNumber(waist_correction) + ", must be >= 0");
  if (!(shoulder_correction >= 0)) {
    fail("shoulder_correction", "= " + FormatNumber(shoulder_correction) + ", must be >= 0");
  }
  if (!(narrow_dv > 0 && narrow_dv < 1))
    fail("narrow_dv", "= " + FormatNumber(narrow_dv) + ", must be in (0, 1)");
  if (!(min_margin >= 0)) fail("min_margin", "= " + FormatNumber(min_margin) + ", must be >= 0");
  if (!(arm_clearance >= 0) || !std::isfinite(arm_clearance))
    fail("arm_clearance", "= " + FormatNumber(arm_clearance) + ", must be >= 0 [m]");
  if (!(arm_link_radius >= 0) || !std::isfinite(arm_link_radius))
    fail("arm_link_radius", "= " + FormatNumber(arm_link_radius) + ", must be >= 0 [m]");
  if (!(arm_lookahead >= 0) || !(arm_lookahead <= 60))
    fail("arm_lookahead", "= " + FormatNumber(arm_lookahead) + ", must be in [0, 60] [s]");
  if (!(arm_stall_time > 0) || !(arm_stall_time <= 600))
    fail("arm_stall_time", "= " + FormatNumber(arm_stall_time) + ", must be in (0, 600] [s]");
  if (!(arm_back_out >= 0) || !(arm_back_out <= 10))
    fail("arm_back_out", "= " + FormatNumber(arm_back_out) + ", must be in [0, 10] [m]");
  if (stability_model != "multibody" && stability_model != "lumped") {
    fail("stability_model", "= '" + stability_model + "', expected multibody or lumped");
  }
}

CooperativeOptions CooperativeOptions::withBuiltInPoses(int n) const {
  CooperativeOptions o = *this;
  // Built-in poses for a 5-joint arm like the RV-M1: the upper arm nearly
  // upright, the forearm folded back over it (travel); in narrow passages
  // the shoulder leans the folded arm back (narrow). Only the waist and the
  // shoulder reconfigure the arm while the platform drives, as in the
  // paper's Fig. 15: the elbow and the wrist keep their travel angles.
  if (o.travel_pose.size() == 0) {
    o.travel_pose = Eigen::VectorXd::Zero(n);
    if (n >= 3) o.travel_pose.head(3) << 0.0, 0.2, 1.2;
  }
  if (o.narrow_pose.size() == 0) {
    o.narrow_pose = o.travel_pose;
    if (n >= 2) o.narrow_pose.head(2) << 0.0, -0.2;
  }
  return o;
}

CooperativePlanner::CooperativePlanner(StabilityModel model, CooperativeOptions options,
                                       Navigator* navigator)
    : model_(std::move(model)), options_(std::move(options)), navigator_(navigator) {
  const int n = model_.arm().n();
  options_.validate(n);
  options_ = options_.withBuiltInPoses(n);
  reference_ = model_.margin(options_.travel_pose, Eigen::Vector2d::Zero());
}

void CooperativePlanner::setMarginFunction(MarginFunction f) {
  margin_ = std::move(f);
  StabilityQuery rest;
  rest.q_arm = options_.travel_pose;
  reference_ = margin_ ? margin_(rest).margin : model_.evaluate(rest).margin;
}

CooperativeStep CooperativePlanner::step(const LocalInput& in_raw, const BandObstacles& obstacles,
                                         double dt, const Eigen::VectorXd& q_arm,
                                         const Eigen::VectorXd& task_pose,
                                         const Eigen::VectorXd& qd_arm,
                                         const Eigen::VectorXd& qdd_arm) {
  CooperativeStep out;
  LocalInput in = in_raw;
  StabilityQuery query;
  query.q_arm = q_arm;
  query.qd_arm = qd_arm;
  query.qdd_arm = qdd_arm;
  auto evaluate = [&](double v, double w, double vdot, double wdot) {
    query.v = v;
    query.omega = w;
    query.vdot = vdot;
    query.omegadot = wdot;
    return margin_ ? margin_(query) : model_.evaluate(query);
  };
  // q_s: the present state, holding its speeds.
  out.q_s = model_.normalisedStability(evaluate(in.v, in.omega, 0.0, 0.0), reference_);
  in.q_s = out.q_s;
  // 1. The platform first.
  out.platform = navigator_->step(in, obstacles, dt);
  // 2. The stability constraint on its command: the acceleration it asks
  //    for (forward dv/dt, centripetal v omega) must leave the ZMP at least
  //    min_margin inside; otherwise the change of speed is scaled down.
  const double period = std::max(dt, 1e-6);
  auto predicted = [&](double v, double w) {
    return evaluate(v, w, (v - in.v) / period, (w - in.omega) / period).margin;
  };
  out.margin = predicted(out.platform.v, out.platform.omega);
  if (out.margin < options_.min_margin) {
    double lo = 0.0, hi = 1.0;  // fraction of the commanded change kept
    for (int k = 0; k < 30; ++k) {
      const double f = 0.5 * (lo + hi);
      const double v = in.v + f * (out.platform.v - in.v);
      const double w = in.omega + f * (out.platform.omega - in.omega);
      (predicted(v, w) >= options_.min_margin ? lo : hi) = f;
    }
    out.platform.v = in.v + lo * (out.platform.v - in.v);
    out.platform.omega = in.omega + lo * (out.platform.omega - in.omega);
    out.margin = predicted(out.platform.v, out.platform.omega);
    out.limited = true;
  }
  // 3. Then the arm.
  const int n = model_.arm().n();
  if (navigator_->state() == Navigator::State::kArrived) {
    out.arm_mode = "task";
    out.arm_target = task_pose.size() == n ? task_pose : options_.travel_pose;
    return out;
  }
  const bool narrow = std::abs(out.platform.d_v) < options_.narrow_dv;
  out.arm_mode = narrow ? "narrow" : "travel";
  out.arm_target = narrow ? options_.narrow_pose : options_.travel_pose;
  // X_G: RG (+1) turns the waist to the right (negative about z) to bring
  // the centre of mass back from the left; the shoulder leans the arm back
  // in by the correction's size. Only these two joints move while driving.
  const double xg = std::clamp(out.platform.x_g, -1.0, 1.0);
  if (n >= 1) out.arm_target[0] -= options_.waist_correction * xg;
  if (n >= 2) out.arm_target[1] -= options_.shoulder_correction * std::abs(xg);
  if (obstacles.scene) keepArmClear(in, obstacles, q_arm, dt, &out);
  return out;
}

namespace {

// The points a joint-space line from `from` to `to` is checked at: every
// 0.05 rad of its largest joint's motion (1.5 cm at the RV-M1's hand), at
// least the quarters.
int LineSteps(const Eigen::VectorXd& from, const Eigen::VectorXd& to) {
  return std::max(4, int(std::ceil((to - from).lpNorm<Eigen::Infinity>() / 0.05)));
}

// Where the platform's command (v, omega) takes it within `horizon`, every
// quarter second (the start included): the poses of a unicycle arc.
std::vector<Pose2> PosesAhead(const Pose2& p, double v, double w, double horizon) {
  std::vector<Pose2> out = {p};
  const int steps = static_cast<int>(std::ceil(horizon / 0.25));
  for (int k = 1; k <= steps; ++k) {
    const double t = std::min(horizon, 0.25 * k);
    const double th = p.theta + w * t;
    if (std::abs(w) < 1e-9) {
      out.push_back({p.x + v * t * std::cos(p.theta), p.y + v * t * std::sin(p.theta), th});
    } else {
      out.push_back({p.x + v / w * (std::sin(th) - std::sin(p.theta)),
                     p.y - v / w * (std::cos(th) - std::cos(p.theta)), th});
    }
  }
  return out;
}

}  // namespace

double CooperativePlanner::clearanceAhead(const Scene& scene, const Eigen::VectorXd& q,
                                          const std::vector<Pose2>& poses) const {
  const ArmGeometry g{
      model_.arm(), model_.armBase(), model_.toolPoint(), options_.arm_link_radius, {},
      0.0};  // the capsules
  double c = std::numeric_limits<double>::infinity();
  if (scene.arm_obstacles.empty()) return c;
  const std::vector<Eigen::Vector3d> points = ArmLinkPoints(g, q);
  for (const Pose2& p : poses) c = std::min(c, ArmSweptClearance(scene, g, points, p.position()));
  return c;
}

// Sections 3.1 and 3.3 with the arm's extent, kept at every planner tick:
// the platform moves only while the arm, where it is, keeps half of
// arm_clearance at every position the next period's command reaches (for
// any heading there: the command changes at every tick), and the arm moves
// only to a target that keeps arm_clearance at every position the command
// reaches within arm_lookahead, along a line (the joints' straight line that the
// reference's quintic follows) that keeps half of it where the platform is
// and goes next. If the planner's target does not, the target is the
// shoulder angle (the joint that reconfigures the arm while driving,
// Fig. 15) that does, keeps the ZMP margin and scores best: the clearest,
// up to twice the margin, then the nearest to the planner's; if none does,
// the arm stays where it is and the platform waits.
void CooperativePlanner::keepArmClear(const LocalInput& in, const BandObstacles& obstacles,
                                      const Eigen::VectorXd& q_arm, double dt,
                                      CooperativeStep* out) {
  const Scene& scene = *obstacles.scene;
  if (scene.arm_obstacles.empty()) return;
  const int n = model_.arm().n();
  if (q_arm.size() != n) return;
  const std::vector<Pose2> ahead =
      PosesAhead(in.pose, out->platform.v, out->platform.omega, options_.arm_lookahead);
  const std::vector<Pose2> far =
      PosesAhead(in.pose, out->platform.v, out->platform.omega, 2 * options_.arm_lookahead);
  const std::vector<Pose2> next =
      PosesAhead(in.pose, out->platform.v, out->platform.omega, std::max(dt, 0.25));
  const double half = 0.5 * options_.arm_clearance;
  // The target's clearance ahead, or -inf if its line is not clear here:
  // half the margin, or where the arm is already closer than that, no
  // closer than it is (an arm caught close to an obstacle may fold away).
  const double now = clearanceAhead(scene, q_arm, next);
  const double line_min = std::min(half, now) - 1e-9;
  if (back_target_.size() == n) {  // backing out for the arm, or reconfiguring after it
    backOut(in, obstacles, q_arm, out);
    return;
  }
  const auto target_clearance = [&](const Eigen::VectorXd& to) {
    const int steps = LineSteps(q_arm, to);
    for (int k = 1; k < steps; ++k) {
      if (clearanceAhead(scene, q_arm + (to - q_arm) * (double(k) / steps), next) < line_min)
        return -std::numeric_limits<double>::infinity();
    }
    return clearanceAhead(scene, to, ahead);
  };
  out->arm_clearance = target_clearance(out->arm_target);
  bool clear = out->arm_clearance >= options_.arm_clearance;
  if (clear) {
    adjusted_target_.resize(0);
  } else if (adjusted_target_.size() == n &&
             target_clearance(adjusted_target_) >= options_.arm_clearance) {
    // The last adjusted target while it stays clear: no new move each tick.
    out->arm_target = adjusted_target_;
    out->arm_clearance = target_clearance(adjusted_target_);
    out->arm_adjusted = true;
    clear = true;
  } else if (n >= 2) {
    // The candidates' score: their clearance over twice the look-ahead (so
    // that a target that the way on will make unclear loses early), up to
    // twice the margin (more is no safer), less 0.05 m per radian from the
    // planner's shoulder.
    const double far_cap = 2 * options_.arm_clearance;
    const Eigen::VectorXd best = bestShoulder(
        out->arm_target, target_clearance,
        [&](const Eigen::VectorXd& q, double) {
          return std::min(clearanceAhead(scene, q, far), far_cap);
        },
        &out->arm_clearance);
    clear = best.size() > 0;
    out->arm_target = clear ? best : q_arm;
    out->arm_adjusted = true;
    adjusted_target_ = out->arm_target;
  }
  if (!clear && startBackOut(in, obstacles, q_arm, ahead, line_min, out)) return;
  if (!clear || now < half) holdForArm(in, obstacles, out);
}

// Backing out: at this speed [m/s], at most `arm_back_out` from where it
// began (the arm's joint-space line to the other side of an obstacle
// clears within tenths of a metre: 0.1-0.2 m beside the Section 5 duct).
constexpr double kBackOutSpeed = 0.1;
// The arm is at its new target within this [rad].
constexpr double kReconfigured = 0.02;

Eigen::VectorXd CooperativePlanner::bestShoulder(
    const Eigen::VectorXd& target, const std::function<double(const Eigen::VectorXd&)>& clearance,
    const std::function<double(const Eigen::VectorXd&, double)>& score,
    double* best_clearance) const {
  const double s0 = target[1];
  const double lo = model_.arm().q_lower[1], hi = model_.arm().q_upper[1];
  double best_score = -std::numeric_limits<double>::infinity();
  Eigen::VectorXd best;
  for (double s = lo; s <= hi + 1e-9; s += 0.05) {
    Eigen::VectorXd q = target;
    q[1] = s;
    if (model_.margin(q, Eigen::Vector2d::Zero()) < options_.min_margin) continue;
    const double c = clearance(q);
    if (c < options_.arm_clearance) continue;
    // Less 0.05 m per radian from the planner's shoulder.
    const double sc = score(q, c) - 0.05 * std::abs(s - s0);
    if (sc <= best_score) continue;
    best = q;
    best_score = sc;
    *best_clearance = c;
  }
  return best;
}

bool CooperativePlanner::startBackOut(const LocalInput& in, const BandObstacles& obstacles,
                                      const Eigen::VectorXd& q_arm, const std::vector<Pose2>& ahead,
                                      double line_min, CooperativeStep* out) {
  // Beside an obstacle the arm may sit on its far side (the shoulder
  // lowered to keep under it): every straight line to a shoulder angle that
  // passes ahead crosses the obstacle where the platform stands. Away from
  // it the line is clear: the target is the best of those shoulder angles.
  if (!(options_.arm_back_out > 0.0) || !(out->platform.v > 0.0)) return false;
  const Scene& scene = *obstacles.scene;
  double c = 0.0;
  const Eigen::VectorXd best = bestShoulder(
      out->arm_target, [&](const Eigen::VectorXd& q) { return clearanceAhead(scene, q, ahead); },
      [&](const Eigen::VectorXd&, double cl) { return std::min(cl, 2 * options_.arm_clearance); },
      &c);
  if (best.size() == 0) return false;
  back_target_ = best;
  back_from_ = in.pose;
  back_line_min_ = line_min;
  reconfigure_since_ = -1.0;
  backOut(in, obstacles, q_arm, out);
  return true;
}

void CooperativePlanner::backOut(const LocalInput& in, const BandObstacles& obstacles,
                                 const Eigen::VectorXd& q_arm, CooperativeStep* out) {
  const Scene& scene = *obstacles.scene;
  out->arm_adjusted = true;
  // The line to the target clear where the platform stands: reconfigure at
  // rest, then drive on with the target as the adjusted one.
  bool line_clear = clearanceAhead(scene, back_target_, {in.pose}) >= back_line_min_;
  const int steps = LineSteps(q_arm, back_target_);
  for (int k = 1; k < steps && line_clear; ++k) {
    const Eigen::VectorXd q = q_arm + (back_target_ - q_arm) * (double(k) / steps);
    line_clear = clearanceAhead(scene, q, {in.pose}) >= back_line_min_;
  }
  if (line_clear || reconfigure_since_ >= 0) {
    if (reconfigure_since_ < 0) reconfigure_since_ = in.t;
    out->arm_target = back_target_;
    out->platform.v = 0.0;
    out->platform.omega = 0.0;
    out->limited = true;
    if ((q_arm - back_target_).lpNorm<Eigen::Infinity>() <= kReconfigured ||
        in.t - reconfigure_since_ > options_.arm_stall_time) {
      adjusted_target_ = back_target_;
      back_target_.resize(0);
    }
    return;
  }
  // Back along the heading, the arm held where it is, its links clear along
  // the way back; else (or once arm_back_out is used up) held.
  out->arm_target = q_arm;
  const std::vector<Pose2> back = PosesAhead(in.pose, -kBackOutSpeed, 0.0, 1.0);
  const bool can = (in.pose.position() - back_from_.position()).norm() < options_.arm_back_out &&
                   clearanceAhead(scene, q_arm, back) >= back_line_min_;
  if (holdForArm(in, obstacles, out) || !can) return;  // held (or, held too long, blocked)
  out->platform.v = -kBackOutSpeed;
  out->platform.omega = 0.0;
}

bool CooperativePlanner::holdForArm(const LocalInput& in, const BandObstacles& obstacles,
                                    CooperativeStep* out) {
  out->platform.v = 0.0;
  out->platform.omega = 0.0;
  out->arm_held = true;
  out->limited = true;
  // A hold that follows the last within a second continues it (a platform
  // that creeps a tick at a time is held all the same).
  if (held_since_ < 0 || in.t - last_held_ > 1.0) held_since_ = in.t;
  last_held_ = in.t;
  if (in.t - held_since_ <= options_.arm_stall_time) return false;
  // No pose of the arm passes where the platform goes: the leg is blocked
  // (the navigator goes back, or plans from here, round it).
  held_since_ = -1.0;
  back_target_.resize(0);
  navigator_->block(in, obstacles,
                    "the arm found no pose keeping cooperative.arm_clearance = " +
                        FormatNumber(options_.arm_clearance) +
                        " m from world.arm_obstacles on the way ahead for " +
                        FormatNumber(options_.arm_stall_time) + " s");
  return true;
}

Pose2 PlatformGoalForTask(const StabilityModel& model, const Eigen::Vector3d& task_W,
                          double heading, double reach) {
  // The arm base at distance `reach` behind the task point along the
  // heading; the platform origin offset from it by the base's mounting.
  const Eigen::Vector3d base_B = model.armBase().translation();
  const double c = std::cos(heading), s = std::sin(heading);
  const Eigen::Vector2d base_W(task_W.x() - reach * c, task_W.y() - reach * s);
  return {base_W.x() - (c * base_B.x() - s * base_B.y()),
          base_W.y() - (s * base_B.x() + c * base_B.y()), heading};
}

}  // namespace mobman
