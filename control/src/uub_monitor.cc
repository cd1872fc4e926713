#include "mobman/control/uub_monitor.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "mobman/control/uub_bounds.h"
#include "mobman/model/format.h"

namespace mobman {

void UubTightMeasure::Add(double t, double t_w, double transient, double nu, double w_m,
                          double lmin, double lmax) {
  if (t < t_w) return;
  w_sup = std::max(w_sup, w_m);
  lambda_max_sup = std::max(lambda_max_sup, lmax);
  lambda_min_inf = std::min(lambda_min_inf, lmin);
  if (std::isnan(nu_tw)) nu_tw = nu;
  if (t >= transient) nu_ultimate = std::max(nu_ultimate, nu);
}

Eigen::VectorXd DampingProbe::Torque(double t, int n_motors) const {
  Eigen::VectorXd tau(n_motors);
  for (int k = 0; k < n_motors; ++k)
    tau[k] = amplitude * std::sin(2 * M_PI * frequency * (1.0 + 0.1 * k) * t);
  return tau;
}

Eigen::VectorXd DampingProbe::Quadrature(double t, int n_motors) const {
  Eigen::VectorXd c(n_motors);
  for (int k = 0; k < n_motors; ++k) c[k] = std::cos(2 * M_PI * frequency * (1.0 + 0.1 * k) * t);
  return c;
}

void UubDampingMeasure::Add(const Eigen::VectorXd& z, const Eigen::VectorXd& z_q,
                            const Eigen::VectorXd& design_x, const Eigen::VectorXd& inertia_xdot,
                            const Eigen::VectorXd& r) {
  moments(0, 0) += z.dot(design_x);
  moments(0, 1) += z.dot(inertia_xdot);
  moments(1, 0) += z_q.dot(design_x);
  moments(1, 1) += z_q.dot(inertia_xdot);
  residual += Eigen::Vector2d(z.dot(r), z_q.dot(r));
  ++samples;
}

void UubDampingMeasure::Merge(const UubDampingMeasure& other) {
  moments += other.moments;
  residual += other.residual;
  samples += other.samples;
}

double UubDampingMeasure::fraction() const {
  const double det = moments.determinant();
  const double scale = moments.cwiseAbs().maxCoeff();
  if (samples == 0 || !(std::abs(det) > 1e-12 * scale * scale))
    return std::numeric_limits<double>::quiet_NaN();
  return 1.0 - moments.partialPivLu().solve(residual)[0];
}

UubDampingMeasure& UubDampingBlocks::At(double tau) {
  const size_t k = block_length > 0 ? static_cast<size_t>(std::max(0.0, tau) / block_length) : 0;
  if (blocks.size() <= k) blocks.resize(k + 1);
  return blocks[k];
}

double UubDampingBlocks::Taper(double tau) const {
  if (!(block_length > 0)) return 1.0;
  const double s = std::sin(M_PI * std::fmod(std::max(0.0, tau), block_length) / block_length);
  return s * s;
}

void UubDampingBlocks::Close() {
  if (blocks.size() < 2 || 2 * blocks.back().samples >= blocks.front().samples) return;
  blocks[blocks.size() - 2].Merge(blocks.back());
  blocks.pop_back();
}

UubDampingMeasure UubDampingBlocks::total() const {
  UubDampingMeasure t;
  for (const UubDampingMeasure& b : blocks) t.Merge(b);
  return t;
}

double UubDampingBlocks::fraction() const { return total().fraction(); }

UubMonitor::UubMonitor(const Plant& plant, const NominalArmModel& nominal,
                       const ArmReference& reference, const VelocityReference* platform_reference,
                       std::vector<Motor> true_motors, const DisturbanceLaw* disturbance,
                       const UubMonitorOptions& options)
    : plant_(plant),
      nominal_(nominal),
      reference_(reference),
      platform_reference_(platform_reference),
      true_motors_(std::move(true_motors)),
      disturbance_(disturbance),
      o_(options),
      k1_nominal_(nominal.torquePerAmpere()) {
  if (o_.mobile && !platform_reference_)
    throw InputError("UubMonitor: a mobile run needs the platform's reference");
  if ((o_.pilot_fit || o_.probe.amplitude != 0.0) && !disturbance_)
    throw InputError("UubMonitor: the pilot fit and the probe need the plant's disturbance law");
  m_.ultimate_error = 0.0;
  m_.peak_error = 0.0;
  if (o_.probe.amplitude != 0.0 && !(o_.probe.frequency > 0))
    throw InputError("UubMonitor: the probe's frequency must be > 0");
  if (o_.probe.amplitude != 0.0)
    m_.arm_damping.block_length = m_.platform_damping.block_length = 10.0 / o_.probe.frequency;
  if (o_.mobile) m_.ev_ultimate = 0.0;
}

double UubMonitor::DesignDamping(double weight_norm) const {
  return o_.kd + (o_.menn ? o_.kz * (weight_norm + o_.z_max) : 0.0);
}

bool UubMonitor::Record(const ClosedLoopSample& smp) {
  const int n = nominal_.n();
  const ArmOutput& o = smp.arm;
  const double na = o.a.norm(), ne = o.e.norm();
  const double nev = o_.mobile ? smp.platform.e_v.norm() : 0.0;
  for (double v : {na, ne, o.weight_norm, nev}) {
    if (!std::isfinite(v)) {
      m_.ok = false;
      m_.failure = "measured signal not finite at t = " + FormatNumber(smp.t) + " s";
      return false;
    }
  }
  const Eigen::VectorXd q = smp.q.tail(n), qd = smp.nu.tail(n);
  if (std::isnan(m_.initial_error)) m_.initial_error = na;
  norm_a_.emplace_back(smp.t, na);
  sum_e2_ += ne * ne;
  sum_ev2_ += nev * nev;
  sum_u2_ += smp.voltages.head(n).squaredNorm();
  ++count_;
  last_t_ = smp.t;
  m_.a_max = std::max(m_.a_max, na);
  m_.weight_norm_max = std::max(m_.weight_norm_max, o.weight_norm);
  m_.x1_norm_max = std::max(m_.x1_norm_max, o.x1_norm);
  if (na > o_.bound) last_violation_ = smp.t;
  if (smp.t >= o_.transient) {
    m_.ultimate_error = std::max(m_.ultimate_error, na);
    m_.peak_error = std::max(m_.peak_error, ne);
    m_.weight_norm_ultimate = std::max(m_.weight_norm_ultimate, o.weight_norm);
    m_.eta_ultimate = std::max(m_.eta_ultimate, o.eta.norm());
    if (o_.mobile) m_.ev_ultimate = std::max(m_.ev_ultimate, nev);
  }
  // ||f2 - f2_hat|| without the derivative-filter part (docs/uub.md).
  const Eigen::VectorXd f2t =
      CurrentLoopMismatch(true_motors_, nominal_.motors, smp.currents, o.i_ad_rate, qd);
  m_.rho2_measured = std::max(m_.rho2_measured, f2t.norm());
  if (o_.pilot_fit || smp.t >= 0.5 * o_.transient) RecordTight(smp, q, qd);
  if (o_.keep_series) m_.series.push_back({smp.t, na, o.weight_norm, ne});
  return true;
}

void UubMonitor::RecordTight(const ClosedLoopSample& smp, const Eigen::VectorXd& q,
                             const Eigen::VectorXd& qd) {
  const int n = nominal_.n();
  const ArmOutput& o = smp.arm;
  const double t_w = 0.5 * o_.transient;
  const Eigen::VectorXd udot = plant_.forwardDynamics(*smp.state);
  const Eigen::VectorXd qdd = udot.tail(n);
  Eigen::VectorXd q_d, qd_d, qdd_d;
  reference_.Evaluate(smp.t, &q_d, &qd_d, &qdd_d);
  const Eigen::VectorXd adot = (qdd_d - qdd) + o_.lambda * (qd_d - qd);
  const Eigen::MatrixXd M0 = nominal_.massMatrix(q);
  const Eigen::VectorXd c0a = nominal_.coriolisTimes(q, qd, o.a);
  if (smp.t >= t_w) {
    // [D5] with the design's damping: M_a0 adot = -(k_d(t) I + C_a10) a + w.
    const Eigen::VectorXd w =
        ArmLumpedDisturbance(M0, adot, c0a, DesignDamping(o.weight_norm), o.a);
    const Eigen::LLT<Eigen::MatrixXd> llt(M0);
    const Eigen::VectorXd ev =
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M0, Eigen::EigenvaluesOnly).eigenvalues();
    m_.arm_tight.Add(smp.t, t_w, o_.transient, std::sqrt(o.a.dot(M0 * o.a)),
                     std::sqrt(std::max(0.0, w.dot(llt.solve(w)))), ev.minCoeff(), ev.maxCoeff());
    // The skew-symmetry of dM_a0/dt - 2 C_a10 the bound rests on, along the
    // plant's velocity: |a^T (dM/dt / 2 - C) a| / ||a||^2, which eats that
    // much of the damping in [D13] (docs/control.md, Section 4b).
    const double a2 = o.a.squaredNorm();
    if (a2 > 1e-18) {
      const double h = 1e-6;
      const Eigen::MatrixXd Mdot =
          (nominal_.massMatrix(q + h * qd) - nominal_.massMatrix(q - h * qd)) / (2 * h);
      const double skew = std::abs(0.5 * o.a.dot(Mdot * o.a) - o.a.dot(c0a));
      m_.arm_tight.skew_residual = std::max(m_.arm_tight.skew_residual, skew / a2);
    }
    Eigen::Vector2d wv = Eigen::Vector2d::Zero(), K = Eigen::Vector2d::Zero(),
                    ev_dot = Eigen::Vector2d::Zero();
    if (o_.mobile) {
      // Eqs. (49), (50), (58) with the design's damping: Mv0 de_v/dt =
      // -K(t) e_v + w_v, K(t) = diag(k_v, k_omega) + (K_z (||Z_hat|| + z_max) + 1) I.
      const PlatformControllerOptions& pc = o_.platform;
      const Eigen::Matrix2d& Mv0 = o_.platform_mass;
      const Eigen::Vector2d e_v = smp.platform.e_v;
      Eigen::Vector2d v_d, vd_dot;
      platform_reference_->Evaluate(smp.t, &v_d, &vd_dot);
      ev_dot = vd_dot - udot.head<2>();
      const double robust = pc.kz * (smp.platform.weight_norm + pc.z_max) + 1.0;
      K = Eigen::Vector2d(pc.k_v + robust, pc.k_omega + robust);
      wv = PlatformLumpedDisturbance(Mv0, ev_dot, K, e_v);
      const Eigen::Vector2d ev2 = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(Mv0).eigenvalues();
      m_.platform_tight.Add(smp.t, t_w, o_.transient, std::sqrt(e_v.dot(Mv0 * e_v)),
                            std::sqrt(std::max(0.0, wv.dot(Mv0.ldlt().solve(wv)))), ev2.minCoeff(),
                            ev2.maxCoeff());
    }
    if (o_.probe.amplitude != 0.0) RecordDamping(smp, M0, adot, w, ev_dot, wv, K);
  }
  if (o_.pilot_fit) {
    // Sample of the function the MENN approximates (eq. 10).
    Eigen::VectorXd tau_dist;
    disturbance_->Compute(smp.t, &tau_dist);
    m_.fit_target.push_back(
        MennTarget(M0, adot, c0a, k1_nominal_, smp.currents, tau_dist, o.f1_nominal));
    m_.fit_sigma.push_back(o.sigma);
    const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M0).eigenvalues();
    lambda_min_ = std::min(lambda_min_, ev.minCoeff());
    lambda_max_ = std::max(lambda_max_, ev.maxCoeff());
  }
}

