#include "mobman/identification/least_squares.h"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <thread>
#include <vector>

#include "column_scaling.h"
#include "mobman/identification/friction_model.h"
#include "mobman/model/robot_description.h"

namespace mobman {

Regression StackRegression(const ArmStructure& arm, const BaseParameters& base,
                           const MotionLog& log, int skip) {
  const std::string where = "log '" + log.path + "'";
  const int n = arm.n();
  // A current log qualifies once its torques are filled in (N K_T i).
  if (log.tau.rows() != log.rows() || log.tau.cols() != n) {
    throw InputError(where +
                     ": has armature currents (i_<joint>) and no joint torques; the "
                     "regression needs tau_<joint> (or the currents times N K_T)");
  }
  if (static_cast<int>(log.joints.size()) != n) {
    throw InputError(where + ": has " + std::to_string(log.joints.size()) +
                     " joints, the arm has " + std::to_string(n));
  }
  const int first = skip, last = log.rows() - skip;
  const int rows = std::max(0, last - first);
  if (rows * n < base.rank) {
    throw InputError(where + ": " + std::to_string(rows) + " samples give " +
                     std::to_string(rows * n) + " equations for " + std::to_string(base.rank) +
                     " base parameters");
  }
  Regression r;
  r.joints = n;
  r.Y.resize(rows * n, base.rank);
  r.tau.resize(rows * n);
  r.qd.resize(rows * n);
  r.sigmoid_column = base.sigmoid_column;
  // Samples are independent: split them over the cores (same result for
  // any split, each row is written once).
  auto stack = [&](int begin, int end) {
    for (int k = begin; k < end; ++k) {
      const Eigen::VectorXd q = log.q.row(k).transpose(), qd = log.dq.row(k).transpose(),
                            qdd = log.ddq.row(k).transpose();
      r.Y.middleRows((k - first) * n, n) = base.Reduce(Regressor<double>(arm, q, qd, qdd));
      r.tau.segment((k - first) * n, n) = log.tau.row(k).transpose();
      r.qd.segment((k - first) * n, n) = qd;
    }
  };
  const int parts =
      std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, 8) * (rows > 2000);
  std::vector<std::thread> workers;
  for (int w = 1; w < parts; ++w)
    workers.emplace_back(stack, first + rows * w / parts, first + rows * (w + 1) / parts);
  stack(first, parts > 1 ? first + rows / parts : last);
  for (std::thread& t : workers) t.join();
  return r;
}

int Regression::numSigmoid() const {
  int k = 0;
  for (int c : sigmoid_column) k += c >= 0;
  return k;
}

Eigen::VectorXd Regression::Predict(const Eigen::VectorXd& theta,
                                    const Eigen::VectorXd& sigmoid) const {
  Eigen::VectorXd out = Y * theta;
  if (numSigmoid() == 0) return out;
  if (sigmoid.size() != 2 * numSigmoid()) {
    throw InputError("Predict: " + std::to_string(sigmoid.size()) +
                     " sigmoid parameters, expected " + std::to_string(2 * numSigmoid()));
  }
  const int samples = static_cast<int>(tau.size()) / joints;
  int s = 0;
  for (int j = 0; j < joints; ++j) {
    const int c = sigmoid_column[j];
    if (c < 0) continue;
    const double f2 = sigmoid[2 * s], f3 = sigmoid[2 * s + 1];
    ++s;
    for (int k = 0; k < samples; ++k) {
      const int i = k * joints + j;
      out[i] += (SigmoidFriction(qd[i], 1.0, f2, f3) - Y(i, c)) * theta[c];
    }
  }
  return out;
}

Eigen::VectorXd JointRms(const Eigen::VectorXd& residual, int joints) {
  Eigen::VectorXd rms = Eigen::VectorXd::Zero(joints);
  const int samples = static_cast<int>(residual.size()) / joints;
  for (int k = 0; k < samples; ++k) rms += residual.segment(k * joints, joints).cwiseAbs2();
  return (rms / std::max(1, samples)).cwiseSqrt();
}

Regression StackRegressions(const std::vector<Regression>& parts) {
  if (parts.size() == 1) return parts.front();
  Regression out;
  Eigen::Index rows = 0;
  for (const Regression& p : parts) rows += p.tau.size();
  out.joints = parts.empty() ? 0 : parts.front().joints;
  out.sigmoid_column = parts.empty() ? std::vector<int>() : parts.front().sigmoid_column;
  out.Y.resize(rows, parts.empty() ? 0 : parts.front().Y.cols());
  out.tau.resize(rows);
  out.qd.resize(rows);
  Eigen::Index at = 0;
  for (const Regression& p : parts) {
    out.Y.middleRows(at, p.tau.size()) = p.Y;
    out.tau.segment(at, p.tau.size()) = p.tau;
    out.qd.segment(at, p.tau.size()) = p.qd;
    at += p.tau.size();
  }
  return out;
}

