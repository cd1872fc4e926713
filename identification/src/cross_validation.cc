#include "mobman/identification/cross_validation.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <string>
#include <thread>

#include "column_scaling.h"

namespace mobman {

std::vector<int> BlockEdges(int samples, int folds) {
  if (folds < 2 || folds > samples) {
    throw std::invalid_argument("BlockEdges: " + std::to_string(folds) + " blocks of " +
                                std::to_string(samples) + " samples");
  }
  std::vector<int> edges;
  for (int b = 0; b <= folds; ++b) edges.push_back(int((long(samples) * b) / folds));
  return edges;
}

Regression SampleRows(const Regression& data, int begin, int end, bool keep) {
  const int n = data.joints;
  const int samples = int(data.tau.size()) / n;
  std::vector<int> rows;
  for (int s = 0; s < samples; ++s) {
    if ((s >= begin && s < end) != keep) continue;
    for (int j = 0; j < n; ++j) rows.push_back(s * n + j);
  }
  Regression out;
  out.joints = n;
  out.sigmoid_column = data.sigmoid_column;
  out.Y.resize(Eigen::Index(rows.size()), data.Y.cols());
  out.tau.resize(Eigen::Index(rows.size()));
  out.qd.resize(Eigen::Index(rows.size()));
  for (size_t i = 0; i < rows.size(); ++i) {
    out.Y.row(Eigen::Index(i)) = data.Y.row(rows[i]);
    out.tau[Eigen::Index(i)] = data.tau[rows[i]];
    out.qd[Eigen::Index(i)] = data.qd[rows[i]];
  }
  return out;
}

Eigen::VectorXd CrossValidationResidual(const Regression& data, int folds, const FitAndPredict& fit,
                                        int threads) {
  const int n = data.joints;
  const std::vector<int> edges = BlockEdges(int(data.tau.size()) / n, folds);
  Eigen::VectorXd residual(data.tau.size());
  std::vector<std::exception_ptr> errors(static_cast<size_t>(folds));
  std::atomic<int> next{0};
  const auto work = [&] {
    for (int b = next++; b < folds; b = next++) {
      try {
        const Regression train = SampleRows(data, edges[b], edges[b + 1], false);
        const Regression test = SampleRows(data, edges[b], edges[b + 1], true);
        residual.segment(Eigen::Index(edges[b]) * n, test.tau.size()) = test.tau - fit(train, test);
      } catch (...) {
        errors[size_t(b)] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min(threads, folds); ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  return residual;
}

Eigen::VectorXd LeastSquaresFit(const Regression& data, bool weighted, const BaseParameters& base) {
  using identification_internal::NormalEquations;
  const auto fit = [&](const Eigen::VectorXd& w) {
    std::vector<int> held;
    return identification_internal::BoundedSolve(NormalEquations(data.Y, data.tau, w),
                                                 base.nonnegative, &held);
  };
  const Eigen::Index rows = data.tau.size();
  const Eigen::VectorXd ols = fit(Eigen::VectorXd::Ones(rows));
  if (!weighted) return ols;
  // As EstimateLeastSquares: each joint's weight 1 / its OLS residual RMS.
  Eigen::VectorXd sigma = JointRms(data.tau - data.Y * ols, data.joints);
  const double floor = sigma.maxCoeff() > 0 ? 1e-6 * sigma.maxCoeff() : 1.0;
  for (Eigen::Index j = 0; j < sigma.size(); ++j) sigma[j] = std::max(sigma[j], floor);
  Eigen::VectorXd w(rows);
  for (Eigen::Index k = 0; k < rows; ++k) w[k] = 1.0 / sigma[k % data.joints];
  return fit(w);
}

Eigen::MatrixXd BlockJointMse(const Eigen::VectorXd& residual, int joints, int folds) {
  const std::vector<int> edges = BlockEdges(int(residual.size()) / joints, folds);
  Eigen::MatrixXd mse = Eigen::MatrixXd::Zero(folds, joints);
  for (int b = 0; b < folds; ++b) {
    for (int s = edges[b]; s < edges[b + 1]; ++s)
      for (int j = 0; j < joints; ++j)
        mse(b, j) +=
            residual[Eigen::Index(s) * joints + j] * residual[Eigen::Index(s) * joints + j];
    mse.row(b) /= double(std::max(1, edges[b + 1] - edges[b]));
  }
  return mse;
}

int OneStandardErrorChoice(const Eigen::MatrixXd& mse) {
  const int k = int(mse.rows());
  const Eigen::VectorXd mean = mse.colwise().mean();
  Eigen::Index best = 0;
  mean.minCoeff(&best);
  const double sd =
      k > 1 ? std::sqrt((mse.col(best).array() - mean[best]).square().sum() / (k - 1)) : 0.0;
  const double bound = mean[best] + sd / std::sqrt(double(k));
  for (int c = 0; c < mean.size(); ++c)
    if (mean[c] <= bound) return c;
  return int(best);
}

}  // namespace mobman
