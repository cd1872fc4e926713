#include "mobman/model/nominal_model.h"

namespace mobman {

Eigen::MatrixXd NominalArmModel::massMatrix(const Eigen::VectorXd& q) const {
  return MassMatrix<double>(arm, parameters, q);
}

Eigen::VectorXd NominalArmModel::coriolisTimes(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                               const Eigen::VectorXd& v) const {
  DynamicsTerms velocity_only;
  velocity_only.inertia = false;
  velocity_only.gravity = false;
  velocity_only.friction = false;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n());
  const Eigen::VectorXd plus =
      InverseDynamics<double>(arm, parameters, q, Eigen::VectorXd(qd + v), zero, velocity_only);
  const Eigen::VectorXd minus =
      InverseDynamics<double>(arm, parameters, q, Eigen::VectorXd(qd - v), zero, velocity_only);
  return 0.25 * (plus - minus);
}

Eigen::VectorXd NominalArmModel::gravity(const Eigen::VectorXd& q) const {
  return GravityForces<double>(arm, parameters, q);
}

Eigen::VectorXd NominalArmModel::friction(const Eigen::VectorXd& qd) const {
  DynamicsTerms friction_only;
  friction_only.inertia = false;
  friction_only.velocity = false;
  friction_only.gravity = false;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n());
  return InverseDynamics<double>(arm, parameters, zero, qd, zero, friction_only);
}

Eigen::VectorXd NominalArmModel::torquePerAmpere() const {
  Eigen::VectorXd k(n());
  for (int i = 0; i < n(); ++i) k[i] = motors[i].gear_ratio * motors[i].torque_constant;
  return k;
}

NominalArmModel MakeNominalArmModel(const RobotDescription& robot, double payload_mass) {
  NominalArmModel m;
  m.arm = BuildArmStructure(robot);
  m.parameters = StandardParameters(robot, m.arm, payload_mass);
  for (const std::string& j : m.arm.joint_names) m.motors.push_back(robot.motorFor(j));
  return m;
}

}  // namespace mobman
