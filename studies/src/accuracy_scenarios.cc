// The accuracy study's further scenarios (scenarios.names) and its own
// scenario drawn at random (--scenario-seed): where the model's hard parts
// are, a joint stop met at speed and the wheels near their voltage limit,
// and wherever a seed puts the arm (accuracy.h, docs/accuracy.md).
#include <algorithm>
#include <random>

#include "accuracy.h"
#include "mobman/model/errors.h"
#include "mobman/model/format.h"
#include "mobman/model/parametric_model.h"

namespace mobman {

namespace {

// The voltage limit of the motor driving `joint` [V].
double VoltageLimit(const RobotDescription& robot, const std::string& joint) {
  for (const Motor& m : robot.motors)
    if (m.joint == joint) return m.voltage_limit;
  throw InputError("accuracy: robot '" + robot.name + "' has no motor for joint '" + joint + "'");
}

// The arm part of q0 (x, y, theta, then the arm's joints).
std::vector<double> ArmStart(const AccuracyConfig& c) {
  return std::vector<double>(c.q0.begin() + std::min<std::ptrdiff_t>(3, c.q0.size()), c.q0.end());
}

// Only the adaptive sweep of the further scenario's integrators.
AccuracyConfig SweepOnly(AccuracyConfig s, const AccuracyConfig& c) {
  s.duration = c.scenario_duration;
  s.sample_interval = std::min(c.sample_interval, c.scenario_duration);
  s.adaptive = c.scenario_adaptive;
  s.fixed.clear();
  s.steps.clear();
  s.l_values.clear();
  s.rotor_models.clear();
  s.rotor_integrators.clear();
  s.scenario_names.clear();
  return s;
}

}  // namespace

const std::vector<std::pair<std::string, std::string>>& AccuracyScenarioNames() {
  static const std::vector<std::pair<std::string, std::string>> names = {
      {"arm_into_stop",
       "the shoulder and the elbow driven 0.3 rad past their upper limits: a fast move (the PD "
       "voltages saturated) ending in both joint stops; the platform at rest"},
      {"turn_near_saturation",
       "the wheels at 0.95 of their voltage limit in opposite directions: the platform turning on "
       "the spot near its top speed while the arm holds its start"},
  };
  return names;
}

AccuracyConfig AccuracyScenarioConfig(const AccuracyConfig& c, const std::string& name,
                                      const RobotDescription& robot) {
  AccuracyConfig s = SweepOnly(c, c);
  const ArmStructure arm = BuildArmStructure(robot);
  s.arm_goal = ArmStart(c);
  s.arm_goal.resize(size_t(arm.n()), 0.0);
  if (name == "arm_into_stop") {
    // The shoulder and the elbow (the second and third joints; the last on
    // a shorter arm) past their upper stops.
    for (int k : {1, 2}) {
      const int j = std::min(k, arm.n() - 1);
      s.arm_goal[size_t(j)] = arm.q_upper[j] + 0.3;
    }
    s.wheel_right_volts = s.wheel_left_volts = 0.0;
  } else if (name == "turn_near_saturation") {
    s.wheel_right_volts = 0.95 * VoltageLimit(robot, robot.platform.right_wheel_joint);
    s.wheel_left_volts = -0.95 * VoltageLimit(robot, robot.platform.left_wheel_joint);
  } else {
    std::string list;
    for (const auto& [n, what] : AccuracyScenarioNames()) list += (list.empty() ? "" : ", ") + n;
    throw InputError("Invalid option: accuracy.scenarios.names: unknown scenario '" + name +
                     "'; expected one of " + list);
  }
  return s;
}

AccuracyConfig DrawAccuracyScenario(const AccuracyConfig& c, unsigned seed,
                                    const RobotDescription& robot) {
  AccuracyConfig s = c;
  const ArmStructure arm = BuildArmStructure(robot);
  std::mt19937 rng(seed);
  s.arm_goal.assign(size_t(arm.n()), 0.0);
  for (int j = 0; j < arm.n(); ++j) {
    const double lo = arm.q_lower[j] + 0.1, hi = std::max(lo, arm.q_upper[j] - 0.1);
    s.arm_goal[size_t(j)] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  const double right = 0.9 * VoltageLimit(robot, robot.platform.right_wheel_joint);
  const double left = 0.9 * VoltageLimit(robot, robot.platform.left_wheel_joint);
  s.wheel_right_volts = std::uniform_real_distribution<double>(-right, right)(rng);
  s.wheel_left_volts = std::uniform_real_distribution<double>(-left, left)(rng);
  s.payload = std::uniform_real_distribution<double>(0.0, 1.2)(rng);
  return s;
}

size_t AccuracyRunCount(const AccuracyConfig& c, const RobotDescription& robot) {
  size_t n = AccuracyRunCount(c);
  for (const std::string& name : c.scenario_names)
    n += AccuracyRunCount(AccuracyScenarioConfig(c, name, robot));
  return n;
}

}  // namespace mobman
