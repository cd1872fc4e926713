// Modified Elman neural network (MENN) of Section 4.1.2 of the paper
// (Mbede et al., "Intelligent mobile manipulator navigation using adaptive
// neuro-fuzzy systems"), eqs. (21)-(28), with the weight tuning laws
// (39)-(40) and (59)-(60).
//
//   x_1 = [1; c; s .* u]           bias, context units, scaled measured inputs
//   z   = V^T x_1,   sigma_i = 1 / (1 + exp(-z_i))            eq. (21)
//   y   = W^T [1; sigma(z)]                                   eqs. (22), (25)
//
// Context units (the Pham-Liu modification of Elman's network: a context
// unit with self-feedback keeps a decaying copy of its hidden unit's past
// output; Pham and Liu, 1992) in continuous time:
//   T_c dc/dt = sigma(z) - c,
// the limit of c(k) = alpha c(k-1) + (1 - alpha) sigma(k-1) with
// alpha = exp(-dt / T_c). The hidden layer has a constant unit (the bias of
// the output layer), as in Lewis et al. (1996); its Jacobian row is zero.
//
// Tuning (eqs. 39-40 with sigma'^T in eq. 40, see docs/control.md):
//   dW/dt = G1 sigma a^T - G1 sigma' V^T x_1 a^T - k G1 ||a|| W
//   dV/dt = G2 x_1 (sigma'^T W a)^T              - k G2 ||a|| V
// Lewis, Yesildirek and Liu (1996), IEEE TNN 7(2), doi:10.1109/72.485674.
#ifndef MOBMAN_CONTROL_MENN_H_
#define MOBMAN_CONTROL_MENN_H_

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace mobman {

/// Sizes and gains of one MENN; maps onto a `menn:` block of a configuration.
struct MennOptions {
  int inputs = 0;                       ///< measured inputs u, > 0
  int outputs = 0;                      ///< outputs y, > 0
  int hidden = 8;                       ///< hidden (sigmoid) units n_h, > 0
  double context_time_constant = 0.05;  ///< T_c of the context units [s], > 0
  double gain_w = 20.0;                 ///< G1 = gain_w I of eq. (39), > 0
  double gain_v = 5.0;                  ///< G2 = gain_v I of eq. (40), >= 0 (0: V fixed)
  double e_modification = 0.05;         ///< k of eqs. (39)-(40), >= 0 (0: no e-modification)
  double initial_v_scale = 0.5;         ///< V(0) uniform in [-s, s] (seeded), W(0) = 0; >= 0
  /// s of x_1 = [1; c; s .* u] (size inputs, each > 0; empty: all 1).
  std::vector<double> input_scale;
  /// Throws InputError naming prefix.field, the value and the bound.
  void Validate(const std::string& prefix) const;
};

/// Everything one evaluation of the network computes.
struct MennEvaluation {
  Eigen::VectorXd x1;         ///< [1; c; s .* u], size 1 + n_h + inputs
  Eigen::VectorXd z;          ///< V^T x_1, size n_h
  Eigen::VectorXd sigma;      ///< [1; sigma(z)], size 1 + n_h
  Eigen::VectorXd sigma_dot;  ///< sigma_i (1 - sigma_i), the diagonal of sigma' (size n_h)
  Eigen::VectorXd y;          ///< W^T sigma, size outputs
};

/// The network's description; its working state is a flat vector
/// [vec(W) ((1 + n_h) x outputs, column-major); vec(V) ((1 + n_h + inputs)
/// x n_h); c (n_h)] so that it can be integrated with the plant.
class Menn {
 public:
  /// Throws InputError for invalid options.
  explicit Menn(const MennOptions& options);
  const MennOptions& options() const { return options_; }
  int numInputs() const { return options_.inputs; }
  int numOutputs() const { return options_.outputs; }
  int numHidden() const { return options_.hidden; }
  int numX1() const { return 1 + options_.hidden + options_.inputs; }
  int sizeW() const { return (1 + options_.hidden) * options_.outputs; }
  int sizeV() const { return numX1() * options_.hidden; }
  int stateSize() const { return sizeW() + sizeV() + options_.hidden; }
  /// W = 0, V uniform in [-initial_v_scale, initial_v_scale] from the seed,
  /// context at sigma(0) = 1/2.
  Eigen::VectorXd initialState(std::uint64_t seed) const;

  /// Eqs. (21), (22), (25) at the state for inputs u (size inputs).
  void Evaluate(const double* state, const Eigen::VectorXd& u, MennEvaluation* e) const;
  /// Writes dstate/dt (size stateSize()): the tuning laws with the error a
  /// (size outputs) and the context dynamics.
  void Derivatives(const double* state, const MennEvaluation& e, const Eigen::VectorXd& a,
                   double* state_dot) const;
  /// dy/dstate (outputs x stateSize()) at the evaluation e of the state:
  /// eqs. (21), (22), (25) differentiated, dy/dW_io = sigma_i e_o,
  /// dy/dV_kh = W_(1+h),: sigma'_h x_1,k, dy/dc_i = sum_h W_(1+h),: sigma'_h
  /// V_(1+i),h (the context units enter x_1).
  void OutputJacobian(const double* state, const MennEvaluation& e, Eigen::MatrixXd* J) const;
  /// d||Z||_F/dstate (stateSize()): [W; V] / ||Z||_F, zero in the context
  /// units; zero at Z = 0, where the norm has no gradient.
  void WeightNormGradient(const double* state, Eigen::VectorXd* g) const;
  /// ||Z||_F with Z = diag{W, V} (eq. 24): sqrt(||W||_F^2 + ||V||_F^2).
  double WeightNorm(const double* state) const;
  double NormW(const double* state) const;
  double NormV(const double* state) const;

  Eigen::Map<const Eigen::MatrixXd> W(const double* state) const;
  Eigen::Map<const Eigen::MatrixXd> V(const double* state) const;
  Eigen::Map<const Eigen::VectorXd> context(const double* state) const;

 private:
  MennOptions options_;
  Eigen::VectorXd scale_;
};

}  // namespace mobman

#endif  // MOBMAN_CONTROL_MENN_H_
