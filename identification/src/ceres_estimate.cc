#include "mobman/identification/ceres_estimate.h"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <deque>

#include "column_scaling.h"
#include "mobman/model/robot_description.h"

namespace mobman {

RobustLoss ParseRobustLoss(const std::string& name, const std::string& what) {
  if (name == "none") return RobustLoss::kNone;
  if (name == "huber") return RobustLoss::kHuber;
  if (name == "cauchy") return RobustLoss::kCauchy;
  throw InputError(what + " '" + name + "': expected none, huber or cauchy");
}

std::string RobustLossName(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kHuber:
      return "huber";
    case RobustLoss::kCauchy:
      return "cauchy";
    case RobustLoss::kNone:
      break;
  }
  return "none";
}

void CeresOptions::Validate() const {
  if (!(loss_scale > 0.0) || !std::isfinite(loss_scale))
    throw InputError("loss scale " + FormatNumber(loss_scale) + ": expected a positive number");
  if (max_iterations < 1)
    throw InputError("max_iterations " + std::to_string(max_iterations) + ": expected >= 1");
  if (threads < 1) throw InputError("threads " + std::to_string(threads) + ": expected >= 1");
  if (!(function_tolerance > 0.0) || !(parameter_tolerance > 0.0))
    throw InputError("Ceres tolerances " + FormatNumber(function_tolerance) + ", " +
                     FormatNumber(parameter_tolerance) + ": expected positive numbers");
}

void ConsistentOptions::Validate() const {
  // A million equations' worth of prior already fixes every parameter to its
  // prior; far above, the squared weights overflow (1e308 made Ceres fail and
  // print its log).
  if (!(prior_weight > 0.0 && prior_weight <= kMaxPriorWeight))
    throw InputError("prior weight " + FormatNumber(prior_weight) +
                     ": expected a number > 0 and <= " + FormatNumber(kMaxPriorWeight));
  if (max_iterations < 1)
    throw InputError("max_iterations " + std::to_string(max_iterations) + ": expected >= 1");
}

namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// One regression equation: residual y . x - b (analytic Jacobian y).
class RowCost final : public ceres::CostFunction {
 public:
  RowCost(const double* row, double b, int p) : row_(row), b_(b), p_(p) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(p);
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    double r = -b_;
    for (int k = 0; k < p_; ++k) r += row_[k] * x[0][k];
    residuals[0] = r;
    if (jacobians != nullptr && jacobians[0] != nullptr) std::copy(row_, row_ + p_, jacobians[0]);
    return true;
  }

 private:
  const double* row_;
  double b_;
  int p_;
};

// Owns its row, for MakeRegressionRowCost.
class OwningRowCost final : public ceres::CostFunction {
 public:
  OwningRowCost(const Eigen::VectorXd& row, double b)
      : row_(row), cost_(row_.data(), b, static_cast<int>(row.size())) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(static_cast<int>(row.size()));
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    return cost_.Evaluate(x, residuals, jacobians);
  }

 private:
  Eigen::VectorXd row_;
  RowCost cost_;
};

std::unique_ptr<ceres::LossFunction> MakeLoss(RobustLoss loss, double scale) {
  switch (loss) {
    case RobustLoss::kHuber:
      return std::make_unique<ceres::HuberLoss>(scale);
    case RobustLoss::kCauchy:
      return std::make_unique<ceres::CauchyLoss>(scale);
    case RobustLoss::kNone:
      break;
  }
  return nullptr;
}

// Per-joint robust noise scale: 1.4826 times the median absolute deviation
// of the OLS residuals (consistent for Gaussian noise, unmoved by a few
// outliers), floored at 1e-9 of the joint's torque RMS (noise-free data).
Eigen::VectorXd JointScales(const Regression& d, const Eigen::VectorXd& theta_ols) {
  const int n = d.joints, samples = static_cast<int>(d.tau.size()) / n;
  const Eigen::VectorXd res = d.tau - d.Y * theta_ols;
  Eigen::VectorXd sigma(n);
  std::vector<double> v(samples);
  for (int j = 0; j < n; ++j) {
    double tau2 = 0.0;
    for (int k = 0; k < samples; ++k) {
      v[k] = res[k * n + j];
      tau2 += d.tau[k * n + j] * d.tau[k * n + j];
    }
    auto median = [](std::vector<double> w) {
      std::nth_element(w.begin(), w.begin() + w.size() / 2, w.end());
      return w[w.size() / 2];
    };
    const double med = median(v);
    for (double& x : v) x = std::abs(x - med);
    const double floor = std::max(1e-9 * std::sqrt(tau2 / samples), 1e-12);
    sigma[j] = std::max(1.4826 * median(v), floor);
  }
  return sigma;
}

