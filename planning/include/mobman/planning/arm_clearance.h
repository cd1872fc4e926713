// The arm's clearance to the 3-D arm obstacles of a scene, measured on the
// links' extent, not at control points: each link is a capsule (the segment
// between consecutive joint origins, from the arm base to the tool point, of
// one radius), or, when the robot's description gives its links collision
// cylinders, each such cylinder (ArmSolidsFromDescription) and the
// payload's sphere. Two questions: the clearance at the platform's pose, and
// the clearance for every heading of the platform at a position (the arm
// carried round as the platform turns on the spot), which is what a planner
// must keep when it does not know the heading the platform will have there.
// Section 3.1 and 3.3 of the paper (Mbede et al., see cooperative.h);
// docs/planning.md#arm-clearance.
#ifndef MOBMAN_PLANNING_ARM_CLEARANCE_H_
#define MOBMAN_PLANNING_ARM_CLEARANCE_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <string>
#include <vector>

#include "mobman/model/parametric_model.h"
#include "mobman/model/robot_description.h"
#include "mobman/planning/scene.h"

namespace mobman {

/// A link's collision cylinder, seen as the capsule round its axis: the
/// points within `radius` of the segment [a, b] (the cylinder's axis, in the
/// frame of the arm link it moves with). The capsule holds the cylinder, so
/// a clearance measured on it is a lower bound of the cylinder's, short by
/// at most `radius` beyond the flat ends.
struct LinkSolid {
  int link = -1;  ///< the ArmStructure link it moves with (-1: the arm base)
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  ///< one end of the axis [m]
  Eigen::Vector3d b = Eigen::Vector3d::Zero();  ///< the other end [m]
  double radius = 0.0;                          ///< [m], >= 0
};

/// The arm's solids from the description's collision cylinders: one per
/// link of the arm (a link joined to an arm link, or to the arm base, by
/// fixed joints moves with it) that has a cylinder; none for links without.
/// Ordered from the arm base to the tip.
std::vector<LinkSolid> ArmSolidsFromDescription(const RobotDescription& robot,
                                                const ArmStructure& arm);

/// The arm as the clearance sees it.
struct ArmGeometry {
  ArmStructure structure;  ///< the arm's joints and links
  /// The arm base's pose in the platform frame B.
  Eigen::Isometry3d X_B_base = Eigen::Isometry3d::Identity();
  Eigen::Vector3d tool_B = Eigen::Vector3d::Zero();  ///< the tool point in the last link [m]
  /// The capsules' radius: half the links' width, the payload's reach [m], >= 0.
  double link_radius = 0.06;
  /// The links' own solids. When given, ArmClearance measures on them (and
  /// on a sphere of payload_radius at the tool point) instead of the
  /// capsules; ArmSweptClearance, the planner's bound, stays on the capsules.
  std::vector<LinkSolid> solids;
  /// With solids: the payload's reach about the tool point (no description
  /// draws the payload) [m]; 0: no payload, nothing beyond the solids.
  double payload_radius = 0.0;
};

/// Points along the arm's link segments in the platform frame B at q, every
/// `spacing` metres or closer (both ends included), from the arm base to
/// the tool point [m]. Throws InputError for a q of the wrong size.
std::vector<Eigen::Vector3d> ArmLinkPoints(const ArmGeometry& arm, const Eigen::VectorXd& q,
                                           double spacing = 0.02);

/// The smallest signed distance of the arm's capsules (or its solids and
/// the payload's sphere, when arm.solids is not empty) at q to the
/// scene's arm obstacles, the platform at `pose` (negative: inside, by at
/// most the depth of the deepest point) [m]; infinity without arm
/// obstacles. The obstacle's name to *nearest if given.
double ArmClearance(const Scene& scene, const ArmGeometry& arm, const Eigen::VectorXd& q,
                    const Pose2& pose, std::string* nearest = nullptr);

/// A lower bound on ArmClearance for every heading of the platform at
/// `position` (W): each point of the arm sweeps a circle about the platform
/// origin at its height, and the distance of that ring to an obstacle is at
/// least the hypotenuse of their horizontal and vertical gaps [m]. No
/// depth inside: a ring that meets an obstacle gives -link_radius, so the
/// bound is on max(ArmClearance, -link_radius) (a positive value is a
/// guarantee for every heading, which is what a planner asks).
double ArmSweptClearance(const Scene& scene, const ArmGeometry& arm, const Eigen::VectorXd& q,
                         const Eigen::Vector2d& position);
/// The same for the arm's link points already computed (ArmLinkPoints at
/// q, platform frame B): one forward kinematics for many positions.
double ArmSweptClearance(const Scene& scene, const ArmGeometry& arm,
                         const std::vector<Eigen::Vector3d>& points,
                         const Eigen::Vector2d& position);

}  // namespace mobman

#endif  // MOBMAN_PLANNING_ARM_CLEARANCE_H_
