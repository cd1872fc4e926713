#include "mobman/identification/base_parameters.h"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include "column_scaling.h"
#include "mobman/model/robot_description.h"

namespace mobman {

Eigen::VectorXd BaseParameters::FromStandard(const Eigen::VectorXd& pi) const {
  Eigen::VectorXd pi_i(independent.size()), pi_d(dependent.size());
  for (size_t k = 0; k < independent.size(); ++k) pi_i[k] = pi[independent[k]];
  for (size_t k = 0; k < dependent.size(); ++k) pi_d[k] = pi[dependent[k]];
  return pi_i + beta * pi_d;
}

Eigen::MatrixXd BaseParameters::Reduce(const Eigen::MatrixXd& Y) const {
  Eigen::MatrixXd out(Y.rows(), independent.size());
  const int standard = static_cast<int>(Y.cols());
  for (size_t k = 0; k < independent.size(); ++k) {
    const int c = independent[k];
    if (c < standard) {
      out.col(k) = Y.col(c);
    } else {
      out.col(k).setZero();
      out(constant_column_joint[c - standard], k) = 1.0;
    }
  }
  return out;
}

int BaseParameters::numStandard() const {
  int top = 0;
  for (int c : independent) top = std::max(top, c + 1);
  for (int c : dependent) top = std::max(top, c + 1);
  return top;
}

int BaseParameters::baseIndexOf(int standard_index) const {
  for (int k = 0; k < rank; ++k)
    if (independent[k] == standard_index) return k;
  return -1;
}

std::vector<int> NonNegativeFriction(const BaseParameters& base, const ArmStructure& arm) {
  std::vector<int> out;
  for (int j = 0; j < arm.n(); ++j) {
    for (const int standard : {arm.viscousFrictionIndex(j), arm.coulombFrictionIndex(j)}) {
      const int k = base.baseIndexOf(standard);
      // The coefficient alone, not a combination with dependent parameters.
      const bool alone =
          k >= 0 && (base.beta.cols() == 0 || base.beta.row(k).cwiseAbs().maxCoeff() == 0.0);
      if (alone) out.push_back(k);
    }
  }
  return out;
}

int BaseParameters::constantColumnIndex(int c) const {
  return numStandard() - static_cast<int>(constant_column_joint.size()) + c;
}

BaseParameters WithFriction(const BaseParameters& base, const ArmStructure& arm,
                            const FrictionModel& friction) {
  const int n = arm.n();
  BaseParameters out = base;
  out.sigmoid_column.assign(n, -1);
  if (friction.empty()) return out;
  if (static_cast<int>(friction.joints.size()) != n) {
    throw InputError("friction model: " + std::to_string(friction.joints.size()) +
                     " joints, the arm has " + std::to_string(n));
  }
  const int standard = arm.numParameters();
  for (int j = 0; j < n; ++j) {
    const JointFriction& f = friction.joints[j];
    if (f.constantColumn()) {
      const int c = static_cast<int>(out.constant_column_joint.size());
      out.constant_column_joint.push_back(j);
      out.independent.push_back(standard + c);
      out.names.push_back((f.asymmetric ? "dfc_" : "tau0_") + arm.joint_names[j]);
    }
    if (f.sigmoid) {
      const int fc = 12 * n + j;
      int k = 0;
      while (k < base.rank && base.independent[k] != fc) ++k;
      if (k == base.rank || (base.beta.cols() > 0 && base.beta.row(k).cwiseAbs().maxCoeff() > 0)) {
        throw InputError("friction model: joint '" + arm.joint_names[j] +
                         "': its Coulomb parameter is not a base parameter of its own; the "
                         "sigmoid model needs it alone");
      }
      out.sigmoid_column[j] = k;
    }
  }
  const int extra = static_cast<int>(out.constant_column_joint.size());
  out.rank = base.rank + extra;
  out.beta = Eigen::MatrixXd::Zero(out.rank, base.dependent.size());
  out.beta.topRows(base.rank) = base.beta;
  return out;
}

BaseParameters ComputeBaseParameters(const ArmStructure& arm, const Eigen::VectorXd& q_lower,
                                     const Eigen::VectorXd& q_upper, int samples,
                                     std::uint64_t seed, double tolerance) {
  const int n = arm.n(), p = arm.numParameters();
  if (q_lower.size() != n || q_upper.size() != n) {
    throw InputError("base parameters: joint ranges have " + std::to_string(q_lower.size()) +
                     " and " + std::to_string(q_upper.size()) + " entries, expected " +
                     std::to_string(n));
  }
  if (samples * n < p) {
    throw InputError("base parameters: " + std::to_string(samples) + " samples give " +
                     std::to_string(samples * n) + " equations for " + std::to_string(p) +
                     " parameters");
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::MatrixXd W(samples * n, p);
  for (int s = 0; s < samples; ++s) {
    Eigen::VectorXd q(n), qd(n), qdd(n);
    for (int i = 0; i < n; ++i) {
      q[i] = q_lower[i] + (q_upper[i] - q_lower[i]) * unit(rng);
      qd[i] = 2.0 * (2.0 * unit(rng) - 1.0);
      qdd[i] = 5.0 * (2.0 * unit(rng) - 1.0);
    }
    W.middleRows(s * n, n) = Regressor<double>(arm, q, qd, qdd);
  }
  Eigen::VectorXd scale;
  const Eigen::MatrixXd Ws = identification_internal::ScaleColumns(W, &scale);
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Ws);
  const Eigen::MatrixXd R = qr.matrixR().topRows(p).triangularView<Eigen::Upper>();
  const double r11 = std::abs(R(0, 0));
  int r = 0;
  while (r < p && std::abs(R(r, r)) > tolerance * r11) ++r;
  BaseParameters b;
  b.rank = r;
  const auto& perm = qr.colsPermutation().indices();
  for (int k = 0; k < r; ++k) b.independent.push_back(perm[k]);
  for (int k = r; k < p; ++k) b.dependent.push_back(perm[k]);
  // W_D = W_I beta: in scaled units beta_s = R11^{-1} R12, and
  // W = W_s diag(s) gives beta_ij = beta_s,ij s_Dj / s_Ii.
  const Eigen::MatrixXd beta_s =
      R.topLeftCorner(r, r).triangularView<Eigen::Upper>().solve(R.topRightCorner(r, p - r));
  b.beta.resize(r, p - r);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < p - r; ++j)
      b.beta(i, j) = beta_s(i, j) * scale[b.dependent[j]] / scale[b.independent[i]];
  // Clean round-off: entries far below the largest are zero.
  const double bmax = b.beta.size() ? b.beta.cwiseAbs().maxCoeff() : 0.0;
  for (int i = 0; i < b.beta.rows(); ++i)
    for (int j = 0; j < b.beta.cols(); ++j)
      if (std::abs(b.beta(i, j)) < 1e-10 * std::max(1.0, bmax)) b.beta(i, j) = 0.0;
  for (int j = 0; j < p - r; ++j)
    if (b.beta.col(j).isZero()) b.unidentifiable.push_back(b.dependent[j]);
  const std::vector<std::string> names = arm.parameterNames();
  for (int i = 0; i < r; ++i) {
    std::ostringstream os;
    os << names[b.independent[i]];
    for (int j = 0; j < p - r; ++j) {
      const double c = b.beta(i, j);
      if (c == 0.0) continue;
      os << (c < 0 ? " - " : " + ");
      if (std::abs(std::abs(c) - 1.0) > 1e-12) os << std::abs(c) << " ";
      os << names[b.dependent[j]];
    }
    b.names.push_back(os.str());
  }
  return b;
}

}  // namespace mobman