ceres::Solver::Options SolverOptions(int max_iterations, int threads,
                                     double function_tolerance = 1e-14,
                                     double parameter_tolerance = 1e-12) {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  o.max_num_iterations = max_iterations;
  o.num_threads = threads;
  o.function_tolerance = function_tolerance;
  o.gradient_tolerance = 1e-16;
  o.parameter_tolerance = parameter_tolerance;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  return o;
}

}  // namespace

std::unique_ptr<ceres::CostFunction> MakeRegressionRowCost(const Eigen::VectorXd& row, double b) {
  return std::make_unique<OwningRowCost>(row, b);
}

namespace {

// A chunk of regression equations, rows [begin, end) of the scaled system
// As x = b, as one residual block with an analytic Jacobian (one block per
// row costs Ceres more than the arithmetic). The parameter block is
// z = [x; f2, f3 of each sigmoid joint]: a sigmoid joint's rows use the
// sigmoid shape G(qd; f2, f3) in place of the tanh column, scaled as it is.
class ChunkCost final : public ceres::CostFunction {
 public:
  ChunkCost(const RowMatrix& As, const Eigen::VectorXd& b, const Regression& data,
            const Eigen::VectorXd& col_scale, const Eigen::VectorXd& row_scale,
            const std::vector<int>& sigmoid_slot, int begin, int end, int num_params)
      : As_(As),
        b_(b),
        data_(data),
        col_scale_(col_scale),
        row_scale_(row_scale),
        sigmoid_slot_(sigmoid_slot),
        begin_(begin),
        end_(end),
        p_(static_cast<int>(As.cols())),
        z_(num_params) {
    set_num_residuals(end - begin);
    mutable_parameter_block_sizes()->push_back(num_params);
  }
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const double* z = params[0];
    double* J = (jacobians != nullptr) ? jacobians[0] : nullptr;
    const int n = data_.joints;
    for (int i = begin_; i < end_; ++i) {
      const double* row = As_.row(i).data();
      double r = -b_[i];
      for (int k = 0; k < p_; ++k) r += row[k] * z[k];
      double* Ji = J ? J + static_cast<size_t>(i - begin_) * z_ : nullptr;
      if (Ji) {
        std::copy(row, row + p_, Ji);
        std::fill(Ji + p_, Ji + z_, 0.0);
      }
      const int j = i % n;
      const int slot = sigmoid_slot_.empty() ? -1 : sigmoid_slot_[j];
      if (slot >= 0) {
        const int c = data_.sigmoid_column[j];
        const double f2 = z[p_ + 2 * slot], f3 = z[p_ + 2 * slot + 1];
        double d[3];
        const double G = SigmoidFriction(data_.qd[i], 1.0, f2, f3, d);
        const double a = 1.0 / (row_scale_[j] * col_scale_[c]);
        r += (a * G - row[c]) * z[c];
        if (Ji) {
          Ji[c] = a * G;
          Ji[p_ + 2 * slot] = a * d[1] * z[c];
          Ji[p_ + 2 * slot + 1] = a * d[2] * z[c];
        }
      }
      residuals[i - begin_] = r;
    }
    return true;
  }

 private:
  const RowMatrix& As_;
  const Eigen::VectorXd& b_;
  const Regression& data_;
  const Eigen::VectorXd& col_scale_;
  const Eigen::VectorXd& row_scale_;
  const std::vector<int>& sigmoid_slot_;
  int begin_, end_, p_, z_;
};

}  // namespace