void UubMonitor::RecordDamping(const ClosedLoopSample& smp, const Eigen::MatrixXd& M0,
                               const Eigen::VectorXd& adot, const Eigen::VectorXd& w,
                               const Eigen::Vector2d& ev_dot, const Eigen::Vector2d& wv,
                               const Eigen::Vector2d& K) {
  const int n = nominal_.n();
  Eigen::VectorXd tau_d;
  disturbance_->Compute(smp.t, &tau_d);
  const int motors = static_cast<int>(tau_d.size());
  const double tau = smp.t - 0.5 * o_.transient;
  // The instruments, tapered in their block (r keeps the probe's whole torque).
  const double taper = m_.arm_damping.Taper(tau);
  const Eigen::VectorXd z = taper * o_.probe.Torque(smp.t, motors);
  const Eigen::VectorXd z_q = taper * o_.probe.Quadrature(smp.t, motors);
  const ArmOutput& o = smp.arm;
  // The arm's motors act on their joints: f_d = tau_d (the probe with it).
  m_.arm_damping.At(tau).Add(z.head(n), z_q.head(n), DesignDamping(o.weight_norm) * o.a, M0 * adot,
                             w + tau_d.head(n));
  if (!o_.mobile) return;
  // The wheels' torques (right, left) as forces on [v, omega]: eq. (45)'s E.
  const double r = plant_.robot().platform.wheel_radius, b = plant_.robot().platform.track;
  Eigen::Matrix2d E;
  E << 1.0 / r, 1.0 / r, 0.5 * b / r, -0.5 * b / r;
  m_.platform_damping.At(tau).Add(E * z.segment<2>(n), E * z_q.segment<2>(n),
                                  K.cwiseProduct(smp.platform.e_v), o_.platform_mass * ev_dot,
                                  wv + E * tau_d.segment<2>(n));
}

