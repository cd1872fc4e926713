// mobman: high-fidelity simulation studies of mobile manipulators.
#include <SimTKcommon/internal/Exception.h>
#include <pthread.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <new>
#include <string>

#include "commands.h"
#include "mobman/model/data_directory.h"
#include "mobman/model/errors.h"
#include "mobman/model/format.h"
#include "output.h"
#include "provenance.h"

namespace {

// A message as one line on the terminal: control characters (a file's
// content echoed in a message may hold escape sequences or line breaks) are
// printed as \xNN, so a message can neither span lines nor drive the
// terminal. UTF-8 text stays as it is, except its C1 controls (U+0080-009F)
// and the bytes that are not UTF-8 (a path's 0xFF).
std::string Printable(const std::string& text) {
  std::string out;
  size_t bad = mobman::InvalidUtf8At(text);
  for (size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (i == bad) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", c);
      out += buf;
      const size_t next = mobman::InvalidUtf8At(text.substr(i + 1));
      bad = next == std::string::npos ? next : i + 1 + next;
      continue;
    }
    const bool c1 = c == 0xC2 && i + 1 < text.size() &&
                    static_cast<unsigned char>(text[i + 1]) >= 0x80 &&
                    static_cast<unsigned char>(text[i + 1]) <= 0x9F;
    if (c < 0x20 || c == 0x7F || c1) {
      const unsigned char shown = c1 ? static_cast<unsigned char>(text[++i]) : c;
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", shown);
      out += buf;
    } else {
      out += text[i];
    }
  }
  return out;
}

int Fail(int status, const std::string& kind, const std::string& what) {
  std::cerr << "mobman: " << kind << Printable(what) << "\n";
  return status;
}

int Main(int argc, char** argv) {
  CLI::App app{
      "mobman: high-fidelity simulation studies of mobile manipulators "
      "(Mbede et al., neuro-fuzzy navigation)",
      "mobman"};
  // The data line says which robots, rules and scenarios the defaults name
  // (an installed tree's own, wherever it was moved; MOBMAN_DATA_DIR).
  app.set_version_flag("--version", std::string("mobman ") + mobman::MobmanVersion() + "\ncommit " +
                                        mobman::MobmanCommit() + "\ndata " +
                                        mobman::DataDirectory());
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
  mobman::RegisterView(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" of exit code 0 to CLI11.
    if (e.get_exit_code() == 0) return app.exit(e);
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
      known |= argc > 1 && sub->get_name() == argv[1];
    if (argc > 1 && argv[1][0] != '-' && !known) {
      return Fail(2, "error: ",
                  "unknown command '" + std::string(argv[1]) + "' (mobman --help lists them)");
    }
    return Fail(2, "error: ", std::string(e.what()) + " (mobman --help lists the options)");
  } catch (const mobman::InputError& e) {
    return Fail(2, "error: ", e.what());
  } catch (const mobman::OutputError& e) {
    return Fail(4, "error: results not written: ", e.what());
  } catch (const mobman::NumericalError& e) {
    return Fail(1, "numerical failure: ", e.what());
  } catch (const SimTK::Exception::Base& e) {
    // Simbody refuses a state it cannot compute with (a singular mass
    // matrix, a constraint it cannot satisfy): a failed run, not a bug.
    return Fail(1, "numerical failure in Simbody: ", e.getMessageText());
  } catch (const std::bad_alloc&) {
    return Fail(3, "internal error: ",
                "out of memory (an input limit is missing: please report the command)");
  } catch (const std::exception& e) {
    return Fail(3, "internal error: ", e.what());
  }
  return mobman::CommandStatus();
}

// The stack every thread of the program runs on, whatever `ulimit -s` says:
// the readers and Simbody recurse (a URDF's tree, yaml-cpp's documents), and
// under `ulimit -s 64` (KiB) the main thread's stack overflowed (SIGSEGV);
// glibc gives new threads RLIMIT_STACK too.
constexpr size_t kThreadStack = size_t(16) << 20;

struct MainCall {
  int argc;
  char** argv;
  int status;
};

extern "C" void* RunMain(void* p) {
  auto* call = static_cast<MainCall*>(p);
  call->status = Main(call->argc, call->argv);
  return nullptr;
}

}  // namespace

// The exit contract (README, docs/reliability.md): 0 success; 1 a result
// that failed its checks or a numerical failure of a run; 2 bad input or a
// bad command line; 3 an internal error (a bug); 4 results not written.
int main(int argc, char** argv) {
  // Over a file-size limit (ulimit -f) a write fails with EFBIG instead of
  // the process being killed: the writers report it as exit 4.
  std::signal(SIGXFSZ, SIG_IGN);
  mobman::ForwardStopSignalsToChildren();
  pthread_attr_t attr;
  MainCall call{argc, argv, 3};
  pthread_t thread;
  if (pthread_attr_init(&attr) == 0 && pthread_attr_setstacksize(&attr, kThreadStack) == 0) {
    pthread_setattr_default_np(&attr);  // the threads the studies start (--jobs)
    if (pthread_create(&thread, &attr, RunMain, &call) == 0) {
      pthread_join(thread, nullptr);
      return call.status;
    }
  }
  return Main(argc, argv);  // no thread could be made: this stack
}
