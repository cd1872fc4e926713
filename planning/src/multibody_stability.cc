#include "mobman/planning/multibody_stability.h"

#include <Simbody.h>

#include "mobman/model/plant.h"

namespace mobman {
namespace {
void CheckQuery(const char* what, const Eigen::VectorXd& v, int n) {
  if (v.size() != n || !v.allFinite()) {
    throw InputError(std::string("stability query ") + what + ": expected " + std::to_string(n) +
                     " finite values, got " + std::to_string(v.size()));
  }
}
}  // namespace

struct MultibodyStabilityModel::Impl {
  Impl(const RobotDescription& robot, const PlantOptions& po) : plant(robot, po) {
    state = plant.defaultState();
    q = Eigen::VectorXd::Zero(plant.numCoordinates());
    plant.setConfiguration(state, q);
  }
  Plant plant;
  SimTK::State state;
  Eigen::VectorXd q;  // the configuration set in `state`
};

MultibodyStabilityModel::MultibodyStabilityModel(const RobotDescription& robot,
                                                 double payload_mass) {
  if (!robot.has_platform) {
    throw InputError("the multibody stability model needs a mobile base; robot '" + robot.name +
                     "' has none");
  }
  PlantOptions po;
  po.payload_mass = payload_mass;
  impl_ = std::make_unique<Impl>(robot, po);
}

MultibodyStabilityModel::~MultibodyStabilityModel() = default;
MultibodyStabilityModel::MultibodyStabilityModel(MultibodyStabilityModel&&) noexcept = default;
MultibodyStabilityModel& MultibodyStabilityModel::operator=(MultibodyStabilityModel&&) noexcept =
    default;

int MultibodyStabilityModel::numArmJoints() const { return impl_->plant.numArmJoints(); }

StabilityEstimate MultibodyStabilityModel::evaluate(const StabilityQuery& query) const {
  Impl& m = *impl_;
  const int n = m.plant.numArmJoints();
  CheckQuery("q_arm", query.q_arm, n);
  // The configuration changes once per planner cycle, the speeds and the
  // accelerations with every candidate: Simbody keeps the position stage.
  if (m.q.tail(n) != query.q_arm) {
    m.q.tail(n) = query.q_arm;
    m.plant.setConfiguration(m.state, m.q);
  }
  Eigen::VectorXd nu = Eigen::VectorXd::Zero(2 + n);
  Eigen::VectorXd nudot = Eigen::VectorXd::Zero(2 + n);
  nu[0] = query.v;
  nu[1] = query.omega;
  nudot[0] = query.vdot;
  nudot[1] = query.omegadot;
  if (query.qd_arm.size() != 0) {
    CheckQuery("qd_arm", query.qd_arm, n);
    nu.tail(n) = query.qd_arm;
  }
  if (query.qdd_arm.size() != 0) {
    CheckQuery("qdd_arm", query.qdd_arm, n);
    nudot.tail(n) = query.qdd_arm;
  }
  m.plant.setSpeeds(m.state, nu);
  const ZmpReport z = m.plant.zmp(m.state, nudot);
  return {z.stability_margin, z.zmp};
}

CooperativePlanner::MarginFunction MultibodyStabilityModel::marginFunction() const {
  return [this](const StabilityQuery& q) { return evaluate(q); };
}

}  // namespace mobman
