// Column scaling shared by the identification solvers.
#ifndef MOBMAN_IDENTIFICATION_SRC_COLUMN_SCALING_H_
#define MOBMAN_IDENTIFICATION_SRC_COLUMN_SCALING_H_

#include <Eigen/Core>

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

}  // namespace mobman::identification_internal

#endif  // MOBMAN_IDENTIFICATION_SRC_COLUMN_SCALING_H_
