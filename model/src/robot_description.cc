// Loading and validation of the robot description (URDF + actuation YAML).
#include "mobman/model/robot_description.h"

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "mobman/model/input_limits.h"

namespace mobman {

namespace {

std::string Fmt(double v) {
  std::ostringstream os;
  os.precision(12);
  os << v;
  return os.str();
}

// Collects console_bridge output (urdfdom's diagnostics) instead of letting
// it reach stderr, so the user gets one message in mobman's words.
class CollectingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char* /*filename*/,
           int /*line*/) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) {
      if (!messages_.empty()) messages_ += "; ";
      messages_ += text;
    }
  }
  const std::string& messages() const { return messages_; }

 private:
  std::string messages_;
};

Eigen::Isometry3d ToIsometry(const urdf::Pose& p) {
  double qx, qy, qz, qw;
  p.rotation.getQuaternion(qx, qy, qz, qw);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
  X.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return X;
}

// Physical ranges of a robot's data, far beyond any robot a mobile
// manipulator study models but small enough that Simbody and the
// integrators compute with them (1e300 kg makes Simbody's mass matrix
// overflow): docs/reliability.md#input-limits.
constexpr double kMaxLinkMass = limits::kMaxMass;  // kg
constexpr double kMaxPrincipalMoment = 1e6;        // kg m^2
constexpr double kMaxLength = 1e3;                 // m: joint offsets, wheel radius, track

void CheckInertia(const std::string& where, const LinkInertia& in) {
  if (!std::isfinite(in.mass) || in.mass <= 0.0 || in.mass > kMaxLinkMass) {
    throw InputError(where + ": mass = " + Fmt(in.mass) +
                     ", expected a finite value > 0 and <= " + Fmt(kMaxLinkMass) + " kg");
  }
  if (!(in.com.cwiseAbs().maxCoeff() <= kMaxLength)) {
    throw InputError(where + ": centre of mass offset beyond " + Fmt(kMaxLength) + " m");
  }
  const Eigen::Matrix3d& I = in.inertia_com;
  if (!I.allFinite() || (I - I.transpose()).cwiseAbs().maxCoeff() > 1e-12) {
    throw InputError(where + ": inertia is not a finite symmetric matrix");
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I);
  const Eigen::Vector3d p = es.eigenvalues();  // ascending
  if (p(0) <= 0.0) {
    throw InputError(where + ": inertia has principal moment " + Fmt(p(0)) +
                     " kg m^2, expected every principal moment > 0");
  }
  if (p(2) > kMaxPrincipalMoment) {
    throw InputError(where + ": inertia has principal moment " + Fmt(p(2)) +
                     " kg m^2, expected at most " + Fmt(kMaxPrincipalMoment));
  }
  // Triangle inequality on the principal moments: I1 + I2 >= I3 (with a
  // relative slack of 1e-9 for values rounded in the file).
  if (p(0) + p(1) < p(2) * (1.0 - 1e-9)) {
    throw InputError(where + ": principal moments " + Fmt(p(0)) + ", " + Fmt(p(1)) + ", " +
                     Fmt(p(2)) +
                     " kg m^2 violate the triangle inequality (the two "
                     "smaller must sum to at least the largest)");
  }
}

// Joint names in the order of the file, with the line of each.
std::vector<std::pair<std::string, int>> JointOrder(const std::string& text) {
  TiXmlDocument doc;
  doc.Parse(text.c_str());
  std::vector<std::pair<std::string, int>> order;
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) return order;
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j != nullptr;
       j = j->NextSiblingElement("joint")) {
    const char* name = j->Attribute("name");
    if (name != nullptr) order.emplace_back(name, j->Row());
  }
  return order;
}

// Every <inertial> has a <mass value> that is a number, all of it: urdfdom
// reads "${m}" (an unexpanded xacro property), "4.97kg", "nan", "inf", ""
// or a missing <mass> as a massless link, silently.
void CheckInertialMasses(const std::string& text, const std::string& where) {
  TiXmlDocument doc;
  doc.Parse(text.c_str());
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) return;
  for (const TiXmlElement* l = robot->FirstChildElement("link"); l != nullptr;
       l = l->NextSiblingElement("link")) {
    const TiXmlElement* in = l->FirstChildElement("inertial");
    if (in == nullptr) continue;
    const char* name = l->Attribute("name");
    const std::string link = "link '" + std::string(name ? name : "?") + "'";
    const TiXmlElement* m = in->FirstChildElement("mass");
    const char* v = m ? m->Attribute("value") : nullptr;
    const std::string at = where + ", line " + std::to_string((m ? m : in)->Row()) + ": " + link;
    if (v == nullptr) {
      throw InputError(at + ": <inertial> without <mass value=\"...\"> (expected the mass in kg)");
    }
    char* end = nullptr;
    const double x = std::strtod(v, &end);
    while (end != nullptr && (*end == ' ' || *end == '\t' || *end == '\n' || *end == '\r')) ++end;
    if (end == v || end == nullptr || *end != '\0' || !std::isfinite(x)) {
      throw InputError(at + ": <mass value=\"" + std::string(v).substr(0, 40) +
                       "\"> is not a finite number (expected the mass in kg; an unexpanded "
                       "xacro property or a unit is not read)");
    }
  }
}

