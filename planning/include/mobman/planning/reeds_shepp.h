// The Reeds-Shepp metric on SE(2) (Reeds and Shepp, "Optimal paths for a car
// that goes both forwards and backwards", Pacific J. Math. 145(2), 1990,
// doi:10.2140/pjm.1990.145.367): the length of the shortest path of a car
// with minimum turning radius rho that may reverse. Computed by OMPL's
// ReedsSheppStateSpace; this wrapper keeps OMPL out of the other headers.
#ifndef MOBMAN_PLANNING_REEDS_SHEPP_H_
#define MOBMAN_PLANNING_REEDS_SHEPP_H_

#include <memory>
#include <vector>

#include "mobman/planning/geometry.h"

namespace mobman {

/// A pose along a Reeds-Shepp path, with the sense of travel there.
struct PathSample {
  Pose2 pose;
  double s = 0.0;     ///< arc length from the path's start [m]
  int direction = 1;  ///< +1 forward, -1 reversing
};

/// The first piece of a Reeds-Shepp path: a turn at the minimum radius or a
/// straight line, driven forward or backward.
struct PathSegment {
  int turn = 0;         ///< +1 left (counter-clockwise), -1 right, 0 straight
  int direction = 1;    ///< +1 forward, -1 reversing
  double length = 0.0;  ///< [m]
};

/// Reeds-Shepp paths (OMPL's state space) of a car with minimum turning radius rho.
class ReedsShepp {
 public:
  /// turning_radius rho > 0 [m].
  explicit ReedsShepp(double turning_radius);
  ~ReedsShepp();
  ReedsShepp(const ReedsShepp& other);
  ReedsShepp& operator=(const ReedsShepp& other);

  double turningRadius() const { return rho_; }
  /// Length of the shortest Reeds-Shepp path from a to b [m] (a metric:
  /// symmetric, and at least the Euclidean distance of the positions).
  double distance(const Pose2& a, const Pose2& b) const;
  /// The shortest path from a to b sampled every `step` metres of arc length
  /// (both ends included).
  std::vector<PathSample> sample(const Pose2& a, const Pose2& b, double step) const;
  /// The first segment of the shortest path from a to b (length 0 if a = b).
  PathSegment firstSegment(const Pose2& a, const Pose2& b) const;
  /// How often the shortest path from a to b changes its sense of travel
  /// (0: driven forward, or backward, throughout).
  int cusps(const Pose2& a, const Pose2& b) const;
  /// The pose at fraction t in [0, 1] of the shortest path's length.
  Pose2 interpolate(const Pose2& a, const Pose2& b, double t) const;

 private:
  struct Impl;
  double rho_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mobman

#endif  // MOBMAN_PLANNING_REEDS_SHEPP_H_
