#include "mobman/control/menn.h"

#include <cmath>
#include <random>
#include <sstream>

#include "mobman/model/errors.h"
#include "mobman/model/format.h"
#include "mobman/model/input_limits.h"

namespace mobman {

void MennOptions::Validate(const std::string& prefix) const {
  auto fail = [&](const std::string& field, const std::string& value, const std::string& bound) {
    throw InputError("Invalid option: " + prefix + "." + field + " = " + value + ", must be " +
                     bound);
  };
  if (inputs <= 0) fail("inputs", std::to_string(inputs), "> 0");
  if (outputs <= 0) fail("outputs", std::to_string(outputs), "> 0");
  if (hidden <= 0) fail("hidden", std::to_string(hidden), "> 0");
  // The weights take hidden * (inputs + outputs) numbers and every step
  // costs as much: bounded so that a typo cannot take the machine's memory.
  if (hidden > limits::kMaxHiddenUnits) {
    fail("hidden", std::to_string(hidden), "<= " + std::to_string(limits::kMaxHiddenUnits));
  }
  if (inputs > limits::kMaxHiddenUnits) {
    fail("inputs", std::to_string(inputs), "<= " + std::to_string(limits::kMaxHiddenUnits));
  }
  if (!(context_time_constant > 0) || !std::isfinite(context_time_constant))
    fail("context_time_constant", FormatNumber(context_time_constant), "> 0");
  if (!(gain_w > 0) || !std::isfinite(gain_w)) fail("gain_w", FormatNumber(gain_w), "> 0");
  if (!(gain_v >= 0) || !std::isfinite(gain_v)) fail("gain_v", FormatNumber(gain_v), ">= 0");
  if (!(e_modification >= 0) || !std::isfinite(e_modification))
    fail("e_modification", FormatNumber(e_modification), ">= 0");
  if (!(initial_v_scale >= 0) || !std::isfinite(initial_v_scale))
    fail("initial_v_scale", FormatNumber(initial_v_scale), ">= 0");
  if (!input_scale.empty() && static_cast<int>(input_scale.size()) != inputs) {
    fail("input_scale", std::to_string(input_scale.size()) + " entries",
         std::to_string(inputs) + " entries (one per input) or empty");
  }
  for (size_t i = 0; i < input_scale.size(); ++i) {
    if (!(input_scale[i] > 0) || !std::isfinite(input_scale[i]))
      fail("input_scale[" + std::to_string(i) + "]", FormatNumber(input_scale[i]), "> 0");
  }
}

Menn::Menn(const MennOptions& options) : options_(options) {
  options_.Validate("menn");
  scale_ = Eigen::VectorXd::Ones(options_.inputs);
  for (size_t i = 0; i < options_.input_scale.size(); ++i) scale_[i] = options_.input_scale[i];
}

Eigen::VectorXd Menn::initialState(std::uint64_t seed) const {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(stateSize());
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-options_.initial_v_scale, options_.initial_v_scale);
  for (int i = 0; i < sizeV(); ++i) x[sizeW() + i] = u(rng);
  x.tail(options_.hidden).setConstant(0.5);
  return x;
}

Eigen::Map<const Eigen::MatrixXd> Menn::W(const double* state) const {
  return Eigen::Map<const Eigen::MatrixXd>(state, 1 + options_.hidden, options_.outputs);
}
Eigen::Map<const Eigen::MatrixXd> Menn::V(const double* state) const {
  return Eigen::Map<const Eigen::MatrixXd>(state + sizeW(), numX1(), options_.hidden);
}
Eigen::Map<const Eigen::VectorXd> Menn::context(const double* state) const {
  return Eigen::Map<const Eigen::VectorXd>(state + sizeW() + sizeV(), options_.hidden);
}