// The joints' parent -> child graph must have no cycle before urdfdom sees
// it: urdfdom links parents to children with shared pointers, so a cycle (a
// joint from a link to itself, a link with two parents, A -> B -> A) leaks
// the whole model even when it then refuses the file. Joints without both
// links are left to urdfdom's own messages.
void CheckJointCycles(const std::string& text, const std::string& where) {
  TiXmlDocument doc;
  doc.Parse(text.c_str());
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) return;
  long links = 0, joints = 0;
  for (const TiXmlElement* l = robot->FirstChildElement("link"); l;
       l = l->NextSiblingElement("link"))
    ++links;
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j;
       j = j->NextSiblingElement("joint"))
    ++joints;
  if (links > limits::kMaxRobotLinks || joints > limits::kMaxRobotLinks) {
    throw InputError(where + ": " + std::to_string(links) + " links and " + std::to_string(joints) +
                     " joints, more than the limit of " + std::to_string(limits::kMaxRobotLinks) +
                     " of each (docs/reliability.md#input-limits)");
  }
  std::map<std::string, std::string> parent_of;  // child link -> parent link
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j != nullptr;
       j = j->NextSiblingElement("joint")) {
    const TiXmlElement* p = j->FirstChildElement("parent");
    const TiXmlElement* c = j->FirstChildElement("child");
    const char* pl = p ? p->Attribute("link") : nullptr;
    const char* cl = c ? c->Attribute("link") : nullptr;
    if (pl == nullptr || cl == nullptr) continue;
    const char* name = j->Attribute("name");
    const std::string joint = name ? name : "?";
    if (std::string(pl) == cl) {
      throw InputError(where + ", line " + std::to_string(j->Row()) + ": joint '" + joint +
                       "' has link '" + cl +
                       "' as both its parent and its child; the links must form a tree");
    }
    if (!parent_of.emplace(cl, pl).second) {
      throw InputError(where + ", line " + std::to_string(j->Row()) + ": link '" + cl +
                       "' is the child of a second joint ('" + joint +
                       "'); the links must form a tree");
    }
  }
  // Each link is walked towards the root once (linear: walking from every
  // link to the root took 46 s for a chain of 20 000 links): a walk stops at
  // a link an earlier walk showed reaches the root, and a cycle is a walk
  // that meets its own path.
  enum : char { kOnPath = 1, kReachesRoot = 2 };
  std::map<std::string, char> state;
  for (const auto& [start, unused] : parent_of) {
    std::vector<std::string> path;
    std::string at = start;
    for (;;) {
      char& s = state[at];
      if (s == kReachesRoot) break;
      if (s == kOnPath) {
        throw InputError(where + ": the joints make a cycle through link '" + at +
                         "'; the links must form a tree");
      }
      s = kOnPath;
      path.push_back(at);
      const auto up = parent_of.find(at);
      if (up == parent_of.end()) break;
      at = up->second;
    }
    for (const std::string& link : path) state[link] = kReachesRoot;
  }
}

// --- YAML helpers: every read names the file and the key path. -------------

// TinyXML parses nested elements recursively: a file nested some 50000
// deep overflows the stack (a crash, not a message). A URDF is four deep;
// anything beyond kMaxXmlDepth is refused before the parser sees it.
constexpr int kMaxXmlDepth = 256;

void CheckXmlNesting(const std::string& text, const std::string& where) {
  int depth = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '<') continue;
    auto skip_to = [&](const char* end) {
      const size_t k = text.find(end, i);
      i = k == std::string::npos ? text.size() : k;
    };
    if (text.compare(i, 4, "<!--") == 0) {
      skip_to("-->");
    } else if (text.compare(i, 9, "<![CDATA[") == 0) {
      skip_to("]]>");
    } else if (text.compare(i, 2, "<?") == 0 || text.compare(i, 2, "<!") == 0) {
      skip_to(">");
    } else if (text.compare(i, 2, "</") == 0) {
      --depth;
      skip_to(">");
    } else {
      // A start tag: to its '>', quoted attribute values skipped.
      char quote = 0;
      size_t k = i + 1;
      for (; k < text.size(); ++k) {
        if (quote) {
          if (text[k] == quote) quote = 0;
        } else if (text[k] == '"' || text[k] == '\'') {
          quote = text[k];
        } else if (text[k] == '>') {
          break;
        }
      }
      if (k >= text.size() || text[k - 1] != '/') ++depth;
      if (depth > kMaxXmlDepth) {
        throw InputError(where + ": elements nested more than " + std::to_string(kMaxXmlDepth) +
                         " deep; not a URDF");
      }
      i = k;
    }
  }
}

