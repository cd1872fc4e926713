// The cooperative planner's multibody stability model (Section 3.3): the
// zero-moment point of the whole robot from every body's rate of change of
// momentum, for the measured state and the commanded accelerations, on the
// multibody model of the robot as the controllers know it (their nominal or
// identified parameters, built with the plant's own Simbody code). With the
// true parameters it is the plant's ZMP (tested); with the controllers'
// parameters it errs only by what they do not know. The lumped model of
// cooperative.h stays as the cheaper option (docs/planning.md compares the
// two with the plant's truth).
#ifndef MOBMAN_PLANNING_MULTIBODY_STABILITY_H_
#define MOBMAN_PLANNING_MULTIBODY_STABILITY_H_

#include <memory>

#include "mobman/model/robot_description.h"
#include "mobman/planning/cooperative.h"

namespace mobman {

/// The ZMP of every body's momentum rate, for the cooperative planner's stability constraint.
class MultibodyStabilityModel {
 public:
  /// `robot` is the description as the controllers know it (for instance
  /// WithStandardParameters of their arm model); payload_mass < 0: its own
  /// payload. Mobile base only. Throws InputError if the description cannot
  /// be built (Plant's messages).
  explicit MultibodyStabilityModel(const RobotDescription& robot, double payload_mass = -1.0);
  ~MultibodyStabilityModel();
  MultibodyStabilityModel(MultibodyStabilityModel&&) noexcept;
  MultibodyStabilityModel& operator=(MultibodyStabilityModel&&) noexcept;

  /// The ZMP for the query (platform at the origin of W, so W is B). Not
  /// thread-safe: it works in one state of its own.
  StabilityEstimate evaluate(const StabilityQuery& query) const;
  /// As a margin function for CooperativePlanner::setMarginFunction (the
  /// model must outlive the planner's use of it).
  CooperativePlanner::MarginFunction marginFunction() const;
  int numArmJoints() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mobman

#endif  // MOBMAN_PLANNING_MULTIBODY_STABILITY_H_
