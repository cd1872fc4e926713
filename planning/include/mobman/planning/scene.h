// The world the planners move in: static obstacles on the floor plan
// (polygons and discs), moving obstacles with their own footprint and a
// trajectory, 3-D obstacles for the arm (boxes and vertical cylinders), the
// platform's footprint, a ring of ultrasonic range sensors (ray casting) and
// the proximity of the arm's control points.
//
// Paper: J. B. Mbede et al., "Intelligent mobile manipulator navigation using
// adaptive neuro-fuzzy systems" (Sections 3.1-3.2: the sensed distances d_a
// of the arm and d_v of the platform).
#ifndef MOBMAN_PLANNING_SCENE_H_
#define MOBMAN_PLANNING_SCENE_H_

#include <Eigen/Core>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "mobman/planning/geometry.h"

namespace mobman {

/// A static floor-plan obstacle: a simple polygon (any orientation) or a disc.
struct StaticObstacle {
  std::string name;
  Polygon polygon;                                   ///< W, empty for a disc
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< disc centre in W [m]
  double radius = 0.0;                               ///< disc radius [m], > 0 for a disc
  bool isDisc() const { return polygon.empty(); }
};

/// Axis-aligned bounding box (min, max) of an obstacle, polygon or disc.
std::pair<Eigen::Vector2d, Eigen::Vector2d> BoundingBox(const StaticObstacle& o);

/// A moving obstacle: a footprint (polygon in its own frame, or a disc of
/// `radius` when the polygon is empty) carried along a trajectory.
struct MovingObstacle {
  std::string name;
  Polygon footprint_B;  ///< in the obstacle's frame
  double radius = 0.0;  ///< disc footprint [m] when footprint_B is empty
  /// Piecewise-linear trajectory through (t, x, y, theta), times strictly
  /// increasing; held at the first pose before and at the last after.
  /// With one waypoint and a non-zero velocity: constant velocity from it.
  std::vector<double> times;
  std::vector<Pose2> poses;
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  ///< [m/s], one-waypoint mode
  Pose2 poseAt(double t) const;
};

/// A 3-D obstacle for the arm: an upright box (centre, size, yaw about z) or
/// a vertical cylinder (centre (x, y), radius, z from z_min to z_max).
struct ArmObstacle {
  enum class Kind { kBox, kCylinder };
  std::string name;
  Kind kind = Kind::kBox;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< W [m]; cylinder: z unused
  Eigen::Vector3d size = Eigen::Vector3d::Zero();    ///< box edge lengths [m]
  double yaw = 0.0;                                  ///< box rotation about z [rad]
  double radius = 0.0, z_min = 0.0, z_max = 0.0;     ///< cylinder [m]
  /// Distance from p to the obstacle (negative inside: minus the depth) and
  /// the closest surface point.
  double distance(const Eigen::Vector3d& p, Eigen::Vector3d* closest = nullptr) const;
};

/// Closest approach of the platform to the obstacles.
struct Clearance {
  double distance = std::numeric_limits<double>::infinity();  ///< [m], 0 in contact
  Eigen::Vector2d robot_point = Eigen::Vector2d::Zero();      ///< W, on the footprint
  Eigen::Vector2d obstacle_point = Eigen::Vector2d::Zero();   ///< W, on the obstacle
  std::string obstacle;                                       ///< its name ("bounds": the wall)
};

/// The world: its bounds, the static and moving obstacles of the platform and the arm's
/// obstacles.
struct Scene {
  /// The world's rectangle (x_min, y_min) - (x_max, y_max) in W [m]; the
  /// platform's footprint must stay inside.
  Eigen::Vector2d bounds_min = Eigen::Vector2d(0, 0), bounds_max = Eigen::Vector2d(10, 10);
  std::vector<StaticObstacle> obstacles;
  std::vector<MovingObstacle> moving;
  std::vector<ArmObstacle> arm_obstacles;

