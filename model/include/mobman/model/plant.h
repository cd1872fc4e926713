// The high-fidelity plant: a Simbody multibody system of the mobile
// manipulator with DC-motor armature currents as continuous states.
//
// Paper: Mbede et al. (see robot_description.h). The plant realises
//  - eq. (1)-(2): arm and platform dynamics, coupled, with the nonholonomic
//    rolling constraint A(q) qdot = 0 enforced by a Simbody constraint (no
//    slip at each wheel's contact, none sideways at the axle);
//  - eq. (3): joint torque N K_T I with the rotor's reflected inertia
//    N^2 J_m and its gyroscopic coupling in the mechanics, by the actuation
//    file's `rotor_model` (RotorModel, docs/model.md#rotor-models): gyrostat
//    (the default: each rotor in its carrier's mass properties, its spin as
//    internal angular momentum), bodies (an explicit rotor body geared to
//    its joint, rotor speed = N qdot: the same dynamics), or armature
//    (N^2 J_m on the joint's diagonal of the mass matrix only);
//  - eq. (4): L dI/dt = u - r I - K_e omega_m with omega_m = N qdot, the
//    seven currents being z-states of a force element, voltages saturated at
//    the amplifier limit.
// See docs/model.md for the state layout and docs/paper-notes.md for every
// interpretation.
//
// Coordinates used by the queries (the "independent" coordinates):
//  - mobile base:  q  = [x, y, theta, q_arm (URDF order)]   (theta in rad)
//                  nu = [v, omega, qdot_arm]  with v the forward speed of
//                       the axle midpoint P0 and omega the yaw rate;
//  - fixed base:   q  = q_arm,  nu = qdot_arm.
// Generalized forces tau_nu are dual to nu: [F_v (N), M_omega (N m), joint
// torques (N m)]. The dynamics in these coordinates are
//     M(q) nudot + h(q, nu) = tau_nu,   h = C(q, nu) nu + G(q),
// exactly the constrained Simbody dynamics (the projection S^T onto the
// admissible motions is exact).
#ifndef MOBMAN_MODEL_PLANT_H_
#define MOBMAN_MODEL_PLANT_H_

#include <Simbody.h>

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "mobman/model/robot_description.h"

namespace mobman {

class Plant;

/// Supplies the commanded armature voltages (before saturation) from the
/// state; called once per realization of Stage::Dynamics. Implementations
/// must be deterministic functions of the state (and their own parameters).
class VoltageLaw {
 public:
  virtual ~VoltageLaw() = default;
  /// Writes one voltage per motor, in Plant::motorNames() order [V].
  virtual void Compute(const Plant& plant, const SimTK::State& state,
                       Eigen::VectorXd* voltages) const = 0;
};

/// Disturbance torques on the motor-driven joints, a function of time (for
/// robustness studies of the controllers: the tau_d of the paper's Lemma).
class DisturbanceLaw {
 public:
  virtual ~DisturbanceLaw() = default;
  /// Writes one torque per motor, in Plant::motorNames() order, acting on
  /// the motor's joint (joint side) [N m].
  virtual void Compute(double t, Eigen::VectorXd* tau) const = 0;
};

/// How the plant is built: fixed or mobile base, friction, joint stops, armature resistance,
/// payload, gravity.
struct PlantOptions {
  /// Weld the platform to the ground: only the arm moves (the wheels are
  /// welded too and have no motors).
  bool fixed_base = false;
  /// Viscous and smooth Coulomb joint friction from the actuation file.
  bool enable_friction = true;
  /// One-sided Hunt-Crossley stops at the URDF joint ranges.
  bool enable_joint_stops = true;
  /// Armature resistance r of eq. (4); false makes the coils ideal (r = 0),
  /// for energy-conservation checks.
  bool enable_armature_resistance = true;
  /// Payload at the hand [kg]; negative: use the actuation file's value.
  double payload_mass = -1.0;
  /// Magnitude of gravity, along -z of the world [m/s^2].
  double gravity = 9.80665;

