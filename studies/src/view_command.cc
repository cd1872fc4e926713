// `mobman view RUN_DIR`: writes replay.html for an existing navigate run
// (replay.h; docs/navigation.md, "Replay in a browser").
#include <iostream>
#include <memory>

#include "commands.h"
#include "mobman/model/errors.h"
#include "output.h"
#include "replay.h"

namespace mobman {

namespace {

struct ViewArgs {
  std::string run_dir;
  std::string out;
  std::string urdf;
  std::string actuation;
  bool force = false;
};

}  // namespace

void RegisterView(CLI::App& app) {
  auto a = std::make_shared<ViewArgs>();
  CLI::App* cmd = app.add_subcommand(
      "view",
      "Writes replay.html for a mobman navigate run directory: the run in 3-D in any browser, "
      "opened from the file system (three.js inlined; no network, no server).");
  cmd->add_option("RUN_DIR", a->run_dir, "the navigate run directory")->required();
  cmd->add_option("--out", a->out, "the page (default: RUN_DIR/replay.html)");
  cmd->add_option("--robot", a->urdf,
                  "URDF file of the run's robot (default: config.json's `robot`)");
  cmd->add_option("--actuation", a->actuation,
                  "its actuation file (default: config.json's `actuation` without --robot)");
  cmd->add_flag("--force", a->force, "overwrite an existing page");
  cmd->callback([a] {
    const std::string out = a->out.empty() ? a->run_dir + "/replay.html" : a->out;
    const std::string problem = ExistingOutputProblem(out, a->force, "--force");
    if (!problem.empty()) throw InputError("view: " + problem);
    WriteReplay(a->run_dir, out, a->urdf, a->actuation);
    std::cout << "view: wrote " << out << " (open it in a browser)" << std::endl;
  });
}

}  // namespace mobman
