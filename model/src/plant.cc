// The Simbody plant: construction and queries. See plant.h.
#include "mobman/model/plant.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <sstream>

#include "mobman/model/format.h"
#include "mobman/model/input_limits.h"
#include "mobman/model/support_polygon.h"
#include "plant_internal.h"

namespace mobman {
namespace {

// Mass of a rotor body [kg]. Simbody stores inertia per unit mass, so a body
// needs a positive mass; the rotor's real mass is part of the link that
// carries its motor (URDF). This small mass sits on the joint axis and is
// counted by the parametric model as a point mass of the carrying link.
constexpr double kRotorMass = 1e-3;

SimTK::Vec3 ToVec3(const Eigen::Vector3d& v) { return SimTK::Vec3(v.x(), v.y(), v.z()); }

SimTK::Transform ToTransform(const Eigen::Isometry3d& X) {
  SimTK::Mat33 R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R(i, j) = X.linear()(i, j);
  return SimTK::Transform(SimTK::Rotation(R, true), ToVec3(X.translation()));
}

Eigen::Matrix3d ToEigen(const SimTK::Mat33& m) {
  Eigen::Matrix3d out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out(i, j) = m(i, j);
  return out;
}

Eigen::Vector3d ToEigen(const SimTK::Vec3& v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

// Element-wise, not through Inertia::toMat33() (whose strided copy trips
// GCC's -Warray-bounds in sanitizer builds).
Eigen::Matrix3d ToEigen(const SimTK::Inertia& I) {
  const SimTK::Vec3 d = I.getMoments();   // xx, yy, zz
  const SimTK::Vec3 p = I.getProducts();  // xy, xz, yz
  Eigen::Matrix3d m;
  m << d[0], p[0], p[1], p[0], d[1], p[2], p[1], p[2], d[2];
  return m;
}

// Mass properties accumulated about a body's origin, in its frame.
struct Accum {
  double m = 0.0;
  Eigen::Vector3d h = Eigen::Vector3d::Zero();   // first moment m c
  Eigen::Matrix3d Io = Eigen::Matrix3d::Zero();  // about the origin
  void add(double mass, const Eigen::Vector3d& c, const Eigen::Matrix3d& Icom) {
    m += mass;
    h += mass * c;
    Io += Icom + mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  }
  SimTK::MassProperties simbody() const {
    const Eigen::Vector3d c = h / m;
    SimTK::Mat33 I;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) I(i, j) = 0.5 * (Io(i, j) + Io(j, i));
    return SimTK::MassProperties(m, ToVec3(c), SimTK::Inertia(I));
  }
};

struct BodyPlan {
  int parent = -1;  // plan index; -1: root
  int joint = -1;   // description joint index; -1: root
  Eigen::Isometry3d X_parent_joint = Eigen::Isometry3d::Identity();
  Accum acc;
  bool is_arm = false;
  std::string link;
};

}  // namespace

void PlantOptions::Validate() const {
  if (!std::isfinite(gravity) || gravity < 0.0) {
    std::ostringstream os;
    os << "Invalid option: plant.gravity = " << gravity << ", must be finite and >= 0 m/s^2";
    throw InputError(os.str());
  }
  if (!std::isfinite(payload_mass)) {
    throw InputError("Invalid option: plant.payload_mass is not finite");
  }
  if (payload_mass > limits::kMaxMass) {
    throw InputError("Invalid option: plant.payload_mass = " + FormatNumber(payload_mass) +
                     " kg, must be <= " + FormatNumber(limits::kMaxMass) +
                     " kg (docs/reliability.md#input-limits)");
  }
}

Plant::Plant(const RobotDescription& robot, const PlantOptions& options)
    : robot_(robot), options_(options), impl_(std::make_unique<Impl>()) {
  options_.Validate();
  ValidateRobotDescription(robot_);
  if (!robot_.has_motors) {
    throw InputError("robot file '" + robot_.urdf_path +
                     "' has no actuation file: the plant simulates the motors of eqs. (3)-(4); "
                     "give --actuation with a motors section (docs/model.md)");
  }
  // A fixed-base arm (no platform section) is welded to the ground.
  if (!robot_.has_platform) options_.fixed_base = true;
  if (options_.payload_mass >= 0.0) robot_.payload.mass = options_.payload_mass;
  const bool fixed = options_.fixed_base;
  const PlatformGeometry& pg = robot_.platform;
  auto is_wheel = [&](const Joint& j) {
    return j.name == pg.left_wheel_joint || j.name == pg.right_wheel_joint;
  };

  // --- Plan the bodies: links joined by fixed joints are merged. --------
  std::vector<BodyPlan> plans;
  plans.push_back(BodyPlan{});
  plans[0].link = pg.root_link;
  int arm_base_plan = -1;
  Eigen::Isometry3d X_body_armbase = Eigen::Isometry3d::Identity();
  std::function<void(const std::string&, int, const Eigen::Isometry3d&, bool)> visit =
      [&](const std::string& link_name, int plan, const Eigen::Isometry3d& X_BL, bool arm) {
        if (link_name == robot_.arm_base_link) {
          arm = true;
          arm_base_plan = plan;
          X_body_armbase = X_BL;
        }
        const Link& l = robot_.link(link_name);
        plans[plan].acc.add(l.inertia.mass, X_BL * l.inertia.com,
                            X_BL.linear() * l.inertia.inertia_com * X_BL.linear().transpose());
        if (link_name == robot_.payload.link && robot_.payload.mass > 0.0) {
          plans[plan].acc.add(robot_.payload.mass, X_BL * robot_.payload.position,
                              Eigen::Matrix3d::Zero());
        }
        for (size_t ji = 0; ji < robot_.joints.size(); ++ji) {
          const Joint& j = robot_.joints[ji];
          if (j.parent != link_name) continue;
          const bool as_fixed = j.type == JointType::kFixed || (fixed && is_wheel(j));
          if (as_fixed) {
            visit(j.child, plan, X_BL * j.origin, arm);
          } else {
            BodyPlan p;
            p.parent = plan;
            p.joint = static_cast<int>(ji);
            p.X_parent_joint = X_BL * j.origin;
            p.is_arm = arm;
            p.link = j.child;
            plans.push_back(p);
            visit(j.child, static_cast<int>(plans.size()) - 1, Eigen::Isometry3d::Identity(), arm);
          }
        }
      };
  visit(pg.root_link, 0, Eigen::Isometry3d::Identity(), false);
  if (arm_base_plan != 0) {
    throw InputError("robot file '" + robot_.urdf_path + "': arm base link '" +
                     robot_.arm_base_link + "' must be fixed to the platform link '" +
                     pg.root_link + "'");
  }
  const bool gyrostat = robot_.rotor_model == RotorModel::kGyrostat;
  const bool no_rotor_bodies = robot_.rotor_model == RotorModel::kArmature || gyrostat;
  if (no_rotor_bodies) {
    // The rotor bodies' small mass (kRotorMass, on the joint axis at the
    // joint frame's origin) stays where the bodies model has it, on the
    // joint's parent, so that every rotor model has one mass distribution and
    // the parametric model's point masses hold for all. The gyrostat also
    // lumps the rotor's inertia, diag(J/2, J/2, J) about the axis a, into the
    // carrier: axisymmetric, it does not change as the rotor spins, so the
    // rotor locked to its carrier is exact and only the spin relative to the
    // carrier is left (ArmatureImpl).
    for (size_t pi = 1; pi < plans.size(); ++pi) {
      const Motor* m = robot_.findMotor(robot_.joints[plans[pi].joint].name);
      if (m != nullptr && m->rotor_inertia > 0.0) {
        Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
        if (gyrostat) {
          const Eigen::Vector3d a =
              plans[pi].X_parent_joint.linear() * robot_.joints[plans[pi].joint].axis.normalized();
          I = 0.5 * m->rotor_inertia * (Eigen::Matrix3d::Identity() + a * a.transpose());
        }
        plans[plans[pi].parent].acc.add(kRotorMass, plans[pi].X_parent_joint.translation(), I);
      }
    }
  }
  for (const BodyPlan& p : plans) {
    // A base welded to the ground may be massless (a fixed-base arm's
    // world link): it carries no dynamics.
    if (fixed && &p == &plans[0]) continue;
    if (p.acc.m <= 0.0) {
      throw InputError("robot file '" + robot_.urdf_path + "': link '" + p.link +
                       "' moves but has no mass (give it an <inertial> with mass > 0)");
    }
  }
  if (static_cast<int>(plans.size()) !=
      1 + static_cast<int>(robot_.armJoints().size()) + (fixed ? 0 : 2)) {
    throw InputError("robot file '" + robot_.urdf_path +
                     "': every movable joint must be on the platform's tree");
  }

  // --- Build the Simbody system. -----------------------------------------
  Impl& im = *impl_;
  std::vector<SimTK::MobilizedBodyIndex> mobods(plans.size());
  std::vector<SimTK::MobilizedBodyIndex> rotors(plans.size());
  im.is_arm_body.assign(1, false);  // ground
  SimTK::MobilizedBody& ground = im.matter.updGround();
  if (fixed) {
    const SimTK::MassProperties base_mass =
        plans[0].acc.m > 0.0 ? plans[0].acc.simbody()
                             : SimTK::MassProperties(0, SimTK::Vec3(0), SimTK::Inertia(0));
    SimTK::MobilizedBody::Weld root(ground, SimTK::Transform(), SimTK::Body::Rigid(base_mass),
                                    SimTK::Transform());
    mobods[0] = root.getMobilizedBodyIndex();
  } else {
    SimTK::MobilizedBody::Planar root(
        ground, SimTK::Transform(), SimTK::Body::Rigid(plans[0].acc.simbody()), SimTK::Transform());
    mobods[0] = root.getMobilizedBodyIndex();
  }
  im.platform = mobods[0];
  im.is_arm_body.push_back(false);
  im.arm_base_body = mobods[0];
  im.X_body_armbase = ToTransform(X_body_armbase);

  std::map<std::string, BuiltMotor> motor_by_joint;
  std::vector<BuiltJoint> friction_joints;
  std::vector<GearConstraintImpl::Gear> gears;
  std::vector<ArmatureImpl::Term> armature_terms;
  for (size_t pi = 1; pi < plans.size(); ++pi) {
    const BodyPlan& p = plans[pi];
    const Joint& j = robot_.joints[p.joint];
    SimTK::MobilizedBody& parent = im.matter.updMobilizedBody(mobods[p.parent]);
    const SimTK::Rotation R_za(SimTK::UnitVec3(ToVec3(j.axis)), SimTK::ZAxis);
    const SimTK::Transform X_PF = ToTransform(p.X_parent_joint) * SimTK::Transform(R_za);
    SimTK::MobilizedBody::Pin pin(parent, X_PF, SimTK::Body::Rigid(p.acc.simbody()),
                                  SimTK::Transform(R_za));
    mobods[pi] = pin.getMobilizedBodyIndex();
    im.is_arm_body.push_back(p.is_arm);
    const Motor& m = robot_.motorFor(j.name);
    BuiltMotor bm;
    bm.params = m;
    if (!options_.enable_armature_resistance) bm.params.resistance = 0.0;
    bm.joint = mobods[pi];
    if (m.rotor_inertia > 0.0 && no_rotor_bodies) {
      ArmatureImpl::Term t;
      t.joint = mobods[pi];
      t.inertia = m.gear_ratio * m.gear_ratio * m.rotor_inertia;
      if (gyrostat) {
        t.carrier = mobods[p.parent];
        t.axis = ToVec3(p.X_parent_joint.linear() * j.axis.normalized());
        t.spin = m.gear_ratio * m.rotor_inertia;
      }
      armature_terms.push_back(t);
    } else if (m.rotor_inertia > 0.0) {
      const double J = m.rotor_inertia;
      SimTK::MobilizedBody::Pin rotor(
          parent, X_PF,
          SimTK::Body::Rigid(SimTK::MassProperties(kRotorMass, SimTK::Vec3(0),
                                                   SimTK::Inertia(0.5 * J, 0.5 * J, J))),
          SimTK::Transform());
      rotors[pi] = rotor.getMobilizedBodyIndex();
      im.is_arm_body.push_back(p.is_arm);
      bm.rotor = rotors[pi];
      // Gear: rotor speed = N * joint speed (nonholonomic; the rotor angle
      // never enters the dynamics of an axisymmetric rotor).
      gears.push_back({rotors[pi], mobods[pi], m.gear_ratio});
    }
    motor_by_joint[j.name] = bm;
    BuiltJoint bj;
    bj.name = j.name;
    bj.mobod = mobods[pi];
    bj.viscous = m.viscous_friction;
    bj.coulomb = m.coulomb_friction;
    bj.has_limits = j.type == JointType::kRevolute;
    bj.lower = j.lower;
    bj.upper = j.upper;
    friction_joints.push_back(bj);
  }
  SimTK::ConstraintIndex gear_constraint;
  if (!gears.empty()) {
    gear_constraint =
        SimTK::Constraint::Custom(new GearConstraintImpl(im.matter, gears)).getConstraintIndex();
  }

  // Motors: arm joints in URDF order, then right and left wheel.
  std::vector<BuiltMotor> built;
  arm_joint_names_ = robot_.armJoints();
  for (const std::string& name : arm_joint_names_) {
    BuiltMotor bm = motor_by_joint.at(name);
    bm.nu_column = static_cast<int>(built.size()) + (fixed ? 0 : 2);
    im.arm_joints.push_back(bm.joint);
    im.arm_rotors.push_back(bm.rotor);
    im.arm_gear.push_back(bm.params.gear_ratio);
    built.push_back(bm);
  }
  if (!fixed) {
    const BuiltMotor& r = motor_by_joint.at(pg.right_wheel_joint);
    const BuiltMotor& l = motor_by_joint.at(pg.left_wheel_joint);
    im.wheel_right = r.joint;
    im.wheel_left = l.joint;
    im.rotor_right = r.rotor;
    im.rotor_left = l.rotor;
    im.gear_right = r.params.gear_ratio;
    im.gear_left = l.params.gear_ratio;
    built.push_back(r);
    built.push_back(l);
    // Eq. (2): rolling without slipping, A(q) qdot = 0: each wheel's contact
    // point (on the floor below its centre) has no forward velocity relative
    // to the ground, and the axle midpoint P0 has no lateral velocity.
    auto* rolling = new RollingConstraintImpl(im.matter, im.platform, im.wheel_right, im.wheel_left,
                                              pg.wheel_radius, pg.track);
    im.rolling = rolling;
    im.rolling_constraint = SimTK::Constraint::Custom(rolling).getConstraintIndex();
  }
  for (const BuiltMotor& bm : built) {
    motor_names_.push_back(bm.params.joint);
    motors_.push_back(bm.params);
  }
  if (!fixed) {
    coordinate_names_ = {"x", "y", "theta"};
    speed_names_ = {"v", "omega"};
  }
  for (const std::string& n : arm_joint_names_) {
    coordinate_names_.push_back(n);
    speed_names_.push_back(n);
  }

  im.gravity = SimTK::Force::Gravity(im.forces, im.matter, -SimTK::ZAxis, options_.gravity);
  im.external = SimTK::Force::DiscreteForces(im.forces, im.matter);
  auto* electrics = new MotorElectricsImpl(*this, im.forces, built);
  im.electrics = electrics;
  im.electrics_force = SimTK::Force::Custom(im.forces, electrics);
  auto* friction = new JointFrictionImpl(im.matter, friction_joints, robot_.coulomb_smoothing_speed,
                                         options_.enable_friction, options_.enable_joint_stops,
                                         robot_.joint_stop_stiffness, robot_.joint_stop_damping);
  im.friction = friction;
  im.friction_force = SimTK::Force::Custom(im.forces, friction);
  if (!armature_terms.empty()) {
    auto* arm = new ArmatureImpl(im.matter, im.forces, im.gravity, im.external, electrics, friction,
                                 armature_terms);
    im.armature = arm;
    im.armature_force = SimTK::Force::Custom(im.forces, arm);
  }

  im.system.realizeTopology();
  im.default_state = im.system.getDefaultState();
  im.system.realize(im.default_state, SimTK::Stage::Instance);
  if (gear_constraint.isValid()) {
    GearConstraintImpl::CheckLayout(im.matter.getConstraint(gear_constraint), im.default_state);
  }
  if (im.rolling != nullptr) {
    im.rolling->Bind(im.matter.getConstraint(im.rolling_constraint), im.default_state);
  }
}

Plant::~Plant() = default;

const SimTK::MultibodySystem& Plant::system() const { return impl_->system; }
SimTK::MultibodySystem& Plant::updSystem() { return impl_->system; }
const SimTK::SimbodyMatterSubsystem& Plant::matter() const { return impl_->matter; }

SimTK::State Plant::defaultState() const { return impl_->default_state; }

namespace {
void CheckSize(const char* what, const Eigen::VectorXd& v, int expected) {
  if (v.size() != expected) {
    std::ostringstream os;
    os << what << ": expected " << expected << " values, got " << v.size();
    throw InputError(os.str());
  }
  if (!v.allFinite()) {
    std::ostringstream os;
    os << what << ": values must be finite";
    throw InputError(os.str());
  }
}
}  // namespace

void Plant::setConfiguration(SimTK::State& s, const Eigen::VectorXd& q) const {
  CheckSize("configuration q", q, numCoordinates());
  int k = 0;
  if (!fixedBase()) {
    const SimTK::MobilizedBody& p = matter().getMobilizedBody(impl_->platform);
    p.setOneQ(s, 0, q[2]);  // Planar: theta, x, y
    p.setOneQ(s, 1, q[0]);
    p.setOneQ(s, 2, q[1]);
    k = 3;
  }
  for (size_t j = 0; j < impl_->arm_joints.size(); ++j)
    matter().getMobilizedBody(impl_->arm_joints[j]).setOneQ(s, 0, q[k + j]);
}

Eigen::VectorXd Plant::configuration(const SimTK::State& s) const {
  Eigen::VectorXd q(numCoordinates());
  int k = 0;
  if (!fixedBase()) {
    const SimTK::MobilizedBody& p = matter().getMobilizedBody(impl_->platform);
    q[0] = p.getOneQ(s, 1);
    q[1] = p.getOneQ(s, 2);
    q[2] = p.getOneQ(s, 0);
    k = 3;
  }
  for (size_t j = 0; j < impl_->arm_joints.size(); ++j)
    q[k + j] = matter().getMobilizedBody(impl_->arm_joints[j]).getOneQ(s, 0);
  return q;
}

std::vector<double> Plant::toleranceScales(const SimTK::State& s) const {
  const Eigen::MatrixXd S = speedMap(s);
  std::vector<double> scale(s.getNY(), 1.0);
  const int nq = s.getNQ();
  for (SimTK::MobilizedBodyIndex b(1); b < matter().getNumBodies(); ++b) {
    const SimTK::MobilizedBody& mb = matter().getMobilizedBody(b);
    // Only one-degree-of-freedom mobilizers (pins: joints, wheels, rotors),
    // whose q is the integral of their u; the platform's planar mobilizer
    // carries the independent coordinates themselves.
    if (mb.getNumU(s) != 1 || mb.getNumQ(s) != 1) continue;
    const int u = mb.getFirstUIndex(s);
    const double f = std::max(1.0, S.row(u).cwiseAbs().maxCoeff());
    scale[nq + u] = f;
    scale[mb.getFirstQIndex(s)] = f;
  }
  return scale;
}

Eigen::MatrixXd Plant::speedMap(const SimTK::State& s) const {
  const Impl& im = *impl_;
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(s.getNU(), numSpeeds());
  auto uix = [&](SimTK::MobilizedBodyIndex b) {
    return static_cast<int>(matter().getMobilizedBody(b).getFirstUIndex(s));
  };
  int col = 0;
  if (!fixedBase()) {
    const SimTK::MobilizedBody& p = matter().getMobilizedBody(im.platform);
    const double th = p.getOneQ(s, 0);
    const int u0 = uix(im.platform);
    const double r = robot_.platform.wheel_radius;
    const double b = robot_.platform.track;
    S(u0 + 1, 0) = std::cos(th);
    S(u0 + 2, 0) = std::sin(th);
    S(uix(im.wheel_right), 0) = 1.0 / r;
    S(uix(im.wheel_left), 0) = 1.0 / r;
    S(u0, 1) = 1.0;
    S(uix(im.wheel_right), 1) = 0.5 * b / r;
    S(uix(im.wheel_left), 1) = -0.5 * b / r;
    if (im.rotor_right.isValid()) {
      S(uix(im.rotor_right), 0) = im.gear_right / r;
      S(uix(im.rotor_right), 1) = im.gear_right * 0.5 * b / r;
    }
    if (im.rotor_left.isValid()) {
      S(uix(im.rotor_left), 0) = im.gear_left / r;
      S(uix(im.rotor_left), 1) = -im.gear_left * 0.5 * b / r;
    }
    col = 2;
  }
  for (size_t j = 0; j < im.arm_joints.size(); ++j) {
    S(uix(im.arm_joints[j]), col + j) = 1.0;
    if (im.arm_rotors[j].isValid()) S(uix(im.arm_rotors[j]), col + j) = im.arm_gear[j];
  }
  return S;
}

void Plant::setSpeeds(SimTK::State& s, const Eigen::VectorXd& nu) const {
  CheckSize("speeds nu", nu, numSpeeds());
  const Eigen::VectorXd u = speedMap(s) * nu;
  SimTK::Vector& su = s.updU();
  for (int i = 0; i < su.size(); ++i) su[i] = u[i];
}

Eigen::VectorXd Plant::speeds(const SimTK::State& s) const {
  Eigen::VectorXd nu(numSpeeds());
  int k = 0;
  if (!fixedBase()) {
    const SimTK::MobilizedBody& p = matter().getMobilizedBody(impl_->platform);
    const double th = p.getOneQ(s, 0);
    nu[0] = std::cos(th) * p.getOneU(s, 1) + std::sin(th) * p.getOneU(s, 2);
    nu[1] = p.getOneU(s, 0);
    k = 2;
  }
  for (size_t j = 0; j < impl_->arm_joints.size(); ++j)
    nu[k + j] = matter().getMobilizedBody(impl_->arm_joints[j]).getOneU(s, 0);
  return nu;
}

Eigen::VectorXd Plant::nuDotFromUDot(const SimTK::State& s, const SimTK::Vector& udot) const {
  Eigen::VectorXd nd(numSpeeds());
  auto uix = [&](SimTK::MobilizedBodyIndex b) {
    return static_cast<int>(matter().getMobilizedBody(b).getFirstUIndex(s));
  };
  int k = 0;
  if (!fixedBase()) {
    const SimTK::MobilizedBody& p = matter().getMobilizedBody(impl_->platform);
    const double th = p.getOneQ(s, 0);
    const double c = std::cos(th), sn = std::sin(th);
    const int u0 = uix(impl_->platform);
    const double omega = p.getOneU(s, 0);
    const double v_lat = -sn * p.getOneU(s, 1) + c * p.getOneU(s, 2);
    nd[0] = c * udot[u0 + 1] + sn * udot[u0 + 2] + omega * v_lat;
    nd[1] = udot[u0];
    k = 2;
  }
  for (size_t j = 0; j < impl_->arm_joints.size(); ++j) nd[k + j] = udot[uix(impl_->arm_joints[j])];
  return nd;
}

SimTK::Vector Plant::speedMapDotTimesNu(const SimTK::State& s) const {
  SimTK::Vector sd(s.getNU(), 0.0);
  if (fixedBase()) return sd;
  const SimTK::MobilizedBody& p = matter().getMobilizedBody(impl_->platform);
  const int u0 = static_cast<int>(p.getFirstUIndex(s));
  const double th = p.getOneQ(s, 0);
  const Eigen::VectorXd nu = speeds(s);
  sd[u0 + 1] = -std::sin(th) * nu[1] * nu[0];
  sd[u0 + 2] = std::cos(th) * nu[1] * nu[0];
  return sd;
}

SimTK::Vector Plant::fullForcesFromNu(const SimTK::State& s, const Eigen::VectorXd& tau) const {
  SimTK::Vector f(s.getNU(), 0.0);
  auto uix = [&](SimTK::MobilizedBodyIndex b) {
    return static_cast<int>(matter().getMobilizedBody(b).getFirstUIndex(s));
  };
  int k = 0;
  if (!fixedBase()) {
    const double r = robot_.platform.wheel_radius;
    const double b = robot_.platform.track;
    f[uix(impl_->wheel_right)] = r * (0.5 * tau[0] + tau[1] / b);
    f[uix(impl_->wheel_left)] = r * (0.5 * tau[0] - tau[1] / b);
    k = 2;
  }
  for (size_t j = 0; j < impl_->arm_joints.size(); ++j) f[uix(impl_->arm_joints[j])] = tau[k + j];
  return f;
}

std::vector<int> Plant::currentIndices(const SimTK::State& s) const {
  const int start = s.getZStart() + s.getZStart(impl_->electrics->subsystem());
  std::vector<int> idx(numMotors());
  for (int k = 0; k < numMotors(); ++k) idx[k] = start + k;
  return idx;
}

const SimTK::Vector* Plant::dynamicsAccelerations(const SimTK::State& s) const {
  return impl_->armature ? impl_->armature->dynamicsAccelerations(s) : nullptr;
}

bool Plant::hasDynamicsAccelerations() const { return impl_->armature != nullptr; }

std::vector<int> Plant::ignorablePositions(const SimTK::State& s) const {
  std::vector<int> q;
  if (!fixedBase()) {
    // The planar mobilizer's q = (angle, x, y), translations in Ground.
    const int q0 = matter().getMobilizedBody(impl_->platform).getFirstQIndex(s);
    q.push_back(q0 + 1);
    q.push_back(q0 + 2);
  }
  for (const BuiltMotor& m : impl_->electrics->motors()) {
    if (m.rotor.isValid()) q.push_back(matter().getMobilizedBody(m.rotor).getFirstQIndex(s));
  }
  std::sort(q.begin(), q.end());
  return q;
}

Eigen::VectorXd Plant::saturateVoltages(const Eigen::VectorXd& u) const {
  CheckSize("voltages", u, numMotors());
  Eigen::VectorXd out = u;
  for (int k = 0; k < numMotors(); ++k) {
    const double lim = motors_[k].voltage_limit;
    if (!std::isnan(u[k])) out[k] = std::clamp(u[k], -lim, lim);
  }
  return out;
}

void Plant::setCurrents(SimTK::State& s, const Eigen::VectorXd& c) const {
  CheckSize("currents", c, numMotors());
  SimTK::Vector& z = impl_->electrics->updCurrents(s);
  for (int k = 0; k < numMotors(); ++k) z[k] = c[k];
}

Eigen::VectorXd Plant::currents(const SimTK::State& s) const {
  const SimTK::Vector& z = impl_->electrics->currents(s);
  Eigen::VectorXd c(numMotors());
  for (int k = 0; k < numMotors(); ++k) c[k] = z[k];
  return c;
}

void Plant::setHeldVoltages(SimTK::State& s, const Eigen::VectorXd& u) const {
  if (u.size() != numMotors()) {
    std::ostringstream os;
    os << "held voltages: expected " << numMotors() << " values, got " << u.size();
    throw InputError(os.str());
  }
  SimTK::Vector& h = impl_->electrics->updHeld(s);
  for (int k = 0; k < numMotors(); ++k) h[k] = u[k];
}

Eigen::VectorXd Plant::heldVoltages(const SimTK::State& s) const {
  const SimTK::Vector& h = impl_->electrics->held(s);
  Eigen::VectorXd u(numMotors());
  for (int k = 0; k < numMotors(); ++k) u[k] = h[k];
  return u;
}

Eigen::VectorXd Plant::appliedVoltages(const SimTK::State& s) const {
  system().realize(s, SimTK::Stage::Dynamics);
  const SimTK::Vector& a = impl_->electrics->applied(s);
  Eigen::VectorXd u(numMotors());
  for (int k = 0; k < numMotors(); ++k) u[k] = a[k];
  return u;
}

void Plant::setExternalForces(SimTK::State& s, const Eigen::VectorXd& tau) const {
  CheckSize("external forces tau_nu", tau, numSpeeds());
  system().realize(s, SimTK::Stage::Position);
  impl_->external.setAllMobilityForces(s, fullForcesFromNu(s, tau));
}

void Plant::lockArm(SimTK::State& s, bool locked) const {
  for (SimTK::MobilizedBodyIndex b : impl_->arm_joints) {
    const SimTK::MobilizedBody& mb = matter().getMobilizedBody(b);
    if (locked) {
      mb.lock(s, SimTK::Motion::Position);
    } else {
      mb.unlock(s);
    }
  }
}

namespace {
// Gravity as applied body forces (moment about the body origin, force), in G.
SimTK::Vector_<SimTK::SpatialVec> GravityBodyForces(const SimTK::SimbodyMatterSubsystem& matter,
                                                    const SimTK::State& s, double g) {
  SimTK::Vector_<SimTK::SpatialVec> F(matter.getNumBodies(),
                                      SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));
  for (SimTK::MobilizedBodyIndex b(1); b < matter.getNumBodies(); ++b) {
    const SimTK::MobilizedBody& mb = matter.getMobilizedBody(b);
    const SimTK::MassProperties& mp = mb.getBodyMassProperties(s);
    const SimTK::Vec3 force(0, 0, -g * mp.getMass());
    const SimTK::Vec3 r = mb.getBodyRotation(s) * mp.getMassCenter();
    F[b] = SimTK::SpatialVec(r % force, force);
  }
  return F;
}
}  // namespace

