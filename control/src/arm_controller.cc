#include "mobman/control/arm_controller.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace mobman {

namespace {

void Require(bool ok, const std::string& field, double value, const std::string& bound) {
  if (!ok)
    throw InputError("Invalid option: " + field + " = " + FormatNumber(value) + ", must be " +
                     bound);
}

MennOptions ArmMennOptions(MennOptions m, int n, bool platform_inputs) {
  m.inputs = 5 * n + (platform_inputs ? 4 : 0);
  m.outputs = n;
  return m;
}

}  // namespace

void CurrentLoopOptions::Validate(const std::string& prefix) const {
  Require(kp > 0 && std::isfinite(kp), prefix + ".kp", kp, "> 0");
  Require(rho2 >= 0 && std::isfinite(rho2), prefix + ".rho2", rho2, ">= 0");
  Require(eps2 > 0 && std::isfinite(eps2), prefix + ".eps2", eps2, "> 0");
  Require(derivative_time_constant > 0 && std::isfinite(derivative_time_constant),
          prefix + ".derivative_time_constant", derivative_time_constant, "> 0");
  Require(saturation_onset > 0 && saturation_onset < 1, prefix + ".saturation_onset",
          saturation_onset, "in (0, 1)");
}

Eigen::VectorXd SaturationAdaptationWeights(const std::vector<Motor>& nominal,
                                            const Eigen::VectorXd& voltage, double onset) {
  Eigen::VectorXd w = Eigen::VectorXd::Ones(voltage.size());
  for (int k = 0; k < voltage.size() && k < int(nominal.size()); ++k) {
    const double lim = nominal[k].voltage_limit;
    if (!(lim > 0)) continue;
    const double s = std::clamp((std::abs(voltage[k]) / lim - onset) / (1.0 - onset), 0.0, 1.0);
    w[k] = 1.0 - s * s * (3.0 - 2.0 * s);
  }
  return w;
}

Eigen::VectorXd CurrentLoopVoltage(const std::vector<Motor>& nominal, const CurrentLoopOptions& o,
                                   const Eigen::VectorXd& current_desired,
                                   const Eigen::VectorXd& current_desired_rate,
                                   const Eigen::VectorXd& current,
                                   const Eigen::VectorXd& joint_speed) {
  const int n = static_cast<int>(nominal.size());
  const Eigen::VectorXd eta = current_desired - current;
  const double ne = eta.norm();
  // Eq. (41): gamma_2 = eta rho_2^2 / (||eta|| rho_2 + eps_2).
  const double g2 = o.rho2 * o.rho2 / (ne * o.rho2 + o.eps2);
  Eigen::VectorXd u(n);
  for (int k = 0; k < n; ++k) {
    const Motor& m = nominal[k];
    // f2_hat of eq. (18) from the nominal constants: f2 = r I + L dI_ad/dt + N K_e qdot (eq. 14).
    const double f2_hat = m.resistance * current[k] + m.inductance * current_desired_rate[k] +
                          m.gear_ratio * m.back_emf_constant * joint_speed[k];
    u[k] = f2_hat + o.kp * eta[k] + g2 * eta[k];  // eq. (18)
  }
  return u;
}

std::string ArmLawName(ArmLaw law) {
  switch (law) {
    case ArmLaw::kMenn:
      return "menn";
    case ArmLaw::kPdGravity:
      return "pd_gravity";
    case ArmLaw::kComputedTorque:
      return "computed_torque";
  }
  return "?";
}

ArmLaw ParseArmLaw(const std::string& name) {
  if (name == "menn") return ArmLaw::kMenn;
  if (name == "pd_gravity") return ArmLaw::kPdGravity;
  if (name == "computed_torque") return ArmLaw::kComputedTorque;
  throw InputError("unknown controller '" + name +
                   "', expected one of: menn, pd_gravity, computed_torque");
}

void ArmControllerOptions::Validate() const {
  Require(kd > 0 && std::isfinite(kd), "arm.kd", kd, "> 0");
  Require(lambda >= 0 && std::isfinite(lambda), "arm.lambda", lambda, ">= 0");
  Require(kz >= 0 && std::isfinite(kz), "arm.kz", kz, ">= 0");
  Require(z_max > 0 && std::isfinite(z_max), "arm.z_max", z_max, "> 0");
  current.Validate("arm.current");
}

