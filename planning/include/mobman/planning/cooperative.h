// Cooperative motion planning (Section 3.3, Fig. 7): the platform's local
// motion is planned first, then the arm's, with the tip-over stability
// margin both as the platform planner's input q_s and as a constraint. The
// arm holds a stable travel configuration while the platform drives (only
// the waist and the shoulder take the fuzzy correction X_G), folds into a
// compact configuration in narrow passages, and reaches for its task once
// the platform has brought it into its preferred operating region.
//
// The planner's stability model is quasi-static and lumped: the zero-moment
// point of the whole robot's centre of mass under the platform's
// acceleration (the cart-table model: zmp = c_xy - (c_z / g) a_xy), against
// the support polygon of the wheels and casters. The closed-loop studies
// report the plant's own ZMP; this model is what the planner can afford at
// its rate (docs/planning.md).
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

 private:
  ArmStructure arm_;
  Eigen::Isometry3d X_B_base_ = Eigen::Isometry3d::Identity();
  double gravity_;
  double platform_mass_ = 0.0;
  Eigen::Vector3d platform_com_B_ = Eigen::Vector3d::Zero();
  std::vector<double> arm_mass_;               // per arm link (with what hangs on it)
  std::vector<Eigen::Vector3d> arm_com_link_;  // in that link's frame
  std::vector<Eigen::Vector2d> support_B_;
  Eigen::Vector2d support_center_B_ = Eigen::Vector2d::Zero();
};

struct CooperativeOptions {
  Eigen::VectorXd travel_pose;       ///< arm configuration while driving [rad] (empty: built in)
  Eigen::VectorXd narrow_pose;       ///< in narrow passages [rad] (empty: built in)
  double waist_correction = 0.4;     ///< waist angle per unit X_G [rad], >= 0
  double shoulder_correction = 0.3;  ///< shoulder lean back per unit |X_G| [rad], >= 0
  double narrow_dv = 0.08;   ///< |d_v| (normalised) below this is a narrow passage, in (0, 1)
  double min_margin = 0.03;  ///< the stability constraint: least ZMP margin [m], >= 0
  void validate(int joints) const;
};

struct CooperativeStep {
  LocalOutput platform;        ///< the platform's command (after the constraint)
  Eigen::VectorXd arm_target;  ///< the arm's joint goal [rad]
  std::string arm_mode;        ///< travel, narrow or task
  double margin = 0.0;         ///< ZMP margin predicted for the command [m]
  double q_s = 0.0;            ///< the stability input given to the platform planner
  bool limited = false;        ///< the constraint slowed the platform down
};

/// Fig. 7: the platform first (Navigator and its local planner, with q_s),
/// the stability constraint on its command, then the arm.
class CooperativePlanner {
 public:
  /// The navigator must outlive this.
  CooperativePlanner(StabilityModel model, CooperativeOptions options, Navigator* navigator);
  /// One cycle. `q_arm` is the arm's present configuration, `task_pose` the
  /// arm's goal once the platform has arrived.
  CooperativeStep step(const LocalInput& in, const BandObstacles& obstacles, double dt,
                       const Eigen::VectorXd& q_arm, const Eigen::VectorXd& task_pose);
  const StabilityModel& model() const { return model_; }
  const CooperativeOptions& options() const { return options_; }
  /// The margin the constraint uses, for the arm at q under the platform's
  /// acceleration a_B [m]; by default the lumped model's. A closed-loop study
  /// can give the plant's own ZMP margin here.
  using MarginFunction =
      std::function<double(const Eigen::VectorXd& q, const Eigen::Vector2d& a_B)>;
  void setMarginFunction(MarginFunction f) { margin_ = std::move(f); }
  /// The margin of the travel pose at rest [m]: q_s's reference.
  double referenceMargin() const { return reference_; }

 private:
  StabilityModel model_;
  CooperativeOptions options_;
  Navigator* navigator_;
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