Eigen::VectorXd Plant::inverseDynamics(const SimTK::State& s, const Eigen::VectorXd& nudot) const {
  CheckSize("accelerations nudot", nudot, numSpeeds());
  system().realize(s, SimTK::Stage::Velocity);
  const Eigen::MatrixXd S = speedMap(s);
  const Eigen::VectorXd ud = S * nudot;
  SimTK::Vector udot = speedMapDotTimesNu(s);
  for (int i = 0; i < udot.size(); ++i) udot[i] += ud[i];
  SimTK::Vector residual;
  matter().calcResidualForceIgnoringConstraints(s, SimTK::Vector(s.getNU(), 0.0),
                                                GravityBodyForces(matter(), s, options_.gravity),
                                                udot, residual);
  Eigen::VectorXd r(residual.size());
  for (int i = 0; i < residual.size(); ++i) r[i] = residual[i];
  if (const ArmatureImpl* a = impl_->armature) a->addInverseDynamics(s, udot, &r);
  return S.transpose() * r;
}

Eigen::VectorXd Plant::biasForces(const SimTK::State& s) const {
  return inverseDynamics(s, Eigen::VectorXd::Zero(numSpeeds()));
}

Eigen::VectorXd Plant::gravityForces(const SimTK::State& s) const {
  SimTK::State rest = s;
  rest.updU() = 0.0;
  return inverseDynamics(rest, Eigen::VectorXd::Zero(numSpeeds()));
}

