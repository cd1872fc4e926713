#include "mobman/integrators/simbody_cvode.h"

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include "mobman/model/errors.h"
#include "mobman/model/interrupt.h"

namespace mobman {

CvodeSimbodyIntegrator::CvodeSimbodyIntegrator(const SimTK::System& system,
                                               const CvodeOptions& options)
    : system_(system), options_(options) {
  auto bad = [](const std::string& m) { throw InputError("Invalid option: " + m); };
  if (!(options.atol_q > 0))
    bad("tolerance.atol_q = " + std::to_string(options.atol_q) + ", must be > 0");
  if (!(options.atol_u > 0))
    bad("tolerance.atol_u = " + std::to_string(options.atol_u) + ", must be > 0");
  if (!(options.atol_z > 0))
    bad("tolerance.atol_z = " + std::to_string(options.atol_z) + ", must be > 0");
}

CvodeSimbodyIntegrator::CvodeSimbodyIntegrator(const SimTK::MultibodySystem& system,
                                               const CvodeOptions& options)
    : CvodeSimbodyIntegrator(static_cast<const SimTK::System&>(system), options) {
  multibody_ = &system;
}

CvodeSimbodyIntegrator::~CvodeSimbodyIntegrator() = default;

void CvodeSimbodyIntegrator::Load(double t, const double* y) {
  work_.updTime() = t;
  SimTK::Vector& Y = work_.updY();
  for (int i = 0; i < Y.size(); ++i) Y[i] = y[i];
  if (augmentation_) augmentation_->Load(t, y + Y.size());
}

int CvodeSimbodyIntegrator::Rhs(double t, const double* y, double* ydot) {
  try {
    Load(t, y);
    const SimTK::Vector* udot = nullptr;
    if (options_.dynamics_accelerations) {
      system_.realize(work_, SimTK::Stage::Dynamics);
      udot = options_.dynamics_accelerations(work_);
    }
    const int nY = work_.getNY();
    if (udot) {
      const int nq = work_.getNQ(), nu = work_.getNU();
      const SimTK::Vector& qd = work_.getQDot();
      const SimTK::Vector& zd = work_.getZDot();
      for (int i = 0; i < nq; ++i) ydot[i] = qd[i];
      for (int i = 0; i < nu; ++i) ydot[nq + i] = (*udot)[i];
      for (int i = 0; i < nY - nq - nu; ++i) ydot[nq + nu + i] = zd[i];
    } else {
      system_.realize(work_, SimTK::Stage::Acceleration);
      const SimTK::Vector& Yd = work_.getYDot();
      for (int i = 0; i < nY; ++i) ydot[i] = Yd[i];
    }
    if (augmentation_) augmentation_->Derivatives(work_, ydot + nY);
    const int n = nY + static_cast<int>(x_.size());
    InjectFaults(t, n, ydot);
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(ydot[i])) return 1;  // recoverable: CVODE retries smaller
    }
    return 0;
  } catch (const std::exception&) {
    return -1;
  }
}

void CvodeSimbodyIntegrator::InjectFaults(double t, int n, double* ydot) {
  const CvodeOptions::InjectedFaults& f = options_.faults;
  if (t >= f.nan_from) ydot[0] = std::numeric_limits<double>::quiet_NaN();
  if (t >= f.noise_from) {
    for (int i = 0; i < n; ++i) {
      // splitmix64 of the evaluation count: reproducible, new every call.
      std::uint64_t z = (noise_calls_++ + 1) * 0x9E3779B97F4A7C15ull;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
      z ^= z >> 31;
      ydot[i] += f.noise_amplitude * (double(z >> 11) * 0x1.0p-53 * 2.0 - 1.0);
    }
  }
}

