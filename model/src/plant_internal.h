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
  std::string name;  ///< the description's joint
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
  /// Adds eq. (3)'s motor torques (N K_T I at the joint, or K_T I on the
  /// rotor body) and the disturbance law's torques to mobility_forces.
  void addJointTorques(const SimTK::State& s, SimTK::Vector& mobility_forces) const;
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
  bool frictionEnabled() const { return friction_; }
  bool stopsEnabled() const { return stops_; }
  double stopDamping() const { return c_stop_; }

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

/// Eq. (2), rolling without slipping, as three velocity constraints on the
/// platform's planar mobilizer u_p = (omega, xdot, ydot) (Ground frame) and
/// the wheels' speeds, with c = cos(theta), s = sin(theta), r the wheel
/// radius and b/2 half the track:
///   right wheel:  c xdot + s ydot + (b/2) omega - r u_right = 0
///   left wheel:   c xdot + s ydot - (b/2) omega - r u_left  = 0
///   axle, lateral: -s xdot + c ydot = 0.
/// The same rows as three Constraint::NoSlip1D at the wheels' floor
/// contacts and the axle midpoint (checked against them), written on the
/// mobilities: no constrained bodies, no station kinematics, no per-call
/// index lookups (Simbody's instance cache through a dynamic_cast, a third
/// of a right-hand side's time with NoSlip1D).
class RollingConstraintImpl : public SimTK::Constraint::Custom::Implementation {
 public:
  RollingConstraintImpl(SimTK::SimbodyMatterSubsystem& matter, SimTK::MobilizedBodyIndex platform,
                        SimTK::MobilizedBodyIndex right, SimTK::MobilizedBodyIndex left,
                        double wheel_radius, double track);
  Implementation* clone() const override { return new RollingConstraintImpl(*this); }
  /// Records where the platform's angle and yaw rate are in the state and
  /// checks the constrained u's layout (the platform's three at 0-2, the
  /// right wheel's at 3, the left's at 4); state realized to Instance.
  /// Throws std::logic_error if the layout is another.
  void Bind(const SimTK::Constraint& c, const SimTK::State& s) const;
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
  /// cos and sin of the platform's angle theta in the state.
  void heading(const SimTK::State& s, double* c, double* sn) const;
  double r_, half_;
  mutable int q_theta_ = -1, u_omega_ = -1, u_x_ = -1, u_y_ = -1;  // set by Bind
};