void ArmReference::Evaluate(double t, Eigen::VectorXd* q, Eigen::VectorXd* qd,
                            Eigen::VectorXd* qdd) const {
  if (trajectory) {
    trajectory(t, q, qd, qdd);
    return;
  }
  // Minimum-jerk blend s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, tau = t / T in [0, 1].
  const double T = move_time;
  const double tau = std::clamp(t / T, 0.0, 1.0);
  const bool moving = t > 0.0 && t < T;
  const double s = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
  const double ds = moving ? 30 * tau * tau * (1 - tau) * (1 - tau) / T : 0.0;
  const double dds = moving ? 60 * tau * (1 - tau) * (1 - 2 * tau) / (T * T) : 0.0;
  const Eigen::VectorXd d = goal - start;
  *q = start + s * d;
  *qd = ds * d;
  *qdd = dds * d;
  if (sine_amplitude.size() > 0) {
    const double w = 2 * M_PI * sine_frequency;
    *q += sine_amplitude * std::sin(w * t);
    *qd += sine_amplitude * (w * std::cos(w * t));
    *qdd -= sine_amplitude * (w * w * std::sin(w * t));
  }
}

ArmController::ArmController(NominalArmModel nominal, const ArmControllerOptions& options,
                             ArmReference reference, bool platform_inputs)
    : nominal_(std::move(nominal)),
      options_(options),
      reference_(std::move(reference)),
      platform_inputs_(platform_inputs),
      menn_(ArmMennOptions(options.menn, nominal_.n(), platform_inputs)) {
  options_.Validate();
  options_.menn = menn_.options();
  const int n = nominal_.n();
  auto check = [&](const Eigen::VectorXd& v, const std::string& what, bool optional) {
    if ((optional && v.size() == 0) || v.size() == n) return;
    throw InputError("arm reference: " + what + " has " + std::to_string(v.size()) +
                     " entries, expected " + std::to_string(n) + " (one per arm joint)");
  };
  if (reference_.trajectory) {
    Eigen::VectorXd q, qd, qdd;
    reference_.trajectory(0.0, &q, &qd, &qdd);
    check(q, "trajectory's q", false);
    check(qd, "trajectory's qdot", false);
    check(qdd, "trajectory's qddot", false);
  } else {
    check(reference_.start, "start", false);
    check(reference_.goal, "goal", false);
    check(reference_.sine_amplitude, "sine_amplitude", true);
    Require(reference_.move_time > 0, "reference.move_time", reference_.move_time, "> 0");
  }
  k1_ = nominal_.torquePerAmpere();
}

int ArmController::stateSize() const {
  return (law() == ArmLaw::kMenn ? menn_.stateSize() : 0) + n();
}

std::vector<std::string> ArmController::inputNames() const {
  std::vector<std::string> names;
  const std::vector<std::string>& j = nominal_.arm.joint_names;
  for (const char* p : {"q_", "dq_", "q_d_", "dq_d_", "ddq_d_"})
    for (const std::string& name : j) names.push_back(p + name);
  if (platform_inputs_)
    for (const char* p : {"v", "omega", "dv", "domega"}) names.push_back(p);
  return names;
}

Eigen::VectorXd ArmController::DesiredTorqueNominal(const ArmMeasurement& m,
                                                    const Eigen::VectorXd& qd_d,
                                                    const Eigen::VectorXd& qdd_d,
                                                    const Eigen::VectorXd& e,
                                                    const Eigen::VectorXd& ed) const {
  // f1_0 = M_a0 (qddot_d + Lambda edot) + C_a10(q, qdot) (qdot_d + Lambda e) + G_0 + F_0:
  // the part of f1 (eq. 11, with the filtered error) the nominal model explains.
  const double lam = options_.lambda;
  const Eigen::VectorXd qr_dot = qd_d + lam * e;
  const Eigen::VectorXd qr_ddot = qdd_d + lam * ed;
  return nominal_.feedforward(m.q, m.qd, qr_dot, qr_ddot);
}

Eigen::VectorXd ArmController::initialState(const ArmMeasurement& m, std::uint64_t seed) const {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(stateSize());
  if (numSlow() > 0) x.tail(numSlow()) = menn_.initialState(seed);
  // Start the I_ad filter at I_ad itself so that dI_ad/dt starts at zero.
  ArmOutput out;
  Compute(m, x.data(), &out, nullptr);
  x.head(n()) = out.i_ad;
  return x;
}

