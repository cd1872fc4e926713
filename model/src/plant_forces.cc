// Force elements of the plant: motor electrics (eqs. 3-4) and joint friction
// with joint stops.
#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "plant_internal.h"

namespace mobman {

MotorElectricsImpl::MotorElectricsImpl(const Plant& plant,
                                       const SimTK::GeneralForceSubsystem& forces,
                                       std::vector<BuiltMotor> motors)
    : plant_(plant), forces_(forces), motors_(std::move(motors)) {}

void MotorElectricsImpl::realizeTopology(SimTK::State& s) const {
  const int n = static_cast<int>(motors_.size());
  const SimTK::SubsystemIndex sub = subsystem();
  z0_ = s.allocateZ(sub, SimTK::Vector(n, 0.0));
  held_ = s.allocateDiscreteVariable(sub, SimTK::Stage::Dynamics,
                                     new SimTK::Value<SimTK::Vector>(SimTK::Vector(n, 0.0)));
  applied_ = s.allocateCacheEntry(sub, SimTK::Stage::Velocity, SimTK::Stage::Dynamics,
                                  new SimTK::Value<SimTK::Vector>(SimTK::Vector(n, 0.0)));
}

const SimTK::Vector& MotorElectricsImpl::currents(const SimTK::State& s) const {
  return s.getZ(subsystem());
}

SimTK::Vector& MotorElectricsImpl::updCurrents(SimTK::State& s) const {
  return s.updZ(subsystem());
}

const SimTK::Vector& MotorElectricsImpl::held(const SimTK::State& s) const {
  return SimTK::Value<SimTK::Vector>::downcast(s.getDiscreteVariable(subsystem(), held_)).get();
}

SimTK::Vector& MotorElectricsImpl::updHeld(SimTK::State& s) const {
  return SimTK::Value<SimTK::Vector>::updDowncast(s.updDiscreteVariable(subsystem(), held_)).upd();
}

const SimTK::Vector& MotorElectricsImpl::applied(const SimTK::State& s) const {
  return SimTK::Value<SimTK::Vector>::downcast(s.getCacheEntry(subsystem(), applied_)).get();
}

double MotorElectricsImpl::motorSpeed(const SimTK::State& s, int k) const {
  const BuiltMotor& m = motors_[k];
  const SimTK::SimbodyMatterSubsystem& matter = plant_.matter();
  if (m.rotor.isValid()) return matter.getMobilizedBody(m.rotor).getOneU(s, 0);
  return m.params.gear_ratio * matter.getMobilizedBody(m.joint).getOneU(s, 0);
}

void MotorElectricsImpl::calcForce(const SimTK::State& s,
                                   SimTK::Vector_<SimTK::SpatialVec>& /*body_forces*/,
                                   SimTK::Vector_<SimTK::Vec3>& /*particle_forces*/,
                                   SimTK::Vector& mobility_forces) const {
  const int n = static_cast<int>(motors_.size());
  const SimTK::SubsystemIndex sub = subsystem();
  SimTK::Vector& u_applied =
      SimTK::Value<SimTK::Vector>::updDowncast(s.updCacheEntry(sub, applied_)).upd();
  if (const VoltageLaw* law = plant_.voltageLaw()) {
    Eigen::VectorXd cmd = Eigen::VectorXd::Zero(n);
    law->Compute(plant_, s, &cmd);
    for (int k = 0; k < n; ++k) u_applied[k] = cmd[k];
  } else {
    u_applied = held(s);
  }
  addJointTorques(s, mobility_forces);
  const SimTK::Vector& I = currents(s);
  SimTK::Vector& zdot = s.updZDot(sub);
  for (int k = 0; k < n; ++k) {
    const Motor& p = motors_[k].params;
    // Amplifier saturation |u| <= u_max; a NaN command stays NaN so that the
    // integrator reports it instead of silently applying a clipped value.
    const double u = std::isnan(u_applied[k])
                         ? u_applied[k]
                         : std::clamp(u_applied[k], -p.voltage_limit, p.voltage_limit);
    u_applied[k] = u;
    // Eq. (4): L dI/dt = u - r I - K_e omega_m, with omega_m = N qdot.
    zdot[k] = (u - p.resistance * I[k] - p.back_emf_constant * motorSpeed(s, k)) / p.inductance;
  }
  s.markCacheValueRealized(sub, applied_);
}

void MotorElectricsImpl::addJointTorques(const SimTK::State& s,
                                         SimTK::Vector& mobility_forces) const {
  const int n = static_cast<int>(motors_.size());
  const SimTK::SimbodyMatterSubsystem& matter = plant_.matter();
  if (const DisturbanceLaw* d = plant_.disturbanceLaw()) {
    Eigen::VectorXd disturbance = Eigen::VectorXd::Zero(n);
    d->Compute(s.getTime(), &disturbance);
    for (int k = 0; k < n; ++k) {
      matter.getMobilizedBody(motors_[k].joint)
          .applyOneMobilityForce(s, 0, disturbance[k], mobility_forces);
    }
  }
  const SimTK::Vector& I = currents(s);
  for (int k = 0; k < n; ++k) {
    const Motor& p = motors_[k].params;
    // Eq. (3): the motor torque K_T I acts on the rotor; through the gear it
    // is N K_T I at the joint. Without a rotor body it is applied directly.
    const double motor_torque = p.torque_constant * I[k];
    if (motors_[k].rotor.isValid()) {
      matter.getMobilizedBody(motors_[k].rotor)
          .applyOneMobilityForce(s, 0, motor_torque, mobility_forces);
    } else {
      matter.getMobilizedBody(motors_[k].joint)
          .applyOneMobilityForce(s, 0, p.gear_ratio * motor_torque, mobility_forces);
    }
  }
}

JointFrictionImpl::JointFrictionImpl(const SimTK::SimbodyMatterSubsystem& matter,
                                     std::vector<BuiltJoint> joints, double smoothing_speed,
                                     bool friction, bool stops, double stop_stiffness,
                                     double stop_damping)
    : matter_(matter),
      joints_(std::move(joints)),
      smoothing_speed_(smoothing_speed),
      friction_(friction),
      stops_(stops),
      k_stop_(stop_stiffness),
      c_stop_(stop_damping) {}

double JointFrictionImpl::jointForce(double q, double qdot, int k) const {
  const BuiltJoint& j = joints_[k];
  double tau = 0.0;
  if (friction_) {
    tau -= j.viscous * qdot + j.coulomb * std::tanh(qdot / smoothing_speed_);
  }
  if (stops_ && j.has_limits) {
    // Hunt-Crossley stop: f = k delta (1 + c delta_dot), never pulling.
    if (q > j.upper) {
      const double delta = q - j.upper;
      tau -= std::max(0.0, k_stop_ * delta * (1.0 + c_stop_ * qdot));
    } else if (q < j.lower) {
      const double delta = j.lower - q;
      tau += std::max(0.0, k_stop_ * delta * (1.0 - c_stop_ * qdot));
    }
  }
  return tau;
}

void JointFrictionImpl::calcForce(const SimTK::State& s,
                                  SimTK::Vector_<SimTK::SpatialVec>& /*body_forces*/,
                                  SimTK::Vector_<SimTK::Vec3>& /*particle_forces*/,
                                  SimTK::Vector& mobility_forces) const {
  for (size_t k = 0; k < joints_.size(); ++k) {
    const SimTK::MobilizedBody& mb = matter_.getMobilizedBody(joints_[k].mobod);
    const double tau = jointForce(mb.getOneQ(s, 0), mb.getOneU(s, 0), static_cast<int>(k));
    mb.applyOneMobilityForce(s, 0, tau, mobility_forces);
  }
}

SimTK::Real JointFrictionImpl::calcPotentialEnergy(const SimTK::State& s) const {
  if (!stops_) return 0.0;
  double pe = 0.0;
  for (const BuiltJoint& j : joints_) {
    if (!j.has_limits) continue;
    const double q = matter_.getMobilizedBody(j.mobod).getOneQ(s, 0);
    const double delta = q > j.upper ? q - j.upper : (q < j.lower ? j.lower - q : 0.0);
    pe += 0.5 * k_stop_ * delta * delta;
  }
  return pe;
}

GearConstraintImpl::GearConstraintImpl(SimTK::SimbodyMatterSubsystem& matter,
                                       const std::vector<Gear>& gears)
    : Implementation(matter, 0, static_cast<int>(gears.size()), 0) {
  for (const Gear& g : gears) {
    addConstrainedMobilizer(matter.getMobilizedBody(g.rotor));
    addConstrainedMobilizer(matter.getMobilizedBody(g.joint));
    ratio_.push_back(g.ratio);
  }
}

void GearConstraintImpl::CheckLayout(const SimTK::Constraint& c, const SimTK::State& s) {
  // Gear k's rotor and joint are the constrained mobilizers 2k and 2k + 1,
  // each a pin with one u, so their constrained u's are 2k and 2k + 1: the
  // error and force methods below index them so, without Simbody's lookup
  // of the index at every call (its instance cache through a dynamic_cast,
  // about 5 % of a navigation run).
  for (int i = 0; i < c.getNumConstrainedMobilizers(); ++i) {
    const SimTK::ConstrainedMobilizerIndex m(i);
    if (c.getNumConstrainedU(s, m) != 1 ||
        c.getConstrainedUIndex(s, m, SimTK::MobilizerUIndex(0)) != i) {
      throw std::logic_error("gear constraint: constrained mobilizer " + std::to_string(i) +
                             " is not one u at constrained index " + std::to_string(i));
    }
  }
}

void GearConstraintImpl::calcVelocityErrors(
    const SimTK::State&, const SimTK::Array_<SimTK::SpatialVec, SimTK::ConstrainedBodyIndex>&,
    const SimTK::Array_<SimTK::Real, SimTK::ConstrainedUIndex>& u,
    SimTK::Array_<SimTK::Real>& verr) const {
  for (size_t k = 0; k < ratio_.size(); ++k) {
    verr[k] =
        u[SimTK::ConstrainedUIndex(2 * k)] - ratio_[k] * u[SimTK::ConstrainedUIndex(2 * k + 1)];
  }
}

void GearConstraintImpl::calcVelocityDotErrors(
    const SimTK::State&, const SimTK::Array_<SimTK::SpatialVec, SimTK::ConstrainedBodyIndex>&,
    const SimTK::Array_<SimTK::Real, SimTK::ConstrainedUIndex>& udot,
    SimTK::Array_<SimTK::Real>& vaerr) const {
  for (size_t k = 0; k < ratio_.size(); ++k) {
    vaerr[k] = udot[SimTK::ConstrainedUIndex(2 * k)] -
               ratio_[k] * udot[SimTK::ConstrainedUIndex(2 * k + 1)];
  }
}

void GearConstraintImpl::addInVelocityConstraintForces(
    const SimTK::State&, const SimTK::Array_<SimTK::Real>& lambda,
    SimTK::Array_<SimTK::SpatialVec, SimTK::ConstrainedBodyIndex>&,
    SimTK::Array_<SimTK::Real, SimTK::ConstrainedUIndex>& mobility_forces) const {
  for (size_t k = 0; k < ratio_.size(); ++k) {
    mobility_forces[SimTK::ConstrainedUIndex(2 * k)] += lambda[k];
    mobility_forces[SimTK::ConstrainedUIndex(2 * k + 1)] -= ratio_[k] * lambda[k];
  }
}

RollingConstraintImpl::RollingConstraintImpl(SimTK::SimbodyMatterSubsystem& matter,
                                             SimTK::MobilizedBodyIndex platform,
                                             SimTK::MobilizedBodyIndex right,
                                             SimTK::MobilizedBodyIndex left, double wheel_radius,
                                             double track)
    : Implementation(matter, 0, 3, 0), r_(wheel_radius), half_(0.5 * track) {
  addConstrainedMobilizer(matter.getMobilizedBody(platform));
  addConstrainedMobilizer(matter.getMobilizedBody(right));
  addConstrainedMobilizer(matter.getMobilizedBody(left));
}

void RollingConstraintImpl::Bind(const SimTK::Constraint& c, const SimTK::State& s) const {
  using CMI = SimTK::ConstrainedMobilizerIndex;
  using MUI = SimTK::MobilizerUIndex;
  const bool layout =
      c.getNumConstrainedMobilizers() == 3 && c.getNumConstrainedU(s, CMI(0)) == 3 &&
      c.getNumConstrainedU(s, CMI(1)) == 1 && c.getNumConstrainedU(s, CMI(2)) == 1 &&
      c.getConstrainedUIndex(s, CMI(0), MUI(0)) == 0 &&
      c.getConstrainedUIndex(s, CMI(1), MUI(0)) == 3 &&
      c.getConstrainedUIndex(s, CMI(2), MUI(0)) == 4;
  if (!layout) {
    throw std::logic_error(
        "rolling constraint: expected the platform's three u's at constrained indices 0-2 and "
        "the wheels' at 3 and 4");
  }
  const SimTK::MobilizedBody& p = c.getMobilizedBodyFromConstrainedMobilizer(CMI(0));
  q_theta_ = p.getFirstQIndex(s);  // Planar: q = (theta, x, y), u = (omega, xdot, ydot)
  u_omega_ = p.getFirstUIndex(s);
  u_x_ = u_omega_ + 1;
  u_y_ = u_omega_ + 2;
}

void RollingConstraintImpl::heading(const SimTK::State& s, double* c, double* sn) const {
  if (q_theta_ < 0) throw std::logic_error("rolling constraint used before Bind()");
  // Simbody calls the methods below some twenty times per right-hand side at
  // one q: cos and sin of the last angle are kept (per thread, as plants may
  // run side by side), the same numbers as computing them again.
  thread_local const RollingConstraintImpl* owner = nullptr;
  thread_local double last = 0.0, last_c = 1.0, last_s = 0.0;
  const double th = s.getQ()[q_theta_];
  if (owner != this || th != last) {
    owner = this;
    last = th;
    last_c = std::cos(th);
    last_s = std::sin(th);
  }
  *c = last_c;
  *sn = last_s;
}

void RollingConstraintImpl::calcVelocityErrors(
    const SimTK::State& s, const SimTK::Array_<SimTK::SpatialVec, SimTK::ConstrainedBodyIndex>&,
    const SimTK::Array_<SimTK::Real, SimTK::ConstrainedUIndex>& u,
    SimTK::Array_<SimTK::Real>& verr) const {
  using CUI = SimTK::ConstrainedUIndex;
  double c, sn;
  heading(s, &c, &sn);
  const double forward = c * u[CUI(1)] + sn * u[CUI(2)];
  verr[0] = forward + half_ * u[CUI(0)] - r_ * u[CUI(3)];
  verr[1] = forward - half_ * u[CUI(0)] - r_ * u[CUI(4)];
  verr[2] = -sn * u[CUI(1)] + c * u[CUI(2)];
}

void RollingConstraintImpl::calcVelocityDotErrors(
    const SimTK::State& s, const SimTK::Array_<SimTK::SpatialVec, SimTK::ConstrainedBodyIndex>&,
    const SimTK::Array_<SimTK::Real, SimTK::ConstrainedUIndex>& udot,
    SimTK::Array_<SimTK::Real>& vaerr) const {
  using CUI = SimTK::ConstrainedUIndex;
  double c, sn;
  heading(s, &c, &sn);
  const SimTK::Vector& u = s.getU();
  const double w = u[u_omega_], xd = u[u_x_], yd = u[u_y_];
  // d/dt of the rows above: thetadot = omega turns (c, s).
  const double lateral = -sn * xd + c * yd;
  const double forward_dot = c * udot[CUI(1)] + sn * udot[CUI(2)] + w * lateral;
  vaerr[0] = forward_dot + half_ * udot[CUI(0)] - r_ * udot[CUI(3)];
  vaerr[1] = forward_dot - half_ * udot[CUI(0)] - r_ * udot[CUI(4)];
  vaerr[2] = -sn * udot[CUI(1)] + c * udot[CUI(2)] - w * (c * xd + sn * yd);
}

void RollingConstraintImpl::addInVelocityConstraintForces(
    const SimTK::State& s, const SimTK::Array_<SimTK::Real>& lambda,
    SimTK::Array_<SimTK::SpatialVec, SimTK::ConstrainedBodyIndex>&,
    SimTK::Array_<SimTK::Real, SimTK::ConstrainedUIndex>& mobility_forces) const {
  using CUI = SimTK::ConstrainedUIndex;
  // The transpose of the rows: f = V^T lambda.
  double c, sn;
  heading(s, &c, &sn);
  const double l0 = lambda[0], l1 = lambda[1], l2 = lambda[2];
  mobility_forces[CUI(0)] += half_ * (l0 - l1);
  mobility_forces[CUI(1)] += c * (l0 + l1) - sn * l2;
  mobility_forces[CUI(2)] += sn * (l0 + l1) + c * l2;
  mobility_forces[CUI(3)] -= r_ * l0;
  mobility_forces[CUI(4)] -= r_ * l1;
}

struct ArmatureImpl::PositionCache {
  Eigen::LLT<Eigen::MatrixXd> mass;        // M + M_r
  Eigen::MatrixXd G;                       // constraint rows, then one row per locked u
  Eigen::MatrixXd MinvGt;                  // (M + M_r)^-1 G^T
  Eigen::PartialPivLU<Eigen::MatrixXd> S;  // G (M + M_r)^-1 G^T
  int constraint_rows = 0;                 // rows of Simbody's G (the rest are locks)
  std::vector<int> u;                      // each term's joint mobility
  std::vector<int> locked;                 // the locked mobilizers' u
  std::vector<Eigen::VectorXd> c;          // gyrostat: each term's J_P^T a (else empty)
  std::vector<SimTK::Vec3> a_G;            // gyrostat: each term's axis in the ground frame
};

ArmatureImpl::ArmatureImpl(const SimTK::SimbodyMatterSubsystem& matter,
                           const SimTK::GeneralForceSubsystem& forces,
                           const SimTK::Force::Gravity& gravity,
                           const SimTK::Force::DiscreteForces& external,
                           const MotorElectricsImpl* electrics, const JointFrictionImpl* friction,
                           std::vector<Term> terms)
    : matter_(matter),
      forces_(forces),
      gravity_(gravity),
      external_(external),
      electrics_(electrics),
      friction_(friction),
      terms_(std::move(terms)) {
  for (const Term& t : terms_) gyrostat_ = gyrostat_ || t.spin > 0.0;
}

void ArmatureImpl::realizeTopology(SimTK::State& s) const {
  cache_ = s.allocateLazyCacheEntry(forces_.getMySubsystemIndex(), SimTK::Stage::Position,
                                    new SimTK::Value<PositionCache>());
  udot_cache_ = s.allocateLazyCacheEntry(forces_.getMySubsystemIndex(), SimTK::Stage::Dynamics,
                                         new SimTK::Value<SimTK::Vector>());
}

const SimTK::Vector* ArmatureImpl::dynamicsAccelerations(const SimTK::State& s) const {
  const SimTK::SubsystemIndex sub = forces_.getMySubsystemIndex();
  if (s.getSystemStage() < SimTK::Stage::Dynamics || !s.isCacheValueRealized(sub, udot_cache_)) {
    return nullptr;
  }
  return &SimTK::Value<SimTK::Vector>::downcast(s.getCacheEntry(sub, udot_cache_)).get();
}

const ArmatureImpl::PositionCache& ArmatureImpl::positionCache(const SimTK::State& s) const {
  const SimTK::SubsystemIndex sub = forces_.getMySubsystemIndex();
  if (s.isCacheValueRealized(sub, cache_)) {
    return SimTK::Value<PositionCache>::downcast(s.getCacheEntry(sub, cache_)).get();
  }
  PositionCache& c = SimTK::Value<PositionCache>::updDowncast(s.updCacheEntry(sub, cache_)).upd();
  const int nu = s.getNU();
  c.u.clear();
  c.c.clear();
  c.a_G.clear();
  for (const Term& t : terms_) {
    c.u.push_back(matter_.getMobilizedBody(t.joint).getFirstUIndex(s));
    if (t.spin > 0.0) {
      // c = J_P^T a: the carrier's angular-velocity Jacobian transposed,
      // applied to a pure moment along a.
      const SimTK::Vec3 a = matter_.getMobilizedBody(t.carrier).getBodyRotation(s) * t.axis;
      SimTK::Vector ct;
      matter_.multiplyByFrameJacobianTranspose(s, t.carrier, SimTK::Vec3(0),
                                               SimTK::SpatialVec(a, SimTK::Vec3(0)), ct);
      Eigen::VectorXd ce(nu);
      for (int i = 0; i < nu; ++i) ce[i] = ct[i];
      c.c.push_back(ce);
      c.a_G.push_back(a);
    } else {
      c.c.emplace_back();
      c.a_G.emplace_back(0.0);
    }
  }
  SimTK::Matrix M;
  matter_.calcM(s, M);
  Eigen::MatrixXd Me(nu, nu);
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nu; ++j) Me(i, j) = M(i, j);
  addRotorMass(c, &Me);
  c.mass.compute(Me);
  // G^T by the constraints' force methods: one sweep per constraint row,
  // where calcG() takes one per mobility.
  SimTK::Matrix Gt;
  matter_.calcGTranspose(s, Gt);
  std::vector<int>& locked = c.locked;
  locked.clear();
  for (SimTK::MobilizedBodyIndex b(1); b < matter_.getNumBodies(); ++b) {
    const SimTK::MobilizedBody& mb = matter_.getMobilizedBody(b);
    if (!mb.isLocked(s)) continue;
    if (mb.getLockLevel(s) == SimTK::Motion::Acceleration) {
      throw std::logic_error(
          "armature: a mobilizer locked at Motion::Acceleration is not supported (lock it at "
          "Position or Velocity)");
    }
    for (int k = 0; k < mb.getNumU(s); ++k) locked.push_back(mb.getFirstUIndex(s) + k);
  }
  c.constraint_rows = Gt.ncol();
  const int m = c.constraint_rows + static_cast<int>(locked.size());
  c.G = Eigen::MatrixXd::Zero(m, nu);
  for (int i = 0; i < c.constraint_rows; ++i)
    for (int j = 0; j < nu; ++j) c.G(i, j) = Gt(j, i);
  for (size_t k = 0; k < locked.size(); ++k) {
    c.G(c.constraint_rows + static_cast<int>(k), locked[k]) = 1.0;
  }
  // Without constraint rows (a fixed-base arm, nothing locked) there is
  // nothing to solve for: Eigen's triangular solve of zero columns binds a
  // null pointer.
  if (m > 0) {
    c.MinvGt = c.mass.solve(c.G.transpose());
    c.S.compute(c.G * c.MinvGt);
  } else {
    c.MinvGt.resize(nu, 0);
  }
  s.markCacheValueRealized(sub, cache_);
  return c;
}

