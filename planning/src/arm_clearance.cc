#include "mobman/planning/arm_clearance.h"

#include <algorithm>
#include <cmath>

#include "mobman/model/errors.h"
#include "mobman/planning/arm_planner.h"

namespace mobman {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The obstacle's horizontal footprint seen from c: the nearest and the
// farthest distance of its points from c (0 nearest when c is above it),
// and its vertical slab.
struct Footprint {
  double nearest = 0.0, farthest = 0.0, z_low = 0.0, z_high = 0.0;
};

Footprint FootprintFrom(const ArmObstacle& o, const Eigen::Vector2d& c) {
  Footprint f;
  if (o.kind == ArmObstacle::Kind::kBox) {
    const double cy = std::cos(o.yaw), sy = std::sin(o.yaw);
    const Eigen::Vector2d d(c.x() - o.center.x(), c.y() - o.center.y());
    const Eigen::Vector2d local(cy * d.x() + sy * d.y(), -sy * d.x() + cy * d.y());
    const Eigen::Vector2d h = 0.5 * o.size.head<2>();
    f.nearest = (local - local.cwiseMax(-h).cwiseMin(h)).norm();
    f.farthest = (local.cwiseAbs() + h).norm();
    f.z_low = o.center.z() - 0.5 * o.size.z();
    f.z_high = o.center.z() + 0.5 * o.size.z();
  } else {
    const double r = (c - o.center.head<2>()).norm();
    f.nearest = std::max(0.0, r - o.radius);
    f.farthest = r + o.radius;
    f.z_low = o.z_min;
    f.z_high = o.z_max;
  }
  return f;
}

// The frames of the arm's links in B at q (link k: after joint k's turn).
std::vector<Eigen::Isometry3d> LinkFrames(const ArmGeometry& arm, const Eigen::VectorXd& q) {
  const ArmStructure& s = arm.structure;
  std::vector<Eigen::Isometry3d> frames;
  Eigen::Isometry3d X = arm.X_B_base;
  for (int k = 0; k < s.n(); ++k) {
    X = X * s.X_parent_joint[k] * Eigen::Isometry3d(Eigen::AngleAxisd(q[k], s.axis[k]));
    frames.push_back(X);
  }
  return frames;
}

// Points along a segment, `spacing` apart or closer, both ends included.
template <typename F>
void AlongSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double spacing, F&& f) {
  const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing)));
  for (int i = 0; i <= steps; ++i) f(a + (b - a) * (double(i) / steps));
}

}  // namespace

std::vector<LinkSolid> ArmSolidsFromDescription(const RobotDescription& robot,
                                                const ArmStructure& arm) {
  std::vector<LinkSolid> solids;
  for (const Link& l : robot.links) {
    if (!l.has_cylinder) continue;
    // Up the fixed joints to an arm link or the arm base.
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    std::string at = l.name;
    int link = -2;
    for (size_t guard = 0; guard <= robot.joints.size() && link == -2; ++guard) {
      const auto k = std::find(arm.link_names.begin(), arm.link_names.end(), at);
      if (k != arm.link_names.end()) {
        link = int(k - arm.link_names.begin());
      } else if (at == robot.arm_base_link) {
        link = -1;
      } else {
        const auto j = std::find_if(robot.joints.begin(), robot.joints.end(),
                                    [&](const Joint& c) { return c.child == at; });
        if (j == robot.joints.end() || j->type != JointType::kFixed) break;
        X = j->origin * X;
        at = j->parent;
      }
    }
    if (link == -2) continue;  // not on the arm (the platform, the wheels)
    const Eigen::Isometry3d C = X * l.cylinder_pose;
    const Eigen::Vector3d half = C.linear().col(2) * (0.5 * l.cylinder_length);
    solids.push_back({link, C.translation() - half, C.translation() + half, l.cylinder_radius});
  }
  std::stable_sort(solids.begin(), solids.end(),
                   [](const LinkSolid& x, const LinkSolid& y) { return x.link < y.link; });
  return solids;
}

