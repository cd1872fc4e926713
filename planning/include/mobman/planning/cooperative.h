// Cooperative motion planning (Section 3.3, Fig. 7): the platform's local
// motion is planned first, then the arm's, with the tip-over stability
// margin both as the platform planner's input q_s and as a constraint. The
// arm holds a stable travel configuration while the platform drives (only
// the waist and the shoulder take the fuzzy correction X_G), folds into a
// compact configuration in narrow passages, and reaches for its task once
// the platform has brought it into its preferred operating region.
//
// The constraint's stability model is a margin function of one candidate
// command (StabilityQuery). Two are provided: the lumped quasi-static model
// below (the ZMP of the whole robot's centre of mass under the platform's
// acceleration, the cart-table model zmp = c_xy - (c_z / g) a_xy) and the
// multibody model of multibody_stability.h (every body's momentum rate for
// the measured state and the commanded accelerations, as the controllers
// know the robot). The closed-loop studies use the multibody one by default
// and report the plant's own ZMP as the referee (docs/planning.md).
#ifndef MOBMAN_PLANNING_COOPERATIVE_H_
#define MOBMAN_PLANNING_COOPERATIVE_H_

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "mobman/model/parametric_model.h"
#include "mobman/model/robot_description.h"
#include "mobman/planning/arm_planner.h"
#include "mobman/planning/navigator.h"

namespace mobman {

/// One candidate command as the stability constraint sees it: the arm's
/// measured configuration and speeds, its commanded accelerations, the
/// platform's speeds at the end of the planner period (the candidate's) and
/// the accelerations that take it there. The ZMP does not depend on where
/// the platform is on level ground: results are in the platform frame B.
struct StabilityQuery {
  Eigen::VectorXd q_arm;        ///< [rad]
  Eigen::VectorXd qd_arm;       ///< [rad/s]; empty: at rest
  Eigen::VectorXd qdd_arm;      ///< [rad/s^2]; empty: zero
  double v = 0.0, omega = 0.0;  ///< platform speeds [m/s, rad/s]
  double vdot = 0.0;            ///< forward acceleration [m/s^2]
  double omegadot = 0.0;        ///< angular acceleration [rad/s^2]
};

/// A stability model's answer: the ZMP's signed distance to the support
/// polygon's edge [m] (positive: stable) and the ZMP in B [m].
struct StabilityEstimate {
  double margin = 0.0;
  Eigen::Vector2d zmp_B = Eigen::Vector2d::Zero();
};

/// The lumped stability model of a mobile manipulator.
class StabilityModel {
 public:
  /// From the description: every link's mass carried by the platform or by
  /// the arm link it hangs on, the support polygon of the wheel contacts and
  /// casters (platform frame B), the arm base's pose in B.
  explicit StabilityModel(const RobotDescription& robot, double gravity = 9.80665);
  const ArmStructure& arm() const { return arm_; }
  const std::vector<Eigen::Vector2d>& supportPolygon() const { return support_B_; }
  const Eigen::Isometry3d& armBase() const { return X_B_base_; }
  /// The payload's point in the last arm link (the tool point, whatever the
  /// payload's mass; zero when the payload hangs on another link) [m].
  const Eigen::Vector3d& toolPoint() const { return tool_B_; }
  /// Centre of mass in B for the arm at q [m].
  Eigen::Vector3d centerOfMass(const Eigen::VectorXd& q) const;
  /// Signed distance of the ZMP to the support polygon's edge [m] (positive:
  /// stable) for the arm at q and the platform's acceleration a_B (in B,
  /// including the centripetal v omega) [m/s^2]; the ZMP in B if asked.
  double margin(const Eigen::VectorXd& q, const Eigen::Vector2d& a_B,
                Eigen::Vector2d* zmp_B = nullptr) const;
  /// q_s of Section 3.2 in [-1, 1]: 1 - margin / reference, signed by the
  /// side the ZMP has moved to (negative left or back, as the paper's sets
  /// LF/BC; positive right or front), 0 when the margin is the reference.
  double normalisedStability(const Eigen::VectorXd& q, const Eigen::Vector2d& a_B,
                             double reference) const;
  /// The same for any model's estimate (same support polygon).
  double normalisedStability(const StabilityEstimate& e, double reference) const;
  /// The lumped model as a margin function: a_B = (vdot, v omega); the arm's
  /// speeds and accelerations and omegadot are ignored (quasi-static).
  StabilityEstimate evaluate(const StabilityQuery& query) const;