CeresEstimate EstimateCeres(const Regression& data, const BaseParameters& base,
                            const CeresOptions& options, const std::string& log_path,
                            const LinearEstimate* ols) {
  options.Validate();
  // The linear estimate checks the rank (listing what cannot be identified)
  // and gives the start point.
  const LinearEstimate ols_here =
      ols == nullptr ? EstimateLeastSquares(data, base, false, log_path) : LinearEstimate{};
  if (ols == nullptr) ols = &ols_here;
  const int n = data.joints, m = static_cast<int>(data.tau.size()), p = base.rank;
  if (options.initial.size() != 0 && options.initial.size() != p) {
    throw InputError("Ceres start point has " + std::to_string(options.initial.size()) +
                     " entries, expected " + std::to_string(p) + " base parameters");
  }
  CeresEstimate e;
  e.method = "ceres";
  e.joint_sigma = JointScales(data, ols->theta);
  // Rows divided by sigma_j, columns by their norms: x = s .* theta.
  RowMatrix A = data.Y;
  Eigen::VectorXd b = data.tau;
  for (int i = 0; i < m; ++i) {
    A.row(i) /= e.joint_sigma[i % n];
    b[i] /= e.joint_sigma[i % n];
  }
  Eigen::VectorXd s;
  const RowMatrix As = identification_internal::ScaleColumns(A, &s);
  // Sigmoid joints: (f2, f3) after x, started at the tanh shape (f2 = 2 / s,
  // f3 = 0, f1 = 2 fc: see friction_model.h).
  const int S = data.numSigmoid();
  std::vector<int> slot(n, -1);
  for (int j = 0, k = 0; j < n && S > 0; ++j)
    if (data.sigmoid_column[j] >= 0) slot[j] = k++;
  Eigen::VectorXd theta0 = options.initial.size() ? options.initial : ols->theta;
  Eigen::VectorXd z(p + 2 * S);
  for (int j = 0; j < n; ++j) {
    if (slot[j] < 0) continue;
    theta0[data.sigmoid_column[j]] *= 2.0;
    z[p + 2 * slot[j]] = 2.0 / options.coulomb_smoothing_speed;
    z[p + 2 * slot[j] + 1] = 0.0;
  }
  z.head(p) = s.cwiseProduct(theta0);

  // The robust loss acts per equation (Ceres applies a loss to a block's
  // squared norm): one row per block with a loss, chunks of rows without.
  const std::unique_ptr<ceres::LossFunction> loss = MakeLoss(options.loss, options.loss_scale);
  const int chunk = loss ? 1 : 256;
  std::deque<ChunkCost> costs;  // cost functions are neither copied nor moved
  for (int i = 0; i < m; i += chunk)
    costs.emplace_back(As, b, data, s, e.joint_sigma, slot, i, std::min(m, i + chunk), p + 2 * S);
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  for (ChunkCost& c : costs) problem.AddResidualBlock(&c, loss.get(), z.data());
  // Physical friction (base.nonnegative): z = s .* theta with s > 0 keeps
  // the bound at zero; the start is moved onto it if it is beyond.
  for (int k : base.nonnegative) {
    z[k] = std::max(z[k], 0.0);
    problem.SetParameterLowerBound(z.data(), k, 0.0);
  }
  ceres::Solver::Summary summary;
  ceres::Solve(SolverOptions(options.max_iterations, options.threads, options.function_tolerance,
                             options.parameter_tolerance),
               &problem, &summary);
  if (!summary.IsSolutionUsable()) {
    throw InputError("log '" + log_path + "': Ceres failed: " + summary.message);
  }
  e.iterations = static_cast<int>(summary.iterations.size()) - 1;
  e.initial_cost = summary.initial_cost;
  e.final_cost = summary.final_cost;
  e.termination = summary.message;
  e.theta = z.head(p).cwiseQuotient(s);
  if (S > 0) e.sigmoid = z.tail(2 * S);
  if (!options.covariance) {
    e.residual_rms = JointRms(data.tau - data.Predict(e.theta, e.sigmoid), n);
    return e;
  }

  ceres::Covariance::Options co;
  // Eigen's sparse QR (MPL-2; SuiteSparse is not linked): 0.45 s against
  // 0.6-0.7 s for DENSE_SVD on 1e5 x 42 (this machine).
  co.algorithm_type = ceres::SPARSE_QR;
  co.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
  co.apply_loss_function = false;
  co.num_threads = options.threads;
  ceres::Covariance covariance(co);
  const int P = p + 2 * S;
  std::vector<std::pair<const double*, const double*>> blocks = {{z.data(), z.data()}};
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> cs(P, P);
  if (!covariance.Compute(blocks, &problem) ||
      !covariance.GetCovarianceBlock(z.data(), z.data(), cs.data())) {
    throw InputError("log '" + log_path +
                     "': Ceres could not compute the covariance (the regressor is "
                     "numerically rank-deficient)");
  }
  // Condition number of the scaled weighted regressor As: the square root
  // of that of (As^T As)^-1.
  const Eigen::MatrixXd cx = cs.topLeftCorner(p, p);
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(cx).eigenvalues();
  e.condition_number = ev[0] > 0 ? std::sqrt(ev[p - 1] / ev[0]) : INFINITY;
  // Huber's M-estimator correction from psi(r) = rho'(r^2) r and
  // psi'(r) = rho'(r^2) + 2 r^2 rho''(r^2) (Ceres' rho is of s = r^2).
  Eigen::VectorXd r(m);
  {
    const double* zp = z.data();
    int i = 0;
    for (const ChunkCost& c : costs) {
      c.Evaluate(&zp, r.data() + i, nullptr);
      i += c.num_residuals();
    }
  }
  double psi2 = 0.0, dpsi = 0.0;
  for (int i = 0; i < m; ++i) {
    double rho[3] = {r[i] * r[i], 1.0, 0.0};
    if (loss) loss->Evaluate(r[i] * r[i], rho);
    psi2 += rho[1] * rho[1] * r[i] * r[i];
    dpsi += rho[1] + 2.0 * r[i] * r[i] * rho[2];
    if (std::abs(r[i]) > options.loss_scale) ++e.outliers;
  }
  const double dof = std::max(1, m - P);
  const double mean_dpsi = dpsi / m;
  const double factor = mean_dpsi > 0 ? (psi2 / dof) / (mean_dpsi * mean_dpsi) : psi2 / dof;
  Eigen::VectorXd sinv = Eigen::VectorXd::Ones(P);
  sinv.head(p) = s.cwiseInverse();
  const Eigen::MatrixXd full = factor * sinv.asDiagonal() * Eigen::MatrixXd(cs) * sinv.asDiagonal();
  e.covariance = full.topLeftCorner(p, p);
  e.std_dev = e.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  if (S > 0) e.sigmoid_std_dev = full.diagonal().tail(2 * S).cwiseMax(0.0).cwiseSqrt();
  e.residual_rms = JointRms(data.tau - data.Predict(e.theta, e.sigmoid), n);
  return e;
}