UubRunMeasures UubMonitor::Finish(bool integration_ok, const std::string& message) const {
  UubRunMeasures r = m_;
  r.arm_damping.Close();
  r.platform_damping.Close();
  if (!integration_ok) {
    r.ok = false;
    r.failure = message;
  }
  if (lambda_max_ > 0) r.inertia_condition = std::sqrt(lambda_max_ / lambda_min_);
  if (count_ > 0) {
    r.rms_error = std::sqrt(sum_e2_ / count_);
    r.effort_rms = std::sqrt(sum_u2_ / count_);
    if (o_.mobile) r.ev_rms = std::sqrt(sum_ev2_ / count_);
  }
  if (o_.mobile) r.platform_rate = PlatformDampingRate(o_.platform, o_.platform_mass);
  // Entered the bound after the last sample outside it; never if the last
  // sample is outside or the run stopped early.
  if (r.ok) {
    if (last_violation_ < 0) {
      r.entered_at = 0.0;
    } else if (last_violation_ < last_t_) {
      r.entered_at = last_violation_ + o_.record_interval;
    }
    r.settled_at = 0.0;
    for (const auto& [t, v] : norm_a_)
      if (v > 2.0 * r.ultimate_error) r.settled_at = t + o_.record_interval;
  } else {
    r.ultimate_error = std::numeric_limits<double>::quiet_NaN();
    r.ev_ultimate = std::numeric_limits<double>::quiet_NaN();
  }
  return r;
}

double PlatformDampingRate(const PlatformControllerOptions& o, const Eigen::Matrix2d& Mv0) {
  const double robust = o.kz * o.z_max + 1.0;
  Eigen::Matrix2d K = Eigen::Vector2d(o.k_v + robust, o.k_omega + robust).asDiagonal();
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix2d> g(K, Mv0, Eigen::EigenvaluesOnly);
  return g.eigenvalues().minCoeff();
}

double ArmReferenceBound(const ArmReference& reference, double duration, int hidden) {
  double q_m = 0.0;
  const int samples = 2000;
  for (int k = 0; k <= samples; ++k) {
    Eigen::VectorXd q, qd, qdd;
    reference.Evaluate(duration * k / samples, &q, &qd, &qdd);
    q_m = std::max(q_m, std::sqrt(1.0 + hidden + 2 * q.squaredNorm() + 2 * qd.squaredNorm() +
                                  qdd.squaredNorm()));
  }
  return q_m;
}

}  // namespace mobman