int CvodeSimbodyIntegrator::Project(double t, const double* y, double* corr, double eps,
                                    double* err) {
  try {
    Load(t, y);
    const int nq = work_.getNQ(), nu = work_.getNU();
    SimTK::Vector qerr(nq, 0.0), uerr(nu, 0.0);
    if (err) {
      for (int i = 0; i < nq; ++i) qerr[i] = err[i];
      for (int i = 0; i < nu; ++i) uerr[i] = err[nq + i];
    }
    SimTK::ProjectOptions opts(eps);
    SimTK::ProjectResults res;
    system_.realize(work_, SimTK::Stage::Position);
    system_.projectQ(work_, qerr, opts, res);
    if (res.getExitStatus() != SimTK::ProjectResults::Succeeded) return 1;
    system_.realize(work_, SimTK::Stage::Velocity);
    system_.projectU(work_, uerr, opts, res);
    if (res.getExitStatus() != SimTK::ProjectResults::Succeeded) return 1;
    const SimTK::Vector& Yp = work_.getY();
    for (int i = 0; i < Yp.size(); ++i) corr[i] = Yp[i] - y[i];
    for (size_t i = 0; i < x_.size(); ++i) corr[Yp.size() + i] = 0.0;  // x is unconstrained
    if (err) {
      for (int i = 0; i < nq; ++i) err[i] = qerr[i];
      for (int i = 0; i < nu; ++i) err[nq + i] = uerr[i];
    }
    return 0;
  } catch (const std::exception&) {
    return -1;
  }
}

void CvodeSimbodyIntegrator::setEventFunctions(int count, EventFunction g) {
  if (count < 0 || (count > 0 && !g)) {
    throw InputError("setEventFunctions: count must be >= 0 with a function");
  }
  num_events_ = count;
  events_ = std::move(g);
}

int CvodeSimbodyIntegrator::Events(double t, const double* y, double* g) {
  try {
    Load(t, y);
    system_.realize(work_, SimTK::Stage::Velocity);
    events_(work_, g);
    return 0;
  } catch (const std::exception&) {
    return -1;
  }
}

void CvodeSimbodyIntegrator::setAugmentation(StateAugmentation* augmentation,
                                             const std::vector<double>& x0) {
  if (augmentation && static_cast<int>(x0.size()) != augmentation->size()) {
    throw InputError("setAugmentation: x0 has " + std::to_string(x0.size()) +
                     " entries, expected " + std::to_string(augmentation->size()));
  }
  augmentation_ = augmentation;
  x_ = augmentation ? x0 : std::vector<double>();
}

int CvodeSimbodyIntegrator::Jacobian(double t, const double* y, const double* fy, double* J) {
  try {
    const int nY = state_.getNY();
    const int nq = state_.getNQ();
    const int n = nY + static_cast<int>(x_.size());
    jac_y_.assign(y, y + n);
    jac_f_.resize(n);
    SetIncrements(y, fy, n);
    auto column = [&](int j) -> int {
      const double inc = jac_inc_[j];
      jac_y_[j] = y[j] + inc;
      const int flag = Rhs(t, jac_y_.data(), jac_f_.data());
      ++jacobian_rhs_evals_;
      jac_y_[j] = y[j];
      if (flag != 0) return flag;
      for (int i = 0; i < n; ++i) J[i + static_cast<long>(n) * j] = (jac_f_[i] - fy[i]) / inc;
      return 0;
    };
    if (mbs_) {
      for (int j = 0; j < nq; ++j) {
        if (ignorable_[j]) {
          std::fill(J + static_cast<long>(n) * j, J + static_cast<long>(n) * (j + 1), 0.0);
        } else if (const int flag = column(j)) {
          return flag;
        }
      }
      const int flag = SpeedAndAuxColumns(t, y, J);
      if (flag == kSingularConstraints) {
        for (int j = nq; j < nY; ++j) {
          if (const int f = column(j)) return f;
        }
      } else if (flag != 0) {
        return flag;
      }
    } else {
      for (int j = 0; j < nY; ++j) {
        if (const int flag = column(j)) return flag;
      }
    }
    if (n == nY) return 0;
    Load(t, y);
    system_.realize(work_, SimTK::Stage::Acceleration);
    if (augmentation_->JacobianColumns(work_, y + nY, n, J + static_cast<long>(n) * nY)) return 0;
    for (int j = nY; j < n; ++j) {
      if (const int flag = column(j)) return flag;
    }
    return 0;
  } catch (const std::exception&) {
    return -1;
  }
}

