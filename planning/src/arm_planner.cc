#include "mobman/planning/arm_planner.h"

#include <algorithm>
#include <cmath>

#include "mobman/model/robot_description.h"

namespace mobman {

std::string DefaultArmRules() { return DataDirectory() + "/rules/arm.fll"; }

ArmControlPoints ComputeArmControlPoints(const ArmStructure& arm, const Eigen::Isometry3d& X_W_base,
                                         const Eigen::VectorXd& q, const Eigen::Vector3d& tool_B) {
  const int n = arm.n();
  if (q.size() != n) {
    throw InputError("arm control points: q has " + std::to_string(q.size()) +
                     " entries, expected " + std::to_string(n));
  }
  std::vector<Eigen::Vector3d> origin(n), axis(n);
  Eigen::Isometry3d X = X_W_base;
  for (int k = 0; k < n; ++k) {
    X = X * arm.X_parent_joint[k];
    origin[k] = X.translation();
    axis[k] = X.linear() * arm.axis[k];
    X = X * Eigen::Isometry3d(Eigen::AngleAxisd(q[k], arm.axis[k]));
  }
  ArmControlPoints cp;
  auto add = [&](const Eigen::Vector3d& p, int moved_by) {  // joints 0..moved_by move p
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3, n);
    for (int k = 0; k <= moved_by; ++k) J.col(k) = axis[k].cross(p - origin[k]);
    cp.p_W.push_back(p);
    cp.J_W.push_back(J);
  };
  for (int k = 1; k < n; ++k) add(origin[k], k - 1);
  add(X * tool_B, n - 1);
  return cp;
}

void ArmPlannerOptions::validate() const {
  auto fail = [](const std::string& f, double v, const std::string& b) {
    throw InputError("Invalid option: arm." + f + " = " + FormatNumber(v) + ", must be " + b);
  };
  if (!(d_min > 0) || !std::isfinite(d_min)) fail("d_min", d_min, "> 0 [m]");
  if (!(attraction_gain >= 0) || !std::isfinite(attraction_gain)) {
    fail("attraction_gain", attraction_gain, ">= 0 [N]");
  }
  if (!(goal_radius > 0) || !std::isfinite(goal_radius))
    fail("goal_radius", goal_radius, "> 0 [m]");
  if (!(repulsion_gain >= 0) || !std::isfinite(repulsion_gain)) {
    fail("repulsion_gain", repulsion_gain, ">= 0 [N m^2]");
  }
  if (!(influence > 0) || !std::isfinite(influence)) fail("influence", influence, "> 0 [m]");
  if (!(max_force > 0) || !std::isfinite(max_force)) fail("max_force", max_force, "> 0 [N]");
  if (!(max_torque_fraction > 0 && max_torque_fraction <= 1)) {
    fail("max_torque_fraction", max_torque_fraction, "in (0, 1]");
  }
  if (!(force_rise_time > 0) || !std::isfinite(force_rise_time)) {
    fail("force_rise_time", force_rise_time, "> 0 [s]");
  }
}

ArtificialForceLimits ArtificialForceLimitsOf(const ArmPlannerOptions& options,
                                              const std::vector<Motor>& arm_motors) {
  const int n = int(arm_motors.size());
  ArtificialForceLimits l;
  l.bound.resize(n);
  l.rate.resize(n);
  for (int j = 0; j < n; ++j) {
    const Motor& m = arm_motors[j];
    const double stall = m.gear_ratio * m.torque_constant * m.voltage_limit / m.resistance;
    l.bound[j] = options.max_torque_fraction * stall;
    l.rate[j] = l.bound[j] / options.force_rise_time;
  }
  return l;
}

