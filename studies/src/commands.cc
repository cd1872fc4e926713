// Shared helpers of the sub-commands.
#include "commands.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "mobman/model/input_limits.h"
#include "mobman/model/robot_description.h"

namespace mobman {

void RobotFiles::add(CLI::App& cmd) {
  cmd.add_option("--robot", urdf, "URDF file of the robot (default: the shipped RV-M1 platform)");
  cmd.add_option("--actuation", actuation,
                 "actuation file (YAML: motors, gears, friction, platform geometry; default: "
                 "the shipped one with the shipped robot, none with --robot: a fixed-base arm "
                 "without motors, which only identify takes)");
}

std::string RobotFiles::urdfPath() const { return urdf.empty() ? DefaultUrdfPath() : urdf; }
std::string RobotFiles::actuationPath() const {
  // --robot without --actuation: the URDF alone (a fixed-base arm without
  // motors); the shipped actuation file belongs to the shipped robot.
  if (actuation.empty()) return urdf.empty() ? DefaultActuationPath() : std::string();
  return actuation;
}

void RequirePlatform(const RobotDescription& robot, const std::string& command) {
  if (robot.has_platform) return;
  throw InputError("robot file '" + robot.urdf_path + "': a fixed-base arm (" +
                   (robot.actuation_path.empty()
                        ? std::string("no actuation file")
                        : "no platform section in actuation file '" + robot.actuation_path + "'") +
                   "); mobman " + command +
                   " drives a mobile base, give an actuation file with "
                   "a platform section");
}

void CheckValueCount(const std::string& what, size_t got, const std::vector<std::string>& names) {
  if (got == names.size()) return;
  std::string list;
  for (size_t i = 0; i < names.size(); ++i) list += (i ? ", " : "") + names[i];
  throw InputError(what + ": expected " + std::to_string(names.size()) + " values (" + list +
                   "), got " + std::to_string(got));
}

std::vector<double> ParseNumberList(const std::string& option, const std::string& text) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const size_t b = item.find_first_not_of(" \t");
    const size_t e = item.find_last_not_of(" \t");
    const std::string t = b == std::string::npos ? "" : item.substr(b, e - b + 1);
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (t.empty() || end == nullptr || *end != '\0' || !std::isfinite(v)) {
      throw InputError(option + ": '" + t + "' (item " + std::to_string(out.size() + 1) +
                       ") is not a finite number; expected comma-separated numbers");
    }
    out.push_back(v);
  }
  if (!text.empty() && text.back() == ',') {
    throw InputError(option + ": trailing comma; expected comma-separated numbers");
  }
  return out;
}

CLI::Validator FinitePositive() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || !std::isfinite(v) || !(v > 0.0)) {
          return "'" + text + "' is not a finite number > 0";
        }
        return "";
      },
      "FINITE > 0");
}

CLI::Validator FiniteNonNegative() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || !std::isfinite(v) || !(v >= 0.0)) {
          return "'" + text + "' is not a finite number >= 0";
        }
        return "";
      },
      "FINITE >= 0");
}

CLI::Validator Count(long lo, long hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        char* end = nullptr;
        errno = 0;
        const long long v = std::strtoll(text.c_str(), &end, 10);
        if (text.empty() || *end != '\0' || errno == ERANGE || v < lo || v > hi) {
          return "'" + text + "' is not an integer from " + std::to_string(lo) + " to " +
                 std::to_string(hi) + " (docs/reliability.md#input-limits)";
        }
        return "";
      },
      "INT in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

CLI::Validator Seed() { return Count(0, 2147483647); }

int& CommandStatus() {
  static int status = 0;
  return status;
}

}  // namespace mobman