void ArmatureImpl::addVelocityForces(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>* F,
                                     SimTK::Vector* f) const {
  if (!gyrostat_) return;
  const PositionCache& c = positionCache(s);
  const SimTK::Vector& u = s.getU();
  for (size_t k = 0; k < terms_.size(); ++k) {
    const Term& t = terms_[k];
    if (t.spin <= 0.0) continue;
    const SimTK::Vec3& a = c.a_G[k];
    const SimTK::Vec3 h = t.spin * u[c.u[k]] * a;  // the spin's angular momentum
    const SimTK::Vec3 w = matter_.getMobilizedBody(t.carrier).getBodyAngularVelocity(s);
    // d/dt h = N J_m qddot a + w_P x h: the second part is a moment on the
    // carrier; the first is in M_r.
    (*F)[t.carrier][0] -= w % h;
    // The rotor's spin equation: J_m (N qddot + a . dw_P/dt) with
    // a . dw_P/dt = a . (J_P udot + alpha_P) (a is fixed in P, so a-dot . w_P
    // = 0); the alpha_P part, times N on the joint side of the gear:
    const SimTK::Vec3 alpha = matter_.getTotalCoriolisAcceleration(s, t.carrier)[0];
    (*f)[c.u[k]] -= t.spin * ~a * alpha;
  }
}