  /// Throws InputError naming the field if a value is out of range.
  void Validate() const;
};

/// One switching function of the model (Plant::switchingFunctions): a
/// function of the state whose zero is where the right-hand side changes
/// its form (docs/model.md, "Switching functions").
struct SwitchingFunction {
  std::string name;  ///< what and where, e.g. "shoulder upper stop"
  /// joint_stop (q at a limit), stop_damping (the stop's damping would
  /// pull: 1 + c qdot = 0 inside a stop), voltage_saturation (a law's
  /// command at a limit), friction_zero_speed (qdot = 0).
  std::string kind;
  /// The force's derivative jumps there: an integrator should stop and
  /// restart at it. False: the physics is smooth there (steep: tanh), the
  /// zero is marked only.
  bool kink = true;
};

/// Energy of the state, all in J.
struct EnergyReport {
  double kinetic = 0.0;    ///< rigid bodies and rotors
  double potential = 0.0;  ///< gravity plus joint-stop springs
  double magnetic = 0.0;   ///< sum of L I^2 / 2 over the motors
  double total() const { return kinetic + potential + magnetic; }
};

/// Zero-moment point and tip-over stability margin.
struct ZmpReport {
  Eigen::Vector2d zmp = Eigen::Vector2d::Zero();  ///< (x, y) in the world [m]
  double plane_height = 0.0;                      ///< z of the support plane [m]
  /// Signed distance of the ZMP to the edge of the support polygon [m]:
  /// positive inside (stable), negative outside.
  double stability_margin = 0.0;
  std::vector<Eigen::Vector2d> support_polygon;  ///< world (x, y), counter-clockwise
  double normal_force = 0.0;                     ///< vertical ground reaction [N]
};

/// Reduced platform dynamics of eq. (45), with nu = [v_p; qdot_arm] and
/// v_p = [v, omega]:
///   Mv_bar vdot + Cv2_bar v + Cv1_bar qdot_a + Rv_bar qddot_a + Fv_bar = tau_v_bar
/// Here Cv2_bar v + Cv1_bar qdot_a is returned as the single vector
/// velocity_terms (the split of the velocity product is not unique), and the
/// gravity term (zero on level ground) as gravity.
struct ReducedPlatformDynamics {
  Eigen::Matrix2d Mv_bar = Eigen::Matrix2d::Zero();  ///< [kg, kg m; kg m, kg m^2]
  Eigen::MatrixXd Rv_bar;                            ///< 2 x n_arm
  Eigen::Vector2d velocity_terms = Eigen::Vector2d::Zero();
  Eigen::Vector2d gravity = Eigen::Vector2d::Zero();
  Eigen::Vector2d friction = Eigen::Vector2d::Zero();  ///< Fv_bar from wheel friction
  /// tau_v_bar per unit wheel torques: tau_v_bar = E * [tau_right; tau_left].
  Eigen::Matrix2d E = Eigen::Matrix2d::Zero();
};

/// The high-fidelity plant: the Simbody multibody system of the arm on its nonholonomic platform
/// (eqs. 1-3, 5) with the motors' armature currents (eq. 4) as states, and its queries.
class Plant {
 public:
  /// Builds the Simbody system. Throws InputError for invalid options or a
  /// description it cannot build (e.g. a movable link without mass).
  explicit Plant(const RobotDescription& robot, const PlantOptions& options = {});
  ~Plant();
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  const RobotDescription& robot() const { return robot_; }
  const PlantOptions& options() const { return options_; }
  const SimTK::MultibodySystem& system() const;
  SimTK::MultibodySystem& updSystem();
  const SimTK::SimbodyMatterSubsystem& matter() const;

  bool fixedBase() const { return options_.fixed_base; }
  int numArmJoints() const { return static_cast<int>(arm_joint_names_.size()); }
  int numMotors() const { return static_cast<int>(motor_names_.size()); }
  int numCoordinates() const { return static_cast<int>(coordinate_names_.size()); }
  int numSpeeds() const { return static_cast<int>(speed_names_.size()); }
  /// Independent coordinates: "x", "y", "theta" (mobile only), arm joints.
  const std::vector<std::string>& coordinateNames() const { return coordinate_names_; }
  /// Independent speeds: "v", "omega" (mobile only), arm joints.
  const std::vector<std::string>& speedNames() const { return speed_names_; }
  const std::vector<std::string>& armJointNames() const { return arm_joint_names_; }
  /// Motors: arm joints in URDF order, then right and left wheel (mobile).
  const std::vector<std::string>& motorNames() const { return motor_names_; }
  const std::vector<Motor>& motors() const { return motors_; }

  /// A state at q = 0 (arm straight up), nu = 0, currents 0, realized to
  /// Stage::Instance. Simbody indices are valid in it.
  SimTK::State defaultState() const;

