#include "mobman/planning/scene.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "mobman/model/errors.h"
#include "mobman/model/format.h"
#include "mobman/model/input_limits.h"

namespace mobman {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

std::pair<Eigen::Vector2d, Eigen::Vector2d> BoundingBox(const StaticObstacle& o) {
  if (!o.isDisc()) return BoundingBox(o.polygon);
  const Eigen::Vector2d r = Eigen::Vector2d::Constant(o.radius);
  return {o.center - r, o.center + r};
}

namespace {

// An obstacle whose bounding box is farther than the nearest one found so
// far is skipped (BoxDistance, kBoxSlack).

// Interior distance of the footprint to the bounds' walls (0 if it pokes out).
Clearance BoundsClearance(const Scene& scene, const Polygon& footprint) {
  Clearance c;
  c.obstacle = "bounds";
  for (const auto& p : footprint) {
    const double d[4] = {p.x() - scene.bounds_min.x(), scene.bounds_max.x() - p.x(),
                         p.y() - scene.bounds_min.y(), scene.bounds_max.y() - p.y()};
    for (int k = 0; k < 4; ++k) {
      const double dist = std::max(0.0, d[k]);
      if (dist < c.distance) {
        c.distance = dist;
        c.robot_point = p;
        c.obstacle_point = p;
        if (k == 0) c.obstacle_point.x() = scene.bounds_min.x();
        if (k == 1) c.obstacle_point.x() = scene.bounds_max.x();
        if (k == 2) c.obstacle_point.y() = scene.bounds_min.y();
        if (k == 3) c.obstacle_point.y() = scene.bounds_max.y();
      }
    }
  }
  return c;
}

void Consider(Clearance* best, double dist, const Eigen::Vector2d& rp, const Eigen::Vector2d& op,
              const std::string& name) {
  if (dist < best->distance) {
    best->distance = dist;
    best->robot_point = rp;
    best->obstacle_point = op;
    best->obstacle = name;
  }
}

std::string Prefix(const std::string& source, const std::string& what) {
  return source + ": " + what;
}

}  // namespace

Pose2 MovingObstacle::poseAt(double t) const {
  if (poses.empty()) return {};
  if (poses.size() == 1) {
    Pose2 p = poses[0];
    const double dt = t - times[0];
    if (dt > 0) {
      p.x += velocity.x() * dt;
      p.y += velocity.y() * dt;
    }
    return p;
  }
  if (t <= times.front()) return poses.front();
  if (t >= times.back()) return poses.back();
  const size_t k = std::upper_bound(times.begin(), times.end(), t) - times.begin();
  const double s = (t - times[k - 1]) / (times[k] - times[k - 1]);
  const Pose2& a = poses[k - 1];
  const Pose2& b = poses[k];
  return {a.x + s * (b.x - a.x), a.y + s * (b.y - a.y),
          WrapAngle(a.theta + s * WrapAngle(b.theta - a.theta))};
}

double ArmObstacle::distance(const Eigen::Vector3d& p, Eigen::Vector3d* closest) const {
  if (kind == Kind::kBox) {
    const double c = std::cos(yaw), s = std::sin(yaw);
    const Eigen::Vector3d d = p - center;
    const Eigen::Vector3d local(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
    const Eigen::Vector3d h = 0.5 * size;
    const Eigen::Vector3d q = local.cwiseMax(-h).cwiseMin(h);
    double dist;
    Eigen::Vector3d surface = q;
    if (q == local) {  // inside: nearest face
      const Eigen::Vector3d depth = h - local.cwiseAbs();
      int axis;
      dist = -depth.minCoeff(&axis);
      surface[axis] = local[axis] >= 0 ? h[axis] : -h[axis];
    } else {
      dist = (local - q).norm();
    }
    if (closest) {
      *closest = center + Eigen::Vector3d(c * surface.x() - s * surface.y(),
                                          s * surface.x() + c * surface.y(), surface.z());
    }
    return dist;
  }
  const Eigen::Vector2d r(p.x() - center.x(), p.y() - center.y());
  const double rn = r.norm();
  const double radial = rn - radius;  // > 0 outside the mantle
  const double below = z_min - p.z(), above = p.z() - z_max;
  const double axial = std::max(below, above);  // > 0 outside the caps' slab
  const Eigen::Vector2d dir = rn > 0 ? Eigen::Vector2d(r / rn) : Eigen::Vector2d(1, 0);
  Eigen::Vector3d surface;
  double dist;
  if (radial <= 0 && axial <= 0) {  // inside
    if (radial > axial) {
      dist = radial;
      surface = {center.x() + radius * dir.x(), center.y() + radius * dir.y(), p.z()};
    } else {
      dist = axial;
      surface = {p.x(), p.y(), below > above ? z_min : z_max};
    }
  } else {
    const double cr = std::min(rn, radius);
    surface = {center.x() + cr * dir.x(), center.y() + cr * dir.y(),
               std::clamp(p.z(), z_min, z_max)};
    dist = (p - surface).norm();
  }
  if (closest) *closest = surface;
  return dist;
}

Polygon Scene::movingFootprint(size_t i, double t) const {
  const MovingObstacle& m = moving.at(i);
  const Pose2 X = m.poseAt(t);
  if (!m.footprint_B.empty()) return Transform(m.footprint_B, X);
  constexpr int kSides = 16;
  const double R = m.radius / std::cos(M_PI / kSides);  // circumscribes the disc
  Polygon p;
  for (int k = 0; k < kSides; ++k) {
    const double a = 2 * M_PI * k / kSides;
    p.emplace_back(X.x + R * std::cos(a), X.y + R * std::sin(a));
  }
  return p;
}

bool Scene::staticCollision(const Polygon& footprint) const {
  for (const auto& p : footprint) {
    if ((p.array() < bounds_min.array()).any() || (p.array() > bounds_max.array()).any()) {
      return true;
    }
  }
  const auto fb = BoundingBox(footprint);
  for (const auto& o : obstacles) {
    if (BoxDistance(fb, BoundingBox(o)) > kBoxSlack) continue;  // disjoint boxes
    if (o.isDisc() ? PolygonDiscDistance(footprint, o.center, o.radius) == 0.0
                   : PolygonsIntersect(footprint, o.polygon)) {
      return true;
    }
  }
  return false;
}

bool Scene::collision(const Polygon& footprint, double t) const {
  if (staticCollision(footprint)) return true;
  for (size_t i = 0; i < moving.size(); ++i) {
    if (PolygonsIntersect(footprint, movingFootprint(i, t))) return true;
  }
  return false;
}

Clearance Scene::staticClearance(const Polygon& footprint) const {
  Clearance best = BoundsClearance(*this, footprint);
  Eigen::Vector2d rp, op;
  const auto fb = BoundingBox(footprint);
  for (const auto& o : obstacles) {
    if (BoxDistance(fb, BoundingBox(o)) > best.distance + kBoxSlack) continue;
    const double d = o.isDisc() ? PolygonDiscDistance(footprint, o.center, o.radius, &rp, &op)
                                : PolygonDistance(footprint, o.polygon, &rp, &op);
    Consider(&best, d, rp, op, o.name);
  }
  return best;
}

Clearance Scene::clearance(const Polygon& footprint, double t) const {
  Clearance best = staticClearance(footprint);
  Eigen::Vector2d rp, op;
  for (size_t i = 0; i < moving.size(); ++i) {
    const double d = PolygonDistance(footprint, movingFootprint(i, t), &rp, &op);
    Consider(&best, d, rp, op, moving[i].name);
  }
  return best;
}

double Scene::castRay(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir, double max_range,
                      double t) const {
  const Polygon walls = {
      bounds_min, {bounds_max.x(), bounds_min.y()}, bounds_max, {bounds_min.x(), bounds_max.y()}};
  double best = RayPolygon(origin, dir, walls, max_range);
  for (const auto& o : obstacles) {
    best = std::min(best, o.isDisc() ? RayCircle(origin, dir, o.center, o.radius, max_range)
                                     : RayPolygon(origin, dir, o.polygon, max_range));
  }
  for (size_t i = 0; i < moving.size(); ++i) {
    if (moving[i].footprint_B.empty()) {
      const Pose2 X = moving[i].poseAt(t);
      best = std::min(best, RayCircle(origin, dir, X.position(), moving[i].radius, max_range));
    } else {
      best = std::min(best, RayPolygon(origin, dir, movingFootprint(i, t), max_range));
    }
  }
  return best;
}

void ValidateScene(const Scene& scene, const std::string& source) {
  if (!(scene.bounds_min.array() < scene.bounds_max.array()).all() ||
      !scene.bounds_min.allFinite() || !scene.bounds_max.allFinite()) {
    throw InputError(Prefix(source,
                            "world.bounds must be finite with x_min < x_max and "
                            "y_min < y_max"));
  }
  // The planners sample and grid the world (OMPL's state space asserts on
  // bounds whose width overflows): a world of at most 10 km.
  if (!(scene.bounds_min.cwiseAbs().maxCoeff() <= limits::kMaxWorldExtent) ||
      !(scene.bounds_max.cwiseAbs().maxCoeff() <= limits::kMaxWorldExtent)) {
    throw InputError(Prefix(source, "world.bounds reach beyond +-" +
                                        FormatNumber(limits::kMaxWorldExtent) +
                                        " m (docs/reliability.md#input-limits)"));
  }
  for (const auto& [what, count, limit] :
       {std::tuple<const char*, size_t, long>{"world.obstacles", scene.obstacles.size(),
                                              limits::kMaxStaticObstacles},
        {"world.moving", scene.moving.size(), limits::kMaxMovingObstacles},
        {"world.arm_obstacles", scene.arm_obstacles.size(), limits::kMaxArmObstacles}}) {
    if (long(count) > limit) {
      throw InputError(Prefix(source, std::string(what) + " has " + std::to_string(count) +
                                          " entries, more than the limit of " +
                                          std::to_string(limit) +
                                          " (docs/reliability.md#input-limits)"));
    }
  }
  auto check_polygon = [&](const Polygon& p, const std::string& what) {
    if (p.size() < 3) {
      throw InputError(Prefix(
          source, what + " has " + std::to_string(p.size()) + " vertices, expected at least 3"));
    }
    for (const auto& v : p) {
      if (!v.allFinite()) throw InputError(Prefix(source, what + " has a non-finite vertex"));
    }
    if (std::abs(SignedArea(p)) < 1e-12) {
      throw InputError(Prefix(source, what + " has zero area"));
    }
  };
  for (const auto& o : scene.obstacles) {
    const std::string what = "obstacle '" + o.name + "'";
    if (o.isDisc()) {
      if (!o.center.allFinite()) {
        throw InputError(Prefix(source, what + ": the disc's center (" +
                                            FormatNumber(o.center.x()) + ", " +
                                            FormatNumber(o.center.y()) + ") is not finite"));
      }
      if (!(o.radius > 0) || !std::isfinite(o.radius)) {
        throw InputError(Prefix(
            source, what + ": radius " + FormatNumber(o.radius) + " must be > 0 and finite"));
      }
    } else {
      check_polygon(o.polygon, what);
    }
  }
  for (const auto& m : scene.moving) {
    const std::string what = "moving obstacle '" + m.name + "'";
    if (m.footprint_B.empty()) {
      if (!(m.radius > 0) || !std::isfinite(m.radius)) {
        throw InputError(Prefix(source, what + ": radius " + FormatNumber(m.radius) +
                                            " must be > 0 (or give a footprint polygon)"));
      }
    } else {
      check_polygon(m.footprint_B, what + " footprint");
    }
    if (m.poses.empty() || m.poses.size() != m.times.size()) {
      throw InputError(Prefix(source, what + " needs at least one waypoint (t, x, y[, theta])"));
    }
    for (size_t k = 0; k < m.poses.size(); ++k) {
      if (!std::isfinite(m.times[k]) || !std::isfinite(m.poses[k].x) ||
          !std::isfinite(m.poses[k].y) || !std::isfinite(m.poses[k].theta)) {
        throw InputError(
            Prefix(source, what + " waypoint " + std::to_string(k + 1) + " is not finite"));
      }
      if (k > 0 && !(m.times[k] > m.times[k - 1])) {
        throw InputError(Prefix(source, what + " waypoint " + std::to_string(k + 1) + ": time " +
                                            FormatNumber(m.times[k]) +
                                            " must be after the previous one (" +
                                            FormatNumber(m.times[k - 1]) + ")"));
      }
    }
    if (!m.velocity.allFinite()) throw InputError(Prefix(source, what + " velocity is not finite"));
    // Its poses are written to scene.json over the run: a speed of 1.7e308
    // m/s made them infinite (null in JSON, and the figures failed).
    if (!(m.velocity.stableNorm() <= limits::kMaxObstacleSpeed)) {
      throw InputError(Prefix(source, what + " velocity " + FormatNumber(m.velocity.stableNorm()) +
                                          " m/s is beyond " +
                                          FormatNumber(limits::kMaxObstacleSpeed) +
                                          " m/s (docs/reliability.md#input-limits)"));
    }
    for (size_t k = 0; k < m.poses.size(); ++k) {
      if (!(std::max(std::abs(m.poses[k].x), std::abs(m.poses[k].y)) <= limits::kMaxWorldExtent) ||
          !(std::abs(m.poses[k].theta) <= limits::kMaxHeading)) {
        throw InputError(Prefix(source, what + " waypoint " + std::to_string(k + 1) +
                                            " is beyond +-" +
                                            FormatNumber(limits::kMaxWorldExtent) + " m or +-" +
                                            FormatNumber(limits::kMaxHeading) + " rad"));
      }
    }
    if (m.poses.size() > 1 && m.velocity.squaredNorm() > 0) {
      throw InputError(Prefix(source, what + " has both waypoints and a velocity: give one"));
    }
  }
  for (const auto& a : scene.arm_obstacles) {
    const std::string what = "arm obstacle '" + a.name + "'";
    const bool ok = a.kind == ArmObstacle::Kind::kBox
                        ? (a.size.array() > 0).all() && a.size.allFinite()
                        : a.radius > 0 && std::isfinite(a.radius) && a.z_max > a.z_min;
    if (!ok || !a.center.allFinite()) {
      throw InputError(
          Prefix(source, what + (a.kind == ArmObstacle::Kind::kBox
                                     ? ": box size must be > 0 in x, y and z"
                                     : ": cylinder needs radius > 0 and z_max > z_min")));
    }
  }
}

Polygon RectangleFootprint(double length, double width, const Eigen::Vector2d& center_B,
                           double margin) {
  const double hx = 0.5 * length + margin, hy = 0.5 * width + margin;
  return {center_B + Eigen::Vector2d(-hx, -hy), center_B + Eigen::Vector2d(hx, -hy),
          center_B + Eigen::Vector2d(hx, hy), center_B + Eigen::Vector2d(-hx, hy)};
}

double FootprintRadius(const Polygon& footprint_B) {
  double r = 0.0;
  for (const auto& p : footprint_B) r = std::max(r, p.norm());
  return r;
}

void UltrasonicOptions::validate() const {
  auto fail = [](const std::string& field, double v, const std::string& bound) {
    throw InputError("Invalid option: sonar." + field + " = " + FormatNumber(v) + ", must be " +
                     bound);
  };
  if (mount_angles.empty() && count < 1) fail("count", count, ">= 1");
  if (mount_angles.empty() && count > limits::kMaxSonarRays) {
    fail("count", count, "<= " + std::to_string(limits::kMaxSonarRays));
  }
  if (long(mount_angles.size()) > limits::kMaxSonarRays) {
    fail("mount_angles", double(mount_angles.size()),
         "at most " + std::to_string(limits::kMaxSonarRays) + " angles");
  }
  if (rays_per_beam > 64) fail("rays_per_beam", rays_per_beam, "<= 64");
  if (!(beam_width >= 0) || !(beam_width < M_PI)) fail("beam_width", beam_width, "in [0, pi)");
  if (rays_per_beam < 1) fail("rays_per_beam", rays_per_beam, ">= 1");
  if (!(max_range > 0) || !std::isfinite(max_range)) fail("max_range", max_range, "> 0");
  if (!(noise_sd >= 0) || !std::isfinite(noise_sd)) fail("noise_sd", noise_sd, ">= 0");
  if (!(rate > 0) || !std::isfinite(rate)) fail("rate", rate, "> 0");
  if (!(mount_radius >= 0) || !std::isfinite(mount_radius)) {
    fail("mount_radius", mount_radius, ">= 0");
  }
  for (double a : mount_angles) {
    if (!std::isfinite(a)) fail("mount_angles", a, "finite");
  }
}

UltrasonicRing::UltrasonicRing(UltrasonicOptions options, const Polygon& footprint_B)
    : options_(std::move(options)), rng_(options_.seed) {
  options_.validate();
  angle_B_ = options_.mount_angles;
  if (angle_B_.empty()) {
    for (int k = 0; k < options_.count; ++k)
      angle_B_.push_back(WrapAngle(2 * M_PI * k / options_.count));
  }
  for (double a : angle_B_) {
    const Eigen::Vector2d dir(std::cos(a), std::sin(a));
    if (options_.mount_radius > 0) {
      mount_B_.push_back(options_.mount_radius * dir);
    } else {  // where the axis leaves the footprint
      double s = RayPolygon(Eigen::Vector2d::Zero(), dir, footprint_B, 1e3);
      mount_B_.push_back((std::isfinite(s) ? s : 0.0) * dir);
    }
  }
}

double UltrasonicRing::coneRange(const Scene& scene, const Pose2& X_WB, size_t k, double t) const {
  const Eigen::Vector2d origin = X_WB.toWorld(mount_B_[k]);
  const int n = options_.rays_per_beam;
  double r = kInf;
  for (int j = 0; j < n; ++j) {
    const double off = n == 1 ? 0.0 : options_.beam_width * (double(j) / (n - 1) - 0.5);
    const double a = X_WB.theta + angle_B_[k] + off;
    r = std::min(r, scene.castRay(origin, {std::cos(a), std::sin(a)}, options_.max_range, t));
  }
  return r;
}

std::vector<Eigen::Vector2d> UltrasonicRing::unknownEchoes(const UltrasonicScan& scan,
                                                           const Scene& known, const Pose2& X_WB,
                                                           double tolerance) const {
  std::vector<Eigen::Vector2d> out;
  for (size_t k = 0; k < scan.range.size() && k < angle_B_.size(); ++k) {
    if (scan.range[k] >= options_.max_range) continue;
    const double expected = std::min(coneRange(known, X_WB, k, scan.time), options_.max_range);
    if (scan.range[k] >= expected - tolerance) continue;
    const double a = X_WB.theta + angle_B_[k];
    out.push_back(X_WB.toWorld(mount_B_[k]) +
                  scan.range[k] * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return out;
}

UltrasonicScan UltrasonicRing::measure(const Scene& scene, const Pose2& X_WB, double t) {
  UltrasonicScan scan;
  scan.time = t;
  scan.mount_B = mount_B_;
  scan.angle_B = angle_B_;
  std::normal_distribution<double> noise(0.0, options_.noise_sd);
  for (size_t k = 0; k < angle_B_.size(); ++k) {
    const double r = coneRange(scene, X_WB, k, t);
    const double e = options_.noise_sd > 0 ? noise(rng_) : 0.0;  // drawn always: same sequence
    scan.range.push_back(std::isfinite(r) ? std::clamp(r + e, 0.0, options_.max_range)
                                          : options_.max_range);
  }
  markMeasured(t);
  return scan;
}

std::vector<Eigen::Vector2d> UltrasonicScan::echoPoints(const Pose2& X_WB, double max_range) const {
  std::vector<Eigen::Vector2d> out;
  for (size_t k = 0; k < range.size(); ++k) {
    if (range[k] >= max_range) continue;
    const Eigen::Vector2d origin = X_WB.toWorld(mount_B[k]);
    const double a = X_WB.theta + angle_B[k];
    out.push_back(origin + range[k] * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return out;
}

int UltrasonicScan::nearest(double max_range) const {
  int best = -1;
  for (size_t k = 0; k < range.size(); ++k) {
    if (range[k] < max_range && (best < 0 || range[k] < range[best])) best = int(k);
  }
  return best;
}

ArmProximity ArmProximityOf(const Scene& scene, const std::vector<Eigen::Vector3d>& points_W) {
  ArmProximity best;
  Eigen::Vector3d closest;
  for (size_t i = 0; i < points_W.size(); ++i) {
    for (const auto& o : scene.arm_obstacles) {
      const double d = o.distance(points_W[i], &closest);
      if (d < best.distance) {
        best.distance = d;
        best.point = int(i);
        best.point_W = points_W[i];
        best.obstacle_point_W = closest;
        best.obstacle = o.name;
      }
    }
  }
  return best;
}

}  // namespace mobman