void ArmatureImpl::addInertiaForces(const PositionCache& c, const SimTK::Vector& udot,
                                    SimTK::Vector* f) const {
  for (size_t k = 0; k < terms_.size(); ++k) {
    const Term& t = terms_[k];
    const int u = c.u[k];
    (*f)[u] -= t.inertia * udot[u];
    if (t.spin > 0.0) {
      const Eigen::VectorXd& ck = c.c[k];
      double cu = 0.0;
      for (int i = 0; i < udot.size(); ++i) {
        cu += ck[i] * udot[i];
        (*f)[i] -= t.spin * ck[i] * udot[u];
      }
      (*f)[u] -= t.spin * cu;
    }
  }
}

SimTK::Vector ArmatureImpl::accelerations(const SimTK::State& s) const {
  const PositionCache& c = positionCache(s);
  const int nu = s.getNU();
  // The applied forces of every other element of the plant.
  SimTK::Vector f(nu, 0.0);
  SimTK::Vector_<SimTK::SpatialVec> F = gravity_.getBodyForces(s);
  const SimTK::Vector_<SimTK::SpatialVec>& Fe = external_.getAllBodyForces(s);
  if (Fe.size() == F.size()) F += Fe;
  const SimTK::Vector& fe = external_.getAllMobilityForces(s);
  if (fe.size() == nu) f += fe;
  electrics_->addJointTorques(s, f);
  SimTK::Vector_<SimTK::Vec3> particles;
  SimTK::Vector_<SimTK::SpatialVec> unused_body;
  friction_->calcForce(s, unused_body, particles, f);
  addVelocityForces(s, &F, &f);
  // residual = M 0 + c - f: the generalized forces left to accelerate.
  SimTK::Vector residual;
  matter_.calcResidualForceIgnoringConstraints(s, f, F, SimTK::Vector(nu, 0.0), residual);
  Eigen::VectorXd rhs(nu);
  for (int i = 0; i < nu; ++i) rhs[i] = -residual[i];
  Eigen::VectorXd udot = c.mass.solve(rhs);
  const int m = static_cast<int>(c.G.rows());
  if (m > 0) {
    // G udot + bias = 0 (SimbodyMatterSubsystem::calcBiasForAccelerationConstraints);
    // a locked u's row has no bias: udot = 0.
    SimTK::Vector bias;
    matter_.calcBiasForAccelerationConstraints(s, bias);
    Eigen::VectorXd r = c.G * udot;
    for (int i = 0; i < c.constraint_rows; ++i) r[i] += bias[i];
    udot.noalias() -= c.MinvGt * c.S.solve(r);
  }
  // A locked u's acceleration is zero, not the solve's rounding of it (as
  // Simbody's own solve, which prescribes it).
  for (int i : c.locked) udot[i] = 0.0;
  SimTK::Vector out(nu);
  for (int i = 0; i < nu; ++i) out[i] = udot[i];
  return out;
}