void CvodeSimbodyIntegrator::SetIncrements(const double* y, const double* fy, int n) {
  // Forward differences with the increment sqrt(eps) times the larger of
  // |y_j| and the scale atol_j / rtol at which the tolerances meet, and at
  // least CVODE's own floor (cvLsDenseDQJac): 1000 |h| eps n |f|_wrms /
  // w_j with the error weights w_j = 1 / (rtol |y_j| + atol_j). The floor
  // is far below the first term unless f is huge or noisy; then it keeps
  // the quotients from amplifying f's noise into a Jacobian so large that
  // every Newton correction, and so every error estimate, is negligible
  // and steps on garbage pass (the injected noise fault found it).
  const double eps = std::numeric_limits<double>::epsilon();
  const double srur = std::sqrt(eps);
  double wrms = 0.0;
  for (int i = 0; i < n; ++i) {
    const double w = fy[i] / (options_.rtol * std::abs(y[i]) + atol_[i]);
    wrms += w * w;
  }
  wrms = std::sqrt(wrms / n);
  const double h = solver_ ? std::abs(solver_->currentStep()) : 0.0;
  const double floor = 1000.0 * h * eps * n * wrms;
  jac_inc_.resize(n);
  for (int j = 0; j < n; ++j) {
    jac_inc_[j] = std::max(srur * std::max(std::abs(y[j]), atol_[j] / options_.rtol),
                           floor * (options_.rtol * std::abs(y[j]) + atol_[j]));
  }
}

int CvodeSimbodyIntegrator::SpeedAndAuxColumns(double t, const double* y, double* J) {
  // With q fixed, udot = udot0 - M^-1 G^T lambda, G udot = -bias (the
  // constraints' acceleration equations, SimbodyMatterSubsystem::
  // calcBiasForAccelerationConstraints), udot0 the accelerations of the
  // applied forces without the constraints: lambda = S^-1 (G udot0 + bias)
  // with S = G M^-1 G^T. G, M^-1 G^T and S depend on q alone, so they are
  // formed here once for all u and z columns, where Simbody's realization
  // forms S anew for every one; a column then needs the forces (Stage::
  // Dynamics: the motors' voltage laws, eq. 4's dI/dt) and O(n) tree
  // sweeps. Exact, not an approximation: the columns are those of the
  // whole right-hand side's differences up to rounding (tested).
  const SimTK::SimbodyMatterSubsystem& matter = mbs_->getMatterSubsystem();
  const int nq = work_.getNQ(), nu = work_.getNU(), nz = work_.getNZ();
  const int nY = nq + nu + nz;
  const int n = nY + static_cast<int>(x_.size());
  Load(t, y);
  system_.realize(work_, SimTK::Stage::Velocity);
  SimTK::Matrix G;
  matter.calcG(work_, G);
  const int m = G.nrow();
  Eigen::MatrixXd Ge(m, nu), MinvGt(nu, m);
  SimTK::Vector row(nu), out(nu);
  for (int i = 0; i < m; ++i) {
    for (int k = 0; k < nu; ++k) row[k] = Ge(i, k) = G(i, k);
    matter.multiplyByMInv(work_, row, out);
    for (int k = 0; k < nu; ++k) MinvGt(k, i) = out[k];
  }
  const Eigen::MatrixXd S = Ge * MinvGt;
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(S);
  if (m > 0) {
    // Redundant or singular constraints: Simbody's own solution is a least
    // squares one, which this solve is not; the caller then takes these
    // columns by differences of the whole right-hand side.
    const double d = lu.matrixLU().diagonal().cwiseAbs().minCoeff();
    const double scale = lu.matrixLU().diagonal().cwiseAbs().maxCoeff();
    if (!(d > 1e-12 * scale)) return kSingularConstraints;
  }
  // The base evaluation on the same path: differences of one method.
  jac_f_.resize(n);
  std::vector<double> f0(n);
  SimTK::Vector udot0, bias;
  SimTK::Vector_<SimTK::SpatialVec> A_GB;
  Eigen::VectorXd r(m);
  auto evaluate = [&](double* f) -> int {
    system_.realize(work_, SimTK::Stage::Dynamics);
    ++jacobian_dynamics_evals_;
    const SimTK::Vector& qd = work_.getQDot();
    for (int i = 0; i < nq; ++i) f[i] = qd[i];
    matter.calcAccelerationIgnoringConstraints(
        work_, mbs_->getMobilityForces(work_, SimTK::Stage::Dynamics),
        mbs_->getRigidBodyForces(work_, SimTK::Stage::Dynamics), udot0, A_GB);
    matter.calcBiasForAccelerationConstraints(work_, bias);
    Eigen::Map<Eigen::VectorXd> udot(f + nq, nu);
    for (int k = 0; k < nu; ++k) udot[k] = udot0[k];
    if (m > 0) {
      for (int i = 0; i < m; ++i) r[i] = bias[i];
      r.noalias() += Ge * udot;
      udot.noalias() -= MinvGt * lu.solve(r);
    }
    const SimTK::Vector& zd = work_.getZDot();
    for (int i = 0; i < nz; ++i) f[nq + nu + i] = zd[i];
    if (augmentation_) augmentation_->Derivatives(work_, f + nY);
    InjectFaults(t, n, f);
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(f[i])) return 1;
    }
    return 0;
  };
  if (const int flag = evaluate(f0.data())) return flag;
  for (int j = nq; j < nY; ++j) {
    const double inc = jac_inc_[j];
    if (j < nq + nu) {
      work_.updU()[j - nq] = y[j] + inc;
    } else {
      work_.updZ()[j - nq - nu] = y[j] + inc;
    }
    const int flag = evaluate(jac_f_.data());
    if (j < nq + nu) {
      work_.updU()[j - nq] = y[j];
    } else {
      work_.updZ()[j - nq - nu] = y[j];
    }
    if (flag != 0) return flag;
    double* col = J + static_cast<long>(n) * j;
    for (int i = 0; i < n; ++i) col[i] = (jac_f_[i] - f0[i]) / inc;
  }
  return 0;
}