 private:
  ArmStructure arm_;
  Eigen::Isometry3d X_B_base_ = Eigen::Isometry3d::Identity();
  Eigen::Vector3d tool_B_ = Eigen::Vector3d::Zero();
  double gravity_;
  double platform_mass_ = 0.0;
  Eigen::Vector3d platform_com_B_ = Eigen::Vector3d::Zero();
  std::vector<double> arm_mass_;               // per arm link (with what hangs on it)
  std::vector<Eigen::Vector3d> arm_com_link_;  // in that link's frame
  std::vector<Eigen::Vector2d> support_B_;
  Eigen::Vector2d support_center_B_ = Eigen::Vector2d::Zero();
};

/// Settings of the cooperative planner (the arm's poses, the stability constraint).
struct CooperativeOptions {
  Eigen::VectorXd travel_pose;       ///< arm configuration while driving [rad] (empty: built in)
  Eigen::VectorXd narrow_pose;       ///< in narrow passages [rad] (empty: built in)
  double waist_correction = 0.4;     ///< waist angle per unit X_G [rad], >= 0
  double shoulder_correction = 0.3;  ///< shoulder lean back per unit |X_G| [rad], >= 0
  double narrow_dv = 0.08;   ///< |d_v| (normalised) below this is a narrow passage, in (0, 1)
  double min_margin = 0.03;  ///< the stability constraint: least ZMP margin [m], >= 0
  /// The margin function a closed-loop study gives the planner: multibody
  /// (multibody_stability.h, from the controllers' model) or lumped
  /// (StabilityModel). The planner itself uses whatever setMarginFunction
  /// gave it, the lumped model by default.
  std::string stability_model = "multibody";
  /// The arm's clearance to the scene's arm obstacles (arm_clearance.h):
  /// the arm's target must keep this much from them at every pose the
  /// platform's command reaches within arm_lookahead; else the planner picks
  /// the nearest shoulder angle that does, and the platform waits while the
  /// arm's present pose is within half of it of one where the platform goes
  /// next [m], >= 0.
  double arm_clearance = 0.1;
  double arm_link_radius = 0.06;  ///< the links' capsule radius [m], >= 0
  double arm_lookahead = 2.0;     ///< [s], >= 0
  /// The platform held this long for the arm: the leg is blocked (the
  /// navigator returns and plans round it) [s], > 0.
  double arm_stall_time = 5.0;
  /// No shoulder angle's line to a pose that passes is clear where the
  /// platform stands (the arm on the far side of the obstacle): the
  /// platform backs out along its heading, at most this far, until it is,
  /// and the arm reconfigures at rest [m], >= 0 (0: it holds).
  double arm_back_out = 1.0;
  void validate(int joints) const;
  /// These options with the built-in travel and narrow poses of an arm of
  /// `joints` joints where they are empty (CooperativePlanner's).
  CooperativeOptions withBuiltInPoses(int joints) const;
};

/// One cycle of the cooperative planner: the platform's command and the arm's goal.
struct CooperativeStep {
  LocalOutput platform;        ///< the platform's command (after the constraint)
  Eigen::VectorXd arm_target;  ///< the arm's joint goal [rad]
  std::string arm_mode;        ///< travel, narrow or task
  double margin = 0.0;         ///< ZMP margin predicted for the command [m]
  double q_s = 0.0;            ///< the stability input given to the platform planner
  bool limited = false;        ///< the constraint slowed the platform down
  /// The arm's clearance (arm_clearance): the target moved to keep it.
  bool arm_adjusted = false;
  bool arm_held = false;  ///< the platform held for the arm's clearance
  /// The clearance of the arm's target over the poses ahead [m].
  double arm_clearance = std::numeric_limits<double>::infinity();
};

/// Fig. 7: the platform first (Navigator and its local planner, with q_s),
/// the stability constraint on its command, then the arm.
class CooperativePlanner {
 public:
  /// The navigator must outlive this.
  CooperativePlanner(StabilityModel model, CooperativeOptions options, Navigator* navigator);
  /// One cycle. `q_arm` is the arm's present configuration, `task_pose` the
  /// arm's goal once the platform has arrived; `qd_arm` its present speeds
  /// and `qdd_arm` its commanded accelerations (empty: zero), which only a
  /// dynamic margin function uses.
  CooperativeStep step(const LocalInput& in, const BandObstacles& obstacles, double dt,
                       const Eigen::VectorXd& q_arm, const Eigen::VectorXd& task_pose,
                       const Eigen::VectorXd& qd_arm = {}, const Eigen::VectorXd& qdd_arm = {});
  const StabilityModel& model() const { return model_; }
  const CooperativeOptions& options() const { return options_; }
  /// The stability model the constraint and q_s use; by default the lumped
  /// model's. Setting one also recomputes the reference margin with it.
  using MarginFunction = std::function<StabilityEstimate(const StabilityQuery&)>;
  void setMarginFunction(MarginFunction f);
  /// The margin of the travel pose at rest [m]: q_s's reference.
  double referenceMargin() const { return reference_; }

