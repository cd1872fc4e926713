#include "mobman/control/platform_controller.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <sstream>

namespace mobman {

namespace {
void Require(bool ok, const std::string& field, double value, const std::string& bound) {
  if (ok) return;
  std::ostringstream os;
  os << "Invalid option: " << field << " = " << value << ", must be " << bound;
  throw InputError(os.str());
}
MennOptions PlatformMennOptions(MennOptions m, int n_arm) {
  m.inputs = 6 + 2 * n_arm;
  m.outputs = 2;
  return m;
}
}  // namespace

NominalPlatformModel MakeNominalPlatformModel(const Plant& plant, const SimTK::State& state) {
  if (plant.fixedBase()) throw InputError("the platform controller needs a mobile plant");
  const ReducedPlatformDynamics r = plant.reducedPlatformDynamics(state);
  NominalPlatformModel m;
  m.Mv_bar = r.Mv_bar;
  m.E = r.E;
  const int n = plant.numArmJoints();
  m.wheel_motors = {plant.motors()[n], plant.motors()[n + 1]};
  m.coulomb_smoothing_speed = plant.robot().coulomb_smoothing_speed;
  return m;
}

NominalPlatformModel MakeNominalPlatformModel(const RobotDescription& robot,
                                              const Eigen::VectorXd& q) {
  const Plant plant(robot);
  if (q.size() != plant.numCoordinates())
    throw InputError("nominal platform: " + std::to_string(q.size()) +
                     " coordinates, the plant has " + std::to_string(plant.numCoordinates()));
  SimTK::State s = plant.defaultState();
  plant.setConfiguration(s, q);
  plant.system().realize(s, SimTK::Stage::Velocity);
  return MakeNominalPlatformModel(plant, s);
}

Eigen::Vector2d NominalPlatformModel::friction(const Eigen::Vector2d& v) const {
  const Eigen::Vector2d phidot = E.transpose() * v;
  Eigen::Vector2d tau;
  for (int k = 0; k < 2; ++k) {
    const Motor& m = wheel_motors[k];
    tau[k] = m.viscous_friction * phidot[k] +
             m.coulomb_friction * std::tanh(phidot[k] / coulomb_smoothing_speed);
  }
  return E * tau;
}

void PlatformControllerOptions::Validate() const {
  Require(k_v > 0 && std::isfinite(k_v), "platform.k_v", k_v, "> 0");
  Require(k_omega > 0 && std::isfinite(k_omega), "platform.k_omega", k_omega, "> 0");
  Require(kz >= 0 && std::isfinite(kz), "platform.kz", kz, ">= 0");
  Require(z_max > 0 && std::isfinite(z_max), "platform.z_max", z_max, "> 0");
  current.Validate("platform.current");
}

void VelocityReference::Evaluate(double t, Eigen::Vector2d* v, Eigen::Vector2d* vdot) const {
  if (trajectory) {
    trajectory(t, v, vdot);
    return;
  }
  *v = Eigen::Vector2d::Zero();
  *vdot = Eigen::Vector2d::Zero();
  Eigen::Vector2d previous = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < times.size() && t >= times[i]; ++i) {
    const double tau = std::clamp((t - times[i]) / ramp_time, 0.0, 1.0);
    const bool ramping = tau > 0.0 && tau < 1.0;
    const double s = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
    const double ds = ramping ? 30 * tau * tau * (1 - tau) * (1 - tau) / ramp_time : 0.0;
    *v = previous + s * (values[i] - previous);
    *vdot = ds * (values[i] - previous);
    previous = *v;
  }
}

void VelocityReference::Validate(const std::string& prefix) const {
  if (trajectory) return;
  auto bad = [&](const std::string& m) { throw InputError(prefix + m); };
  if (times.empty() || times.size() != values.size())
    bad("times and the speeds must be non-empty lists of equal length");
  if (times.size() > 1000) bad("more than 1000 segments");
  if (times.front() != 0.0) bad("times must start at 0");
  for (size_t i = 0; i < times.size(); ++i) {
    if (!values[i].allFinite() || std::abs(values[i][0]) > 5.0 || std::abs(values[i][1]) > 10.0)
      bad("segment " + std::to_string(i) +
          " has a non-finite or implausible speed (|v| <= 5 m/s, |omega| <= 10 rad/s)");
    if (!std::isfinite(times[i]) || (i > 0 && !(times[i] > times[i - 1])))
      bad("times must increase");
  }
  if (!(ramp_time > 0) || !std::isfinite(ramp_time))
    bad("ramp_time = " + FormatNumber(ramp_time) + ", must be > 0");
}

