// Sub-commands of the mobman program. Each Register* adds its options and a
// callback to the CLI11 application; callbacks throw InputError for bad
// input, which main() reports as one line with exit status 2.
#ifndef MOBMAN_STUDIES_COMMANDS_H_
#define MOBMAN_STUDIES_COMMANDS_H_

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "mobman/model/robot_description.h"

namespace mobman {

/// Options naming the robot files, shared by the commands.
struct RobotFiles {
  std::string urdf;       ///< empty: the shipped RV-M1 platform
  std::string actuation;  ///< empty: the shipped actuation file
  void add(CLI::App& cmd);
  std::string urdfPath() const;
  std::string actuationPath() const;
};

/// Throws InputError unless the robot has a platform (the actuation file's
/// `platform` section): `command` drives the mobile base.
void RequirePlatform(const RobotDescription& robot, const std::string& command);

/// Throws InputError "<what>: expected N values (name, ...), got M" unless a
/// vector given for `names` has one value per name (`got` of them).
void CheckValueCount(const std::string& what, size_t got, const std::vector<std::string>& names);

/// Parses "v1,v2,..." into numbers; throws InputError naming `option`.
std::vector<double> ParseNumberList(const std::string& option, const std::string& text);

/// Reads and validates an idloop configuration as `mobman idloop` does
/// before it runs; throws InputError naming the file and the key.
void CheckIdloopConfig(const std::string& path);

void RegisterPlantDemo(CLI::App& app);
void RegisterModelCommands(CLI::App& app);
void RegisterAccuracy(CLI::App& app);
void RegisterUub(CLI::App& app);
void RegisterIdentify(CLI::App& app);
void RegisterExcite(CLI::App& app);
void RegisterIdloop(CLI::App& app);
void RegisterFuzzy(CLI::App& app);
void RegisterPlan(CLI::App& app);
void RegisterNavigate(CLI::App& app);
void RegisterSweep(CLI::App& app);
void RegisterView(CLI::App& app);

/// Option checks run while the command line is parsed, so a bad value is a
/// parse error (one line, exit 2) before anything runs, and an override is
/// never replaced by a default. FinitePositive: a finite number > 0;
/// FiniteNonNegative: >= 0.
/// Count(lo, hi): an integer in [lo, hi] (the limits of
/// `docs/reliability.md#input-limits`). Seed: an integer >= 0.
CLI::Validator FinitePositive();
CLI::Validator FiniteNonNegative();
CLI::Validator Count(long lo, long hi);
CLI::Validator Seed();

/// Exit status of the command that ran (set by the callbacks).
int& CommandStatus();

}  // namespace mobman

#endif  // MOBMAN_STUDIES_COMMANDS_H_
