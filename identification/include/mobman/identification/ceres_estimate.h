// The Ceres estimate of the base parameters (issue 5): robust
// M-estimation on the regressor equations tau = Y_base theta, with
// covariance from Ceres, and a physically consistent mode in which every
// link's pseudo-inertia is parametrised by its log-Cholesky factor
// (Rucker and Wensing 2022, "Smooth parameterization of rigid-body inertia",
// doi:10.1109/LRA.2022.3144517), so that masses are positive and inertias
// satisfy the triangle inequalities by construction.
//
// Residuals are each joint equation divided by that joint's noise scale
// sigma_j (the OLS residual RMS, as in WLS): the robust loss acts on
// dimensionless residuals, its scale is in units of sigma_j. Parameters are
// column-scaled inside the solver (units kg against kg m^2).
//
// Covariance: Ceres' Covariance (DENSE_SVD, the loss switched off) gives
// (J^T J)^-1; the M-estimator's asymptotic covariance (Huber 1981, eq. 7.6.5)
// multiplies it by [sum psi^2 / (m - p)] / [sum psi' / m]^2, psi the
// derivative of the loss at the residuals; with no loss this is sigma^2
// (J^T J)^-1, the least-squares covariance.
#ifndef MOBMAN_IDENTIFICATION_CERES_ESTIMATE_H_
#define MOBMAN_IDENTIFICATION_CERES_ESTIMATE_H_

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "mobman/identification/base_parameters.h"
#include "mobman/identification/least_squares.h"
#include "mobman/model/parametric_model.h"

namespace ceres {
class CostFunction;
}