void Menn::Evaluate(const double* state, const Eigen::VectorXd& u, MennEvaluation* e) const {
  const int nh = options_.hidden;
  e->x1.resize(numX1());
  e->x1[0] = 1.0;
  e->x1.segment(1, nh) = context(state);
  e->x1.tail(options_.inputs) = scale_.cwiseProduct(u);
  e->z.noalias() = V(state).transpose() * e->x1;
  e->sigma.resize(1 + nh);
  e->sigma[0] = 1.0;
  e->sigma_dot.resize(nh);
  for (int i = 0; i < nh; ++i) {
    const double s = 1.0 / (1.0 + std::exp(-e->z[i]));  // eq. (21)
    e->sigma[1 + i] = s;
    e->sigma_dot[i] = s * (1.0 - s);  // diagonal of sigma' (text after eq. 60)
  }
  e->y.noalias() = W(state).transpose() * e->sigma;  // eqs. (22), (25)
}

void Menn::Derivatives(const double* state, const MennEvaluation& e, const Eigen::VectorXd& a,
                       double* state_dot) const {
  const int nh = options_.hidden;
  const double k = options_.e_modification;
  const double na = a.norm();
  const auto Wh = W(state);
  const auto Vh = V(state);
  Eigen::Map<Eigen::MatrixXd> Wd(state_dot, 1 + nh, options_.outputs);
  Eigen::Map<Eigen::MatrixXd> Vd(state_dot + sizeW(), numX1(), nh);
  Eigen::Map<Eigen::VectorXd> cd(state_dot + sizeW() + sizeV(), nh);
  // sigma' V^T x_1 = sigma' z, with sigma' = [0; diag(sigma_dot)] ((1 + n_h) x n_h).
  Eigen::VectorXd sp_z = Eigen::VectorXd::Zero(1 + nh);
  sp_z.tail(nh) = e.sigma_dot.cwiseProduct(e.z);
  // Eq. (39): dW = G1 (sigma - sigma' V^T x_1) a^T - k G1 ||a|| W.
  Wd.noalias() = options_.gain_w * ((e.sigma - sp_z) * a.transpose() - k * na * Wh);
  // Eq. (40) with sigma'^T: dV = G2 x_1 (sigma'^T W a)^T - k G2 ||a|| V.
  const Eigen::VectorXd Wa = Wh * a;  // (1 + n_h)
  const Eigen::VectorXd spT_Wa = e.sigma_dot.cwiseProduct(Wa.tail(nh));
  Vd.noalias() = options_.gain_v * (e.x1 * spT_Wa.transpose() - k * na * Vh);
  // Context units: T_c dc/dt = sigma(z) - c.
  cd = (e.sigma.tail(nh) - context(state)) / options_.context_time_constant;
}

void Menn::OutputJacobian(const double* state, const MennEvaluation& e, Eigen::MatrixXd* J) const {
  const int nh = options_.hidden, no = options_.outputs, nx = numX1();
  const auto Wh = W(state);
  const auto Vh = V(state);
  J->setZero(no, stateSize());
  // y_o = sum_i W_io sigma_i (eqs. 22, 25).
  for (int o = 0; o < no; ++o) J->block(o, o * (1 + nh), 1, 1 + nh) = e.sigma.transpose();
  // sigma_(1+h) = s(z_h), z_h = V_:h^T x_1 (eq. 21): dy/dz_h = W_(1+h),: sigma'_h.
  const Eigen::MatrixXd dy_dz =
      (Wh.bottomRows(nh).array().colwise() * e.sigma_dot.array()).matrix().transpose();  // no x nh
  for (int h = 0; h < nh; ++h) {
    J->block(0, sizeW() + h * nx, no, nx) = dy_dz.col(h) * e.x1.transpose();
  }
  // x_1 = [1; c; s .* u]: dz/dc = V_(1..nh),:^T.
  J->rightCols(nh) = dy_dz * Vh.middleRows(1, nh).transpose();
}

void Menn::WeightNormGradient(const double* state, Eigen::VectorXd* g) const {
  g->setZero(stateSize());
  const double norm = WeightNorm(state);
  if (!(norm > 0.0)) return;
  const int nz = sizeW() + sizeV();
  g->head(nz) = Eigen::Map<const Eigen::VectorXd>(state, nz) / norm;
}

double Menn::NormW(const double* state) const { return W(state).norm(); }
double Menn::NormV(const double* state) const { return V(state).norm(); }
double Menn::WeightNorm(const double* state) const {
  return std::sqrt(W(state).squaredNorm() + V(state).squaredNorm());
}

}  // namespace mobman
