// The shipped RV-M1 arm for the identification tests: its structure, the
// "true" parameters (carrying 0.5 kg), the prior ones (no payload), the base
// parameters and the true base values. Built once.
#ifndef MOBMAN_TESTS_SUPPORT_DEFAULT_ARM_H_
#define MOBMAN_TESTS_SUPPORT_DEFAULT_ARM_H_

#include "mobman/identification/base_parameters.h"
#include "mobman/model/parametric_model.h"
#include "support/test_support.h"

namespace mobman::testing {

struct DefaultArm {
  DefaultArm()
      : arm(BuildArmStructure(DefaultRobot())),
        lower(arm.q_lower),
        upper(arm.q_upper),
        pi(StandardParameters(DefaultRobot(), arm, 0.5)),
        prior(StandardParameters(DefaultRobot(), arm, 0.0)),
        base(ComputeBaseParameters(arm, lower, upper)),
        truth(base.FromStandard(pi)) {}
  ArmStructure arm;
  Eigen::VectorXd lower, upper, pi, prior;
  BaseParameters base;
  Eigen::VectorXd truth;  ///< base parameters of pi
};

inline const DefaultArm& TheDefaultArm() {
  static const DefaultArm a;
  return a;
}

}  // namespace mobman::testing

#endif  // MOBMAN_TESTS_SUPPORT_DEFAULT_ARM_H_
