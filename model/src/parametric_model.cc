// Parametric model: structure and parameters from a description, and the
// double instantiation of the templates.
#include "mobman/model/parametric_model.h"

#include <Eigen/Eigenvalues>
#include <functional>

#include "mobman/model/parametric_model_impl.h"

namespace mobman {
namespace {

struct MergedLink {
  std::string link;
  Eigen::Isometry3d X_body_link;
};

// Walks the serial arm from its base; fills arm and, per moving body, the
// links merged into it.
void Walk(const RobotDescription& robot, const std::string& base, ArmStructure* arm,
          std::vector<std::vector<MergedLink>>* bodies) {
  std::function<void(const std::string&, int, const Eigen::Isometry3d&)> visit =
      [&](const std::string& link, int body, const Eigen::Isometry3d& X_BL) {
        if (body >= 0) (*bodies)[body].push_back({link, X_BL});
        int movable_children = 0;
        for (const Joint& j : robot.joints) {
          if (j.parent != link) continue;
          if (j.type == JointType::kFixed) {
            visit(j.child, body, X_BL * j.origin);
            continue;
          }
          if (++movable_children > 1) {
            throw InputError("robot file '" + robot.urdf_path + "': link '" + link +
                             "' has more than one movable child joint; the parametric "
                             "model takes a serial arm");
          }
          arm->joint_names.push_back(j.name);
          arm->link_names.push_back(j.child);
          arm->X_parent_joint.push_back(X_BL * j.origin);
          arm->axis.push_back(j.axis.normalized());
          arm->gear_ratio.push_back(robot.gearRatio(j.name));
          bodies->emplace_back();
          visit(j.child, static_cast<int>(bodies->size()) - 1, Eigen::Isometry3d::Identity());
        }
      };
  visit(base, -1, Eigen::Isometry3d::Identity());
}

}  // namespace

std::vector<std::string> ArmStructure::parameterNames() const {
  static const char* kLink[10] = {"m", "mx", "my", "mz", "Ixx", "Ixy", "Ixz", "Iyy", "Iyz", "Izz"};
  std::vector<std::string> names;
  for (int i = 0; i < n(); ++i)
    for (const char* p : kLink) names.push_back(std::string(p) + "_" + link_names[i]);
  for (const char* p : {"J", "fv", "fc"})
    for (int i = 0; i < n(); ++i) names.push_back(std::string(p) + "_" + joint_names[i]);
  return names;
}

ArmStructure BuildArmStructure(const RobotDescription& robot, double gravity,
                               const std::string& base_link) {
  const std::string base = base_link.empty() ? robot.arm_base_link : base_link;
  if (robot.linkIndex(base) < 0) {
    throw InputError("robot file '" + robot.urdf_path + "': no base link named '" + base + "'");
  }
  ArmStructure arm;
  arm.coulomb_smoothing_speed = robot.coulomb_smoothing_speed;
  // Orientation of the base in the world: the chain from the URDF root to
  // the base must be fixed joints (the root is level).
  Eigen::Matrix3d R_world_base = Eigen::Matrix3d::Identity();
  std::string link = base;
  for (;;) {
    const Joint* up = nullptr;
    for (const Joint& j : robot.joints)
      if (j.child == link) up = &j;
    if (up == nullptr) break;
    if (up->type != JointType::kFixed) {
      throw InputError("robot file '" + robot.urdf_path + "': arm base '" + base +
                       "' must be fixed to the root link (joint '" + up->name + "' moves)");
    }
    R_world_base = up->origin.linear() * R_world_base;
    link = up->parent;
  }
  arm.gravity_base = R_world_base.transpose() * Eigen::Vector3d(0, 0, -gravity);
  std::vector<std::vector<MergedLink>> bodies;
  Walk(robot, base, &arm, &bodies);
  if (arm.n() == 0) {
    throw InputError("robot file '" + robot.urdf_path + "': no movable joint below link '" + base +
                     "'");
  }
  arm.q_lower.resize(arm.n());
  arm.q_upper.resize(arm.n());
  for (int i = 0; i < arm.n(); ++i) {
    const Joint& j = robot.joint(arm.joint_names[i]);
    const bool turns = j.type == JointType::kContinuous;  // no limits: one turn
    arm.q_lower[i] = turns ? -M_PI : j.lower;
    arm.q_upper[i] = turns ? M_PI : j.upper;
  }
  return arm;
}

Eigen::VectorXd StandardParameters(const RobotDescription& robot, const ArmStructure& arm,
                                   double payload_mass) {
  ArmStructure check;
  std::vector<std::vector<MergedLink>> bodies;
  const std::string base = robot.arm_base_link;
  Walk(robot, base, &check, &bodies);
  const int n = arm.n();
  if (check.joint_names != arm.joint_names) {
    throw InputError("StandardParameters: the arm structure does not belong to robot '" +
                     robot.name + "'");
  }
  const double mp = payload_mass >= 0.0 ? payload_mass : robot.payload.mass;
  Eigen::VectorXd pi = Eigen::VectorXd::Zero(arm.numParameters());
  for (int i = 0; i < n; ++i) {
    double m = 0.0;
    Eigen::Vector3d h = Eigen::Vector3d::Zero();
    Eigen::Matrix3d Io = Eigen::Matrix3d::Zero();
    auto add = [&](double mass, const Eigen::Vector3d& c, const Eigen::Matrix3d& Ic) {
      m += mass;
      h += mass * c;
      Io += Ic + mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    };
    for (const MergedLink& ml : bodies[i]) {
      const Link& l = robot.link(ml.link);
      const Eigen::Matrix3d R = ml.X_body_link.linear();
      add(l.inertia.mass, ml.X_body_link * l.inertia.com,
          R * l.inertia.inertia_com * R.transpose());
      if (ml.link == robot.payload.link && mp > 0.0) {
        add(mp, ml.X_body_link * robot.payload.position, Eigen::Matrix3d::Zero());
      }
    }
    const Motor* next = i + 1 < n ? robot.findMotor(arm.joint_names[i + 1]) : nullptr;
    if (next != nullptr && next->rotor_inertia > 0.0) {
      add(kRotorBodyMass, arm.X_parent_joint[i + 1].translation(), Eigen::Matrix3d::Zero());
    }
    pi.segment<10>(10 * i) << m, h.x(), h.y(), h.z(), Io(0, 0), Io(0, 1), Io(0, 2), Io(1, 1),
        Io(1, 2), Io(2, 2);
    // Without motors (no actuation file): no rotor, no friction known.
    if (const Motor* motor = robot.findMotor(arm.joint_names[i])) {
      pi[10 * n + i] = motor->rotor_inertia;
      pi[11 * n + i] = motor->viscous_friction;
      pi[12 * n + i] = motor->coulomb_friction;
    }
  }
  return pi;
}

RobotDescription WithStandardParameters(const RobotDescription& robot, const ArmStructure& arm,
                                        const Eigen::VectorXd& pi) {
  ArmStructure check;
  std::vector<std::vector<MergedLink>> bodies;
  Walk(robot, robot.arm_base_link, &check, &bodies);
  const int n = arm.n();
  if (check.joint_names != arm.joint_names) {
    throw InputError("WithStandardParameters: the arm structure does not belong to robot '" +
                     robot.name + "'");
  }
  if (pi.size() != arm.numParameters()) {
    throw InputError("WithStandardParameters: " + std::to_string(pi.size()) +
                     " parameters, expected " + std::to_string(arm.numParameters()));
  }
  RobotDescription out = robot;
  out.payload.mass = 0.0;  // counted in its link's parameters
  for (int i = 0; i < n; ++i) {
    double m = pi[10 * i];
    Eigen::Vector3d h = pi.segment<3>(10 * i + 1);
    Eigen::Matrix3d Io;
    Io << pi[10 * i + 4], pi[10 * i + 5], pi[10 * i + 6], pi[10 * i + 5], pi[10 * i + 7],
        pi[10 * i + 8], pi[10 * i + 6], pi[10 * i + 8], pi[10 * i + 9];
    // The next joint's rotor body, which StandardParameters counted here.
    const Motor* next = i + 1 < n ? robot.findMotor(arm.joint_names[i + 1]) : nullptr;
    if (next != nullptr && next->rotor_inertia > 0.0) {
      const Eigen::Vector3d p = arm.X_parent_joint[i + 1].translation();
      m -= kRotorBodyMass;
      h -= kRotorBodyMass * p;
      Io -= kRotorBodyMass * (p.squaredNorm() * Eigen::Matrix3d::Identity() - p * p.transpose());
    }
    const std::string& name = arm.link_names[i];
    if (!(m > 0.0)) {
      throw InputError("the parameters give arm link '" + name + "' a mass of " + FormatNumber(m) +
                       " kg; a multibody model needs a positive mass");
    }
    const Eigen::Vector3d c = h / m;
    const Eigen::Matrix3d Ic =
        Io - m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(Ic).eigenvalues();
    if (!(ev.minCoeff() > 0.0) || !(ev[0] + ev[1] >= ev[2] * (1.0 - 1e-9))) {
      throw InputError("the parameters give arm link '" + name +
                       "' an inertia about its centre of mass with principal moments " +
                       FormatNumber(ev[0]) + ", " + FormatNumber(ev[1]) + ", " +
                       FormatNumber(ev[2]) +
                       " kg m^2; a multibody model needs them positive and obeying the triangle "
                       "inequality");
    }
    for (const MergedLink& ml : bodies[i]) {
      Link& l = out.links[out.linkIndex(ml.link)];
      if (ml.link == name) {
        l.inertia.mass = m;
        l.inertia.com = c;
        l.inertia.inertia_com = Ic;
      } else {
        l.inertia.mass = 0.0;
        l.inertia.com.setZero();
        l.inertia.inertia_com.setZero();
      }
    }
    for (Motor& motor : out.motors) {
      if (motor.joint != arm.joint_names[i]) continue;
      motor.rotor_inertia = pi[10 * n + i];
      motor.viscous_friction = pi[11 * n + i];
      motor.coulomb_friction = pi[12 * n + i];
    }
  }
  return out;
}

template VectorX<double> InverseDynamics<double>(const ArmStructure&, const VectorX<double>&,
                                                 const VectorX<double>&, const VectorX<double>&,
                                                 const VectorX<double>&, const DynamicsTerms&);
template MatrixX<double> Regressor<double>(const ArmStructure&, const VectorX<double>&,
                                           const VectorX<double>&, const VectorX<double>&);
template MatrixX<double> MassMatrix<double>(const ArmStructure&, const VectorX<double>&,
                                            const VectorX<double>&);
template VectorX<double> BiasForces<double>(const ArmStructure&, const VectorX<double>&,
                                            const VectorX<double>&, const VectorX<double>&);
template VectorX<double> GravityForces<double>(const ArmStructure&, const VectorX<double>&,
                                               const VectorX<double>&);

}  // namespace mobman
