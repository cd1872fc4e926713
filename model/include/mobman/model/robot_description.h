// Robot description of a mobile manipulator: kinematics and inertias from a
// URDF file, and what URDF cannot say (DC-motor electrics, gearing, friction,
// platform geometry, payload) from an actuation file in YAML.
//
// Paper: J. B. Mbede et al., "Intelligent mobile manipulator navigation using
// adaptive neuro-fuzzy systems" (referred to as "the paper" in mobman).
// The motor constants are those of eqs. (3)-(4); the platform geometry (wheel
// radius r_v, track b, centre-of-mass offset d) is that of eq. (5).
//
// Every value is in SI units. Frames follow URDF: each link has a frame, a
// joint's origin is the pose of the joint frame (= child link frame at q = 0)
// in the parent link frame.
#ifndef MOBMAN_MODEL_ROBOT_DESCRIPTION_H_
#define MOBMAN_MODEL_ROBOT_DESCRIPTION_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "mobman/model/data_directory.h"
#include "mobman/model/errors.h"
#include "mobman/model/format.h"

namespace mobman {

/// Mass properties of one rigid link, in its own frame.
struct LinkInertia {
  double mass = 0.0;                                      ///< kg, > 0 for a body
  Eigen::Vector3d com = Eigen::Vector3d::Zero();          ///< m, in link frame
  Eigen::Matrix3d inertia_com = Eigen::Matrix3d::Zero();  ///< kg m^2, about com, link axes
};

/// A rigid link of the robot with its inertia and geometry.
struct Link {
  std::string name;
  LinkInertia inertia;
  /// Box collision geometry of the link, if the URDF gives one (size in m,
  /// pose in link frame). The platform's box is its footprint.
  bool has_box = false;
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();
  Eigen::Isometry3d box_pose = Eigen::Isometry3d::Identity();
  /// Cylinder collision geometry of the link, if the URDF gives one instead
  /// of a box (radius and length in m; its axis is the pose's z, the pose in
  /// the link frame). For drawing (replay.html); the mass properties are
  /// the URDF's `inertial` element's, whatever the geometry.
  bool has_cylinder = false;
  double cylinder_radius = 0.0;  ///< [m]
  double cylinder_length = 0.0;  ///< [m]
  /// The cylinder's centre and axis (z) in the link frame.
  Eigen::Isometry3d cylinder_pose = Eigen::Isometry3d::Identity();
};

enum class JointType { kRevolute, kContinuous, kFixed };

/// A joint of the robot between two links, with its axis and limits.
struct Joint {
  std::string name;
  JointType type = JointType::kFixed;
  std::string parent;                                        ///< parent link name
  std::string child;                                         ///< child link name
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  ///< X_parent_joint
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();           ///< unit, in joint frame
  double lower = 0.0;                                        ///< rad, revolute only
  double upper = 0.0;                                        ///< rad, revolute only
  double velocity_limit = 0.0;  ///< rad/s, maximum joint speed (0: none given)
  double effort_limit = 0.0;    ///< N m (0: none given)
};

/// One DC motor with its gear, driving one joint (eqs. 3-4 of the paper).
struct Motor {
  std::string joint;               ///< name of the driven URDF joint
  double resistance = 0.0;         ///< r, armature resistance [Ohm], > 0
  double inductance = 0.0;         ///< L, armature inductance [H], > 0
  double torque_constant = 0.0;    ///< K_T, motor side [N m/A], > 0
  double back_emf_constant = 0.0;  ///< K_e, motor side [V s/rad], > 0
  double gear_ratio = 1.0;         ///< N, motor speed / joint speed, > 0
  double rotor_inertia = 0.0;      ///< J_m, rotor about its axis [kg m^2], >= 0
  double viscous_friction = 0.0;   ///< joint side [N m s/rad], >= 0
  double coulomb_friction = 0.0;   ///< joint side [N m], >= 0
  double voltage_limit = 0.0;      ///< |u| saturates at this [V], > 0
};

/// The differential-drive platform (eq. 5 and Table 2).
struct PlatformGeometry {
  std::string root_link;          ///< the link that rolls on the floor
  std::string left_wheel_joint;   ///< wheel at +y of the platform frame
  std::string right_wheel_joint;  ///< wheel at -y of the platform frame
  double wheel_radius = 0.0;      ///< r_v [m]
  double track = 0.0;             ///< b, distance between the wheels [m]
  /// Contact points of the passive casters in the platform frame (x, y) [m];
  /// with the two wheel contacts they span the support polygon.
  std::vector<Eigen::Vector2d> caster_points;
};

/// How the plant carries the motors' rotors (actuation file key `rotor_model`).
enum class RotorModel {
  /// A rotor body per motor on the joint's parent, geared to the joint by a
  /// constraint: reflected inertia N^2 J_m and the rotor's gyroscopic and
  /// angular-momentum couplings.
  kBodies,
  /// No rotor bodies: N^2 J_m added to the joint's diagonal of the mass
  /// matrix only (MuJoCo's `armature`); the rotor's own angular momentum
  /// J_m N qdot and its coupling with the parent's rotation are neglected.
  kArmature,
  /// No rotor bodies, the same dynamics as kBodies: each rotor's mass and
  /// inertia are lumped into its carrier (the joint's parent, which holds
  /// the stator), and its spin relative to the carrier, N qdot, is kept as
  /// an internal angular momentum J_m N qdot along the joint axis (a
  /// gyrostat): N^2 J_m on the joint's diagonal, the coupling N J_m with the
  /// carrier's rotation and the gyroscopic torque on the carrier. One
  /// mobility and one constraint row fewer per motor than kBodies. The
  /// default.
  kGyrostat,
};

/// "bodies", "armature" or "gyrostat".
const char* RotorModelName(RotorModel m);
/// The rotor model of a name RotorModelName gives; false for any other name.
bool ParseRotorModel(const std::string& name, RotorModel* model);

/// Optional point mass at the hand (Table 1: at most 1.2 kg including hand).
struct Payload {
  std::string link;                                    ///< link that carries it
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< m, in that link frame
  double mass = 0.0;                                   ///< kg, >= 0
};

/// A mobile manipulator (a tree of links rooted at the platform) or a
/// fixed-base arm (a serial chain rooted at the URDF's root link, welded to
/// the ground: no `platform` section in the actuation file, or no actuation
/// file at all).
struct RobotDescription {
  std::string name;
  std::string urdf_path;
  std::string actuation_path;  ///< empty: no actuation file (no motors, a fixed base)
  /// The actuation file has a `platform` section: a differential-drive
  /// base. False: a fixed-base arm; `platform.root_link` is then the URDF's
  /// root link and the wheel joints are empty.
  bool has_platform = true;
  /// An actuation file gave a motor for every movable joint. False: no
  /// actuation file (a torque log needs none); `motors` is empty, gear
  /// ratios are 1, rotor inertia and friction 0, and the plant, which
  /// simulates the motors of eqs. (3)-(4), refuses the description.
  bool has_motors = true;
  std::vector<Link> links;
  std::vector<Joint> joints;  ///< in the order they appear in the URDF file
  std::vector<Motor> motors;  ///< one per movable joint, in joint order
  PlatformGeometry platform;
  Payload payload;
  /// Support polygon of the arm alone on its base, in the arm-base link
  /// frame (used when the platform is welded to the ground) [m].
  std::string arm_base_link;
  std::vector<Eigen::Vector2d> arm_base_footprint;
  /// Speed scale of the smooth Coulomb friction tanh(qdot / s) [rad/s].
  double coulomb_smoothing_speed = 0.01;
  /// Joint-stop model: stiffness [N m/rad] and Hunt-Crossley damping [s/rad].
  double joint_stop_stiffness = 2000.0;
  double joint_stop_damping = 1.0;
  /// How the plant builds the rotors (docs/model.md, "Rotor models").
  RotorModel rotor_model = RotorModel::kGyrostat;