std::vector<double> CvodeSimbodyIntegrator::jacobianAt(double t, const std::vector<double>& y) {
  const int n = state_.getNY() + static_cast<int>(x_.size());
  if (!solver_ || static_cast<int>(y.size()) != n) {
    throw InputError("jacobianAt: needs initialize() and a state of " + std::to_string(n) +
                     " entries");
  }
  std::vector<double> fy(n), J(static_cast<size_t>(n) * n);
  if (Rhs(t, y.data(), fy.data()) != 0 || Jacobian(t, y.data(), fy.data(), J.data()) != 0) {
    throw NumericalError("jacobianAt: an evaluation of the right-hand side failed at t = " +
                         std::to_string(t));
  }
  return J;
}

void CvodeSimbodyIntegrator::initialize(const SimTK::State& state) {
  state_ = state;
  system_.realize(state_, SimTK::Stage::Time);
  system_.project(state_, options_.rtol * 1e-2);
  work_ = state_;
  const int nq = state_.getNQ(), nu = state_.getNU(), nz = state_.getNZ();
  const int nx = static_cast<int>(x_.size());
  cvode::Problem p;
  p.n = nq + nu + nz + nx;
  p.rhs = [this](double t, const double* y, double* yd) { return Rhs(t, y, yd); };
  if (options_.projection && state_.getNUErr() + state_.getNQErr() > 0) {
    p.project = [this](double t, const double* y, double* c, double e, double* er) {
      return Project(t, y, c, e, er);
    };
  }
  if (num_events_ > 0) {
    p.num_roots = num_events_;
    p.roots = [this](double t, const double* y, double* g) { return Events(t, y, g); };
  }
  cvode::Settings s;
  s.rtol = options_.rtol;
  s.atol.assign(nq, options_.atol_q);
  s.atol.insert(s.atol.end(), nu, options_.atol_u);
  s.atol.insert(s.atol.end(), nz, options_.atol_z);
  if (!options_.atol_scale.empty()) {
    if (options_.atol_scale.size() != size_t(nq + nu + nz)) {
      throw InputError("Invalid option: tolerance.atol_scale has " +
                       std::to_string(options_.atol_scale.size()) +
                       " entries, the system's state has " + std::to_string(nq + nu + nz));
    }
    for (int i = 0; i < nq + nu + nz; ++i) {
      if (!(options_.atol_scale[i] > 0) || !std::isfinite(options_.atol_scale[i])) {
        throw InputError("Invalid option: tolerance.atol_scale[" + std::to_string(i) +
                         "] = " + std::to_string(options_.atol_scale[i]) + ", must be > 0");
      }
      s.atol[i] *= options_.atol_scale[i];
    }
  }
  for (int i = 0; i < nx; ++i) s.atol.push_back(augmentation_->absoluteTolerance(i));
  atol_ = s.atol;
  ignorable_.assign(nq, 0);
  for (int i : options_.ignorable_q) {
    if (i < 0 || i >= nq || ignorable_[i]) {
      throw InputError("Invalid option: ignorable_q has " + std::to_string(i) +
                       ", must be distinct indices in [0, " + std::to_string(nq) + ")");
    }
    ignorable_[i] = 1;
  }
  mbs_ = options_.jacobian == CvodeOptions::Jacobian::kStructured ? multibody_ : nullptr;
  if (augmentation_ || mbs_) {
    p.jacobian = [this](double t, const double* y, const double* fy, double* J) {
      return Jacobian(t, y, fy, J);
    };
  }
  s.max_order = options_.max_order;
  s.max_steps = options_.max_steps;
  s.max_step = options_.max_step;
  s.min_step = options_.min_step;
  s.max_jacobian_age = options_.max_jacobian_age;
  s.max_newton_iterations = options_.max_newton_iterations;
  s.newton_coefficient = options_.newton_coefficient;
  s.projection = static_cast<bool>(p.project);
  s.num_slow = augmentation_ ? augmentation_->numSlow() : 0;
  const SimTK::Vector& Y = state_.getY();
  std::vector<double> y0(Y.size());
  for (int i = 0; i < Y.size(); ++i) y0[i] = Y[i];
  y0.insert(y0.end(), x_.begin(), x_.end());
  solver_ = std::make_unique<cvode::Solver>(std::move(p), s, state_.getTime(), y0);
}