Eigen::MatrixXd Plant::massMatrix(const SimTK::State& s) const {
  system().realize(s, SimTK::Stage::Position);
  SimTK::Matrix M;
  matter().calcM(s, M);
  Eigen::MatrixXd Me(M.nrow(), M.ncol());
  for (int i = 0; i < M.nrow(); ++i)
    for (int j = 0; j < M.ncol(); ++j) Me(i, j) = M(i, j);
  if (const ArmatureImpl* a = impl_->armature) a->addMassMatrix(s, &Me);
  const Eigen::MatrixXd S = speedMap(s);
  Eigen::MatrixXd Mr = S.transpose() * Me * S;
  return 0.5 * (Mr + Mr.transpose());
}

Eigen::MatrixXd Plant::armMassMatrix(const SimTK::State& s) const {
  const int k = fixedBase() ? 0 : 2;
  return massMatrix(s).block(k, k, numArmJoints(), numArmJoints());
}

Eigen::MatrixXd Plant::armPlatformCoupling(const SimTK::State& s) const {
  if (fixedBase()) return Eigen::MatrixXd(0, 0);
  return massMatrix(s).block(2, 0, numArmJoints(), 2);
}

ReducedPlatformDynamics Plant::reducedPlatformDynamics(const SimTK::State& s) const {
  if (fixedBase()) {
    throw InputError("reducedPlatformDynamics: the plant has a fixed base (no platform motion)");
  }
  ReducedPlatformDynamics out;
  const Eigen::MatrixXd M = massMatrix(s);
  out.Mv_bar = M.block<2, 2>(0, 0);
  out.Rv_bar = M.block(0, 2, 2, numArmJoints());
  const Eigen::VectorXd h = biasForces(s);
  const Eigen::VectorXd g = gravityForces(s);
  out.gravity = g.head<2>();
  out.velocity_terms = (h - g).head<2>();
  const double r = robot_.platform.wheel_radius;
  const double b = robot_.platform.track;
  out.E << 1.0 / r, 1.0 / r, 0.5 * b / r, -0.5 * b / r;
  // Wheel friction mapped to nu: F_bar = -E tau_friction(wheels).
  const SimTK::MobilizedBody& wr = matter().getMobilizedBody(impl_->wheel_right);
  const SimTK::MobilizedBody& wl = matter().getMobilizedBody(impl_->wheel_left);
  const auto& fj = impl_->friction->joints();
  Eigen::Vector2d tw = Eigen::Vector2d::Zero();
  for (size_t k = 0; k < fj.size(); ++k) {
    if (fj[k].mobod == impl_->wheel_right)
      tw[0] = impl_->friction->jointForce(wr.getOneQ(s, 0), wr.getOneU(s, 0), static_cast<int>(k));
    if (fj[k].mobod == impl_->wheel_left)
      tw[1] = impl_->friction->jointForce(wl.getOneQ(s, 0), wl.getOneU(s, 0), static_cast<int>(k));
  }
  out.friction = -out.E * tw;
  return out;
}