std::vector<Eigen::Vector3d> ArmLinkPoints(const ArmGeometry& arm, const Eigen::VectorXd& q,
                                           double spacing) {
  if (!(spacing > 0)) throw InputError("ArmLinkPoints: spacing must be > 0");
  const ArmControlPoints cp = ComputeArmControlPoints(arm.structure, arm.X_B_base, q, arm.tool_B);
  std::vector<Eigen::Vector3d> chain = {arm.X_B_base.translation()};
  chain.insert(chain.end(), cp.p_W.begin(), cp.p_W.end());
  std::vector<Eigen::Vector3d> points = {chain.front()};
  for (size_t k = 1; k < chain.size(); ++k) {
    const Eigen::Vector3d a = chain[k - 1], b = chain[k];
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing)));
    for (int i = 1; i <= steps; ++i) points.push_back(a + (b - a) * (double(i) / steps));
  }
  return points;
}

double ArmClearance(const Scene& scene, const ArmGeometry& arm, const Eigen::VectorXd& q,
                    const Pose2& pose, std::string* nearest) {
  if (scene.arm_obstacles.empty()) return kInf;
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  double best = kInf;
  const auto at = [&](const Eigen::Vector3d& p, double radius) {  // p in B
    const Eigen::Vector3d w(pose.x + c * p.x() - s * p.y(), pose.y + s * p.x() + c * p.y(), p.z());
    for (const ArmObstacle& o : scene.arm_obstacles) {
      const double d = o.distance(w) - radius;
      if (d < best) {
        best = d;
        if (nearest) *nearest = o.name;
      }
    }
  };
  if (arm.solids.empty()) {
    for (const Eigen::Vector3d& p : ArmLinkPoints(arm, q)) at(p, arm.link_radius);
    return best;
  }
  if (q.size() != arm.structure.n()) {
    throw InputError("ArmClearance: q has " + std::to_string(q.size()) + " entries, expected " +
                     std::to_string(arm.structure.n()));
  }
  const std::vector<Eigen::Isometry3d> frames = LinkFrames(arm, q);
  for (const LinkSolid& solid : arm.solids) {
    const Eigen::Isometry3d& X = solid.link < 0 ? arm.X_B_base : frames[size_t(solid.link)];
    // Points 1 cm apart: between them the capsule's surface sags by at
    // most r - sqrt(r^2 - 0.005^2), under 0.4 mm for r >= 3 cm.
    AlongSegment(X * solid.a, X * solid.b, 0.01,
                 [&](const Eigen::Vector3d& p) { at(p, solid.radius); });
  }
  if (arm.payload_radius > 0) {
    at(frames.empty() ? arm.X_B_base * arm.tool_B : frames.back() * arm.tool_B, arm.payload_radius);
  }
  return best;
}

double ArmSweptClearance(const Scene& scene, const ArmGeometry& arm, const Eigen::VectorXd& q,
                         const Eigen::Vector2d& position) {
  if (scene.arm_obstacles.empty()) return kInf;
  return ArmSweptClearance(scene, arm, ArmLinkPoints(arm, q), position);
}

double ArmSweptClearance(const Scene& scene, const ArmGeometry& arm,
                         const std::vector<Eigen::Vector3d>& points,
                         const Eigen::Vector2d& position) {
  if (scene.arm_obstacles.empty()) return kInf;
  std::vector<Footprint> feet;
  for (const ArmObstacle& o : scene.arm_obstacles) feet.push_back(FootprintFrom(o, position));
  double best = kInf;
  for (const Eigen::Vector3d& p : points) {
    const double rho = std::hypot(p.x(), p.y());
    for (const Footprint& f : feet) {
      const double gap_h = rho < f.nearest    ? f.nearest - rho
                           : rho > f.farthest ? rho - f.farthest
                                              : 0;
      const double gap_v = std::max({f.z_low - p.z(), p.z() - f.z_high, 0.0});
      best = std::min(best, std::hypot(gap_h, gap_v) - arm.link_radius);
    }
  }
  return best;
}

}  // namespace mobman
