#include "mobman/planning/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mobman {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Proper or improper intersection of the closed segments ab and cd.
bool SegmentsIntersect(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                       const Eigen::Vector2d& d) {
  const double d1 = Cross(b - a, c - a), d2 = Cross(b - a, d - a);
  const double d3 = Cross(d - c, a - c), d4 = Cross(d - c, b - c);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) {
    return true;
  }
  auto on_segment = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q,
                       const Eigen::Vector2d& r) {  // r on pq, given collinear
    return std::min(p.x(), q.x()) <= r.x() && r.x() <= std::max(p.x(), q.x()) &&
           std::min(p.y(), q.y()) <= r.y() && r.y() <= std::max(p.y(), q.y());
  };
  return (d1 == 0 && on_segment(a, b, c)) || (d2 == 0 && on_segment(a, b, d)) ||
         (d3 == 0 && on_segment(c, d, a)) || (d4 == 0 && on_segment(c, d, b));
}

}  // namespace

Eigen::Vector2d Pose2::toWorld(const Eigen::Vector2d& p_B) const {
  const double c = std::cos(theta), s = std::sin(theta);
  return {x + c * p_B.x() - s * p_B.y(), y + s * p_B.x() + c * p_B.y()};
}

Eigen::Vector2d Pose2::toBody(const Eigen::Vector2d& p_W) const {
  const double c = std::cos(theta), s = std::sin(theta);
  const Eigen::Vector2d d = p_W - position();
  return {c * d.x() + s * d.y(), -s * d.x() + c * d.y()};
}

double WrapAngle(double a) {
  a = std::remainder(a, 2.0 * M_PI);
  return a <= -M_PI ? a + 2.0 * M_PI : a;
}

Polygon Transform(const Polygon& polygon_B, const Pose2& X_WB) {
  Polygon out;
  out.reserve(polygon_B.size());
  for (const auto& p : polygon_B) out.push_back(X_WB.toWorld(p));
  return out;
}

std::pair<Eigen::Vector2d, Eigen::Vector2d> BoundingBox(const Polygon& polygon) {
  Eigen::Vector2d lo(kInf, kInf), hi(-kInf, -kInf);
  for (const auto& p : polygon) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return {lo, hi};
}

double BoxDistance(const std::pair<Eigen::Vector2d, Eigen::Vector2d>& a,
                   const std::pair<Eigen::Vector2d, Eigen::Vector2d>& b) {
  const double dx = std::max({0.0, a.first.x() - b.second.x(), b.first.x() - a.second.x()});
  const double dy = std::max({0.0, a.first.y() - b.second.y(), b.first.y() - a.second.y()});
  return std::hypot(dx, dy);
}

double SignedArea(const Polygon& polygon) {
  double a = 0.0;
  for (size_t i = 0, n = polygon.size(); i < n; ++i) a += Cross(polygon[i], polygon[(i + 1) % n]);
  return 0.5 * a;
}

bool PointInPolygon(const Polygon& polygon, const Eigen::Vector2d& p) {
  bool inside = false;
  const size_t n = polygon.size();
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const auto& a = polygon[i];
    const auto& b = polygon[j];
    if (SegmentSegmentDistance(a, b, p, p) == 0.0) return true;  // on the boundary
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

Eigen::Vector2d ClosestPointOnSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                      const Eigen::Vector2d& p) {
  const Eigen::Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  if (l2 == 0.0) return a;
  const double t = std::clamp((p - a).dot(ab) / l2, 0.0, 1.0);
  return a + t * ab;
}

double SegmentSegmentDistance(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                              const Eigen::Vector2d& c, const Eigen::Vector2d& d) {
  if (SegmentsIntersect(a, b, c, d)) return 0.0;
  return std::min(
      {(ClosestPointOnSegment(a, b, c) - c).norm(), (ClosestPointOnSegment(a, b, d) - d).norm(),
       (ClosestPointOnSegment(c, d, a) - a).norm(), (ClosestPointOnSegment(c, d, b) - b).norm()});
}

bool PolygonsIntersect(const Polygon& a, const Polygon& b) {
  if (a.empty() || b.empty()) return false;
  const auto [alo, ahi] = BoundingBox(a);
  const auto [blo, bhi] = BoundingBox(b);
  if ((alo.array() > bhi.array()).any() || (blo.array() > ahi.array()).any()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    for (size_t j = 0; j < b.size(); ++j) {
      if (SegmentsIntersect(a[i], a[(i + 1) % a.size()], b[j], b[(j + 1) % b.size()])) return true;
    }
  }
  return PointInPolygon(a, b[0]) || PointInPolygon(b, a[0]);
}