namespace mobman {

enum class RobustLoss { kNone, kHuber, kCauchy };

/// "none", "huber", "cauchy"; throws InputError naming `what` otherwise.
RobustLoss ParseRobustLoss(const std::string& name, const std::string& what);
std::string RobustLossName(RobustLoss loss);

/// Settings of the robust Ceres estimate of the base parameters.
struct CeresOptions {
  RobustLoss loss = RobustLoss::kHuber;
  /// Loss scale in units of each joint's sigma: 1.345 gives the Huber
  /// estimator 95 % efficiency on Gaussian noise (Huber 1981).
  double loss_scale = 1.345;
  int max_iterations = 100;
  /// Ceres' stopping tests: the relative change of the cost, and of the
  /// parameters, in an iteration below these (> 0).
  double function_tolerance = 1e-14;
  double parameter_tolerance = 1e-12;  ///< see function_tolerance
  int threads = 2;
  /// s of the Coulomb term tanh(qdot / s) [rad/s] (the sigmoid's start).
  double coulomb_smoothing_speed = 0.01;
  /// Start point (base parameters); empty: the OLS estimate.
  Eigen::VectorXd initial;
  /// Compute the covariance (std_dev, condition number); false: the fits of
  /// a cross-validation, which use only theta (the covariance was half of a
  /// fit's time).
  bool covariance = true;
  void Validate() const;  ///< throws InputError naming the bad field
};

/// A Ceres estimate of the base parameters with its uncertainty and the solver's report.
struct CeresEstimate {
  std::string method;            ///< "ceres" or "ceres-consistent"
  Eigen::VectorXd theta;         ///< base parameters
  Eigen::VectorXd std_dev;       ///< from Ceres' covariance, see above
  Eigen::MatrixXd covariance;    ///< of theta
  Eigen::VectorXd residual_rms;  ///< per joint [N m]
  Eigen::VectorXd joint_sigma;   ///< the per-joint scales sigma_j [N m]
  double condition_number = 0.0;
  int iterations = 0;
  double initial_cost = 0.0, final_cost = 0.0;
  std::string termination;  ///< Ceres' termination message
  int outliers = 0;         ///< residuals beyond the loss scale at the solution
  /// Consistent mode only: the physically consistent standard parameters
  /// (13 n, then the friction constant columns) whose base parameters are theta.
  Eigen::VectorXd standard;
  /// Sigmoid friction: f2 [s/rad], f3 [rad/s] of each sigmoid joint in joint
  /// order (the Coulomb base column holds f1), their standard deviations;
  /// empty without sigmoid joints.
  Eigen::VectorXd sigmoid, sigmoid_std_dev;
};

/// Robust estimate of the base parameters. Throws InputError listing the
/// base parameters the data cannot identify when the stacked regressor is
/// rank-deficient, or when Ceres fails (its message).
/// `ols`, if given, is the OLS estimate of the same data (else computed).
CeresEstimate EstimateCeres(const Regression& data, const BaseParameters& base,
                            const CeresOptions& options, const std::string& log_path,
                            const LinearEstimate* ols = nullptr);

/// The largest ConsistentOptions::prior_weight.
constexpr double kMaxPriorWeight = 1e6;

/// Settings of the physically consistent estimate (positive-definite inertias in log-Cholesky
/// coordinates).
struct ConsistentOptions {
  /// Weight of the pull towards the prior (the description's parameters) in
  /// log-Cholesky coordinates, relative to one equation's worth of data: it
  /// only fixes the directions the data leave free (the non-base ones).
  double prior_weight = 1e-6;
  int max_iterations = 200;
  /// Throws InputError for a prior weight outside (0, kMaxPriorWeight] or
  /// max_iterations < 1.
  void Validate() const;
};

/// Physically consistent estimate: standard parameters pi(phi) with each
/// link's pseudo-inertia U U^T (U upper triangular, exp on its diagonal),
/// rotor inertias and friction coefficients bounded below by zero, fitted to
/// the robust estimate `unconstrained` through its information matrix:
/// minimises ||L^T (K pi(phi) - theta)||^2 + prior, with K pi the base
/// parameters and L L^T = Cov^-1, which is the robust cost's Gauss-Newton
/// model at theta (exact for the weighted least-squares cost).
/// `prior` is the description's standard parameters (13 n); `data` gives
/// the residual RMS. Standard deviations and covariance are the
/// unconstrained estimate's (the constraints are inequalities: where none
/// is active they change neither).
CeresEstimate EstimateConsistent(const ArmStructure& arm, const BaseParameters& base,
                                 const Regression& data, const CeresEstimate& unconstrained,
                                 const Eigen::VectorXd& prior, const ConsistentOptions& options,
                                 const std::string& log_path);

/// Log-Cholesky coordinates of one link (10): alpha, d1, d2, d3, s12, s23,
/// s13, t1, t2, t3 (Rucker and Wensing 2022, eq. 12).
template <typename T>
void LinkFromLogCholesky(const T* phi, T* link);  // link: m, m c (3), I (6) at the link frame
/// The inverse map; throws InputError if the link's pseudo-inertia is not
/// positive definite.
Eigen::Matrix<double, 10, 1> LogCholeskyFromLink(const double* link, const std::string& name);

/// Checks of a link's standard parameters: mass > 0 and the inertia about
/// the centre of mass positive with the triangle inequalities; the smallest
/// eigenvalue of the pseudo-inertia (> 0 iff consistent) is written.
bool IsPhysicallyConsistent(const double* link, double* min_pseudo_eigenvalue = nullptr);

/// The cost functions, for gradient checks: one regression row (residual
/// y . x - b) and the consistent mode's data term.
std::unique_ptr<ceres::CostFunction> MakeRegressionRowCost(const Eigen::VectorXd& row, double b);
std::unique_ptr<ceres::CostFunction> MakeConsistentCost(const ArmStructure& arm,
                                                        const BaseParameters& base,
                                                        const Eigen::MatrixXd& Lt,
                                                        const Eigen::VectorXd& theta);

}  // namespace mobman

#endif  // MOBMAN_IDENTIFICATION_CERES_ESTIMATE_H_
