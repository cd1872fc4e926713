// The elastic band of the platform's local planner (Section 3.2): a chain of
// bubbles, free balls in the Reeds-Shepp metric, between the robot and the
// next roadmap node, deformed by an internal contraction (the virtual spring
// whose strength is the fuzzy output F_v) and by repulsion from the sensed
// obstacles. The band is after Quinlan and Khatib (1993,
// doi:10.1109/ROBOT.1993.291936) with the Reeds-Shepp bubbles of Khatib,
// Jaouni, Chatila and Laumond (1997, doi:10.1109/IROS.1997.655122).
//
// A bubble around pose q of Euclidean clearance c (footprint to the nearest
// obstacle) has the Reeds-Shepp radius r = c / (1 + R / rho), R the
// footprint's lever arm and rho the turning radius: along a Reeds-Shepp
// path of length L no point of the footprint moves more than L (1 + R/rho),
// so every pose within r of q is free. Consecutive bubbles must overlap; a
// gap that no new bubble can fill is a separation (the band is cut).
#ifndef MOBMAN_PLANNING_ELASTIC_BAND_H_
#define MOBMAN_PLANNING_ELASTIC_BAND_H_

#include <string>
#include <vector>

#include "mobman/planning/reeds_shepp.h"
#include "mobman/planning/scene.h"

namespace mobman {

/// What the band sees: the static map and the echo points of the latest
/// ultrasonic scan (moving obstacles are known only through them).
struct BandObstacles {
  const Scene* scene = nullptr;           ///< static obstacles and bounds
  std::vector<Eigen::Vector2d> echoes_W;  ///< sensed points in W [m]
};

/// Settings of the elastic band: contraction, repulsion, bubble sizes.
struct ElasticBandOptions {
  /// Fraction of the way to the neighbours' midpoint a bubble moves per
  /// update at F_v = 1 (internal contraction), in (0, 1].
  double contraction_gain = 0.3;
  /// Displacement per metre of intrusion into the influence distance, >= 0.
  double repulsion_gain = 0.5;
  double influence_distance = 0.5;  ///< obstacles closer than this repel [m], > 0
  double max_move = 0.05;           ///< largest displacement of a bubble per update [m], > 0
  /// Smallest usable bubble [m], > 0: a gap that needs a smaller one cuts the band.
  double min_radius = 0.01;
  double spacing = 0.25;  ///< initial bubble spacing along the path [m], > 0
  int max_bubbles = 400;  ///< a band that needs more is cut, >= 3
  /// A cusp (where the band's sense of travel changes) is passed once the
  /// robot is this close to it [m], > 0.
  double cusp_tolerance = 0.1;
  /// Throws InputError naming the field ("band.min_radius = 0, must be > 0").
  void validate() const;
};

/// A bubble of the elastic band: a pose and its free Reeds-Shepp radius.
struct Bubble {
  Pose2 pose;
  double radius = 0.0;     ///< Reeds-Shepp radius [m]
  double clearance = 0.0;  ///< Euclidean clearance of the footprint [m]
  int direction = 1;       ///< sense of travel through the bubble: +1 forward, -1 reversing
};

/// The elastic band of bubbles between the robot and its target, deformed by the sensed obstacles.
class ElasticBand {
 public:
  ElasticBand(ElasticBandOptions options, Polygon footprint_B, double turning_radius);

  /// Lays the band along the Reeds-Shepp path from `from` to `to`.
  /// Returns false (and the band is cut) if no chain of bubbles fits.
  bool reset(const Pose2& from, const Pose2& to, const BandObstacles& obstacles);
  /// Lays the band along Reeds-Shepp paths through the poses in turn.
  bool reset(const std::vector<Pose2>& through, const BandObstacles& obstacles);
  /// One update: bubbles the robot has passed are dropped (the band is the
  /// path ahead, anchored at its first bubble), interior bubbles contract with gain
  /// contraction_gain * f_v and are repelled by obstacles, gaps are filled
  /// and redundant bubbles removed. Returns false if the band separated.
  bool update(const Pose2& robot, const BandObstacles& obstacles, double f_v);

  bool separated() const { return separated_; }
  /// Why the band was cut ("gap between bubbles 3 and 4 at (x, y) ...").
  const std::string& reason() const { return reason_; }
  const std::vector<Bubble>& bubbles() const { return bubbles_; }
  /// Reeds-Shepp length along the bubble centres [m].
  double length() const;
  /// The smallest clearance over the bubbles [m].
  double minClearance() const;
  /// Changes of the sense of travel along the band (its Reeds-Shepp cusps).
  int cusps() const;
  /// Clearance of the footprint at a pose (static map and echoes) [m].
  Clearance clearanceAt(const Pose2& pose, const BandObstacles& obstacles) const;
  const ReedsShepp& metric() const { return metric_; }

 private:
  Bubble makeBubble(const Pose2& pose, int direction, const BandObstacles& obstacles) const;
  bool repair(const BandObstacles& obstacles);
  Eigen::Vector2d repulsion(const Pose2& pose, const BandObstacles& obstacles) const;
  Bubble nudge(const Bubble& mid, const Bubble& a, const Bubble& b,
               const BandObstacles& obstacles) const;
  ElasticBandOptions options_;
  Polygon footprint_B_;
  ReedsShepp metric_;
  double lever_;  // R: the footprint's farthest point from the reference [m]
  double scale_;  // 1 + R / rho
  std::vector<Bubble> bubbles_;
  bool separated_ = false;
  std::string reason_;
};

}  // namespace mobman

#endif  // MOBMAN_PLANNING_ELASTIC_BAND_H_
