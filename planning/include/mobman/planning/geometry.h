// Planar geometry for the planners: poses on SE(2), polygons and circles,
// their intersection, distance and ray casting. All lengths in m, angles in
// rad, everything in the world frame W unless a name says otherwise.
#ifndef MOBMAN_PLANNING_GEOMETRY_H_
#define MOBMAN_PLANNING_GEOMETRY_H_

#include <Eigen/Core>
#include <vector>

namespace mobman {

/// A platform pose: position (x, y) of the platform frame's origin and its
/// heading theta, in W.
struct Pose2 {
  double x = 0.0, y = 0.0, theta = 0.0;
  Eigen::Vector2d position() const { return {x, y}; }
  /// A point given in the platform frame, expressed in W.
  Eigen::Vector2d toWorld(const Eigen::Vector2d& p_B) const;
  /// A point given in W, expressed in the platform frame.
  Eigen::Vector2d toBody(const Eigen::Vector2d& p_W) const;
};

/// Angle wrapped to (-pi, pi].
double WrapAngle(double a);

using Polygon = std::vector<Eigen::Vector2d>;  ///< simple polygon, vertices in order

/// The polygon placed at pose X_WB (vertices given in B).
Polygon Transform(const Polygon& polygon_B, const Pose2& X_WB);

/// Axis-aligned bounding box of a polygon: (min, max).
std::pair<Eigen::Vector2d, Eigen::Vector2d> BoundingBox(const Polygon& polygon);

/// Distance between two axis-aligned boxes (min, max) (0 if they overlap):
/// a lower bound of the distance between whatever they hold, so that a
/// distance query may skip what lies in a box farther than it needs (by
/// more than kBoxSlack, the margin for rounding: the result is the same).
double BoxDistance(const std::pair<Eigen::Vector2d, Eigen::Vector2d>& a,
                   const std::pair<Eigen::Vector2d, Eigen::Vector2d>& b);
constexpr double kBoxSlack = 1e-12;  ///< [m], far below any distance compared

/// Signed area: positive for counter-clockwise vertices.
double SignedArea(const Polygon& polygon);

/// True if p is inside or on the boundary of the simple polygon.
bool PointInPolygon(const Polygon& polygon, const Eigen::Vector2d& p);

/// Distance between the closed segments ab and cd (0 if they intersect).
double SegmentSegmentDistance(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                              const Eigen::Vector2d& c, const Eigen::Vector2d& d);

/// Closest point of segment ab to p.
Eigen::Vector2d ClosestPointOnSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                      const Eigen::Vector2d& p);

/// True if the two simple polygons overlap (share any point).
bool PolygonsIntersect(const Polygon& a, const Polygon& b);

/// Euclidean distance between two simple polygons; 0 if they overlap.
/// If `a_point` and `b_point` are given, the closest points are written
/// there (when the polygons overlap, both are set to a shared point).
double PolygonDistance(const Polygon& a, const Polygon& b, Eigen::Vector2d* a_point = nullptr,
                       Eigen::Vector2d* b_point = nullptr);

/// Distance from the polygon to a disc (center, radius); 0 if they overlap.
double PolygonDiscDistance(const Polygon& polygon, const Eigen::Vector2d& center, double radius,
                           Eigen::Vector2d* polygon_point = nullptr,
                           Eigen::Vector2d* disc_point = nullptr);

/// First hit of the ray origin + s dir (dir unit, s in [0, max_range]) with
/// the polygon's edges: s, or +infinity when there is none.
double RayPolygon(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir, const Polygon& polygon,
                  double max_range);

/// First hit of the ray with a circle: s, or +infinity.
double RayCircle(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir,
                 const Eigen::Vector2d& center, double radius, double max_range);

}  // namespace mobman

#endif  // MOBMAN_PLANNING_GEOMETRY_H_