void ArmController::Prepare(const ArmMeasurement& m, ArmPrepared* p) const {
  reference_.Evaluate(m.t, &p->q_d, &p->qd_d, &p->qdd_d);
  p->e = p->q_d - m.q;
  const Eigen::VectorXd ed = p->qd_d - m.qd;
  p->a = ed + options_.lambda * p->e;  // filtered error (eq. 8 for lambda = 0, goal at rest)
  p->f1_nominal = Eigen::VectorXd::Zero(n());
  switch (law()) {
    case ArmLaw::kPdGravity:
      p->tau_known = options_.kd * p->a + nominal_.gravity(m.q);
      break;
    case ArmLaw::kComputedTorque:
      p->f1_nominal = DesiredTorqueNominal(m, p->qd_d, p->qdd_d, p->e, ed);
      p->tau_known = p->f1_nominal + options_.kd * p->a;
      break;
    case ArmLaw::kMenn:
      p->tau_known = options_.kd * p->a;  // K_D a of eq. (29)
      if (options_.nominal_feedforward) {
        p->f1_nominal = DesiredTorqueNominal(m, p->qd_d, p->qdd_d, p->e, ed);
        p->tau_known += p->f1_nominal;
      }
      p->menn_input.resize(menn_.numInputs());
      p->menn_input.head(5 * n()) << m.q, m.qd, p->q_d, p->qd_d, p->qdd_d;
      if (platform_inputs_) p->menn_input.tail(4) = m.platform;
      break;
  }
  if (m.artificial_force.size() == n()) p->tau_known += m.artificial_force;  // F_art, eq. (15)
}

void ArmController::CommandJacobian(const ArmPrepared& p, const double* x,
                                    Eigen::MatrixXd* D) const {
  if (law() != ArmLaw::kMenn) {
    D->resize(n(), 0);
    return;
  }
  const double* xm = x + n();  // MENN part
  MennEvaluation ev;
  menn_.Evaluate(xm, p.menn_input, &ev);
  menn_.OutputJacobian(xm, ev, D);
  // Eq. (38): +-k_Z (||Z_hat|| + Z_M) a, as in Compute.
  Eigen::VectorXd g;
  menn_.WeightNormGradient(xm, &g);
  const double kz = options_.robust_sign_as_printed ? -options_.kz : options_.kz;
  D->noalias() += (kz * p.a) * g.transpose();
}

void ArmController::Compute(const ArmMeasurement& m, const double* x, ArmOutput* out,
                            double* xdot) const {
  ArmPrepared p;
  Prepare(m, &p);
  Compute(m, p, x, out, xdot);
}

void ArmController::Compute(const ArmMeasurement& m, const ArmPrepared& p, const double* x,
                            ArmOutput* out, double* xdot) const {
  const int n = this->n();
  out->q_d = p.q_d;
  out->e = p.e;
  out->a = p.a;
  out->tau_d = p.tau_known;
  out->f1_nominal = p.f1_nominal;
  const double* xm = x + n;  // MENN part
  MennEvaluation ev;
  if (law() == ArmLaw::kMenn) {
    menn_.Evaluate(xm, p.menn_input, &ev);
    out->f1_hat = ev.y;
    out->sigma = ev.sigma;
    out->x1_norm = ev.x1.norm();
    out->norm_w = menn_.NormW(xm);
    out->norm_v = menn_.NormV(xm);
    out->weight_norm = std::hypot(out->norm_w, out->norm_v);
    // Eq. (38); it enters tau_d with a minus sign (docs/control.md), eq. (29).
    const double robust = options_.kz * (out->weight_norm + options_.z_max);
    out->tau_d += ev.y + (options_.robust_sign_as_printed ? -robust : robust) * p.a;
  } else {
    out->f1_hat = Eigen::VectorXd::Zero(n);
    out->sigma.resize(0);
    out->x1_norm = 0.0;
    out->weight_norm = out->norm_w = out->norm_v = 0.0;
  }
  out->i_ad = out->tau_d.cwiseQuotient(k1_);  // eq. (15): I_ad = K_1^{-1} (...)
  out->eta = out->i_ad - m.current;
  const Eigen::Map<const Eigen::VectorXd> filter(x, n);
  out->i_ad_rate = (out->i_ad - filter) / options_.current.derivative_time_constant;
  out->voltage = CurrentLoopVoltage(nominal_.motors, options_.current, out->i_ad, out->i_ad_rate,
                                    m.current, m.qd);
  if (xdot) Eigen::Map<Eigen::VectorXd>(xdot, n) = out->i_ad_rate;
  if (xdot && law() == ArmLaw::kMenn) {
    // Eqs. (39)-(40), the error of a saturated joint left out.
    const Eigen::VectorXd a =
        options_.current.saturation_aware
            ? Eigen::VectorXd(p.a.cwiseProduct(SaturationAdaptationWeights(
                  nominal_.motors, out->voltage, options_.current.saturation_onset)))
            : p.a;
    menn_.Derivatives(xm, ev, a, xdot + n);
    // Without adaptation the weights stay; the context units still run.
    if (!options_.adaptation) std::fill(xdot + n, xdot + n + menn_.sizeW() + menn_.sizeV(), 0.0);
  }
}

}  // namespace mobman
