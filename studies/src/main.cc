// mobman: high-fidelity simulation studies of mobile manipulators.
#include <CLI/CLI.hpp>
#include <iostream>

#include "commands.h"
#include "mobman/model/robot_description.h"
#include "output.h"

int main(int argc, char** argv) {
  CLI::App app{
      "mobman: high-fidelity simulation studies of mobile manipulators "
      "(Mbede et al., neuro-fuzzy navigation)",
      "mobman"};
  app.set_version_flag("--version", std::string("mobman ") + MOBMAN_VERSION);
  app.require_subcommand(1);
  mobman::RegisterPlantDemo(app);
  mobman::RegisterModelCommands(app);
  mobman::RegisterAccuracy(app);
  mobman::RegisterUub(app);
  mobman::RegisterIdentify(app);
  mobman::RegisterExcite(app);
  mobman::RegisterIdloop(app);
  mobman::RegisterFuzzy(app);
  mobman::RegisterPlan(app);
  mobman::RegisterNavigate(app);
  mobman::RegisterSweep(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const mobman::InputError& e) {
    std::cerr << "mobman: error: " << e.what() << "\n";
    return 2;
  } catch (const mobman::OutputError& e) {
    std::cerr << "mobman: error: results not written: " << e.what() << "\n";
    return 4;
  } catch (const std::exception& e) {
    std::cerr << "mobman: internal error: " << e.what() << "\n";
    return 3;
  }
  return mobman::CommandStatus();
}
