// Internals of the Simbody plant shared by plant.cc and plant_forces.cc.
#ifndef MOBMAN_MODEL_SRC_PLANT_INTERNAL_H_
#define MOBMAN_MODEL_SRC_PLANT_INTERNAL_H_

#include <Simbody.h>

#include <vector>

#include "mobman/model/plant.h"

namespace mobman {

/// One motor as built: its joint mobilizer and (if J_m > 0) its rotor.
struct BuiltMotor {
  Motor params;
  SimTK::MobilizedBodyIndex joint;
  SimTK::MobilizedBodyIndex rotor;  ///< invalid when the rotor has no inertia
  int nu_column = -1;               ///< for arm joints: the nu index; -1 for wheels
};

/// Joint for friction and stops.
struct BuiltJoint {
  SimTK::MobilizedBodyIndex mobod;
  double viscous = 0.0;
  double coulomb = 0.0;
  bool has_limits = false;
  double lower = 0.0;
  double upper = 0.0;
};

/// DC-motor armature electrics, eqs. (3)-(4): currents are z-states.
class MotorElectricsImpl : public SimTK::Force::Custom::Implementation {
 public:
  MotorElectricsImpl(const Plant& plant, const SimTK::GeneralForceSubsystem& forces,
                     std::vector<BuiltMotor> motors);
  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                 SimTK::Vector_<SimTK::Vec3>& particle_forces,
                 SimTK::Vector& mobility_forces) const override;
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0.0; }
  void realizeTopology(SimTK::State& s) const override;
  bool dependsOnlyOnPositions() const override { return false; }

  const SimTK::Vector& currents(const SimTK::State& s) const;
  SimTK::Vector& updCurrents(SimTK::State& s) const;
  const SimTK::Vector& held(const SimTK::State& s) const;
  SimTK::Vector& updHeld(SimTK::State& s) const;
  /// Applied (saturated) voltages; valid after Stage::Dynamics.
  const SimTK::Vector& applied(const SimTK::State& s) const;
  /// Motor (rotor) speed omega_m of motor k [rad/s].
  double motorSpeed(const SimTK::State& s, int k) const;
  const std::vector<BuiltMotor>& motors() const { return motors_; }
  SimTK::SubsystemIndex subsystem() const { return forces_.getMySubsystemIndex(); }

 private:
  const Plant& plant_;
  const SimTK::GeneralForceSubsystem& forces_;
  std::vector<BuiltMotor> motors_;
  // Indices allocated in realizeTopology (the Implementation is const there).
  mutable SimTK::ZIndex z0_;
  mutable SimTK::DiscreteVariableIndex held_;
  mutable SimTK::CacheEntryIndex applied_;
};

/// Viscous + smooth Coulomb friction and Hunt-Crossley joint stops.
class JointFrictionImpl : public SimTK::Force::Custom::Implementation {
 public:
  JointFrictionImpl(const SimTK::SimbodyMatterSubsystem& matter, std::vector<BuiltJoint> joints,
                    double smoothing_speed, bool friction, bool stops, double stop_stiffness,
                    double stop_damping);
  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                 SimTK::Vector_<SimTK::Vec3>& particle_forces,
                 SimTK::Vector& mobility_forces) const override;
  SimTK::Real calcPotentialEnergy(const SimTK::State& s) const override;
  bool dependsOnlyOnPositions() const override { return false; }
  /// Generalized force of joint k at (q, qdot) [N m].
  double jointForce(double q, double qdot, int k) const;
  const std::vector<BuiltJoint>& joints() const { return joints_; }

 private:
  const SimTK::SimbodyMatterSubsystem& matter_;
  std::vector<BuiltJoint> joints_;
  double smoothing_speed_;
  bool friction_;
  bool stops_;
  double k_stop_;
  double c_stop_;
};

/// Gears between rotors and their joints, each pair mobilized on the same
/// parent: u_rotor_k - N_k u_joint_k = 0 (one nonholonomic equation per
/// pair). Simbody's generic SpeedCoupler evaluates a Function with
/// heap-allocated arguments and quadrupled the cost of a right-hand side;
/// these are the same equations written directly, all gears in one
/// constraint: Simbody's per-constraint bookkeeping (instance-cache lookups
/// in every G and G^T product while it forms G M^-1 G^T) is paid once
/// instead of once per gear.
class GearConstraintImpl : public SimTK::Constraint::Custom::Implementation {
 public:
  struct Gear {
    SimTK::MobilizedBodyIndex rotor, joint;
    double ratio;
  };
  GearConstraintImpl(SimTK::SimbodyMatterSubsystem& matter, const std::vector<Gear>& gears);
  Implementation* clone() const override { return new GearConstraintImpl(*this); }
  /// Throws std::logic_error unless constrained mobilizer i of c (this
  /// constraint's handle) has one u at constrained index i (state realized
  /// to Instance): the layout the methods below rely on.
  static void CheckLayout(const SimTK::Constraint& c, const SimTK::State& s);
  void calcVelocityErrors(const SimTK::State& s,
                          const SimTK::Array_<SimTK::SpatialVec, SimTK::ConstrainedBodyIndex>& V_AB,
                          const SimTK::Array_<SimTK::Real, SimTK::ConstrainedUIndex>& u,
                          SimTK::Array_<SimTK::Real>& verr) const override;
  void calcVelocityDotErrors(
      const SimTK::State& s,
      const SimTK::Array_<SimTK::SpatialVec, SimTK::ConstrainedBodyIndex>& A_AB,
      const SimTK::Array_<SimTK::Real, SimTK::ConstrainedUIndex>& udot,
      SimTK::Array_<SimTK::Real>& vaerr) const override;
  void addInVelocityConstraintForces(
      const SimTK::State& s, const SimTK::Array_<SimTK::Real>& lambda,
      SimTK::Array_<SimTK::SpatialVec, SimTK::ConstrainedBodyIndex>& body_forces,
      SimTK::Array_<SimTK::Real, SimTK::ConstrainedUIndex>& mobility_forces) const override;

 private:
  std::vector<double> ratio_;  // gear k: rotor and joint at constrained u 2k, 2k + 1
};

struct Plant::Impl {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::Force::Gravity gravity;
  SimTK::Force::DiscreteForces external;
  SimTK::Force::Custom electrics_force;
  SimTK::Force::Custom friction_force;
  const MotorElectricsImpl* electrics = nullptr;
  const JointFrictionImpl* friction = nullptr;

  SimTK::MobilizedBodyIndex platform;  // Planar (mobile) or Weld (fixed)
  SimTK::MobilizedBodyIndex wheel_left, wheel_right;
  SimTK::MobilizedBodyIndex arm_base_body;            // mobilized body carrying arm_base
  SimTK::Transform X_body_armbase;                    // arm_base link frame in that body
  std::vector<SimTK::MobilizedBodyIndex> arm_joints;  // nu order
  std::vector<SimTK::MobilizedBodyIndex> arm_rotors;  // may be invalid
  std::vector<double> arm_gear;
  SimTK::MobilizedBodyIndex rotor_left, rotor_right;
  double gear_left = 1.0, gear_right = 1.0;
  std::vector<bool> is_arm_body;  // per mobilized body, for the fixed-base ZMP
  SimTK::State default_state;
};

}  // namespace mobman

#endif  // MOBMAN_MODEL_SRC_PLANT_INTERNAL_H_