cvode::Status CvodeSimbodyIntegrator::stepTo(double t, bool stop_at_t) {
  CheckInterrupt();  // a host's Ctrl-C (mobman/model/interrupt.h), between steps only
  const cvode::Status st = solver_->advance(t, stop_at_t);
  state_.updTime() = solver_->t();
  SimTK::Vector& Y = state_.updY();
  const std::vector<double>& y = solver_->y();
  for (int i = 0; i < Y.size(); ++i) Y[i] = y[i];
  x_.assign(y.begin() + Y.size(), y.end());
  if (augmentation_) augmentation_->Load(state_.getTime(), x_.data());
  system_.realize(state_, SimTK::Stage::Velocity);
  return st;
}

cvode::Status CvodeSimbodyIntegrator::reinitialize(const SimTK::State& state) {
  state_ = state;
  work_ = state;
  const SimTK::Vector& Y = state_.getY();
  std::vector<double> y(Y.size());
  for (int i = 0; i < Y.size(); ++i) y[i] = Y[i];
  y.insert(y.end(), x_.begin(), x_.end());
  return solver_->reinit(state_.getTime(), y);
}

cvode::Status CvodeSimbodyIntegrator::restartAtRoot() {
  const double t_root = solver_->t();
  const double t_start = solver_->lastStepStart();
  if (t_start < t_root) {
    cvode::Status st = solver_->reinit(t_start, solver_->interpolate(t_start));
    // The root found again on the way (at t_root to CVODE's root
    // tolerance) is the same one: advance until t_root itself.
    while (st.ok && solver_->t() < t_root) st = solver_->advance(t_root, true);
    if (!st.ok) return st;
  }
  const std::vector<double> y = solver_->y();
  const cvode::Status st = solver_->reinit(t_root, y);
  state_.updTime() = t_root;
  SimTK::Vector& Y = state_.updY();
  for (int i = 0; i < Y.size(); ++i) Y[i] = y[i];
  x_.assign(y.begin() + Y.size(), y.end());
  if (augmentation_) augmentation_->Load(t_root, x_.data());
  system_.realize(state_, SimTK::Stage::Velocity);
  work_ = state_;
  return st;
}

cvode::Statistics CvodeSimbodyIntegrator::statistics() const {
  cvode::Statistics s = solver_->statistics();
  s.rhs_evals_jacobian += jacobian_rhs_evals_;
  s.jacobian_dynamics_evals = jacobian_dynamics_evals_;
  return s;
}

}  // namespace mobman