  /// Sets the independent coordinates (size numCoordinates()).
  void setConfiguration(SimTK::State& s, const Eigen::VectorXd& q) const;
  /// Sets every generalized speed to u = S(q) nu, which satisfies all
  /// constraints exactly (size numSpeeds()).
  void setSpeeds(SimTK::State& s, const Eigen::VectorXd& nu) const;
  void setCurrents(SimTK::State& s, const Eigen::VectorXd& currents) const;
  Eigen::VectorXd configuration(const SimTK::State& s) const;
  Eigen::VectorXd speeds(const SimTK::State& s) const;
  Eigen::VectorXd currents(const SimTK::State& s) const;

  /// Voltage source; not owned, must outlive its use (nullptr: the held
  /// voltages of the state are applied).
  void setVoltageLaw(const VoltageLaw* law) { voltage_law_ = law; }
  const VoltageLaw* voltageLaw() const { return voltage_law_; }
  /// Disturbance source; not owned, must outlive its use (nullptr: none).
  void setDisturbanceLaw(const DisturbanceLaw* law) { disturbance_law_ = law; }
  const DisturbanceLaw* disturbanceLaw() const { return disturbance_law_; }
  /// Position of each motor's current in the state's Y = [q, u, z]
  /// (motorNames() order): dY_i/dt = dI/dt of eq. (4) with
  /// d(dI/dt)/du = 1 / L between the saturation limits.
  std::vector<int> currentIndices(const SimTK::State& s) const;
  /// Applies the amplifier saturation |u_k| <= u_max,k to commanded voltages.
  Eigen::VectorXd saturateVoltages(const Eigen::VectorXd& u) const;
  /// Held voltages, a discrete state variable used when no law is set
  /// (zero-order hold). Changing them invalidates Stage::Dynamics.
  void setHeldVoltages(SimTK::State& s, const Eigen::VectorXd& u) const;
  Eigen::VectorXd heldVoltages(const SimTK::State& s) const;
  /// The model's switching functions with this plant's options and
  /// voltage law: per limited arm joint with stops on, its upper and lower
  /// stop and their damping's clamp; per motor under a voltage law, its
  /// upper and lower saturation; per arm joint with friction, its zero
  /// speed. Held voltages switch only where the caller changes them.
  std::vector<SwitchingFunction> switchingFunctions() const;
  /// Their values at the state, in that order (g has one entry each);
  /// realizes Stage::Velocity.
  void evaluateSwitchingFunctions(const SimTK::State& s, double* g) const;
  /// Whether a zero of function i at the state is the model's: a
  /// stop_damping zero counts only inside its stop; every other always.
  bool switchingFunctionApplies(const SimTK::State& s, int i) const;
  /// Voltages actually applied (after saturation) [V]; realizes Dynamics.
  Eigen::VectorXd appliedVoltages(const SimTK::State& s) const;
  /// External generalized forces tau_nu added to the plant (default zero).
  void setExternalForces(SimTK::State& s, const Eigen::VectorXd& tau_nu) const;
  /// Lock (true) or free every arm joint (and its rotor).
  void lockArm(SimTK::State& s, bool locked) const;

  // --- Queries. Each realizes what it needs on the given state. ---------

