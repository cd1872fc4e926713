// The classic identification baseline: ordinary and weighted linear least
// squares on the base parameters, tau = Y_base theta (Gautier and Khalil
// 1990; Swevers et al. 1997, doi:10.1109/70.631234).
#ifndef MOBMAN_IDENTIFICATION_LEAST_SQUARES_H_
#define MOBMAN_IDENTIFICATION_LEAST_SQUARES_H_

#include <Eigen/Core>
#include <string>
#include <vector>

#include "mobman/identification/base_parameters.h"
#include "mobman/identification/motion_log.h"

namespace mobman {

/// The regression problem of a torque log: sample k gives rows
/// [k n, k n + n) of Y (its base regressor) and tau.
struct Regression {
  Eigen::MatrixXd Y;    ///< (rows n) x r
  Eigen::VectorXd tau;  ///< (rows n)
  Eigen::VectorXd qd;   ///< joint speed of each row (rows n) [rad/s]
  int joints = 0;
  /// Per joint, the base column of a sigmoid Coulomb term, else -1
  /// (BaseParameters::sigmoid_column; empty: none).
  std::vector<int> sigmoid_column;
  /// Y theta with each sigmoid joint's Coulomb column replaced by the
  /// sigmoid shape of its (f2, f3) (`sigmoid`: two per sigmoid joint, in
  /// joint order; empty without sigmoid joints).
  Eigen::VectorXd Predict(const Eigen::VectorXd& theta,
                          const Eigen::VectorXd& sigmoid = Eigen::VectorXd()) const;
  int numSigmoid() const;
};

/// Per-joint RMS of a stacked residual (rows n).
Eigen::VectorXd JointRms(const Eigen::VectorXd& residual, int joints);

/// Stacks the base regressor over the log's samples, leaving out `skip`
/// samples at each end (the derivative filter's end effects). Throws
/// InputError naming the log if it has no torques (a current log whose
/// `tau` was not filled in) or too few equations for the base parameters.
Regression StackRegression(const ArmStructure& arm, const BaseParameters& base,
                           const MotionLog& log, int skip = 0);

/// The regressions' rows one after the other (the same arm and base).
Regression StackRegressions(const std::vector<Regression>& parts);

/// An ordinary or weighted least-squares estimate of the base parameters with its uncertainty.
struct LinearEstimate {
  std::string method;             ///< "ols" or "wls"
  Eigen::VectorXd theta;          ///< base parameters
  Eigen::VectorXd std_dev;        ///< from sigma^2 (Y^T W Y)^{-1}
  Eigen::VectorXd residual_rms;   ///< per joint [N m]
  Eigen::VectorXd joint_sigma;    ///< WLS: per-joint noise estimate used as weight (OLS: all 1)
  double condition_number = 0.0;  ///< of the stacked (weighted) regressor
};

/// Ordinary (weighted = false) or weighted least squares, the weights being
/// 1 / sigma_j with sigma_j each joint's OLS residual RMS. Throws InputError
/// listing the base parameters the data cannot identify when the stacked
/// regressor is rank-deficient (never a silent estimate).
LinearEstimate EstimateLeastSquares(const Regression& data, const BaseParameters& base,
                                    bool weighted, const std::string& log_path);

}  // namespace mobman

#endif  // MOBMAN_IDENTIFICATION_LEAST_SQUARES_H_