void ArmatureImpl::calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                             SimTK::Vector_<SimTK::Vec3>& /*particle_forces*/,
                             SimTK::Vector& mobility_forces) const {
  const SimTK::SubsystemIndex sub = forces_.getMySubsystemIndex();
  SimTK::Vector& udot =
      SimTK::Value<SimTK::Vector>::updDowncast(s.updCacheEntry(sub, udot_cache_)).upd();
  udot = accelerations(s);
  s.markCacheValueRealized(sub, udot_cache_);
  // mobility_forces is indexed by u (MobilizedBody::applyOneMobilityForce
  // adds at the mobilizer's first u; each term's joint has one).
  addInertiaForces(positionCache(s), udot, &mobility_forces);
  addVelocityForces(s, &body_forces, &mobility_forces);
}

void ArmatureImpl::addMassMatrix(const SimTK::State& s, Eigen::MatrixXd* M) const {
  addRotorMass(positionCache(s), M);
}

void ArmatureImpl::addRotorMass(const PositionCache& c, Eigen::MatrixXd* M) const {
  for (size_t k = 0; k < terms_.size(); ++k) {
    const int u = c.u[k];
    (*M)(u, u) += terms_[k].inertia;
    if (terms_[k].spin > 0.0) {
      M->row(u) += terms_[k].spin * c.c[k].transpose();
      M->col(u) += terms_[k].spin * c.c[k];
    }
  }
}

