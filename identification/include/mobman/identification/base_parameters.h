// Identifiable base parameters of a serial arm, computed numerically from
// its regressor (Gautier 1990, "Numerical calculation of the base inertial
// parameters of robots", doi:10.1109/ROBOT.1990.126315): QR with column
// pivoting of the regressor stacked over random states.
#ifndef MOBMAN_IDENTIFICATION_BASE_PARAMETERS_H_
#define MOBMAN_IDENTIFICATION_BASE_PARAMETERS_H_

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "mobman/identification/friction_model.h"
#include "mobman/model/parametric_model.h"

namespace mobman {

/// tau = Y pi = Y_I pi_base with pi_base = pi_I + beta pi_D.
struct BaseParameters {
  int rank = 0;                     ///< number of base parameters r
  std::vector<int> independent;     ///< indices in pi of the base set I (size r)
  std::vector<int> dependent;       ///< the other indices D, in beta's column order
  std::vector<int> unidentifiable;  ///< indices in D that enter no base parameter (zero column)
  Eigen::MatrixXd beta;             ///< r x |D|
  std::vector<std::string> names;   ///< each base parameter as "p + c p' + ..."
  /// Friction constant columns (WithFriction): extended standard index
  /// 13 n + c belongs to joint constant_column_joint[c] (row of the joint).
  std::vector<int> constant_column_joint;
  /// Per joint, the base column of its Coulomb parameter when the joint's
  /// friction is sigmoid (f1), else -1 (WithFriction).
  std::vector<int> sigmoid_column;
  /// Base parameters the estimators hold >= 0 (NonNegativeFriction: the
  /// joints' viscous and Coulomb coefficients; empty: every sign allowed).
  std::vector<int> nonnegative;
  /// pi_base = pi_I + beta pi_D from standard parameters pi (13 n, or
  /// 13 n + constant columns with WithFriction).
  Eigen::VectorXd FromStandard(const Eigen::VectorXd& pi) const;
  /// The base columns of a regressor Y (rows x 13 n): Y_I, the friction
  /// constant columns included (rows are joints 0..n-1 of one sample).
  Eigen::MatrixXd Reduce(const Eigen::MatrixXd& Y) const;
  int numStandard() const;  ///< 13 n + the number of constant columns
  /// The base parameter that is the standard (extended) parameter
  /// `standard_index` alone: its index in the base set, or -1 if that
  /// parameter is not in the base set I.
  int baseIndexOf(int standard_index) const;
  /// The extended standard index of friction constant column c: 13 n + c.
  int constantColumnIndex(int c) const;
};

/// The base parameters that are a joint's viscous (fv) or Coulomb (fc, a
/// sigmoid's f1) friction coefficient alone: physical friction takes no
/// energy from nowhere, fv >= 0 and fc >= 0. Offsets and an asymmetric
/// joint's dfc have either sign and are not listed.
std::vector<int> NonNegativeFriction(const BaseParameters& base, const ArmStructure& arm);

/// Base parameters of the arm from `samples` random states (joint angles in
/// the given ranges, speeds and accelerations uniform in +-2 rad/s and
/// +-5 rad/s^2) drawn from the seed. Columns whose pivot is below
/// tolerance times the largest are dependent.
BaseParameters ComputeBaseParameters(const ArmStructure& arm, const Eigen::VectorXd& q_lower,
                                     const Eigen::VectorXd& q_upper, int samples = 200,
                                     std::uint64_t seed = 1, double tolerance = 1e-9);

/// The base parameters with a friction model (friction_model.h): each
/// joint's constant column (dfc_<joint> or tau0_<joint>) appended as a base
/// parameter of its own (a constant is no rigid-body torque: the data's rank
/// test still checks), and the sigmoid joints' Coulomb columns located.
/// Throws InputError naming the joint when a sigmoid joint's Coulomb
/// parameter is merged with others (the sigmoid needs it alone).
BaseParameters WithFriction(const BaseParameters& base, const ArmStructure& arm,
                            const FrictionModel& friction);

}  // namespace mobman

#endif  // MOBMAN_IDENTIFICATION_BASE_PARAMETERS_H_