  /// Joint-space mass matrix M(q) = S^T M_full S in nu coordinates.
  Eigen::MatrixXd massMatrix(const SimTK::State& s) const;
  /// h(q, nu) = C(q, nu) nu + G(q): Coriolis, centrifugal and gravity.
  Eigen::VectorXd biasForces(const SimTK::State& s) const;
  /// G(q): gravity part of h.
  Eigen::VectorXd gravityForces(const SimTK::State& s) const;
  /// The arm block M_a(q) of the mass matrix (n_arm x n_arm).
  Eigen::MatrixXd armMassMatrix(const SimTK::State& s) const;
  /// R_a: arm rows, platform columns [v, omega] of M (eq. 1: R_a qddot_v);
  /// R_v = R_a^T (eq. 2). Empty for a fixed base.
  Eigen::MatrixXd armPlatformCoupling(const SimTK::State& s) const;
  /// Eq. (45) terms at the state. Mobile base only.
  ReducedPlatformDynamics reducedPlatformDynamics(const SimTK::State& s) const;
  /// Generalized forces of motors (N K_T I), friction and joint stops in nu
  /// coordinates, at the state's currents and speeds.
  Eigen::VectorXd actuatorForces(const SimTK::State& s) const;
  /// Forward dynamics of the whole plant (motors, friction, stops, gravity,
  /// external forces of the state): nudot (from dynamicsAccelerations where
  /// the rotor model has them).
  Eigen::VectorXd forwardDynamics(const SimTK::State& s) const;
  /// Inverse dynamics: tau_nu = M nudot + h, the total generalized force
  /// that produces nudot at (q, nu).
  Eigen::VectorXd inverseDynamics(const SimTK::State& s, const Eigen::VectorXd& nudot) const;
  EnergyReport energy(const SimTK::State& s) const;
  /// Largest velocity-constraint violation (m/s for the rolling
  /// constraints, rad/s for the gears).
  double constraintError(const SimTK::State& s) const;
  /// Lateral velocity of the axle midpoint P0 [m/s] (zero when rolling).
  double lateralAxleSpeed(const SimTK::State& s) const;
  /// Velocity of P_c, the platform's centre of mass (eq. 5's output point).
  Eigen::Vector2d comPointVelocity(const SimTK::State& s) const;
  /// ZMP with the accelerations of the state (forward dynamics).
  ZmpReport zmp(const SimTK::State& s) const;
  /// ZMP with prescribed nudot (e.g. zero: quasi-static).
  ZmpReport zmp(const SimTK::State& s, const Eigen::VectorXd& nudot) const;

  /// Per entry of the system's Y = [q, u, z]: how much larger the entry's
  /// errors are than those of the independent coordinates and speeds it
  /// follows, max(1, max_j |S_ij|) for a wheel's or rotor's angle and speed
  /// (a wheel rotor turns N / r times faster than the platform drives), 1
  /// otherwise. Absolute tolerances scaled by it ask the same accuracy of
  /// the platform's motion from every entry (CvodeOptions::atol_scale).
  std::vector<double> toleranceScales(const SimTK::State& s) const;
  /// Positions of the state's q the plant's dynamics do not depend on
  /// (CvodeOptions::ignorable_q), ascending: every rotor's angle (the rotor
  /// bodies are built axisymmetric, with their centre of mass on the axis)
  /// and, on a mobile base, the platform's x and y (a level floor, uniform
  /// gravity, rolling constraints and forces that do not change when the
  /// robot is carried across the floor). A voltage law that reads the
  /// platform's position makes x and y matter again: its owner decides.
  std::vector<int> ignorablePositions(const SimTK::State& s) const;
  /// The system's accelerations udot (Simbody's u) at Stage::Dynamics, for
  /// an integrator that then needs no Stage::Acceleration
  /// (CvodeOptions::dynamics_accelerations): with the armature and gyrostat
  /// rotor models their element solves the constrained dynamics for udot
  /// while the forces are computed, and Simbody's Stage::Acceleration
  /// solves them again. Null with the rotor bodies (or without rotor
  /// inertia), or when s is not realized to Dynamics since its last change.
  const SimTK::Vector* dynamicsAccelerations(const SimTK::State& s) const;
  /// Whether dynamicsAccelerations can give them (the rotor model's).
  bool hasDynamicsAccelerations() const;
  /// S(q): full generalized speeds u = S nu (rows: Simbody u, cols: nu).
  Eigen::MatrixXd speedMap(const SimTK::State& s) const;

 private:
  struct Impl;
  ZmpReport zmpFromUDot(const SimTK::State& s, const SimTK::Vector& udot) const;
  SimTK::Vector speedMapDotTimesNu(const SimTK::State& s) const;
  SimTK::Vector fullForcesFromNu(const SimTK::State& s, const Eigen::VectorXd& tau_nu) const;
  Eigen::VectorXd nuDotFromUDot(const SimTK::State& s, const SimTK::Vector& udot) const;

  RobotDescription robot_;
  PlantOptions options_;
  std::vector<std::string> coordinate_names_;
  std::vector<std::string> speed_names_;
  std::vector<std::string> arm_joint_names_;
  std::vector<std::string> motor_names_;
  std::vector<Motor> motors_;
  const VoltageLaw* voltage_law_ = nullptr;
  const DisturbanceLaw* disturbance_law_ = nullptr;
  std::unique_ptr<Impl> impl_;
  friend class MotorElectricsImpl;
};

}  // namespace mobman

#endif  // MOBMAN_MODEL_PLANT_H_
