#include "mobman/identification/motor_electrics.h"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>

#include "mobman/model/robot_description.h"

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
    Eigen::VectorXd di;
    try {
      di = FilteredDerivative(log.t, log.current.col(j), options);
    } catch (const InputError& e) {
      throw InputError(where + ": " + e.what());
    }
    // Eq. (4): u = r I + L dI/dt + K_e (N qdot).
    Eigen::MatrixXd A(rows, 3);
    Eigen::VectorXd b(rows);
    for (int k = first; k < last; ++k) {
      A(k - first, 0) = log.current(k, j);
      A(k - first, 1) = di[k];
      A(k - first, 2) = gear_ratio[j] * log.dq(k, j);
      b[k - first] = log.voltage(k, j);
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
    const double sigma2 = res.squaredNorm() / std::max(1, rows - 3);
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