  /// The moving obstacle i's footprint at time t, as a polygon in W (a disc
  /// as a 16-gon circumscribing it, so the polygon covers the disc).
  Polygon movingFootprint(size_t i, double t) const;
  /// True if the footprint (in W) overlaps a static obstacle or leaves the bounds.
  bool staticCollision(const Polygon& footprint_W) const;
  /// The same, with the moving obstacles at time t too.
  bool collision(const Polygon& footprint_W, double t) const;
  /// Closest static obstacle (or the world's boundary) to the footprint.
  Clearance staticClearance(const Polygon& footprint_W) const;
  /// Closest obstacle including the moving ones at time t.
  Clearance clearance(const Polygon& footprint_W, double t) const;
  /// First echo along the ray from origin (unit dir) within max_range, static
  /// and moving obstacles at time t and the world's boundary; +infinity if none.
  double castRay(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir, double max_range,
                 double t) const;
};

/// Checks a scene built in code or read from a file: bounds ordered, polygons
/// with at least 3 vertices and non-zero area, radii > 0, trajectories with
/// increasing times, boxes and cylinders with positive sizes. Throws
/// InputError naming `source` and the obstacle.
void ValidateScene(const Scene& scene, const std::string& source);

/// The platform's footprint in its own frame: a rectangle (counter-clockwise)
/// of the given length (x) and width (y) centred at `center_B`, grown by
/// `margin` on every side [m].
Polygon RectangleFootprint(double length, double width, const Eigen::Vector2d& center_B,
                           double margin);

/// Distance from the reference point to the farthest footprint vertex [m]
/// (the lever arm that turns a rotation into a displacement of the outline).
double FootprintRadius(const Polygon& footprint_B);

/// A ring of ultrasonic range sensors on the platform. Each beam is a cone
/// of `beam_width` sampled by `rays_per_beam` rays; the range is the nearest
/// echo within `max_range`, plus Gaussian noise of `noise_sd`; no echo reads
/// `max_range` (the sensor's "nothing seen").
struct UltrasonicOptions {
  int count = 16;                    ///< sensors, evenly spaced unless angles are given
  std::vector<double> mount_angles;  ///< [rad] in the platform frame (empty: even)
  double mount_radius = 0.0;         ///< sensors on an ellipse through the footprint edge
                                     ///< when 0; else on a circle of this radius [m]
  double beam_width = 0.26;          ///< full cone angle [rad] (about 15 deg)
  int rays_per_beam = 5;             ///< rays across the cone, >= 1
  double max_range = 3.0;            ///< [m] (the paper's maximum ultrasonic range)
  double noise_sd = 0.01;            ///< [m], >= 0
  double rate = 10.0;                ///< scans per second [Hz], > 0
  unsigned seed = 1;                 ///< noise generator seed
  /// Throws InputError naming the field ("sonar.count = 0, must be >= 1").
  void validate() const;
};

/// One scan: per sensor, its mounting pose in the platform frame and the range.
struct UltrasonicScan {
  double time = 0.0;
  std::vector<Eigen::Vector2d> mount_B;  ///< sensor positions, platform frame [m]
  std::vector<double> angle_B;           ///< beam axes, platform frame [rad]
  std::vector<double> range;             ///< [m], max_range when nothing is seen
  /// The echo points in W (only the sensors that saw something).
  std::vector<Eigen::Vector2d> echoPoints(const Pose2& X_WB, double max_range) const;
  /// Index of the shortest range (-1 if nothing seen).
  int nearest(double max_range) const;
};

/// The ring of ultrasonic sensors on the platform's outline.
class UltrasonicRing {
 public:
  /// `footprint_B` places the sensors on its outline when mount_radius = 0.
  UltrasonicRing(UltrasonicOptions options, const Polygon& footprint_B);
  const UltrasonicOptions& options() const { return options_; }
  /// Ranges from pose X_WB at time t (draws the noise from the ring's own
  /// seeded generator: the same seed gives the same scans).
  UltrasonicScan measure(const Scene& scene, const Pose2& X_WB, double t);
  /// The echo points of `scan` that the known map does not explain: a range
  /// shorter by more than `tolerance` than the noise-free range the ring
  /// would read in `known` (static obstacles only) at the same pose. A sonar
  /// reports a range, not a bearing: each point is put on its beam's axis,
  /// so a cone grazing a known door jamb does not become a phantom obstacle
  /// in the doorway, while an unknown obstacle is placed conservatively.
  std::vector<Eigen::Vector2d> unknownEchoes(const UltrasonicScan& scan, const Scene& known,
                                             const Pose2& X_WB, double tolerance) const;
  /// True when a new scan is due at time t (at the ring's rate).
  bool due(double t) const { return t + 1e-12 >= next_time_; }
  void markMeasured(double t) { next_time_ = t + 1.0 / options_.rate; }

 private:
  UltrasonicOptions options_;
  double coneRange(const Scene& scene, const Pose2& X_WB, size_t k, double t) const;
  std::vector<Eigen::Vector2d> mount_B_;
  std::vector<double> angle_B_;
  std::mt19937_64 rng_;
  double next_time_ = -std::numeric_limits<double>::infinity();
};

/// Proximity of the arm's control points to the 3-D obstacles.
struct ArmProximity {
  double distance = std::numeric_limits<double>::infinity();  ///< d_a [m]
  int point = -1;                                             ///< control point index
  Eigen::Vector3d point_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d obstacle_point_W = Eigen::Vector3d::Zero();
  std::string obstacle;
};
/// The closest (control point, obstacle) pair; points in W [m].
ArmProximity ArmProximityOf(const Scene& scene, const std::vector<Eigen::Vector3d>& points_W);

}  // namespace mobman

#endif  // MOBMAN_PLANNING_SCENE_H_