Eigen::VectorXd Plant::actuatorForces(const SimTK::State& s) const {
  system().realize(s, SimTK::Stage::Velocity);
  SimTK::Vector f(s.getNU(), 0.0);
  const SimTK::Vector& I = impl_->electrics->currents(s);
  const auto& ms = impl_->electrics->motors();
  for (size_t k = 0; k < ms.size(); ++k) {
    const double tau_m = ms[k].params.torque_constant * I[static_cast<int>(k)];
    if (ms[k].rotor.isValid()) {
      matter().getMobilizedBody(ms[k].rotor).applyOneMobilityForce(s, 0, tau_m, f);
    } else {
      matter()
          .getMobilizedBody(ms[k].joint)
          .applyOneMobilityForce(s, 0, ms[k].params.gear_ratio * tau_m, f);
    }
  }
  const auto& fj = impl_->friction->joints();
  for (size_t k = 0; k < fj.size(); ++k) {
    const SimTK::MobilizedBody& mb = matter().getMobilizedBody(fj[k].mobod);
    mb.applyOneMobilityForce(
        s, 0, impl_->friction->jointForce(mb.getOneQ(s, 0), mb.getOneU(s, 0), static_cast<int>(k)),
        f);
  }
  Eigen::VectorXd fe(f.size());
  for (int i = 0; i < f.size(); ++i) fe[i] = f[i];
  return speedMap(s).transpose() * fe;
}

