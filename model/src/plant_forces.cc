// Force elements of the plant: motor electrics (eqs. 3-4) and joint friction
// with joint stops.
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
  Eigen::VectorXd disturbance;
  if (const DisturbanceLaw* d = plant_.disturbanceLaw()) {
    disturbance = Eigen::VectorXd::Zero(n);
    d->Compute(s.getTime(), &disturbance);
    for (int k = 0; k < n; ++k) {
      plant_.matter()
          .getMobilizedBody(motors_[k].joint)
          .applyOneMobilityForce(s, 0, disturbance[k], mobility_forces);
    }
  }
  const SimTK::Vector& I = currents(s);
  SimTK::Vector& zdot = s.updZDot(sub);
  const SimTK::SimbodyMatterSubsystem& matter = plant_.matter();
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
  s.markCacheValueRealized(sub, applied_);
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

}  // namespace mobman
