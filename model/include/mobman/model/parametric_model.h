// Parametric rigid-body model of a serial arm on a fixed base, templated on
// the scalar so that Ceres can differentiate it (ENVIRONMENT pitfall 8).
//
// It gives M(q), C(q, qdot) qdot + G(q), G(q), inverse dynamics and the
// linear regressor Y(q, qdot, qddot) with tau = Y pi (Atkeson, An and
// Hollerbach 1986; Khalil and Dombre 2002), for the arm's links plus
// geared rotors (reflected inertia and gyroscopic coupling, as in the
// Simbody plant) and smooth friction. With the true parameters it agrees with
// the Simbody plant built with PlantOptions::fixed_base (tested to near
// machine precision). The nominal M_a0 and C_a10 of eq. (10) of the paper are
// this model with nominal or identified parameters.
//
// Parameter vector pi, for n joints (size 13 n):
//   [ link 1 .. link n: m, m c_x, m c_y, m c_z, I_xx, I_xy, I_xz, I_yy, I_yz, I_zz
//       (first moment and inertia about the link frame's origin, link axes;
//        units kg, kg m, kg m^2),
//     J_1 .. J_n: rotor inertias about the motor axis [kg m^2],
//     fv_1 .. fv_n: viscous friction [N m s/rad],
//     fc_1 .. fc_n: Coulomb friction [N m] ]
// Friction torque of joint i: fv_i qdot_i + fc_i tanh(qdot_i / s).
#ifndef MOBMAN_MODEL_PARAMETRIC_MODEL_H_
#define MOBMAN_MODEL_PARAMETRIC_MODEL_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "mobman/model/robot_description.h"

namespace mobman {

/// Mass of the small rotor bodies of the Simbody plant [kg], a point mass on
/// the joint axis that the parametric model counts in the carrying link.
inline constexpr double kRotorBodyMass = 1e-3;

/// Kinematic structure of a serial arm (double: not identified).
struct ArmStructure {
  std::vector<std::string> joint_names;  ///< movable joints, base to tip
  std::vector<std::string> link_names;   ///< link moved by each joint
  /// Joint frame in the previous link's frame (the base for joint 1).
  std::vector<Eigen::Isometry3d> X_parent_joint;
  std::vector<Eigen::Vector3d> axis;  ///< unit, joint frame
  std::vector<double> gear_ratio;     ///< N of each joint's motor
  /// Joint limits of the description [rad] (n each; +-pi for a continuous joint).
  Eigen::VectorXd q_lower, q_upper;
  Eigen::Vector3d gravity_base = Eigen::Vector3d(0, 0, -9.80665);  ///< in base frame [m/s^2]
  double coulomb_smoothing_speed = 0.01;                           ///< s in tanh(qdot / s) [rad/s]
  int n() const { return static_cast<int>(joint_names.size()); }
  int numParameters() const { return 13 * n(); }
  /// Where joint j's own parameters are in pi: its rotor inertia J, viscous
  /// friction fv and Coulomb friction fc (the layout above).
  int rotorInertiaIndex(int j) const { return 10 * n() + j; }
  int viscousFrictionIndex(int j) const { return 11 * n() + j; }  ///< fv of joint j in pi
  int coulombFrictionIndex(int j) const { return 12 * n() + j; }  ///< fc of joint j in pi
  /// Names of the entries of pi, e.g. "m_upper_arm", "J_elbow".
  std::vector<std::string> parameterNames() const;
};

/// Builds the arm from its base link (the description's arm_base_link by
/// default) along the movable joints. Links joined by fixed joints are
/// merged. Throws InputError if the arm is not a serial chain.
ArmStructure BuildArmStructure(const RobotDescription& robot, double gravity = 9.80665,
                               const std::string& base_link = "");

/// The true parameter vector of the description (links merged as the plant
/// merges them, payload at the hand, rotor body masses on their carriers).
/// payload_mass < 0: the description's payload.
Eigen::VectorXd StandardParameters(const RobotDescription& robot, const ArmStructure& arm,
                                   double payload_mass = -1.0);

/// The inverse of StandardParameters: the description whose arm links carry
/// the parameters pi (13 n; nominal or identified) and whose arm motors
/// carry its rotor inertias and friction. Each moving body's parameters go
/// to its arm link (links merged into it and the payload then have no mass:
/// pi already counts them); the rotor body masses that StandardParameters
/// adds are taken out again, so that a Plant built from the result has the
/// mass distribution pi describes (a round trip reproduces pi to rounding).
/// Throws InputError naming the link if pi gives a body no positive mass or
/// an inertia that is not positive definite (not physical: Simbody needs it).
RobotDescription WithStandardParameters(const RobotDescription& robot, const ArmStructure& arm,
                                        const Eigen::VectorXd& pi);

/// What the inverse dynamics includes.
struct DynamicsTerms {
  bool inertia = true;   ///< the terms in qddot
  bool velocity = true;  ///< Coriolis, centrifugal and gyroscopic terms
  bool gravity = true;
  bool friction = true;
};

template <typename T>
using VectorX = Eigen::Matrix<T, Eigen::Dynamic, 1>;
template <typename T>
using MatrixX = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;

/// Recursive Newton-Euler inverse dynamics: joint torques [N m] that produce
/// qddot at (q, qdot); sizes n; pi of size 13 n.
template <typename T>
VectorX<T> InverseDynamics(const ArmStructure& arm, const VectorX<T>& pi, const VectorX<T>& q,
                           const VectorX<T>& qd, const VectorX<T>& qdd,
                           const DynamicsTerms& terms = {});

/// Regressor Y (n x 13 n) with InverseDynamics(..., all terms) = Y pi.
template <typename T>
MatrixX<T> Regressor(const ArmStructure& arm, const VectorX<T>& q, const VectorX<T>& qd,
                     const VectorX<T>& qdd);

/// Joint-space mass matrix M(q) (n x n), including reflected rotor inertia.
template <typename T>
MatrixX<T> MassMatrix(const ArmStructure& arm, const VectorX<T>& pi, const VectorX<T>& q);

/// C(q, qdot) qdot + G(q) (no friction).
template <typename T>
VectorX<T> BiasForces(const ArmStructure& arm, const VectorX<T>& pi, const VectorX<T>& q,
                      const VectorX<T>& qd);

/// G(q).
template <typename T>
VectorX<T> GravityForces(const ArmStructure& arm, const VectorX<T>& pi, const VectorX<T>& q);

}  // namespace mobman

#endif  // MOBMAN_MODEL_PARAMETRIC_MODEL_H_