PlatformController::PlatformController(NominalPlatformModel nominal,
                                       const PlatformControllerOptions& options,
                                       VelocityReference reference, int n_arm)
    : nominal_(std::move(nominal)),
      options_(options),
      reference_(std::move(reference)),
      menn_(PlatformMennOptions(options.menn, n_arm)) {
  options_.Validate();
  options_.menn = menn_.options();
  if (!reference_.trajectory &&
      (reference_.times.size() != reference_.values.size() || reference_.times.empty())) {
    throw InputError("velocity reference: times and values must be non-empty and of equal size");
  }
  for (size_t i = 1; i < reference_.times.size(); ++i) {
    if (!(reference_.times[i] > reference_.times[i - 1]))
      throw InputError("velocity reference: times must increase");
  }
  Require(reference_.ramp_time > 0, "reference.ramp_time", reference_.ramp_time, "> 0");
  if (nominal_.wheel_motors.size() != 2) throw InputError("nominal platform: two wheel motors");
  E_inv_ = nominal_.E.inverse();
}

Eigen::VectorXd PlatformController::initialState(const PlatformMeasurement& m,
                                                 std::uint64_t seed) const {
  Eigen::VectorXd x(stateSize());
  x.tail(menn_.stateSize()) = menn_.initialState(seed);
  x.head(2).setZero();
  PlatformOutput out;
  Compute(m, x.data(), &out, nullptr);
  x.head(2) = out.i_d;
  return x;
}

Eigen::VectorXd PlatformController::MennInput(const PlatformMeasurement& m, Eigen::Vector2d* v_d,
                                              Eigen::Vector2d* vd_dot) const {
  reference_.Evaluate(m.t, v_d, vd_dot);
  Eigen::VectorXd u(menn_.numInputs());
  u << m.v, *v_d, *vd_dot, m.qd_arm, m.qdd_arm;
  return u;
}

void PlatformController::CommandJacobian(const PlatformMeasurement& m, const double* x,
                                         Eigen::MatrixXd* D) const {
  Eigen::Vector2d v_d, vd_dot;
  const Eigen::VectorXd u = MennInput(m, &v_d, &vd_dot);
  const double* xm = x + 2;  // MENN part
  MennEvaluation ev;
  menn_.Evaluate(xm, u, &ev);
  menn_.OutputJacobian(xm, ev, D);
  // -gamma of eq. (58): k_Z (||Z_hat|| + Z_M) e_v + e_v, as in Compute.
  Eigen::VectorXd g;
  menn_.WeightNormGradient(xm, &g);
  D->noalias() += (options_.kz * (v_d - m.v)) * g.transpose();
}

void PlatformController::Compute(const PlatformMeasurement& m, const double* x, PlatformOutput* out,
                                 double* xdot, const Eigen::Vector2d* command_offset) const {
  Eigen::Vector2d vd_dot;
  const Eigen::VectorXd u = MennInput(m, &out->v_d, &vd_dot);
  out->e_v = out->v_d - m.v;  // eq. (46)
  const double* xm = x + 2;   // MENN part
  MennEvaluation ev;
  menn_.Evaluate(xm, u, &ev);
  out->weight_norm = menn_.WeightNorm(xm);
  const Eigen::Vector2d K(options_.k_v, options_.k_omega);
  // Eq. (58).
  const Eigen::Vector2d gamma =
      -options_.kz * (out->weight_norm + options_.z_max) * out->e_v - out->e_v;
  Eigen::Vector2d f_hat = ev.y;
  if (options_.nominal_feedforward) f_hat += nominal_.Mv_bar * vd_dot + nominal_.friction(m.v);
  out->tau_v_bar = f_hat + K.cwiseProduct(out->e_v) - gamma;  // eqs. (49), (52)
  if (command_offset) out->tau_v_bar += *command_offset;
  const Eigen::Vector2d tau_w = E_inv_ * out->tau_v_bar;  // eq. (44)
  for (int k = 0; k < 2; ++k) {
    const Motor& mo = nominal_.wheel_motors[k];
    out->i_d[k] = tau_w[k] / (mo.gear_ratio * mo.torque_constant);
  }
  out->eta = out->i_d - m.wheel_current;
  const Eigen::Vector2d filter(x[0], x[1]);
  const double tf = options_.current.derivative_time_constant;
  const Eigen::VectorXd i_rate = (out->i_d - filter) / tf;
  out->voltage = CurrentLoopVoltage(nominal_.wheel_motors, options_.current, out->i_d, i_rate,
                                    m.wheel_current, m.wheel_speed);
  if (xdot) {
    // Eqs. (59)-(60); e_v drives both wheels: its weight is the smaller of
    // theirs while either saturates.
    const double w = options_.current.saturation_aware
                         ? SaturationAdaptationWeights(nominal_.wheel_motors, out->voltage,
                                                       options_.current.saturation_onset)
                               .minCoeff()
                         : 1.0;
    menn_.Derivatives(xm, ev, w * out->e_v, xdot + 2);
    xdot[0] = i_rate[0];
    xdot[1] = i_rate[1];
  }
}

}  // namespace mobman