// --- Physically consistent mode ---------------------------------------------

template <typename T>
void LinkFromLogCholesky(const T* phi, T* link) {
  using std::exp;
  // U = e^alpha [[e^d1, s12, s13, t1], [0, e^d2, s23, t2], [0, 0, e^d3, t3],
  // [0, 0, 0, 1]]; J = U U^T = [[Sigma, h], [h^T, m]].
  const T ea = exp(phi[0]);
  T U[4][4];
  for (auto& row : U)
    for (T& u : row) u = T(0.0);
  U[0][0] = ea * exp(phi[1]);
  U[1][1] = ea * exp(phi[2]);
  U[2][2] = ea * exp(phi[3]);
  U[0][1] = ea * phi[4];
  U[1][2] = ea * phi[5];
  U[0][2] = ea * phi[6];
  U[0][3] = ea * phi[7];
  U[1][3] = ea * phi[8];
  U[2][3] = ea * phi[9];
  U[3][3] = ea;
  T J[4][4];
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      J[i][j] = T(0.0);
      for (int k = std::max(i, j); k < 4; ++k) J[i][j] += U[i][k] * U[j][k];
    }
  }
  // m = J33, h = J(0:3, 3), I = tr(Sigma) 1 - Sigma.
  const T tr = J[0][0] + J[1][1] + J[2][2];
  link[0] = J[3][3];
  link[1] = J[0][3];
  link[2] = J[1][3];
  link[3] = J[2][3];
  link[4] = tr - J[0][0];
  link[5] = -J[0][1];
  link[6] = -J[0][2];
  link[7] = tr - J[1][1];
  link[8] = -J[1][2];
  link[9] = tr - J[2][2];
}

template void LinkFromLogCholesky<double>(const double*, double*);

