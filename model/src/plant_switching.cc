// The plant's switching functions (docs/model.md#switching-functions): where
// the right-hand side of eqs. (1)-(5) with the joint stops, the amplifiers'
// saturation and the smooth Coulomb friction changes its form.
#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

#include "plant_internal.h"

namespace mobman {
namespace {

enum class Term {
  kUpperStop,
  kLowerStop,
  kUpperDamping,
  kLowerDamping,
  kUpperSat,
  kLowerSat,
  kZeroSpeed
};

// Calls f(term, k) for each switching function in Plant::switchingFunctions'
// order; k is the friction joint's (arm joint's) or the motor's index.
template <class F>
void ForEachTerm(const JointFrictionImpl& friction, bool law, int num_motors, F f) {
  const std::vector<BuiltJoint>& joints = friction.joints();
  if (friction.stopsEnabled()) {
    for (size_t k = 0; k < joints.size(); ++k) {
      if (!joints[k].has_limits) continue;
      f(Term::kUpperStop, int(k));
      f(Term::kLowerStop, int(k));
      if (friction.stopDamping() > 0) {
        f(Term::kUpperDamping, int(k));
        f(Term::kLowerDamping, int(k));
      }
    }
  }
  if (law) {
    for (int k = 0; k < num_motors; ++k) {
      f(Term::kUpperSat, k);
      f(Term::kLowerSat, k);
    }
  }
  if (friction.frictionEnabled()) {
    for (size_t k = 0; k < joints.size(); ++k) {
      if (joints[k].coulomb > 0) f(Term::kZeroSpeed, int(k));
    }
  }
}

}  // namespace

std::vector<SwitchingFunction> Plant::switchingFunctions() const {
  std::vector<SwitchingFunction> out;
  const std::vector<BuiltJoint>& joints = impl_->friction->joints();
  ForEachTerm(*impl_->friction, voltage_law_ != nullptr, numMotors(), [&](Term t, int k) {
    switch (t) {
      case Term::kUpperStop:
        out.push_back({joints[k].name + " upper stop", "joint_stop", true});
        break;
      case Term::kLowerStop:
        out.push_back({joints[k].name + " lower stop", "joint_stop", true});
        break;
      case Term::kUpperDamping:
        out.push_back({joints[k].name + " upper stop damping", "stop_damping", true});
        break;
      case Term::kLowerDamping:
        out.push_back({joints[k].name + " lower stop damping", "stop_damping", true});
        break;
      case Term::kUpperSat:
        out.push_back({motor_names_[k] + " upper saturation", "voltage_saturation", true});
        break;
      case Term::kLowerSat:
        out.push_back({motor_names_[k] + " lower saturation", "voltage_saturation", true});
        break;
      case Term::kZeroSpeed:
        out.push_back({joints[k].name + " zero speed", "friction_zero_speed", false});
        break;
    }
  });
  return out;
}

void Plant::evaluateSwitchingFunctions(const SimTK::State& s, double* g) const {
  system().realize(s, SimTK::Stage::Velocity);
  const JointFrictionImpl& friction = *impl_->friction;
  const std::vector<BuiltJoint>& joints = friction.joints();
  const double c = friction.stopDamping();
  Eigen::VectorXd cmd;
  if (voltage_law_) {
    cmd = Eigen::VectorXd::Zero(numMotors());
    voltage_law_->Compute(*this, s, &cmd);
  }
  int i = 0;
  ForEachTerm(friction, voltage_law_ != nullptr, numMotors(), [&](Term t, int k) {
    const SimTK::MobilizedBody& mb = matter().getMobilizedBody(joints[k].mobod);
    switch (t) {
      case Term::kUpperStop:  // JointFrictionImpl::jointForce's Hunt-Crossley stop
        g[i] = mb.getOneQ(s, 0) - joints[k].upper;
        break;
      case Term::kLowerStop:
        g[i] = mb.getOneQ(s, 0) - joints[k].lower;
        break;
      case Term::kUpperDamping:  // k delta (1 + c qdot) clamped at 0
        g[i] = 1.0 + c * mb.getOneU(s, 0);
        break;
      case Term::kLowerDamping:
        g[i] = 1.0 - c * mb.getOneU(s, 0);
        break;
      case Term::kUpperSat:  // MotorElectricsImpl::calcForce's clamp
        g[i] = cmd[k] - motors_[k].voltage_limit;
        break;
      case Term::kLowerSat:
        g[i] = cmd[k] + motors_[k].voltage_limit;
        break;
      case Term::kZeroSpeed:  // tanh(qdot / v_s): smooth, steep
        g[i] = mb.getOneU(s, 0);
        break;
    }
    ++i;
  });
}

bool Plant::switchingFunctionApplies(const SimTK::State& s, int i) const {
  const JointFrictionImpl& friction = *impl_->friction;
  const std::vector<BuiltJoint>& joints = friction.joints();
  bool applies = true;
  int n = 0;
  ForEachTerm(friction, voltage_law_ != nullptr, numMotors(), [&](Term t, int k) {
    if (n++ != i) return;
    if (t != Term::kUpperDamping && t != Term::kLowerDamping) return;
    system().realize(s, SimTK::Stage::Position);
    const double q = matter().getMobilizedBody(joints[k].mobod).getOneQ(s, 0);
    applies = t == Term::kUpperDamping ? q > joints[k].upper : q < joints[k].lower;
  });
  return applies;
}

}  // namespace mobman