/// The rotors without rotor bodies (RotorModel::kArmature and kGyrostat).
/// Armature: the reflected inertia A_k = N_k^2 J_m,k on joint k's diagonal
/// of the mass matrix. Gyrostat: the rotor locked to its carrier P (the
/// joint's parent) is in P's mass properties, and its spin N_k qdot_k about
/// the axis a (fixed in P) relative to P adds the kinetic energy
///   T_k = N_k J_m,k qdot_k (a . w_P) + N_k^2 J_m,k qdot_k^2 / 2,
/// which is the rotor body's kinetic energy less the locked part: the same
/// dynamics as the geared rotor body (RotorModel::kBodies). With the spin
/// momentum h_k = N_k J_m,k qdot_k a and the carrier's angular-velocity
/// Jacobian J_P (w_P = J_P u, a_P = J_P udot + alpha_P):
///   mass matrix  M + sum_k [A_k e_k e_k^T + N_k J_m,k (e_k c_k^T + c_k e_k^T)],
///                c_k = J_P^T a;
///   forces       -w_P x h_k on P (gyroscopic) and -N_k J_m,k a . alpha_P
///                on joint k.
/// Simbody has neither term, so this element solves the constrained
/// dynamics with the full mass matrix itself,
///   (M + M_r) udot + G^T lambda = f + f_r - c,   G udot + bias = 0,
/// from the applied forces of every other element (gravity, the external
/// forces, eq. 3's motor torques and disturbances, friction and stops), and
/// applies f_r - M_r udot. Simbody's own solve with M then returns the same
/// udot (the KKT system has one solution), so every integrator, and the
/// structured Newton matrix, sees the rotor dynamics. M + M_r and the
/// constraint matrices depend on q alone and are formed once per position.
/// A locked mobilizer (Plant::lockArm) is one more row udot = 0.
class ArmatureImpl : public SimTK::Force::Custom::Implementation {
 public:
  struct Term {
    SimTK::MobilizedBodyIndex joint;
    double inertia = 0.0;  ///< N^2 J_m [kg m^2]
    /// Gyrostat only (spin > 0): the carrier, the joint axis a in its frame
    /// and N J_m [kg m^2].
    SimTK::MobilizedBodyIndex carrier;
    SimTK::Vec3 axis{0.0, 0.0, 1.0};
    double spin = 0.0;
  };
  ArmatureImpl(const SimTK::SimbodyMatterSubsystem& matter,
               const SimTK::GeneralForceSubsystem& forces, const SimTK::Force::Gravity& gravity,
               const SimTK::Force::DiscreteForces& external, const MotorElectricsImpl* electrics,
               const JointFrictionImpl* friction, std::vector<Term> terms);
  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                 SimTK::Vector_<SimTK::Vec3>& particle_forces,
                 SimTK::Vector& mobility_forces) const override;
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0.0; }
  void realizeTopology(SimTK::State& s) const override;
  bool dependsOnlyOnPositions() const override { return false; }
  const std::vector<Term>& terms() const { return terms_; }
  /// The accelerations udot of the rotor dynamics at the state (Stage::
  /// Velocity realized).
  SimTK::Vector accelerations(const SimTK::State& s) const;
  /// The accelerations calcForce solved for at the state's last Stage::
  /// Dynamics realization (the same as Simbody's at Stage::Acceleration, up
  /// to rounding), or null if the state is not realized that far since.
  const SimTK::Vector* dynamicsAccelerations(const SimTK::State& s) const;
  /// Adds M_r to Simbody's mass matrix M (nu x nu; Stage::Position).
  void addMassMatrix(const SimTK::State& s, Eigen::MatrixXd* M) const;
  /// Adds M_r udot - f_r to an inverse-dynamics residual (nu; Stage::Velocity).
  void addInverseDynamics(const SimTK::State& s, const SimTK::Vector& udot,
                          Eigen::VectorXd* residual) const;
  /// The rotors' kinetic energy beyond Simbody's bodies' (Stage::Velocity).
  double kineticEnergy(const SimTK::State& s) const;
  /// d/dt of the gyrostat's spin momenta, sum_k N_k J_m,k (qddot_k a +
  /// qdot_k w_P x a), in the ground frame (Stage::Velocity; zero for the
  /// armature): the moment they take from the rest of the robot.
  SimTK::Vec3 spinMomentumRate(const SimTK::State& s, const SimTK::Vector& udot) const;

 private:
  struct PositionCache;
  const PositionCache& positionCache(const SimTK::State& s) const;
  /// Adds f_r, the gyrostat's velocity-dependent forces, to body forces F
  /// and mobility forces f.
  void addVelocityForces(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>* F,
                         SimTK::Vector* f) const;
  /// Adds -M_r udot to f.
  void addInertiaForces(const PositionCache& c, const SimTK::Vector& udot, SimTK::Vector* f) const;
  /// Adds M_r to M (nu x nu).
  void addRotorMass(const PositionCache& c, Eigen::MatrixXd* M) const;

  const SimTK::SimbodyMatterSubsystem& matter_;
  const SimTK::GeneralForceSubsystem& forces_;
  SimTK::Force::Gravity gravity_;
  SimTK::Force::DiscreteForces external_;
  const MotorElectricsImpl* electrics_;
  const JointFrictionImpl* friction_;
  std::vector<Term> terms_;
  bool gyrostat_ = false;
  mutable SimTK::CacheEntryIndex cache_;
  mutable SimTK::CacheEntryIndex udot_cache_;  // calcForce's udot (Stage::Dynamics)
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
  SimTK::Force::Custom armature_force;             // kArmature and kGyrostat only
  const ArmatureImpl* armature = nullptr;          // nullptr: rotor bodies (or no rotor inertia)
  const RollingConstraintImpl* rolling = nullptr;  // mobile base only
  SimTK::ConstraintIndex rolling_constraint;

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