  const Link& link(const std::string& name) const;
  const Joint& joint(const std::string& name) const;
  int jointIndex(const std::string& name) const;  ///< -1 if absent
  int linkIndex(const std::string& name) const;   ///< -1 if absent
  const Motor& motorFor(const std::string& joint_name) const;
  /// The motor of a joint, nullptr if the description has none for it.
  const Motor* findMotor(const std::string& joint_name) const;
  /// N of the joint's motor, 1 without motors (a joint-side torque).
  double gearRatio(const std::string& joint_name) const;
  /// Names of the arm's movable joints, in URDF order (the wheel joints excluded).
  std::vector<std::string> armJoints() const;
};

/// Reads a URDF and an actuation YAML file and validates them together.
/// `actuation_path` empty: the URDF alone, a fixed-base arm without motors.
/// The actuation file's `platform` section is optional (none: a fixed base),
/// and so are `arm` (base_link: the root link; base_footprint: the base
/// link's collision box) and `payload` when it has none.
/// Throws InputError naming the file, element, value and expectation for a
/// missing or malformed file, an unknown or missing joint, a non-positive
/// mass, resistance or inductance, an inertia that is not positive definite
/// or violates the triangle inequality, and so on.
RobotDescription LoadRobotDescription(const std::string& urdf_path,
                                      const std::string& actuation_path);

/// Checks a description built in code (the same checks as the loader).
void ValidateRobotDescription(const RobotDescription& robot);

/// The robot shipped with mobman: RV-M1 arm on a differential-drive platform
/// (robots/ of DataDirectory()).
std::string DefaultUrdfPath();
std::string DefaultActuationPath();

}  // namespace mobman

#endif  // MOBMAN_MODEL_ROBOT_DESCRIPTION_H_