namespace {

Eigen::Matrix4d PseudoInertia(const double* link) {
  Eigen::Matrix3d I;
  I << link[4], link[5], link[6], link[5], link[7], link[8], link[6], link[8], link[9];
  Eigen::Matrix4d J = Eigen::Matrix4d::Zero();
  J.topLeftCorner<3, 3>() = 0.5 * I.trace() * Eigen::Matrix3d::Identity() - I;
  J.block<3, 1>(0, 3) = Eigen::Vector3d(link[1], link[2], link[3]);
  J.block<1, 3>(3, 0) = Eigen::RowVector3d(link[1], link[2], link[3]);
  J(3, 3) = link[0];
  return J;
}

}  // namespace

Eigen::Matrix<double, 10, 1> LogCholeskyFromLink(const double* link, const std::string& name) {
  const Eigen::Matrix4d J = PseudoInertia(link);
  // U U^T = J with U upper triangular: the lower Cholesky factor of the
  // reversed matrix, reversed.
  const Eigen::Matrix4d P = Eigen::Matrix4d::Identity().rowwise().reverse();
  const Eigen::LLT<Eigen::Matrix4d> llt(P * J * P);
  if (llt.info() != Eigen::Success || !J.allFinite()) {
    throw InputError(name + ": the pseudo-inertia is not positive definite (mass " +
                     FormatNumber(link[0]) + " kg); no log-Cholesky coordinates");
  }
  const Eigen::Matrix4d U = P * Eigen::Matrix4d(llt.matrixL()) * P;
  const double ea = U(3, 3);
  Eigen::Matrix<double, 10, 1> phi;
  phi << std::log(ea), std::log(U(0, 0) / ea), std::log(U(1, 1) / ea), std::log(U(2, 2) / ea),
      U(0, 1) / ea, U(1, 2) / ea, U(0, 2) / ea, U(0, 3) / ea, U(1, 3) / ea, U(2, 3) / ea;
  return phi;
}

bool IsPhysicallyConsistent(const double* link, double* min_pseudo_eigenvalue) {
  const Eigen::Matrix4d J = PseudoInertia(link);
  const double lambda = Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(J).eigenvalues()[0];
  if (min_pseudo_eigenvalue != nullptr) *min_pseudo_eigenvalue = lambda;
  if (!(link[0] > 0.0)) return false;
  // Inertia about the centre of mass, its principal moments and the
  // triangle inequalities (equivalent to J > 0 for a density on R^3).
  const Eigen::Vector3d c = Eigen::Vector3d(link[1], link[2], link[3]) / link[0];
  Eigen::Matrix3d I;
  I << link[4], link[5], link[6], link[5], link[7], link[8], link[6], link[8], link[9];
  const Eigen::Matrix3d Ic =
      I - link[0] * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  const Eigen::Vector3d e = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(Ic).eigenvalues();
  const double tol = 1e-12 * std::max(1.0, e.cwiseAbs().maxCoeff());
  return e[0] > 0.0 && e[0] + e[1] >= e[2] - tol && lambda > 0.0;
}

namespace {

// K with theta = K pi (r x 13 n).
Eigen::MatrixXd BaseMap(const BaseParameters& base, int num_standard) {
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(base.rank, num_standard);
  for (int k = 0; k < base.rank; ++k) K(k, base.independent[k]) = 1.0;
  for (size_t j = 0; j < base.dependent.size(); ++j) K.col(base.dependent[j]) = base.beta.col(j);
  return K;
}

// Data term: Lt (K pi(phi, q) - theta), phi the links' log-Cholesky
// coordinates (10 n), q the rotor inertias and friction (3 n).
struct ConsistentDataTerm {
  int n;
  int extra;            // friction constant columns after the 13 n
  Eigen::MatrixXd LtK;  // Lt K
  Eigen::VectorXd Lt_theta;
  template <typename T>
  bool operator()(T const* const* params, T* residuals) const {
    const int total = 13 * n + extra;
    std::vector<T> pi(total);
    for (int i = 0; i < n; ++i) LinkFromLogCholesky(params[0] + 10 * i, pi.data() + 10 * i);
    for (int k = 0; k < 3 * n + extra; ++k) pi[10 * n + k] = params[1][k];
    for (int r = 0; r < LtK.rows(); ++r) {
      T sum = T(-Lt_theta[r]);
      for (int c = 0; c < total; ++c)
        if (LtK(r, c) != 0.0) sum += LtK(r, c) * pi[c];
      residuals[r] = sum;
    }
    return true;
  }
};

// Weak pull towards the prior: sqrt(w) (x - x_prior) / scale.
class PriorTerm final : public ceres::CostFunction {
 public:
  PriorTerm(Eigen::VectorXd prior, Eigen::VectorXd weight)
      : prior_(std::move(prior)), weight_(std::move(weight)) {
    set_num_residuals(static_cast<int>(prior_.size()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(prior_.size()));
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const int k = static_cast<int>(prior_.size());
    for (int i = 0; i < k; ++i) residuals[i] = weight_[i] * (x[0][i] - prior_[i]);
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      std::fill(jacobians[0], jacobians[0] + k * k, 0.0);
      for (int i = 0; i < k; ++i) jacobians[0][i * k + i] = weight_[i];
    }
    return true;
  }