Eigen::VectorXd LimitArtificialForce(const Eigen::VectorXd& f, const Eigen::VectorXd& previous,
                                     double dt, const ArtificialForceLimits& limits) {
  if (limits.bound.size() == 0) return f;
  if (limits.bound.size() != f.size() || previous.size() != f.size()) {
    throw InputError("F_art limits: " + std::to_string(limits.bound.size()) + " joints, F_art " +
                     std::to_string(f.size()) + ", previous " + std::to_string(previous.size()));
  }
  const Eigen::VectorXd step = limits.rate * std::max(dt, 0.0);
  const Eigen::VectorXd g = previous + (f - previous).cwiseMax(-step).cwiseMin(step);
  return g.cwiseMax(-limits.bound).cwiseMin(limits.bound);
}

ArmReactivePlanner::ArmReactivePlanner(ArmPlannerOptions options)
    : options_((options.validate(), std::move(options))),
      engine_(FuzzyEngine::Load(options_.rules.empty() ? DefaultArmRules() : options_.rules)) {
  const std::string file = options_.rules.empty() ? DefaultArmRules() : options_.rules;
  in_ratio_ = engine_.input("d_ratio");
  out_att_ = engine_.output("w_att");
  out_rep_ = engine_.output("w_rep");
  if (in_ratio_ < 0 || out_att_ < 0 || out_rep_ < 0 || engine_.inputs().size() != 1) {
    throw InputError("rule file '" + file +
                     "': the arm planner needs exactly the input d_ratio (d_a / d_min) and the "
                     "outputs w_att, w_rep (Section 3.1)");
  }
}

ArmPlan ArmReactivePlanner::plan(const Scene& scene, const ArmControlPoints& points,
                                 const Eigen::Vector3d& goal_W) const {
  const int n = points.J_W.empty() ? 0 : int(points.J_W[0].cols());
  ArmPlan out;
  out.f_art = Eigen::VectorXd::Zero(n);
  const ArmProximity nearest = ArmProximityOf(scene, points.p_W);
  out.d_a = nearest.distance;
  out.nearest = nearest.obstacle;
  // Fuzzy decision on d_a against d_min (the ratio saturates at the range).
  const auto& range = engine_.inputs()[in_ratio_];
  double x = std::isfinite(out.d_a) ? out.d_a / options_.d_min : range.max;
  x = std::clamp(x, range.min, range.max);
  double w[2];
  engine_.EvaluateFast(&x, w);
  out.w_att = std::clamp(w[out_att_], 0.0, 1.0);
  out.w_rep = std::clamp(w[out_rep_], 0.0, 1.0);
  auto cap = [&](Eigen::Vector3d f) {
    const double m = f.norm();
    return m > options_.max_force ? Eigen::Vector3d(f * (options_.max_force / m)) : f;
  };
  // Goal sink at the tool.
  const Eigen::Vector3d e = goal_W - points.p_W[points.tool()];
  out.goal_distance = e.norm();
  Eigen::Vector3d f_tool = Eigen::Vector3d::Zero();
  if (out.goal_distance > 1e-12) {
    f_tool = out.w_att * options_.attraction_gain *
             std::min(1.0, out.goal_distance / options_.goal_radius) * e / out.goal_distance;
  }
  std::vector<Eigen::Vector3d> forces(points.p_W.size(), Eigen::Vector3d::Zero());
  forces[points.tool()] += f_tool;
  // Obstacle sources at every control point.
  Eigen::Vector3d closest;
  for (size_t i = 0; i < points.p_W.size(); ++i) {
    for (const auto& o : scene.arm_obstacles) {
      const double d = o.distance(points.p_W[i], &closest);
      if (d >= options_.influence) continue;
      Eigen::Vector3d away = points.p_W[i] - closest;
      if (d < 0) away = -away;  // inside: push out through the nearest face
      const double r = std::max(std::abs(d), 1e-3);
      if (away.norm() < 1e-12) continue;
      forces[i] += out.w_rep * options_.repulsion_gain / (r * r) * away.normalized();
    }
  }
  for (size_t i = 0; i < forces.size(); ++i) {
    const Eigen::Vector3d f = cap(forces[i]);
    if (int(i) == points.tool()) out.force_tool_W = f;
    out.f_art += points.J_W[i].transpose() * f;
  }
  return out;
}

}  // namespace mobman
