// mobman: high-fidelity simulation studies of mobile manipulators.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "commands.h"
#include "mobman/model/robot_description.h"

namespace mobman {

void RobotFiles::add(CLI::App& cmd) {
  cmd.add_option("--robot", urdf, "URDF file of the robot (default: the shipped RV-M1 platform)");
  cmd.add_option("--actuation", actuation,
                 "actuation file (YAML: motors, gears, friction, platform geometry; default: "
                 "the shipped one)");
}

std::string RobotFiles::urdfPath() const { return urdf.empty() ? DefaultUrdfPath() : urdf; }
std::string RobotFiles::actuationPath() const {
  return actuation.empty() ? DefaultActuationPath() : actuation;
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

int& CommandStatus() {
  static int status = 0;
  return status;
}

}  // namespace mobman

int main(int argc, char** argv) {
  CLI::App app{
      "mobman: high-fidelity simulation studies of mobile manipulators "
      "(Mbede et al., neuro-fuzzy navigation)",
      "mobman"};
  app.set_version_flag("--version", std::string("mobman ") + MOBMAN_VERSION);
  app.require_subcommand(1);
  mobman::RegisterPlantDemo(app);
  mobman::RegisterModelCommands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const mobman::InputError& e) {
    std::cerr << "mobman: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "mobman: internal error: " << e.what() << "\n";
    return 3;
  }
  return mobman::CommandStatus();
}