 private:
  Eigen::VectorXd prior_, weight_;
};

std::unique_ptr<ceres::DynamicAutoDiffCostFunction<ConsistentDataTerm>> MakeDataTerm(
    int n, const Eigen::MatrixXd& LtK, const Eigen::VectorXd& Lt_theta) {
  const int extra = static_cast<int>(LtK.cols()) - 13 * n;
  auto cost = std::make_unique<ceres::DynamicAutoDiffCostFunction<ConsistentDataTerm>>(
      new ConsistentDataTerm{n, extra, LtK, Lt_theta});
  cost->AddParameterBlock(10 * n);
  cost->AddParameterBlock(3 * n + extra);
  cost->SetNumResiduals(static_cast<int>(LtK.rows()));
  return cost;
}

// Lt with Lt^T Lt = Cov^-1, through the correlation matrix (the covariance
// spans many orders of magnitude).
Eigen::MatrixXd InformationFactor(const Eigen::MatrixXd& cov, const std::string& log_path) {
  const Eigen::VectorXd d = cov.diagonal().cwiseMax(0.0).cwiseSqrt();
  if ((d.array() <= 0.0).any()) {
    throw InputError("log '" + log_path +
                     "': a base parameter has zero variance; the consistent mode needs "
                     "noisy data's covariance");
  }
  const Eigen::MatrixXd corr = d.cwiseInverse().asDiagonal() * cov * d.cwiseInverse().asDiagonal();
  const Eigen::MatrixXd info = corr.ldlt().solve(Eigen::MatrixXd::Identity(cov.rows(), cov.rows()));
  const Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (info + info.transpose()));
  if (llt.info() != Eigen::Success) {
    throw InputError("log '" + log_path + "': the covariance of the base parameters is singular");
  }
  return Eigen::MatrixXd(llt.matrixU()) * d.cwiseInverse().asDiagonal();
}

// Stops when the cost (a chi^2: one unit is one standard deviation) fell
// by less than 1e-3 over the last 10 iterations: what is left is the weak
// prior creeping along directions the data do not see, which changes no
// base parameter measurably. Ceres' tolerances are relative and the cost
// here tends to zero, so they would not stop it.
class ChiSquareStall final : public ceres::IterationCallback {
 public:
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& it) override {
    costs_.push_back(it.cost);
    const size_t k = costs_.size();
    if (k > 10 && costs_[k - 11] - costs_[k - 1] < 1e-3) {
      stopped = true;
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }
  bool stopped = false;

 private:
  std::vector<double> costs_;
};

}  // namespace

std::unique_ptr<ceres::CostFunction> MakeConsistentCost(const ArmStructure& arm,
                                                        const BaseParameters& base,
                                                        const Eigen::MatrixXd& Lt,
                                                        const Eigen::VectorXd& theta) {
  const Eigen::MatrixXd K = BaseMap(base, std::max(arm.numParameters(), base.numStandard()));
  return MakeDataTerm(arm.n(), Lt * K, Lt * theta);
}