double PolygonDistance(const Polygon& a, const Polygon& b, Eigen::Vector2d* a_point,
                       Eigen::Vector2d* b_point) {
  if (PolygonsIntersect(a, b)) {
    // A shared point: a vertex inside the other polygon, or an edge crossing.
    Eigen::Vector2d shared = PointInPolygon(b, a[0]) ? a[0] : b[0];
    if (!PointInPolygon(b, a[0]) && !PointInPolygon(a, b[0])) {
      for (size_t i = 0; i < a.size(); ++i) {
        for (size_t j = 0; j < b.size(); ++j) {
          const auto& p = a[i];
          const auto& q = a[(i + 1) % a.size()];
          const auto& r = b[j];
          const auto& s = b[(j + 1) % b.size()];
          if (SegmentsIntersect(p, q, r, s)) {
            const double den = Cross(q - p, s - r);
            shared = den == 0.0 ? r : Eigen::Vector2d(p + Cross(r - p, s - r) / den * (q - p));
            i = a.size();
            break;
          }
        }
      }
    }
    if (a_point) *a_point = shared;
    if (b_point) *b_point = shared;
    return 0.0;
  }
  double best = kInf;
  auto consider = [&](const Eigen::Vector2d& pa, const Eigen::Vector2d& pb) {
    const double dist = (pa - pb).norm();
    if (dist < best) {
      best = dist;
      if (a_point) *a_point = pa;
      if (b_point) *b_point = pb;
    }
  };
  for (size_t i = 0; i < a.size(); ++i) {
    const auto& p = a[i];
    const auto& q = a[(i + 1) % a.size()];
    for (size_t j = 0; j < b.size(); ++j) {
      const auto& r = b[j];
      const auto& s = b[(j + 1) % b.size()];
      consider(p, ClosestPointOnSegment(r, s, p));
      consider(ClosestPointOnSegment(p, q, r), r);
    }
  }
  return best;
}

double PolygonDiscDistance(const Polygon& polygon, const Eigen::Vector2d& center, double radius,
                           Eigen::Vector2d* polygon_point, Eigen::Vector2d* disc_point) {
  double best = kInf;
  Eigen::Vector2d closest = center;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d c =
        ClosestPointOnSegment(polygon[i], polygon[(i + 1) % polygon.size()], center);
    const double dist = (c - center).norm();
    if (dist < best) {
      best = dist;
      closest = c;
    }
  }
  if (PointInPolygon(polygon, center) || best <= radius) {
    if (polygon_point) *polygon_point = PointInPolygon(polygon, center) ? center : closest;
    if (disc_point) *disc_point = PointInPolygon(polygon, center) ? center : closest;
    return 0.0;
  }
  if (polygon_point) *polygon_point = closest;
  if (disc_point) *disc_point = center + radius * (closest - center) / best;
  return best - radius;
}

double RayPolygon(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir, const Polygon& polygon,
                  double max_range) {
  double best = kInf;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d a = polygon[i];
    const Eigen::Vector2d e = polygon[(i + 1) % polygon.size()] - a;
    const double den = Cross(dir, e);
    if (den == 0.0) continue;  // parallel: a grazing ray does not echo
    const Eigen::Vector2d w = a - origin;
    const double s = Cross(w, e) / den;    // along the ray
    const double u = Cross(w, dir) / den;  // along the edge
    if (s >= 0.0 && s <= max_range && u >= 0.0 && u <= 1.0) best = std::min(best, s);
  }
  return best;
}

double RayCircle(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir,
                 const Eigen::Vector2d& center, double radius, double max_range) {
  const Eigen::Vector2d m = origin - center;
  const double b = m.dot(dir);
  const double c = m.squaredNorm() - radius * radius;
  if (c <= 0.0) return 0.0;  // the sensor is inside the circle
  const double disc = b * b - c;
  if (disc < 0.0 || b > 0.0) return kInf;
  const double s = -b - std::sqrt(disc);
  return s <= max_range ? s : kInf;
}

}  // namespace mobman