Eigen::VectorXd Plant::forwardDynamics(const SimTK::State& s) const {
  system().realize(s, SimTK::Stage::Dynamics);
  if (const SimTK::Vector* udot = dynamicsAccelerations(s)) return nuDotFromUDot(s, *udot);
  system().realize(s, SimTK::Stage::Acceleration);
  return nuDotFromUDot(s, s.getUDot());
}

EnergyReport Plant::energy(const SimTK::State& s) const {
  system().realize(s, SimTK::Stage::Dynamics);
  EnergyReport e;
  e.kinetic = system().calcKineticEnergy(s);
  if (const ArmatureImpl* a = impl_->armature) e.kinetic += a->kineticEnergy(s);
  e.potential = system().calcPotentialEnergy(s);
  const SimTK::Vector& I = impl_->electrics->currents(s);
  for (int k = 0; k < numMotors(); ++k) e.magnetic += 0.5 * motors_[k].inductance * I[k] * I[k];
  return e;
}

double Plant::constraintError(const SimTK::State& s) const {
  system().realize(s, SimTK::Stage::Velocity);
  const SimTK::Vector& uerr = s.getUErr();
  double m = 0.0;
  for (int i = 0; i < uerr.size(); ++i) m = std::max(m, std::abs(uerr[i]));
  const SimTK::Vector& qerr = s.getQErr();
  for (int i = 0; i < qerr.size(); ++i) m = std::max(m, std::abs(qerr[i]));
  return m;
}

