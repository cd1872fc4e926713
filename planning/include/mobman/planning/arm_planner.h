// The arm's reactive fuzzy planner (Section 3.1, Fig. 2): attraction of the
// end point X_A = h(q_a) to the goal X_G and repulsion of the arm's control
// points from the obstacles, by harmonic potential functions (Kim and
// Khosla, 1992, doi:10.1109/70.143352), weighted by fuzzy decisions on the
// distance d_a to the obstacles against d_min. The result is the artificial
// force F_art that the arm controller takes in eq. (15), in joint space:
// F_art = sum_i J_i^T F_i over the control points i.
//
// Potentials: the goal is a sink and each obstacle's nearest point a source
// of the 3-D harmonic potential 1/r, so the potential has no minimum in free
// space (Laplace's equation). The sink's force 1/r^2 is singular at the goal
// and vanishing far from it: only its direction is kept, with a magnitude
// that grows linearly up to goal_radius and is constant beyond (documented
// in docs/paper-notes.md). The sources' force is k_rep / r^2, capped.
#ifndef MOBMAN_PLANNING_ARM_PLANNER_H_
#define MOBMAN_PLANNING_ARM_PLANNER_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "mobman/control/fuzzy.h"
#include "mobman/model/parametric_model.h"
#include "mobman/model/robot_description.h"
#include "mobman/planning/scene.h"

namespace mobman {

/// The arm's control points in W and their translational Jacobians (3 x n):
/// the origin of every joint frame after the first and the tool point.
struct ArmControlPoints {
  std::vector<Eigen::Vector3d> p_W;                 ///< the points in W [m]
  std::vector<Eigen::MatrixXd> J_W;                 ///< d p_W / d q, 3 x n each
  int tool() const { return int(p_W.size()) - 1; }  ///< the tool point's index (the last)
};

/// Forward kinematics of the arm with its base at X_W_base (W: the world).
/// `tool_B` is the tool point in the last link's frame [m].
ArmControlPoints ComputeArmControlPoints(const ArmStructure& arm, const Eigen::Isometry3d& X_W_base,
                                         const Eigen::VectorXd& q, const Eigen::Vector3d& tool_B);

/// Settings of the arm's reactive fuzzy planner.
struct ArmPlannerOptions {
  std::string rules;              ///< FLL rule file (default: studies/rules/arm.fll)
  double d_min = 0.15;            ///< the distance the decisions are taken against [m], > 0
  double attraction_gain = 15.0;  ///< goal force at goal_radius and beyond [N], >= 0
  double goal_radius = 0.1;       ///< the goal force grows linearly inside this [m], > 0
  double repulsion_gain = 0.02;   ///< k_rep of the source force k_rep / r^2 [N m^2], >= 0
  double influence = 0.3;         ///< obstacles farther than this do not repel [m], > 0
  double max_force = 40.0;        ///< cap of each control point's force [N], > 0
  /// F_art's bound per joint as a fraction of the torque the joint's motor
  /// delivers at stall at its voltage limit (N K_T u_max / r), in (0, 1]
  /// (ArtificialForceLimitsOf).
  double max_torque_fraction = 0.2;
  /// F_art's rate limit per joint: its bound over this time [s], > 0.
  double force_rise_time = 0.5;
  /// Throws InputError naming arm.field for a value out of range.
  void validate() const;
};

/// F_art (eq. 15) as an input the arm controller is verified for: each
/// joint's |F_art_j| at most bound[j], its change over one planner period
/// dt at most rate[j] dt (the arm loop's quintic over that period then
/// changes it at most 1.875 rate[j]).
struct ArtificialForceLimits {
  Eigen::VectorXd bound;  ///< [N m] per arm joint
  Eigen::VectorXd rate;   ///< [N m/s] per arm joint
};

/// The limits of `options` for the arm's motors (one per joint, in joint
/// order): bound_j = max_torque_fraction N_j K_T,j u_max,j / r_j, rate_j =
/// bound_j / force_rise_time.
ArtificialForceLimits ArtificialForceLimitsOf(const ArmPlannerOptions& options,
                                              const std::vector<Motor>& arm_motors);

/// `f` limited: from `previous` toward it by at most rate dt per joint, and
/// within +-bound. Empty limits: f as it is.
Eigen::VectorXd LimitArtificialForce(const Eigen::VectorXd& f, const Eigen::VectorXd& previous,
                                     double dt, const ArtificialForceLimits& limits);

/// One cycle's output of the arm planner: the artificial force F_art of eq. (15) and what it came
/// from.
struct ArmPlan {
  Eigen::VectorXd f_art;                                   ///< F_art of eq. (15), joint space [N m]
  Eigen::Vector3d force_tool_W = Eigen::Vector3d::Zero();  ///< the tool's Cartesian force [N]
  double d_a = 0.0;                 ///< smallest control-point distance to an obstacle [m]
  double w_att = 1.0, w_rep = 0.0;  ///< the fuzzy weights
  double goal_distance = 0.0;       ///< |X_G - X_A| [m]
  std::string nearest;              ///< the nearest obstacle
};

/// The arm's reactive fuzzy planner: attraction to the goal and repulsion from obstacles near the
/// tool.
class ArmReactivePlanner {
 public:
  /// Loads the rule file; it must have the input d_ratio (d_a / d_min) and
  /// the outputs w_att, w_rep in [0, 1]. Throws InputError naming the file.
  explicit ArmReactivePlanner(ArmPlannerOptions options);
  /// F_art at the control points, toward goal_W (X_G), away from the
  /// scene's arm obstacles.
  ArmPlan plan(const Scene& scene, const ArmControlPoints& points,
               const Eigen::Vector3d& goal_W) const;
  const FuzzyEngine& engine() const { return engine_; }          ///< the loaded rules
  const ArmPlannerOptions& options() const { return options_; }  ///< as given

 private:
  ArmPlannerOptions options_;
  FuzzyEngine engine_;
  int in_ratio_, out_att_, out_rep_;
};

/// The default arm rule file shipped with mobman.
std::string DefaultArmRules();

}  // namespace mobman

#endif  // MOBMAN_PLANNING_ARM_PLANNER_H_