void ArmatureImpl::addInverseDynamics(const SimTK::State& s, const SimTK::Vector& udot,
                                      Eigen::VectorXd* residual) const {
  const int nu = s.getNU();
  SimTK::Vector f(nu, 0.0);
  addInertiaForces(positionCache(s), udot, &f);  // -M_r udot
  SimTK::Vector_<SimTK::SpatialVec> F(matter_.getNumBodies(), SimTK::SpatialVec(SimTK::Vec3(0)));
  SimTK::Vector fv(nu, 0.0);
  addVelocityForces(s, &F, &fv);  // f_r
  SimTK::Vector JtF;
  matter_.multiplyBySystemJacobianTranspose(s, F, JtF);
  for (int i = 0; i < nu; ++i) (*residual)[i] -= f[i] + fv[i] + JtF[i];
}

SimTK::Vec3 ArmatureImpl::spinMomentumRate(const SimTK::State& s, const SimTK::Vector& udot) const {
  if (!gyrostat_) return SimTK::Vec3(0.0);
  const PositionCache& c = positionCache(s);
  const SimTK::Vector& u = s.getU();
  SimTK::Vec3 rate(0.0);
  for (size_t k = 0; k < terms_.size(); ++k) {
    const Term& t = terms_[k];
    if (t.spin <= 0.0) continue;
    const int ui = c.u[k];
    const SimTK::Vec3& a = c.a_G[k];
    const SimTK::Vec3 w = matter_.getMobilizedBody(t.carrier).getBodyAngularVelocity(s);
    rate += t.spin * (udot[ui] * a + u[ui] * (w % a));
  }
  return rate;
}

double ArmatureImpl::kineticEnergy(const SimTK::State& s) const {
  const PositionCache& c = positionCache(s);
  const SimTK::Vector& u = s.getU();
  double T = 0.0;
  for (size_t k = 0; k < terms_.size(); ++k) {
    const Term& t = terms_[k];
    const double ui = u[c.u[k]];
    T += 0.5 * t.inertia * ui * ui;
    if (t.spin > 0.0) {
      T +=
          t.spin * ui * (~c.a_G[k] * matter_.getMobilizedBody(t.carrier).getBodyAngularVelocity(s));
    }
  }
  return T;
}

}  // namespace mobman