double Plant::lateralAxleSpeed(const SimTK::State& s) const {
  if (fixedBase()) return 0.0;
  const SimTK::MobilizedBody& p = matter().getMobilizedBody(impl_->platform);
  const double th = p.getOneQ(s, 0);
  return -std::sin(th) * p.getOneU(s, 1) + std::cos(th) * p.getOneU(s, 2);
}

Eigen::Vector2d Plant::comPointVelocity(const SimTK::State& s) const {
  if (fixedBase()) return Eigen::Vector2d::Zero();
  const SimTK::MobilizedBody& p = matter().getMobilizedBody(impl_->platform);
  const double th = p.getOneQ(s, 0);
  const double d = robot_.link(robot_.platform.root_link).inertia.com.x();
  return Eigen::Vector2d(p.getOneU(s, 1) - d * std::sin(th) * p.getOneU(s, 0),
                         p.getOneU(s, 2) + d * std::cos(th) * p.getOneU(s, 0));
}

ZmpReport Plant::zmp(const SimTK::State& s) const {
  // The armature's and the gyrostat's element has the accelerations at
  // Stage::Dynamics already (dynamicsAccelerations): no second solve (as
  // forwardDynamics).
  system().realize(s, SimTK::Stage::Dynamics);
  if (const SimTK::Vector* udot = dynamicsAccelerations(s)) return zmpFromUDot(s, *udot);
  system().realize(s, SimTK::Stage::Acceleration);
  return zmpFromUDot(s, s.getUDot());
}