namespace {

// Weighted solve with the rank check; w holds one weight per row.
LinearEstimate Solve(const Regression& d, const BaseParameters& base, const Eigen::VectorXd& w,
                     const std::string& log_path) {
  const Eigen::MatrixXd A = w.asDiagonal() * d.Y;
  const Eigen::VectorXd b = w.asDiagonal() * d.tau;
  // Column scaling so that the rank test compares directions, not units.
  Eigen::VectorXd s;
  const Eigen::MatrixXd As = identification_internal::ScaleColumns(A, &s);
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(As);
  const double r11 = std::abs(qr.matrixR()(0, 0));
  int rank = 0;
  const int p = static_cast<int>(As.cols());
  while (rank < p && std::abs(qr.matrixR()(rank, rank)) > 1e-10 * r11) ++rank;
  if (rank < p) {
    std::string list;
    for (int k = rank; k < p; ++k)
      list += (list.empty() ? "" : "; ") + base.names[qr.colsPermutation().indices()[k]];
    throw InputError("log '" + log_path + "': the excitation is rank-deficient (rank " +
                     std::to_string(rank) + " of " + std::to_string(p) +
                     "); these base parameters cannot be identified from it: " + list);
  }
  LinearEstimate e;
  e.theta = s.cwiseInverse().asDiagonal() * qr.solve(b);
  const Eigen::VectorXd res = b - A * e.theta;
  const double dof = std::max<double>(1.0, static_cast<double>(A.rows() - p));
  const double sigma2 = res.squaredNorm() / dof;
  // Cov = sigma^2 (A^T A)^{-1}, through the scaled QR: A^T A = S R^T R S.
  const Eigen::MatrixXd R = qr.matrixR().topLeftCorner(p, p).triangularView<Eigen::Upper>();
  const Eigen::MatrixXd Rinv =
      R.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(p, p));
  const Eigen::MatrixXd cov_perm = sigma2 * Rinv * Rinv.transpose();
  e.std_dev.resize(p);
  for (int k = 0; k < p; ++k) {
    const int j = qr.colsPermutation().indices()[k];
    e.std_dev[j] = std::sqrt(cov_perm(k, k)) / s[j];
  }
  // The singular values of A P are those of R (Q is orthogonal).
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(R);
  e.condition_number = svd.singularValues()(0) / svd.singularValues()(p - 1);
  const Eigen::VectorXd raw = d.tau - d.Y * e.theta;
  e.residual_rms = Eigen::VectorXd::Zero(d.joints);
  const int samples = static_cast<int>(d.tau.size()) / d.joints;
  for (int k = 0; k < samples; ++k)
    e.residual_rms += raw.segment(k * d.joints, d.joints).cwiseAbs2();
  e.residual_rms = (e.residual_rms / samples).cwiseSqrt();
  return e;
}

// Solve with the columns in `held` fixed at zero; the estimate's vectors
// are of every column (a held one: value and standard deviation 0).
LinearEstimate SolveHolding(const Regression& d, const BaseParameters& base,
                            const Eigen::VectorXd& w, const std::string& log_path,
                            const std::vector<int>& held) {
  if (held.empty()) return Solve(d, base, w, log_path);
  const int p = static_cast<int>(d.Y.cols());
  std::vector<int> free;
  for (int k = 0; k < p; ++k)
    if (std::find(held.begin(), held.end(), k) == held.end()) free.push_back(k);
  Regression sub = d;
  BaseParameters sub_base;
  sub.Y.resize(d.Y.rows(), Eigen::Index(free.size()));
  for (size_t i = 0; i < free.size(); ++i) {
    sub.Y.col(Eigen::Index(i)) = d.Y.col(free[i]);
    sub_base.names.push_back(base.names[size_t(free[i])]);
  }
  const LinearEstimate s = Solve(sub, sub_base, w, log_path);
  LinearEstimate e = s;
  e.theta = Eigen::VectorXd::Zero(p);
  e.std_dev = Eigen::VectorXd::Zero(p);
  for (size_t i = 0; i < free.size(); ++i) {
    e.theta[free[i]] = s.theta[Eigen::Index(i)];
    e.std_dev[free[i]] = s.std_dev[Eigen::Index(i)];
  }
  return e;
}

// Least squares with base.nonnegative >= 0 (BoundedSolve's active set).
LinearEstimate SolveBounded(const Regression& d, const BaseParameters& base,
                            const Eigen::VectorXd& w, const std::string& log_path) {
  const LinearEstimate free = Solve(d, base, w, log_path);  // the rank check on every column
  bool feasible = true;
  for (int k : base.nonnegative) feasible = feasible && free.theta[k] >= 0;
  if (feasible) return free;
  std::vector<int> held;
  identification_internal::BoundedSolve(identification_internal::NormalEquations(d.Y, d.tau, w),
                                        base.nonnegative, &held);
  // The estimate and its uncertainty with the held set, by the QR.
  return SolveHolding(d, base, w, log_path, held);
}

}  // namespace

LinearEstimate EstimateLeastSquares(const Regression& data, const BaseParameters& base,
                                    bool weighted, const std::string& log_path) {
  const int rows = static_cast<int>(data.tau.size());
  LinearEstimate ols = SolveBounded(data, base, Eigen::VectorXd::Ones(rows), log_path);
  ols.method = "ols";
  ols.joint_sigma = Eigen::VectorXd::Ones(data.joints);
  if (!weighted) return ols;
  // Each joint's noise from its OLS residual (Gautier 1997); a joint with
  // an exact fit keeps weight 1 relative to the smallest positive sigma.
  Eigen::VectorXd sigma = ols.residual_rms;
  const double floor = sigma.maxCoeff() > 0 ? 1e-6 * sigma.maxCoeff() : 1.0;
  for (int j = 0; j < sigma.size(); ++j) sigma[j] = std::max(sigma[j], floor);
  Eigen::VectorXd w(rows);
  for (int k = 0; k < rows; ++k) w[k] = 1.0 / sigma[k % data.joints];
  LinearEstimate wls = SolveBounded(data, base, w, log_path);
  wls.method = "wls";
  wls.joint_sigma = sigma;
  return wls;
}

}  // namespace mobman