class YamlReader {
 public:
  explicit YamlReader(std::string path) : path_(std::move(path)) {}

  YAML::Node Child(const YAML::Node& parent, const std::string& key,
                   const std::string& where) const {
    if (!parent.IsMap()) {
      throw InputError(Where(where) + ": expected a mapping");
    }
    YAML::Node n = parent[key];
    if (!n) throw InputError(Where(where + "." + key) + ": missing");
    return n;
  }

  double Number(const YAML::Node& parent, const std::string& key, const std::string& where) const {
    YAML::Node n = Child(parent, key, where);
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      throw InputError(Where(where + "." + key) + ": '" + Scalar(n) + "' is not a number");
    }
    if (!std::isfinite(v)) {
      throw InputError(Where(where + "." + key) + ": " + Scalar(n) + " is not finite");
    }
    return v;
  }

  double Positive(const YAML::Node& parent, const std::string& key, const std::string& where,
                  const char* unit) const {
    double v = Number(parent, key, where);
    if (v <= 0.0) {
      throw InputError(Where(where + "." + key) + " = " + Fmt(v) + ", expected > 0 " + unit);
    }
    return v;
  }

  double NonNegative(const YAML::Node& parent, const std::string& key, const std::string& where,
                     const char* unit) const {
    double v = Number(parent, key, where);
    if (v < 0.0) {
      throw InputError(Where(where + "." + key) + " = " + Fmt(v) + ", expected >= 0 " + unit);
    }
    return v;
  }

  std::string String(const YAML::Node& parent, const std::string& key,
                     const std::string& where) const {
    YAML::Node n = Child(parent, key, where);
    if (!n.IsScalar()) {
      throw InputError(Where(where + "." + key) + ": expected a string");
    }
    return n.as<std::string>();
  }

  std::vector<double> Vector(const YAML::Node& n, size_t size, const std::string& where) const {
    if (!n.IsSequence() || n.size() != size) {
      throw InputError(Where(where) + ": expected a list of " + std::to_string(size) + " numbers");
    }
    std::vector<double> out;
    for (size_t i = 0; i < size; ++i) {
      double v = 0.0;
      try {
        v = n[i].as<double>();
      } catch (const YAML::Exception&) {
        throw InputError(Where(where) + "[" + std::to_string(i) + "]: '" + Scalar(n[i]) +
                         "' is not a number");
      }
      if (!std::isfinite(v)) {
        throw InputError(Where(where) + "[" + std::to_string(i) + "]: not finite");
      }
      out.push_back(v);
    }
    return out;
  }

  std::vector<Eigen::Vector2d> Points(const YAML::Node& parent, const std::string& key,
                                      const std::string& where, size_t min_count) const {
    YAML::Node n = Child(parent, key, where);
    if (!n.IsSequence() || n.size() < min_count) {
      throw InputError(Where(where + "." + key) + ": expected a list of at least " +
                       std::to_string(min_count) + " [x, y] points");
    }
    std::vector<Eigen::Vector2d> pts;
    for (size_t i = 0; i < n.size(); ++i) {
      auto v = Vector(n[i], 2, where + "." + key + "[" + std::to_string(i) + "]");
      pts.emplace_back(v[0], v[1]);
    }
    return pts;
  }

  std::string Where(const std::string& key) const {
    return "actuation file '" + path_ + "': " + key;
  }

 private:
  static std::string Scalar(const YAML::Node& n) {
    return n.IsScalar() ? n.Scalar() : std::string("<not a scalar>");
  }
  std::string path_;
};

