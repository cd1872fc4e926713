#include "mobman/model/nominal_model.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>

#include "mobman/model/input_limits.h"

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

Eigen::VectorXd NominalArmModel::feedforward(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                             const Eigen::VectorXd& v,
                                             const Eigen::VectorXd& a) const {
  DynamicsTerms inertia_gravity;
  inertia_gravity.velocity = false;
  inertia_gravity.friction = false;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n());
  return InverseDynamics<double>(arm, parameters, q, zero, a, inertia_gravity) +
         coriolisTimes(q, qd, v) + friction(qd);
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

NominalArmModel LoadNominalArmModel(const std::string& path, const RobotDescription& robot) {
  return ParseNominalArmModel(ReadInputFile(path, "identified model"), path, robot);
}

NominalArmModel ParseNominalArmModel(const std::string& text, const std::string& path,
                                     const RobotDescription& robot) {
  const std::string where = "identified model '" + path + "'";
  const YAML::Node root = LoadYaml(text, where);
  NominalArmModel m = MakeNominalArmModel(robot, 0.0);
  try {
    if (!root.IsMap() || !root["joints"] || !root["standard_parameters"])
      throw InputError(where + ": needs the keys 'joints' and 'standard_parameters'");
    const auto joints = root["joints"].as<std::vector<std::string>>();
    if (joints != m.arm.joint_names) {
      std::string list;
      for (const std::string& j : m.arm.joint_names) list += (list.empty() ? "" : ", ") + j;
      throw InputError(where + ": joints do not match the robot's arm (" + list + ")");
    }
    const auto pi = root["standard_parameters"].as<std::vector<double>>();
    if (static_cast<int>(pi.size()) != m.arm.numParameters()) {
      throw InputError(where + ": standard_parameters has " + std::to_string(pi.size()) +
                       " values, expected " + std::to_string(m.arm.numParameters()) +
                       " (13 per joint)");
    }
    for (size_t i = 0; i < pi.size(); ++i) {
      if (!std::isfinite(pi[i]))
        throw InputError(where + ": standard_parameters[" + std::to_string(i) + "] is not finite");
      m.parameters[static_cast<int>(i)] = pi[i];
    }
    if (const YAML::Node motors = root["motors"]) {
      for (int i = 0; i < m.n(); ++i) {
        const YAML::Node e = motors[m.arm.joint_names[i]];
        if (!e) continue;
        Motor& mo = m.motors[i];
        auto get = [&](const char* key, double* out) {
          if (!e[key]) return;
          const double v = e[key].as<double>();
          if (!(v > 0) || !std::isfinite(v)) {
            throw InputError(where + ": motors." + m.arm.joint_names[i] + "." + key + " = " +
                             e[key].as<std::string>() + ", must be > 0");
          }
          *out = v;
        };
        get("resistance", &mo.resistance);
        get("inductance", &mo.inductance);
        get("back_emf_constant", &mo.back_emf_constant);
        get("torque_constant", &mo.torque_constant);
      }
    }
  } catch (const YAML::Exception& e) {
    throw InputError(where + ", line " + std::to_string(e.mark.line + 1) +
                     ": wrong type: " + e.msg);
  }
  return m;
}

}  // namespace mobman
