// Column scaling shared by the identification solvers.
#ifndef MOBMAN_IDENTIFICATION_SRC_COLUMN_SCALING_H_
#define MOBMAN_IDENTIFICATION_SRC_COLUMN_SCALING_H_

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

namespace mobman::identification_internal {

/// A with each column divided by its norm, so that rank tests compare
/// directions, not units (kg against kg m^2). A column below 1e-10 of the
/// largest is round-off: it is zeroed (scaled up it would look independent)
/// and its scale set to 1. Writes the scales (A = result * diag(scale)).
inline Eigen::MatrixXd ScaleColumns(const Eigen::MatrixXd& A, Eigen::VectorXd* scale) {
  *scale = A.colwise().norm().transpose();
  const double largest = scale->size() ? scale->maxCoeff() : 0.0;
  Eigen::MatrixXd out = A;
  for (int j = 0; j < scale->size(); ++j) {
    if ((*scale)[j] > 1e-10 * largest) {
      out.col(j) /= (*scale)[j];
    } else {
      (*scale)[j] = 1.0;
      out.col(j).setZero();
    }
  }
  return out;
}

/// The normal equations of weighted least squares, N theta = b with
/// N = Y^T W^2 Y and b = Y^T W^2 tau (row weights w): formed once, solved
/// for any set of columns held at zero.
struct NormalEquations {
  Eigen::MatrixXd N;
  Eigen::VectorXd b;
  NormalEquations(const Eigen::MatrixXd& Y, const Eigen::VectorXd& tau, const Eigen::VectorXd& w) {
    const Eigen::MatrixXd A = w.asDiagonal() * Y;
    N = A.transpose() * A;
    b = A.transpose() * (w.asDiagonal() * tau);
  }
  /// The solution with the columns in `held` fixed at 0, scaled by the
  /// diagonal (a column's units do not matter); a zero column is 0.
  Eigen::VectorXd solve(const std::vector<int>& held = {}) const {
    Eigen::VectorXd s = N.diagonal().cwiseMax(0.0).cwiseSqrt();
    for (Eigen::Index k = 0; k < s.size(); ++k) s[k] = s[k] > 0 ? 1.0 / s[k] : 0.0;
    for (int k : held) s[k] = 0.0;
    Eigen::MatrixXd Ns = s.asDiagonal() * N * s.asDiagonal();
    for (Eigen::Index k = 0; k < s.size(); ++k)
      if (s[k] == 0.0) Ns(k, k) = 1.0;  // a held or empty column: theta_k = 0
    return s.asDiagonal() * Ns.ldlt().solve(s.asDiagonal() * b);
  }
};

/// Weighted least squares with theta_k >= 0 for k in `nonnegative`
/// (Lawson and Hanson's active set, Solving Least Squares Problems, 1974,
/// ch. 23, on the normal equations): the most negative bounded parameter is
/// held at zero and the rest solved again, until none is negative; a held
/// one whose descent direction b - N theta is positive (the cost falls as it
/// grows) is released. Writes the held columns.
inline Eigen::VectorXd BoundedSolve(const NormalEquations& ne, const std::vector<int>& nonnegative,
                                    std::vector<int>* held) {
  held->clear();
  Eigen::VectorXd theta = ne.solve();
  const int limit = 3 * static_cast<int>(nonnegative.size()) + 3;
  for (int iteration = 0; iteration < limit; ++iteration) {
    int worst = -1;
    for (int k : nonnegative)
      if (theta[k] < 0 && (worst < 0 || theta[k] < theta[worst])) worst = k;
    if (worst >= 0) {
      held->push_back(worst);
    } else {
      const Eigen::VectorXd descent = ne.b - ne.N * theta;
      const double scale = ne.b.cwiseAbs().maxCoeff();
      auto release = held->end();
      for (auto it = held->begin(); it != held->end(); ++it)
        if (descent[*it] > 1e-9 * scale &&
            (release == held->end() || descent[*it] > descent[*release]))
          release = it;
      if (release == held->end()) break;
      held->erase(release);
    }
    theta = ne.solve(*held);
  }
  return theta;
}

}  // namespace mobman::identification_internal

#endif  // MOBMAN_IDENTIFICATION_SRC_COLUMN_SCALING_H_