// The footprint of a link's collision box on the floor (its four lower
// corners in the link frame, x and y), empty without a box.
std::vector<Eigen::Vector2d> BoxFootprint(const Link& l) {
  std::vector<Eigen::Vector2d> pts;
  if (!l.has_box) return pts;
  const Eigen::Vector3d h = 0.5 * l.box_size;
  const double corners[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  for (const auto& sxy : corners) {
    const Eigen::Vector3d c = l.box_pose * Eigen::Vector3d(sxy[0] * h.x(), sxy[1] * h.y(), -h.z());
    pts.emplace_back(c.x(), c.y());
  }
  return pts;
}

// Wheels: continuous joints on the root link, axle through the platform
// origin, at height r_v and lateral offset +-b/2, axis +y (eq. 5).
void ValidatePlatform(const RobotDescription& robot, const std::string& urdf,
                      const std::string& act) {
  const PlatformGeometry& p = robot.platform;
  if (!(p.wheel_radius > 0.0) || !(p.track > 0.0) || !(p.wheel_radius <= kMaxLength) ||
      !(p.track <= kMaxLength)) {
    throw InputError(act + ": platform.wheel_radius and platform.track must be > 0 m and <= " +
                     Fmt(kMaxLength) + " m");
  }
  for (int side = 0; side < 2; ++side) {
    const std::string& jn = side == 0 ? p.left_wheel_joint : p.right_wheel_joint;
    const char* key = side == 0 ? "platform.left_wheel_joint" : "platform.right_wheel_joint";
    int ji = robot.jointIndex(jn);
    if (ji < 0) {
      throw InputError(act + ": " + key + " = '" + jn + "' is not a joint of the URDF");
    }
    const Joint& j = robot.joints[ji];
    if (j.type != JointType::kContinuous || j.parent != p.root_link) {
      throw InputError(urdf + ": wheel joint '" + jn +
                       "' must be a continuous joint whose parent is '" + p.root_link + "'");
    }
    const Eigen::Vector3d expect(0.0, (side == 0 ? 0.5 : -0.5) * p.track, p.wheel_radius);
    if ((j.origin.translation() - expect).norm() > 1e-6 ||
        (j.origin.linear() - Eigen::Matrix3d::Identity()).norm() > 1e-9 ||
        (j.axis - Eigen::Vector3d::UnitY()).norm() > 1e-9) {
      throw InputError(urdf + ": wheel joint '" + jn + "' origin must be xyz=\"0 " +
                       Fmt(expect.y()) + " " + Fmt(expect.z()) +
                       "\" rpy=\"0 0 0\" with axis \"0 1 0\" to agree with the "
                       "actuation file's wheel_radius and track");
    }
  }
}

}  // namespace

const Link& RobotDescription::link(const std::string& n) const {
  int i = linkIndex(n);
  if (i < 0) throw InputError("robot '" + name + "': no link named '" + n + "'");
  return links[i];
}

const Joint& RobotDescription::joint(const std::string& n) const {
  int i = jointIndex(n);
  if (i < 0) throw InputError("robot '" + name + "': no joint named '" + n + "'");
  return joints[i];
}

int RobotDescription::jointIndex(const std::string& n) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == n) return static_cast<int>(i);
  return -1;
}

int RobotDescription::linkIndex(const std::string& n) const {
  for (size_t i = 0; i < links.size(); ++i)
    if (links[i].name == n) return static_cast<int>(i);
  return -1;
}

const Motor& RobotDescription::motorFor(const std::string& joint_name) const {
  for (const Motor& m : motors)
    if (m.joint == joint_name) return m;
  throw InputError("robot '" + name + "': no motor drives joint '" + joint_name + "'");
}

const Motor* RobotDescription::findMotor(const std::string& joint_name) const {
  for (const Motor& m : motors)
    if (m.joint == joint_name) return &m;
  return nullptr;
}

double RobotDescription::gearRatio(const std::string& joint_name) const {
  if (!has_motors) return 1.0;
  return motorFor(joint_name).gear_ratio;
}

std::vector<std::string> RobotDescription::armJoints() const {
  std::vector<std::string> out;
  for (const Joint& j : joints) {
    if (j.type == JointType::kFixed) continue;
    if (j.name == platform.left_wheel_joint || j.name == platform.right_wheel_joint) continue;
    out.push_back(j.name);
  }
  return out;
}

