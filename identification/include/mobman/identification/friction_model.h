// The friction model of each joint in an identification (issue 19): what
// the regression adds to the rigid-body model's viscous and Coulomb terms
// (fv qdot + fc tanh(qdot / s), parametric_model.h).
//
//   coulomb     viscous and symmetric Coulomb friction (the default).
//   asymmetric  a per-direction Coulomb term: fc+ when qdot > 0, fc- when
//               qdot < 0. fc+ s+ - fc- s- with s+- = (1 +- tanh(qdot / s)) / 2
//               is fc tanh(qdot / s) + dfc, fc = (fc+ + fc-) / 2 and
//               dfc = (fc+ - fc-) / 2: one constant column, dfc_<joint>.
//   offset      a constant torque tau0_<joint> (sensor bias, gravity-
//               compensation residual). The same column as dfc: a log cannot
//               tell an asymmetric Coulomb term from an offset, so a joint
//               takes one or the other, never both.
//   sigmoid     the Coulomb term of the form used in published
//               identifications of torque-controlled arms (Gaz et al. 2019):
//               f1 / (1 + exp(-f2 (qdot + f3))) - f1 / (1 + exp(-f2 f3)),
//               zero at rest. f1 is the Coulomb column's parameter (linear,
//               in the regressor); f2 [s/rad] and f3 [rad/s] are nonlinear
//               and go into the Ceres cost. The linear estimates (OLS, WLS)
//               use the tanh shape, the Ceres start point f2 = 2 / s, f3 = 0
//               gives f1 (sigma(2 qdot / s) - 1/2) = (f1 / 2) tanh(qdot / s).
// Any of them with "+offset" unless asymmetric, e.g. "sigmoid+offset".
#ifndef MOBMAN_IDENTIFICATION_FRICTION_MODEL_H_
#define MOBMAN_IDENTIFICATION_FRICTION_MODEL_H_

#include <string>
#include <vector>

namespace mobman {

/// The friction terms identified for one joint beyond viscous and Coulomb friction.
struct JointFriction {
  bool asymmetric = false;  ///< per-direction Coulomb (one constant column, dfc)
  bool offset = false;      ///< constant torque offset (one constant column, tau0)
  bool sigmoid = false;     ///< sigmoid Coulomb shape, f2 and f3 in the Ceres cost
  bool constantColumn() const { return asymmetric || offset; }
  std::string name() const;  ///< "coulomb", "asymmetric", "sigmoid+offset", ...
};

/// The friction model of the arm's joints: which columns the regressor gets.
struct FrictionModel {
  std::vector<JointFriction> joints;  ///< one per arm joint, the arm's order
  int numConstantColumns() const;
  bool anySigmoid() const;
  bool empty() const { return joints.empty(); }
};

/// Parses "[JOINT=]MODEL,..." (MODEL: coulomb, asymmetric, sigmoid, each
/// optionally "+offset" except asymmetric); an item without JOINT= applies
/// to every joint not named. Throws InputError naming `what`, the item and
/// the joint for an unknown model or joint or asymmetric+offset.
FrictionModel ParseFrictionModel(const std::string& spec, const std::vector<std::string>& joints,
                                 const std::string& what);

/// The sigmoid term and its derivatives in f1, f2, f3 (d[0..2]).
double SigmoidFriction(double qd, double f1, double f2, double f3, double* d = nullptr);

}  // namespace mobman

#endif  // MOBMAN_IDENTIFICATION_FRICTION_MODEL_H_
