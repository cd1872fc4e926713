// The nominal arm model the controllers use: M_a0(q), C_a10(q, qdot) of
// eq. (10) of the paper (Mbede et al., see robot_description.h), the gravity
// and friction the nominal feedforward compensates, and the nominal motor
// constants of f2_hat (eq. 18). It is the parametric model of
// parametric_model.h with nominal parameters (from the robot files) or
// identified ones; control/ reads it through this type only.
#ifndef MOBMAN_MODEL_NOMINAL_MODEL_H_
#define MOBMAN_MODEL_NOMINAL_MODEL_H_

#include <Eigen/Core>
#include <string>
#include <vector>

#include "mobman/model/parametric_model.h"
#include "mobman/model/robot_description.h"

namespace mobman {

/// Nominal model of the arm on a fixed base (sizes n = arm joints).
struct NominalArmModel {
  ArmStructure arm;
  Eigen::VectorXd parameters;  ///< pi, 13 n (parametric_model.h)
  std::vector<Motor> motors;   ///< nominal constants, arm joint order

  int n() const { return arm.n(); }
  /// M_a0(q) (n x n) [kg m^2], including the reflected rotor inertia.
  Eigen::MatrixXd massMatrix(const Eigen::VectorXd& q) const;
  /// C_a10(q, qdot) v with the Christoffel-symbol factorisation (for which
  /// dM_a0/dt - 2 C_a10 is skew-symmetric): the symmetric bilinear form of
  /// the velocity terms, C(q, qdot) v = [h(q, qdot + v) - h(q, qdot - v)] / 4
  /// with h(q, w) = C(q, w) w [N m].
  Eigen::VectorXd coriolisTimes(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                const Eigen::VectorXd& v) const;
  /// G(q) [N m].
  Eigen::VectorXd gravity(const Eigen::VectorXd& q) const;
  /// Joint friction at qdot (viscous + smooth Coulomb) [N m].
  Eigen::VectorXd friction(const Eigen::VectorXd& qd) const;
  /// M_a0(q) a + C_a10(q, qdot) v + G(q) + F(qdot) [N m], the nominal
  /// feedforward of the controllers (with a = qddot_r, v = qdot_r), in four
  /// recursive Newton-Euler passes instead of the n + 4 of the four terms
  /// apart: M_a0 a + G in one (at zero speed), C_a10 v as coriolisTimes.
  Eigen::VectorXd feedforward(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                              const Eigen::VectorXd& v, const Eigen::VectorXd& a) const;
  /// K_1 = N K_T per joint (eq. 15): joint torque per ampere [N m/A].
  Eigen::VectorXd torquePerAmpere() const;
};

/// The nominal model of a description: its arm, its standard parameters
/// with the given payload (< 0: the description's), its motors.
NominalArmModel MakeNominalArmModel(const RobotDescription& robot, double payload_mass = -1.0);

/// An identified model file (YAML, written by `mobman identify`, format in
/// docs/identification.md): the arm of `robot` with the file's standard
/// parameters (13 n, dynamically equivalent to the identified base
/// parameters) and, where the file gives them, its motor constants. Throws
/// InputError naming the file and the key for a malformed file or one whose
/// joints are not the robot's.
NominalArmModel LoadNominalArmModel(const std::string& path, const RobotDescription& robot);
/// The same from the file's text; `path` names it in messages.
NominalArmModel ParseNominalArmModel(const std::string& text, const std::string& path,
                                     const RobotDescription& robot);

}  // namespace mobman

#endif  // MOBMAN_MODEL_NOMINAL_MODEL_H_