void ValidateRobotDescription(const RobotDescription& robot) {
  const std::string urdf = "robot file '" + robot.urdf_path + "'";
  const std::string act = "actuation file '" + robot.actuation_path + "'";
  for (const Link& l : robot.links) {
    if ((robot.has_platform && l.name == robot.platform.root_link) || l.inertia.mass != 0.0 ||
        l.inertia.inertia_com.cwiseAbs().maxCoeff() != 0.0) {
      CheckInertia(urdf + ": link '" + l.name + "' <inertial>", l.inertia);
    }
  }
  if (robot.linkIndex(robot.platform.root_link) < 0) {
    throw InputError(act + ": platform.root_link = '" + robot.platform.root_link +
                     "' is not a link of the URDF");
  }
  // The links make one tree rooted at platform.root_link: no joint joins a
  // link to itself, no link is the child of two joints, and every link is
  // reached from the root (a cycle or a second tree is not). The plant
  // builds its bodies by walking this tree.
  std::map<std::string, std::string> parent_joint;
  for (const Joint& j : robot.joints) {
    if (robot.linkIndex(j.parent) < 0 || robot.linkIndex(j.child) < 0) {
      throw InputError(urdf + ": joint '" + j.name + "' connects unknown links");
    }
    if (j.parent == j.child) {
      throw InputError(urdf + ": joint '" + j.name + "' has link '" + j.child +
                       "' as both its parent and its child; the links must form a tree");
    }
    if (!parent_joint.emplace(j.child, j.name).second) {
      throw InputError(urdf + ": link '" + j.child + "' is the child of two joints ('" +
                       parent_joint[j.child] + "' and '" + j.name +
                       "'); the links must form a tree");
    }
    if (!(j.origin.translation().cwiseAbs().maxCoeff() <= kMaxLength)) {
      throw InputError(urdf + ": joint '" + j.name + "' <origin> is farther than " +
                       Fmt(kMaxLength) + " m from its parent");
    }
  }
  if (parent_joint.count(robot.platform.root_link)) {
    throw InputError(urdf + ": platform.root_link '" + robot.platform.root_link +
                     "' is the child of joint '" + parent_joint[robot.platform.root_link] +
                     "'; the root of the tree has no parent");
  }
  {
    // Breadth first from the root over a parent -> children index (linear:
    // scanning every joint for every link was quadratic in the links).
    std::multimap<std::string, std::string> children;
    for (const Joint& j : robot.joints) children.emplace(j.parent, j.child);
    std::vector<std::string> order = {robot.platform.root_link};
    std::set<std::string> reached(order.begin(), order.end());
    for (size_t k = 0; k < order.size(); ++k) {
      const auto [first, last] = children.equal_range(order[k]);
      for (auto it = first; it != last; ++it) {
        if (reached.insert(it->second).second) order.push_back(it->second);
      }
    }
    for (const Link& l : robot.links) {
      if (!reached.count(l.name)) {
        throw InputError(urdf + ": link '" + l.name + "' is not connected to platform.root_link '" +
                         robot.platform.root_link + "' (a joint cycle or a second tree)");
      }
    }
  }
  for (const Joint& j : robot.joints) {
    if (j.type == JointType::kFixed) continue;
    if (std::abs(j.axis.norm() - 1.0) > 1e-6) {
      throw InputError(urdf + ": joint '" + j.name + "' <axis> has length " + Fmt(j.axis.norm()) +
                       ", expected a unit vector");
    }
    if (j.type == JointType::kRevolute && !(j.lower < j.upper)) {
      throw InputError(urdf + ": joint '" + j.name + "' <limit lower=" + Fmt(j.lower) +
                       " upper=" + Fmt(j.upper) + ">, expected lower < upper");
    }
    int count = 0;
    for (const Motor& m : robot.motors) count += (m.joint == j.name);
    if (robot.has_motors && count != 1) {
      throw InputError(act + ": motors." + j.name + ": " +
                       (count == 0 ? "missing" : "given more than once") +
                       ", every movable joint of the URDF needs exactly one motor");
    }
  }
  for (const Motor& m : robot.motors) {
    int ji = robot.jointIndex(m.joint);
    if (ji < 0 || robot.joints[ji].type == JointType::kFixed) {
      throw InputError(act + ": motors." + m.joint + ": no movable joint of that name in the URDF");
    }
    const std::string w = act + ": motors." + m.joint + ".";
    auto positive = [&](double v, const char* field, const char* unit) {
      if (!std::isfinite(v) || v <= 0.0)
        throw InputError(w + field + " = " + Fmt(v) + ", expected > 0 " + unit);
    };
    auto nonneg = [&](double v, const char* field, const char* unit) {
      if (!std::isfinite(v) || v < 0.0)
        throw InputError(w + field + " = " + Fmt(v) + ", expected >= 0 " + unit);
    };
    positive(m.resistance, "resistance", "Ohm");
    positive(m.inductance, "inductance", "H");
    positive(m.torque_constant, "torque_constant", "N m/A");
    positive(m.back_emf_constant, "back_emf_constant", "V s/rad");
    positive(m.gear_ratio, "gear_ratio", "");
    positive(m.voltage_limit, "voltage_limit", "V");
    nonneg(m.rotor_inertia, "rotor_inertia", "kg m^2");
    nonneg(m.viscous_friction, "viscous_friction", "N m s/rad");
    nonneg(m.coulomb_friction, "coulomb_friction", "N m");
  }
  if (!robot.has_motors && !robot.motors.empty()) {
    throw InputError(act + ": motors given for a description marked as having none");
  }
  if (robot.has_platform) {
    ValidatePlatform(robot, urdf, act);
  } else {
    // A fixed-base arm is one serial chain: no link has two movable child
    // joints (links joined by fixed joints count as one body).
    std::function<void(const std::string&, std::vector<std::string>*)> movable_below =
        [&](const std::string& link, std::vector<std::string>* out) {
          for (const Joint& j : robot.joints) {
            if (j.parent != link) continue;
            if (j.type == JointType::kFixed) {
              movable_below(j.child, out);
            } else {
              out->push_back(j.name);
            }
          }
        };
    for (const Link& l : robot.links) {
      bool merged_into_parent = false;
      for (const Joint& j : robot.joints)
        merged_into_parent |= j.child == l.name && j.type == JointType::kFixed;
      if (merged_into_parent) continue;
      std::vector<std::string> below;
      movable_below(l.name, &below);
      if (below.size() > 1) {
        throw InputError(
            urdf + ": joints '" + below[0] + "' and '" + below[1] + "' both branch from link '" +
            l.name + "': a fixed-base arm (" +
            (robot.actuation_path.empty() ? "no actuation file" : "no platform section in " + act) +
            ") is one serial chain; a mobile base needs the actuation file's "
            "platform section");
      }
    }
  }
  if (!(robot.payload.mass >= 0.0) || !(robot.payload.mass <= kMaxLinkMass)) {
    throw InputError(act + ": payload.mass = " + Fmt(robot.payload.mass) +
                     ", expected >= 0 and <= " + Fmt(kMaxLinkMass) + " kg");
  }
  if (robot.linkIndex(robot.payload.link) < 0) {
    throw InputError(act + ": payload.link = '" + robot.payload.link +
                     "' is not a link of the URDF");
  }
  if (robot.linkIndex(robot.arm_base_link) < 0) {
    throw InputError(act + ": arm.base_link = '" + robot.arm_base_link +
                     "' is not a link of the URDF");
  }
  if (!(robot.coulomb_smoothing_speed > 0.0)) {
    throw InputError(act + ": friction.coulomb_smoothing_speed must be > 0 rad/s");
  }
}

