#include "mobman/identification/motor_electrics.h"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>

#include "mobman/model/errors.h"
#include "mobman/model/format.h"

namespace mobman {

std::vector<MotorElectricsEstimate> EstimateMotorElectrics(const MotionLog& log,
                                                           const std::vector<double>& gear_ratio,
                                                           const LogOptions& options, int skip) {
  const std::string where = "log '" + log.path + "'";
  if (log.effort != EffortKind::kCurrent)
    throw InputError(where + ": the motor electrics need armature currents (i_<joint> columns)");
  if (log.voltage.size() == 0)
    throw InputError(where + ": the motor electrics need armature voltages (u_<joint> columns)");
  const int nj = static_cast<int>(log.joints.size());
  if (static_cast<int>(gear_ratio.size()) != nj) {
    throw InputError("motor electrics: " + std::to_string(gear_ratio.size()) + " gear ratios for " +
                     std::to_string(nj) + " joints");
  }
  const int first = skip, last = log.rows() - skip, rows = last - first;
  if (rows < 10) {
    throw InputError(where + ": " + std::to_string(std::max(rows, 0)) +
                     " samples after leaving out the ends, at least 10 are needed");
  }
  std::vector<MotorElectricsEstimate> out;
  for (int j = 0; j < nj; ++j) {
    // Parallel filtering: every signal of eq. (4) through the same zero-phase
    // low-pass as dI/dt. A noisy current sensor puts noise in the regressor
    // (errors in variables), which biases least squares (r towards 0, L
    // anywhere); filtered, that noise shrinks by the ratio of the cut-off to
    // the Nyquist frequency while the equation, linear, still holds.
    Eigen::VectorXd di, i_f, u_f, qd_f;
    try {
      di = FilteredDerivative(log.t, log.current.col(j), options);
      i_f = ZeroPhaseLowPass(log.t, log.current.col(j), options);
      u_f = ZeroPhaseLowPass(log.t, log.voltage.col(j), options);
      qd_f = log.dq_derived ? Eigen::VectorXd(log.dq.col(j))
                            : ZeroPhaseLowPass(log.t, log.dq.col(j), options);
    } catch (const InputError& e) {
      throw InputError(where + ": " + e.what());
    }
    // Eq. (4): u = r I + L dI/dt + K_e (N qdot).
    Eigen::MatrixXd A(rows, 3);
    Eigen::VectorXd b(rows);
    for (int k = first; k < last; ++k) {
      A(k - first, 0) = i_f[k];
      A(k - first, 1) = di[k];
      A(k - first, 2) = gear_ratio[j] * qd_f[k];
      b[k - first] = u_f[k];
    }
    // Scaled columns: L's column is 1e3-1e4 times the others' scale.
    const Eigen::Vector3d s = A.colwise().norm().transpose();
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A * s.cwiseMax(1e-300).cwiseInverse().asDiagonal(),
                                                Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::Vector3d sv = svd.singularValues();
    if (!(s.minCoeff() > 0) || sv[2] < 1e-8 * sv[0]) {
      throw InputError(where + ", joint '" + log.joints[j] +
                       "': the current, its rate and the speed are (nearly) proportional; "
                       "r, L and K_e cannot be separated (excite the motor with varying voltage "
                       "at several speeds)");
    }
    const Eigen::Vector3d x = s.cwiseInverse().asDiagonal() * svd.solve(b);
    const Eigen::VectorXd res = b - A * x;
    // The filtered residuals are correlated: about 2 f_c / rate of the
    // samples are independent, which widens the covariance by rate / (2 f_c).
    const double rate = (rows - 1) / (log.t[last - 1] - log.t[first]);
    const double correlation = std::max(1.0, rate / (2.0 * options.derivative_cutoff_hz));
    const double sigma2 = correlation * res.squaredNorm() / std::max(1, rows - 3);
    // Cov = sigma^2 S^-1 V Sigma^-2 V^T S^-1.
    const Eigen::Matrix3d V = svd.matrixV();
    const Eigen::Matrix3d cov = sigma2 * s.cwiseInverse().asDiagonal() * V *
                                sv.cwiseAbs2().cwiseInverse().asDiagonal() * V.transpose() *
                                s.cwiseInverse().asDiagonal();
    MotorElectricsEstimate e;
    e.joint = log.joints[j];
    e.resistance = x[0];
    e.inductance = x[1];
    e.back_emf_constant = x[2];
    e.resistance_sd = std::sqrt(cov(0, 0));
    e.inductance_sd = std::sqrt(cov(1, 1));
    e.back_emf_constant_sd = std::sqrt(cov(2, 2));
    e.residual_rms = std::sqrt(res.squaredNorm() / rows);
    out.push_back(e);
  }
  return out;
}

}  // namespace mobman
