// Blocked cross-validation of an estimator on a stacked regression (the
// choice of the estimate by its prediction; docs/identification.md): the
// samples split into consecutive blocks of time, never random samples,
// since neighbouring samples are correlated (a random split predicts a
// sample from its neighbours, not from the physics).
#ifndef MOBMAN_IDENTIFICATION_CROSS_VALIDATION_H_
#define MOBMAN_IDENTIFICATION_CROSS_VALIDATION_H_

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "mobman/identification/least_squares.h"

namespace mobman {

/// The first sample of each of `folds` consecutive blocks of [0, samples)
/// of (nearly) equal length, and `samples` last: block b is
/// [edges[b], edges[b + 1]). Throws std::invalid_argument unless
/// 2 <= folds <= samples.
std::vector<int> BlockEdges(int samples, int folds);

/// The rows of samples [begin, end) of a stacked regression (`keep`), or of
/// every other sample (!keep).
Regression SampleRows(const Regression& data, int begin, int end, bool keep);

/// Fits an estimate on `train` and returns its predicted torques of `test`
/// (rows as test.tau).
using FitAndPredict =
    std::function<Eigen::VectorXd(const Regression& train, const Regression& test)>;

/// Each block's torques predicted by the estimate fitted on the other
/// blocks: the held-out residual tau - tau_hat of every row (as data.tau).
/// The blocks' fits run on up to `threads` threads (fit must be safe to
/// call concurrently); an exception of a fit is rethrown, the lowest
/// block's, once every thread has stopped.
Eigen::VectorXd CrossValidationResidual(const Regression& data, int folds, const FitAndPredict& fit,
                                        int threads = 1);

/// The ordinary (or, `weighted`, the weighted: each joint's rows divided by
/// its OLS residual RMS) least-squares base parameters, as
/// EstimateLeastSquares gives them but by column-scaled normal equations and
/// without their uncertainty: the fits of a cross-validation, where only the
/// prediction is used (4 times faster). Assumes the rank EstimateLeastSquares
/// checked on the whole regression.
/// With base.nonnegative, the bounded active set EstimateLeastSquares uses.
Eigen::VectorXd LeastSquaresFit(const Regression& data, bool weighted, const BaseParameters& base);

/// The mean squared held-out residual of each block (rows) and joint
/// (columns) of a CrossValidationResidual over `folds` blocks.
Eigen::MatrixXd BlockJointMse(const Eigen::VectorXd& residual, int joints, int folds);

/// The one-standard-error rule (Hastie, Tibshirani and Friedman, The
/// Elements of Statistical Learning, 2nd ed., Sec. 7.10): of candidates
/// ordered from the simplest, the first whose mean block error is within
/// one standard error (over the blocks) of the best one's. `mse`: one column
/// per candidate, one row per block.
int OneStandardErrorChoice(const Eigen::MatrixXd& mse);

}  // namespace mobman

#endif  // MOBMAN_IDENTIFICATION_CROSS_VALIDATION_H_