 private:
  void keepArmClear(const LocalInput& in, const BandObstacles& obstacles,
                    const Eigen::VectorXd& q_arm, double dt, CooperativeStep* out);
  // Holds the platform for the arm; true when the hold has lasted
  // arm_stall_time and the leg was blocked.
  bool holdForArm(const LocalInput& in, const BandObstacles& obstacles, CooperativeStep* out);
  // The shoulder angle (every 0.05 rad of its range, the other joints as in
  // `target`) that keeps the ZMP margin and clearance(q) >= arm_clearance
  // with the best score(q, clearance) less 0.05 per radian from target's
  // (its clearance in *best_clearance); empty if none.
  Eigen::VectorXd bestShoulder(const Eigen::VectorXd& target,
                               const std::function<double(const Eigen::VectorXd&)>& clearance,
                               const std::function<double(const Eigen::VectorXd&, double)>& score,
                               double* best_clearance) const;
  // No shoulder angle's line is clear here, but one would keep the
  // clearance ahead: it becomes the back-out's target (true).
  bool startBackOut(const LocalInput& in, const BandObstacles& obstacles,
                    const Eigen::VectorXd& q_arm, const std::vector<Pose2>& ahead, double line_min,
                    CooperativeStep* out);
  // One tick of the back-out: the platform backs along its heading until the
  // arm's line to the target is clear where it stands, then holds while the
  // arm gets there.
  void backOut(const LocalInput& in, const BandObstacles& obstacles, const Eigen::VectorXd& q_arm,
               CooperativeStep* out);
  double clearanceAhead(const Scene& scene, const Eigen::VectorXd& q,
                        const std::vector<Pose2>& poses) const;
  StabilityModel model_;
  CooperativeOptions options_;
  Navigator* navigator_;
  Eigen::VectorXd adjusted_target_;  // the arm's last target moved for clearance (empty: none)
  double held_since_ = -1.0;         // the platform held for the arm since then (< 0: not)
  double last_held_ = -1e9;          // the last tick the platform was held for the arm
  Eigen::VectorXd back_target_;      // the back-out's arm target (empty: not backing out)
  Pose2 back_from_;                  // where the back-out began
  double back_line_min_ = 0.0;       // the clearance the arm's line keeps meanwhile [m]
  double reconfigure_since_ = -1.0;  // the arm reconfiguring at rest since then (< 0: not)
  double reference_;
  MarginFunction margin_;
};

/// Where to stop the platform so that a task point (W) lies `reach` metres
/// in front of the arm base, the platform facing along `heading` [rad]: the
/// arm's preferred operating region (Section 5, Fig. 19).
Pose2 PlatformGoalForTask(const StabilityModel& model, const Eigen::Vector3d& task_W,
                          double heading, double reach);

}  // namespace mobman

#endif  // MOBMAN_PLANNING_COOPERATIVE_H_
