#include "fuzz/fuzz_targets.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <typeinfo>

#include "accuracy.h"
#include "commands.h"
#include "envelope_json.h"
#include "excite.h"
#include "mobman/control/fuzzy.h"
#include "mobman/identification/motion_log.h"
#include "mobman/model/nominal_model.h"
#include "mobman/model/plant.h"
#include "mobman/model/robot_description.h"
#include "mobman/planning/roadmap.h"
#include "navigation.h"
#include "replay.h"
#include "scenario.h"
#include "sweep.h"
#include "uub.h"

namespace fs = std::filesystem;

namespace mobman::fuzz {
namespace {

const RobotDescription& DefaultRobot() {
  static const RobotDescription robot =
      LoadRobotDescription(DefaultUrdfPath(), DefaultActuationPath());
  return robot;
}

// The scene the roadmap seeds were learned for (tests/fuzz/seeds/roadmap.json).
const Scene& RoadmapScene() {
  static const Scene scene =
      LoadScenario(std::string(MOBMAN_DATA_DIR) + "/scenarios/doorway.yaml").scene;
  return scene;
}

// What every command does with a robot file: read it and build the plant
// (a URDF that parses but makes no tree must stop at the reader's checks).
void ReadUrdf(const std::string& path) {
  Plant plant(LoadRobotDescription(path, DefaultActuationPath()));
}

void ReadActuation(const std::string& path) { LoadRobotDescription(DefaultUrdfPath(), path); }

void ReadIdentifiedModel(const std::string& path) { LoadNominalArmModel(path, DefaultRobot()); }

// Reading a log derives the missing speeds and accelerations on a uniform
// grid (the seed has positions and currents only): degenerate times reach
// the resampling.
void ReadMotionLogFile(const std::string& path) { ReadMotionLog(path, DefaultRobot().armJoints()); }

void ReadRules(const std::string& path) { FuzzyEngine::Load(path); }

void ReadRoadmap(const std::string& path) { Roadmap::Load(path, RoadmapScene()); }

// What `mobman navigate` and `mobman plan` check before anything runs.
void ReadScenario(const std::string& path) {
  Scenario s = LoadScenario(path);
  s.validate();
  CheckQuery(s, PlatformFootprint(DefaultRobot(), s.footprint_margin));
  CheckNavigationScenario(s, DefaultRobot());
}

void ReadAccuracy(const std::string& path) { LoadAccuracyConfig(path).Validate(); }
void ReadUub(const std::string& path) { LoadUubConfig(path).Validate(); }
void ReadExcite(const std::string& path) { LoadExciteConfig(path).Validate(); }
void ReadIdloop(const std::string& path) { CheckIdloopConfig(path); }
void ReadSweep(const std::string& path) { LoadSweep(path); }
// navigate's closed_loop.certified_envelope and uub's --from-runs DIR.
void ReadCertified(const std::string& path) { ReadCertifiedEnvelope(path); }
void ReadEvents(const std::string& path) { ReadReplayEvents(path); }
void ReadRecordedRuns(const std::string& path) {
  LoadRecordedRuns(fs::path(path).parent_path().string(), DefaultRobot().armJoints());
}

// The scratch folder: <tmp>/input/<file> with <tmp>/robots, rules,
// scenarios, configs, sweeps linked to the shipped ones.
const std::string& ScratchInputDir() {
  static const std::string dir = [] {
    char tmpl[] = "/tmp/mobman-fuzz-XXXXXX";
    if (!mkdtemp(tmpl)) {
      std::perror("mobman fuzz: mkdtemp");
      std::abort();
    }
    const fs::path root(tmpl);
    for (const char* sub : {"robots", "rules", "scenarios", "configs", "sweeps"}) {
      fs::create_directory_symlink(fs::path(MOBMAN_DATA_DIR) / sub, root / sub);
    }
    fs::create_directory(root / "input");
    static const std::string keep = root.string();
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(keep, ec);
    });
    return (root / "input").string();
  }();
  return dir;
}

}  // namespace

const std::vector<Target>& Targets() {
  static const std::vector<Target> targets = {
      {"urdf", "robot.urdf", "studies/robots/rv_m1_platform.urdf", ReadUrdf},
      {"actuation", "actuation.yaml", "studies/robots/rv_m1_actuation.yaml", ReadActuation},
      {"identified_model", "model.yaml", "tests/fuzz/seeds/identified_model.yaml",
       ReadIdentifiedModel},
      {"motion_log", "log.csv", "tests/fuzz/seeds/motion_log.csv", ReadMotionLogFile},
      {"rules", "rules.fll", "studies/rules/platform.fll;studies/rules/arm.fll", ReadRules},
      {"roadmap", "roadmap.json", "tests/fuzz/seeds/roadmap.json", ReadRoadmap},
      {"scenario", "scenario.yaml",
       "studies/scenarios/section5.yaml;studies/scenarios/doorway.yaml", ReadScenario},
      {"accuracy", "accuracy.yaml", "studies/configs/accuracy.yaml", ReadAccuracy},
      {"uub", "uub.yaml", "studies/configs/uub.yaml", ReadUub},
      {"excite", "excite.yaml", "studies/configs/excite.yaml", ReadExcite},
      {"idloop", "idloop.yaml", "studies/configs/idloop.yaml", ReadIdloop},
      {"sweep", "sweep.yaml",
       "studies/sweeps/navigation_benchmark.yaml;tests/fuzz/seeds/sweep.yaml", ReadSweep},
      {"certified_envelope", "envelope.json", "studies/models/certified-envelope.json",
       ReadCertified},
      {"trajectory", "trajectory.csv", "tests/fuzz/seeds/trajectory.csv", ReadRecordedRuns},
      {"events", "events.csv", "tests/fuzz/seeds/events.csv", ReadEvents},
  };
  return targets;
}

const Target* FindTarget(const std::string& name) {
  for (const Target& t : Targets()) {
    if (name == t.name) return &t;
  }
  return nullptr;
}

bool RunInput(const Target& target, const uint8_t* data, size_t size) {
  const std::string path = ScratchInputDir() + "/" + target.file_name;
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    if (!out) {
      std::fprintf(stderr, "mobman fuzz: cannot write %s\n", path.c_str());
      std::abort();
    }
  }
  try {
    target.read(path);
    return true;
  } catch (const InputError&) {
    return false;
  } catch (const std::exception& e) {
    // The CLI would print "internal error": bad input must get InputError.
    std::fprintf(stderr, "mobman fuzz: %s reader threw %s: %s\n", target.name, typeid(e).name(),
                 e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "mobman fuzz: %s reader threw a non-standard exception\n", target.name);
    std::abort();
  }
}

}  // namespace mobman::fuzz
