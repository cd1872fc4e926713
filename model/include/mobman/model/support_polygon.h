// Planar geometry for the tip-over stability margin: convex hull of the
// floor contacts and the signed distance of the zero-moment point to it.
#ifndef MOBMAN_MODEL_SUPPORT_POLYGON_H_
#define MOBMAN_MODEL_SUPPORT_POLYGON_H_

#include <Eigen/Core>
#include <vector>

namespace mobman {

/// Convex hull of the points, counter-clockwise, without collinear points
/// (Andrew's monotone chain). Fewer than three distinct points: returned as is.
std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> points);

/// Signed distance of p to the boundary of a convex counter-clockwise polygon
/// (at least three vertices) [same unit as the points]: positive inside,
/// negative outside.
double SignedDistanceToConvexPolygon(const std::vector<Eigen::Vector2d>& polygon,
                                     const Eigen::Vector2d& p);

}  // namespace mobman

#endif  // MOBMAN_MODEL_SUPPORT_POLYGON_H_