RobotDescription LoadRobotDescription(const std::string& urdf_path,
                                      const std::string& actuation_path) {
  RobotDescription robot;
  robot.urdf_path = urdf_path;
  robot.actuation_path = actuation_path;
  const std::string urdf_where = "robot file '" + urdf_path + "'";

  // --- URDF ------------------------------------------------------------
  const std::string text = ReadInputFile(urdf_path, "robot file");
  CheckXmlNesting(text, urdf_where);
  CheckJointCycles(text, urdf_where);
  CheckInertialMasses(text, urdf_where);
  CollectingHandler handler;
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(text);
  console_bridge::restorePreviousOutputHandler();
  if (!model) {
    throw InputError(urdf_where + ": not a valid URDF" +
                     (handler.messages().empty() ? std::string() : ": " + handler.messages()));
  }
  // urdfdom links the tree with shared pointers from parent to child: a
  // joint from a link to itself (refused below) makes a cycle that would
  // never be freed. The links are unlinked when this function leaves.
  struct Unlink {
    urdf::ModelInterface* m;
    ~Unlink() {
      for (auto& kv : m->links_) {
        kv.second->child_links.clear();
        kv.second->child_joints.clear();
        kv.second->parent_joint.reset();
      }
    }
  } unlink{model.get()};
  robot.name = model->getName();

  std::vector<std::string> link_names;
  for (const auto& kv : model->links_) link_names.push_back(kv.first);
  for (const std::string& ln : link_names) {
    const auto& ul = model->links_.at(ln);
    Link l;
    l.name = ln;
    if (ul->inertial) {
      const auto& in = *ul->inertial;
      Eigen::Isometry3d X = ToIsometry(in.origin);
      l.inertia.mass = in.mass;
      l.inertia.com = X.translation();
      Eigen::Matrix3d I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      l.inertia.inertia_com = X.linear() * I * X.linear().transpose();
    }
    if (ul->collision && ul->collision->geometry &&
        ul->collision->geometry->type == urdf::Geometry::BOX) {
      auto box = std::static_pointer_cast<urdf::Box>(ul->collision->geometry);
      l.has_box = true;
      l.box_size = Eigen::Vector3d(box->dim.x, box->dim.y, box->dim.z);
      l.box_pose = ToIsometry(ul->collision->origin);
    } else if (ul->collision && ul->collision->geometry &&
               ul->collision->geometry->type == urdf::Geometry::CYLINDER) {
      auto c = std::static_pointer_cast<urdf::Cylinder>(ul->collision->geometry);
      if (!(c->radius > 0) || !(c->length > 0)) {
        throw InputError(urdf_where + ": link '" + ln +
                         "': collision cylinder needs a radius and a length > 0");
      }
      l.has_cylinder = true;
      l.cylinder_radius = c->radius;
      l.cylinder_length = c->length;
      l.cylinder_pose = ToIsometry(ul->collision->origin);
    }
    robot.links.push_back(l);
  }

  for (const auto& [jname, line] : JointOrder(text)) {
    auto it = model->joints_.find(jname);
    if (it == model->joints_.end()) continue;
    const auto& uj = *it->second;
    Joint j;
    j.name = jname;
    j.parent = uj.parent_link_name;
    j.child = uj.child_link_name;
    j.origin = ToIsometry(uj.parent_to_joint_origin_transform);
    j.axis = Eigen::Vector3d(uj.axis.x, uj.axis.y, uj.axis.z);
    const std::string where =
        urdf_where + ", line " + std::to_string(line) + ": joint '" + jname + "'";
    switch (uj.type) {
      case urdf::Joint::REVOLUTE:
        j.type = JointType::kRevolute;
        break;
      case urdf::Joint::CONTINUOUS:
        j.type = JointType::kContinuous;
        break;
      case urdf::Joint::FIXED:
        j.type = JointType::kFixed;
        break;
      default:
        throw InputError(where +
                         ": type is not supported (mobman takes "
                         "revolute, continuous and fixed joints)");
    }
    if (uj.limits) {
      j.lower = uj.limits->lower;
      j.upper = uj.limits->upper;
      j.velocity_limit = uj.limits->velocity;
      j.effort_limit = uj.limits->effort;
    }
    if (j.type != JointType::kFixed && j.axis.norm() > 0.0) {
      if (std::abs(j.axis.norm() - 1.0) > 1e-6) {
        throw InputError(where + ": <axis> has length " + Fmt(j.axis.norm()) +
                         ", expected a unit vector");
      }
    }
    robot.joints.push_back(j);
  }

  // The root of the link tree (urdfdom checked there is exactly one).
  const std::string root_link = model->getRoot() ? model->getRoot()->name : std::string();

  // --- actuation YAML --------------------------------------------------
  if (actuation_path.empty()) {
    // The URDF alone: a fixed-base arm without motors (a torque log needs
    // no actuation file).
    robot.has_platform = false;
    robot.has_motors = false;
    robot.platform.root_link = root_link;
    robot.arm_base_link = root_link;
    robot.payload.link = root_link;
    robot.arm_base_footprint = BoxFootprint(robot.link(root_link));
    ValidateRobotDescription(robot);
    return robot;
  }
  const std::string atext = ReadInputFile(actuation_path, "actuation file");
  YamlReader y(actuation_path);
  const YAML::Node root = LoadYaml(atext, "actuation file '" + actuation_path + "'");
  if (!root.IsMap()) {
    throw InputError("actuation file '" + actuation_path +
                     "': expected a mapping with keys motors and optionally platform, arm, "
                     "payload, friction, joint_stops");
  }
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    static const char* kKeys[] = {"platform", "arm",         "payload",    "motors",
                                  "friction", "joint_stops", "rotor_model"};
    if (std::find(std::begin(kKeys), std::end(kKeys), key) == std::end(kKeys)) {
      throw InputError(y.Where(key) +
                       ": unknown key (expected platform, arm, payload, motors, friction, "
                       "joint_stops, rotor_model)");
    }
  }
  if (root["rotor_model"]) {
    const YAML::Node rn = root["rotor_model"];
    const std::string rm = rn.IsScalar() ? rn.as<std::string>() : std::string("(not a string)");
    if (!ParseRotorModel(rm, &robot.rotor_model)) {
      throw InputError(y.Where("rotor_model") + " = '" + rm +
                       "': expected bodies (rotor bodies geared to their joints), armature "
                       "(N^2 J_m on the joint's diagonal of the mass matrix) or gyrostat (the "
                       "rotors' inertia in their carriers and their spin as internal angular "
                       "momentum)");
    }
  }
  double d = 0.0;
  if (YAML::Node pn = root["platform"]) {
    robot.platform.root_link = y.String(pn, "root_link", "platform");
    robot.platform.left_wheel_joint = y.String(pn, "left_wheel_joint", "platform");
    robot.platform.right_wheel_joint = y.String(pn, "right_wheel_joint", "platform");
    robot.platform.wheel_radius = y.Positive(pn, "wheel_radius", "platform", "m");
    robot.platform.track = y.Positive(pn, "track", "platform", "m");
    d = y.Number(pn, "com_offset", "platform");
    robot.platform.caster_points = y.Points(pn, "caster_points", "platform", 1);
  } else {
    robot.has_platform = false;  // a fixed-base arm
    robot.platform.root_link = root_link;
  }

  if (YAML::Node an = root["arm"]) {
    robot.arm_base_link = y.String(an, "base_link", "arm");
    if (robot.has_platform || an["base_footprint"]) {
      robot.arm_base_footprint = y.Points(an, "base_footprint", "arm", 3);
    }
  } else if (robot.has_platform) {
    y.Child(root, "arm", "");  // throws: missing
  } else {
    robot.arm_base_link = root_link;
  }
  if (!robot.has_platform && robot.arm_base_footprint.empty() &&
      robot.linkIndex(robot.arm_base_link) >= 0) {
    robot.arm_base_footprint = BoxFootprint(robot.link(robot.arm_base_link));
  }

  if (YAML::Node payload = root["payload"]) {
    robot.payload.link = y.String(payload, "link", "payload");
    auto pos = y.Vector(y.Child(payload, "position", "payload"), 3, "payload.position");
    robot.payload.position = Eigen::Vector3d(pos[0], pos[1], pos[2]);
    robot.payload.mass = y.NonNegative(payload, "mass", "payload", "kg");
  } else if (robot.has_platform) {
    y.Child(root, "payload", "");  // throws: missing
  } else {
    robot.payload.link = robot.arm_base_link;  // no payload
  }

  if (YAML::Node fr = root["friction"]) {
    robot.coulomb_smoothing_speed = y.Positive(fr, "coulomb_smoothing_speed", "friction", "rad/s");
  }
  if (YAML::Node js = root["joint_stops"]) {
    robot.joint_stop_stiffness = y.Positive(js, "stiffness", "joint_stops", "N m/rad");
    robot.joint_stop_damping = y.NonNegative(js, "damping", "joint_stops", "s/rad");
  }

  YAML::Node mn = y.Child(root, "motors", "");
  if (!mn.IsMap()) throw InputError(y.Where("motors") + ": expected a mapping of joint names");
  for (const auto& kv : mn) {
    const std::string jn = kv.first.as<std::string>();
    const std::string w = "motors." + jn;
    int ji = robot.jointIndex(jn);
    if (ji < 0 || robot.joints[ji].type == JointType::kFixed) {
      throw InputError(y.Where(w) + ": no movable joint named '" + jn + "' in robot file '" +
                       urdf_path + "'");
    }
    Motor m;
    m.joint = jn;
    m.resistance = y.Positive(kv.second, "resistance", w, "Ohm");
    m.inductance = y.Positive(kv.second, "inductance", w, "H");
    m.torque_constant = y.Positive(kv.second, "torque_constant", w, "N m/A");
    m.back_emf_constant = y.Positive(kv.second, "back_emf_constant", w, "V s/rad");
    m.gear_ratio = y.Positive(kv.second, "gear_ratio", w, "");
    m.rotor_inertia = y.NonNegative(kv.second, "rotor_inertia", w, "kg m^2");
    m.viscous_friction = y.NonNegative(kv.second, "viscous_friction", w, "N m s/rad");
    m.coulomb_friction = y.NonNegative(kv.second, "coulomb_friction", w, "N m");
    m.voltage_limit = y.Positive(kv.second, "voltage_limit", w, "V");
    robot.motors.push_back(m);
  }
  // Motors in joint order.
  std::vector<Motor> ordered;
  for (const Joint& j : robot.joints) {
    for (const Motor& m : robot.motors)
      if (m.joint == j.name) ordered.push_back(m);
  }
  if (ordered.size() == robot.motors.size()) robot.motors = ordered;

  ValidateRobotDescription(robot);

  // d of eq. (5) must agree with the platform link's centre of mass.
  if (robot.has_platform) {
    const Link& pl = robot.link(robot.platform.root_link);
    if (std::abs(pl.inertia.com.x() - d) > 1e-3 || std::abs(pl.inertia.com.y()) > 1e-3) {
      throw InputError(y.Where("platform.com_offset") + " = " + Fmt(d) +
                       " m disagrees with the centre of mass of link '" + pl.name + "' in '" +
                       urdf_path + "' (x = " + Fmt(pl.inertia.com.x()) +
                       ", y = " + Fmt(pl.inertia.com.y()) +
                       " m); expected them to agree within 1 mm, with y = 0");
    }
  }
  return robot;
}

const char* RotorModelName(RotorModel m) {
  switch (m) {
    case RotorModel::kArmature:
      return "armature";
    case RotorModel::kGyrostat:
      return "gyrostat";
    case RotorModel::kBodies:
      break;
  }
  return "bodies";
}

bool ParseRotorModel(const std::string& name, RotorModel* model) {
  for (RotorModel m : {RotorModel::kBodies, RotorModel::kArmature, RotorModel::kGyrostat}) {
    if (name == RotorModelName(m)) {
      *model = m;
      return true;
    }
  }
  return false;
}

std::string DefaultUrdfPath() { return DataDirectory() + "/robots/rv_m1_platform.urdf"; }
std::string DefaultActuationPath() { return DataDirectory() + "/robots/rv_m1_actuation.yaml"; }

}  // namespace mobman