ZmpReport Plant::zmp(const SimTK::State& s, const Eigen::VectorXd& nudot) const {
  CheckSize("accelerations nudot", nudot, numSpeeds());
  system().realize(s, SimTK::Stage::Velocity);
  const Eigen::VectorXd ud = speedMap(s) * nudot;
  SimTK::Vector udot = speedMapDotTimesNu(s);
  for (int i = 0; i < udot.size(); ++i) udot[i] += ud[i];
  return zmpFromUDot(s, udot);
}

ZmpReport Plant::zmpFromUDot(const SimTK::State& s, const SimTK::Vector& udot) const {
  system().realize(s, SimTK::Stage::Velocity);
  SimTK::Vector_<SimTK::SpatialVec> A;
  matter().calcBodyAccelerationFromUDot(s, udot, A);
  const Eigen::Vector3d g(0, 0, -options_.gravity);
  Eigen::Vector3d F = Eigen::Vector3d::Zero();
  Eigen::Vector3d M = Eigen::Vector3d::Zero();  // about the world origin
  auto add = [&](double m, const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                 const Eigen::Matrix3d& I_G, const Eigen::Vector3d& w,
                 const Eigen::Vector3d& alpha) {
    F += m * (a - g);
    M += m * p.cross(a - g) + I_G * alpha + w.cross(I_G * w);
  };
  const bool fixed = fixedBase();
  for (SimTK::MobilizedBodyIndex b(1); b < matter().getNumBodies(); ++b) {
    if (fixed && !impl_->is_arm_body[b]) continue;
    const SimTK::MobilizedBody& mb = matter().getMobilizedBody(b);
    const SimTK::MassProperties& mp = mb.getBodyMassProperties(s);
    const double m = mp.getMass();
    const Eigen::Matrix3d R = ToEigen(mb.getBodyRotation(s).asMat33());
    const Eigen::Vector3d c_B = ToEigen(mp.getMassCenter());
    const Eigen::Matrix3d Io_B = ToEigen(mp.calcInertia());
    const Eigen::Matrix3d Ic_B =
        Io_B - m * (c_B.squaredNorm() * Eigen::Matrix3d::Identity() - c_B * c_B.transpose());
    const Eigen::Vector3d r = R * c_B;
    const Eigen::Vector3d w = ToEigen(mb.getBodyAngularVelocity(s));
    const Eigen::Vector3d alpha = ToEigen(A[b][0]);
    const Eigen::Vector3d a = ToEigen(A[b][1]) + alpha.cross(r) + w.cross(w.cross(r));
    add(m, ToEigen(mb.getBodyOriginLocation(s)) + r, a, R * Ic_B * R.transpose(), w, alpha);
  }
  // The gyrostat's rotors spin inside their carriers: the rate of their
  // spin momenta is part of the moment the robot needs (the rotor bodies
  // carry it in Simbody's bodies above).
  if (const ArmatureImpl* ar = impl_->armature) M += ToEigen(ar->spinMomentumRate(s, udot));
  ZmpReport out;
  std::vector<Eigen::Vector2d> local;
  SimTK::Transform X_GP;  // support frame in the world
  if (fixed) {
    // The arm on its base: the base link (merged into the welded platform)
    // is at rest and adds its weight.
    const Link& base = robot_.link(robot_.arm_base_link);
    const SimTK::Transform X_G_base =
        matter().getMobilizedBody(impl_->arm_base_body).getBodyTransform(s) * impl_->X_body_armbase;
    const Eigen::Vector3d p = ToEigen(X_G_base.p() + X_G_base.R() * ToVec3(base.inertia.com));
    add(base.inertia.mass, p, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero(),
        Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    local = robot_.arm_base_footprint;
    X_GP = X_G_base;
  } else {
    local = robot_.platform.caster_points;
    local.emplace_back(0.0, 0.5 * robot_.platform.track);
    local.emplace_back(0.0, -0.5 * robot_.platform.track);
    X_GP = matter().getMobilizedBody(impl_->platform).getBodyTransform(s);
  }
  const double z0 = X_GP.p()[2];
  const Eigen::Vector3d O(0, 0, z0);
  const Eigen::Vector3d Mo = M - O.cross(F);
  out.plane_height = z0;
  out.normal_force = F.z();
  out.zmp = Eigen::Vector2d(-Mo.y() / F.z(), Mo.x() / F.z());
  std::vector<Eigen::Vector2d> world;
  for (const Eigen::Vector2d& p : local) {
    const SimTK::Vec3 w = X_GP * SimTK::Vec3(p.x(), p.y(), 0.0);
    world.emplace_back(w[0], w[1]);
  }
  out.support_polygon = ConvexHull(world);
  out.stability_margin = SignedDistanceToConvexPolygon(out.support_polygon, out.zmp);
  return out;
}

}  // namespace mobman