CeresEstimate EstimateConsistent(const ArmStructure& arm, const BaseParameters& base,
                                 const Regression& data, const CeresEstimate& unconstrained,
                                 const Eigen::VectorXd& prior, const ConsistentOptions& options,
                                 const std::string& log_path) {
  options.Validate();
  const int n = arm.n();
  if (prior.size() != arm.numParameters()) {
    throw InputError("consistent mode: prior has " + std::to_string(prior.size()) +
                     " entries, expected " + std::to_string(arm.numParameters()));
  }
  const std::vector<std::string> names = arm.parameterNames();
  // Start and prior: the description's links; a link whose prior is not
  // consistent (a massless link, say) starts as a small body.
  Eigen::VectorXd phi(10 * n), q(3 * n);
  for (int i = 0; i < n; ++i) {
    double link[10];
    for (int k = 0; k < 10; ++k) link[k] = prior[10 * i + k];
    if (!IsPhysicallyConsistent(link)) {
      const double small[10] = {1e-3, 0, 0, 0, 1e-6, 0, 0, 1e-6, 0, 1e-6};
      std::copy(small, small + 10, link);
    }
    phi.segment<10>(10 * i) = LogCholeskyFromLink(link, arm.link_names[i]);
  }
  // Rotor inertias, friction, then the friction constant columns (offsets,
  // Coulomb asymmetries: of either sign, prior 0).
  const int standard = std::max(arm.numParameters(), base.numStandard());
  const int extra = standard - arm.numParameters();
  q.conservativeResize(3 * n + extra);
  for (int k = 0; k < 3 * n; ++k) q[k] = std::max(0.0, prior[10 * n + k]);
  for (int k = 0; k < extra; ++k) q[3 * n + k] = 0.0;
  // A sigmoid joint's Coulomb parameter is f1 (twice a tanh amplitude).
  for (int j = 0; j < n; ++j)
    if (j < static_cast<int>(base.sigmoid_column.size()) && base.sigmoid_column[j] >= 0)
      q[2 * n + j] *= 2.0;
  const Eigen::VectorXd phi_prior = phi, q_prior = q;

  const Eigen::MatrixXd Lt = InformationFactor(unconstrained.covariance, log_path);
  const Eigen::MatrixXd K = BaseMap(base, standard);
  auto data_term = MakeDataTerm(n, Lt * K, Lt * unconstrained.theta);
  // The data term is a chi^2 over all equations; the prior's weight is per
  // equation, so it scales with their number.
  const double w = std::sqrt(options.prior_weight * static_cast<double>(data.tau.size()));
  // The prior on q in units of what the data resolve: a parameter that is a
  // base parameter of its own is scaled by its standard deviation (or its
  // prior value if larger), so the prior never outweighs the data. Scaled
  // by max(|prior|, 1e-6) as before, a friction coefficient whose prior is 0
  // (no actuation file, or friction not given) was pinned to 0 and the
  // other parameters absorbed it (issue 19: the consistent model's
  // validation RMS up to 4x the unconstrained one's on wrist joints).
  Eigen::VectorXd wq(3 * n + extra);
  for (int k = 0; k < 3 * n + extra; ++k) {
    double scale = std::max(std::abs(q_prior[k]), 1e-6);
    const int index = 10 * n + k;
    for (int b = 0; b < base.rank; ++b) {
      if (base.independent[b] != index) continue;
      scale = std::max(scale, unconstrained.std_dev[b]);
    }
    wq[k] = w / scale;
  }
  ceres::Problem problem;
  problem.AddResidualBlock(data_term.release(), nullptr, phi.data(), q.data());
  problem.AddResidualBlock(new PriorTerm(phi_prior, Eigen::VectorXd::Constant(10 * n, w)), nullptr,
                           phi.data());
  problem.AddResidualBlock(new PriorTerm(q_prior, wq), nullptr, q.data());
  for (int k = 0; k < 3 * n; ++k) problem.SetParameterLowerBound(q.data(), k, 0.0);
  ceres::Solver::Options so = SolverOptions(options.max_iterations, 1);
  ChiSquareStall stall;
  so.callbacks.push_back(&stall);
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable()) {
    throw InputError("log '" + log_path +
                     "': Ceres failed in the consistent mode: " + summary.message);
  }
  CeresEstimate e = unconstrained;
  e.method = "ceres-consistent";
  e.standard.resize(standard);
  for (int i = 0; i < n; ++i) LinkFromLogCholesky(phi.data() + 10 * i, e.standard.data() + 10 * i);
  e.standard.tail(3 * n + extra) = q;
  e.theta = K * e.standard;
  e.iterations = static_cast<int>(summary.iterations.size()) - 1;
  e.initial_cost = summary.initial_cost;
  e.final_cost = summary.final_cost;
  e.termination = stall.stopped ? "converged: the cost fell by less than 1e-3 (chi^2 units) in "
                                  "the last 10 iterations"
                                : summary.message;
  e.residual_rms = JointRms(data.tau - data.Predict(e.theta, e.sigmoid), n);
  return e;
}

}  // namespace mobman
