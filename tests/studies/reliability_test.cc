// Reliability of the studies (docs/reliability.md): the same inputs give
// byte-identical result files, whatever --jobs; injected faults stop or
// degrade a navigation run as documented, with readable outputs, a summary
// that says what happened and when, and an exit status that says it; a disk
// that refuses writes; runs killed at random moments never leave a file
// that looks complete; input beyond the documented limits is refused.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <thread>
#include <tuple>

#include "mobman/model/input_limits.h"
#include "support/test_support.h"

namespace mobman {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

nlohmann::json Json(const std::string& path) {
  return nlohmann::json::parse(testing::ReadText(path));
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The result files of a run directory, relative to it: CSV, JSON and YAML,
// without what the machine measured (resources.json, timing.csv).
std::set<std::string> ResultFiles(const std::string& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string name = e.path().filename().string();
    if (name == "resources.json" || name == "timing.csv") continue;
    const std::string ext = e.path().extension().string();
    if (ext == ".csv" || ext == ".json" || ext == ".yaml") {
      out.insert(fs::relative(e.path(), dir).string());
    }
  }
  return out;
}

// Byte-identical result files in a and b (at least `min_files` of them).
void ExpectIdenticalResults(const std::string& a, const std::string& b, size_t min_files) {
  const std::set<std::string> fa = ResultFiles(a), fb = ResultFiles(b);
  EXPECT_EQ(fa, fb);
  EXPECT_GE(fa.size(), min_files);
  for (const std::string& f : fa) {
    if (!fb.count(f)) continue;
    EXPECT_TRUE(testing::ReadText(a + "/" + f) == testing::ReadText(b + "/" + f))
        << f << " differs between the two runs";
  }
}

// Runs `first` and then `second` (mobman arguments without --out) into the
// same run directory, the first run's moved away in between (the same
// command line twice: no path in the outputs differs), and compares them.
void ExpectReproducible(const testing::TempDir& dir, const std::string& first,
                        const std::string& second, size_t min_files, int status = 0) {
  const std::string run = dir.file("run"), kept = dir.file("first");
  testing::CommandResult r = testing::RunMobman(first + " --out " + run);
  ASSERT_EQ(r.status, status) << r.out;
  fs::rename(run, kept);
  r = testing::RunMobman(second + " --out " + run);
  ASSERT_EQ(r.status, status) << r.out;
  ExpectIdenticalResults(kept, run, min_files);
}

// Cells of one CSV line (quoted cells may hold commas).
size_t CsvCells(const std::string& line) {
  size_t n = 1;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') quoted = !quoted;
    if (c == ',' && !quoted) ++n;
  }
  return n;
}

// A file under its final name is whole: JSON parses, a CSV ends with a
// line break and every row has the header's number of cells.
void ExpectComplete(const fs::path& p) {
  const std::string text = testing::ReadText(p.string());
  if (p.extension() == ".json") {
    EXPECT_TRUE(nlohmann::json::accept(text)) << p << " is not whole JSON";
  } else if (p.extension() == ".csv") {
    ASSERT_FALSE(text.empty()) << p;
    EXPECT_EQ(text.back(), '\n') << p << " does not end with a line break";
    std::stringstream in(text);
    std::string header, line;
    std::getline(in, header);
    const size_t n = CsvCells(header);
    for (int row = 2; std::getline(in, line); ++row) {
      EXPECT_EQ(CsvCells(line), n) << p << ", line " << row;
    }
  }
}

void ExpectAllComplete(const std::string& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file() && !EndsWith(e.path().string(), ".partial")) ExpectComplete(e.path());
  }
}

// Runs mobman with writes limited to `kib` KiB per file (RLIMIT_FSIZE, as a
// full disk). SIGXFSZ keeps its default action, which kills a process: mobman
// itself ignores it, so that its writes fail with EFBIG and it exits 4.
testing::CommandResult RunWithFileSizeLimit(const std::string& args, unsigned long kib) {
  const std::string cmd = "bash -c \"ulimit -f " + std::to_string(kib) + "; exec " + MOBMAN_BINARY +
                          " " + args + "\" 2>&1";
  testing::CommandResult r;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// --- reproducibility: every study, twice, and across --jobs ---------------

// A study run twice with the same command line.
struct TwiceCase {
  const char* name;
  const char* args;
  size_t min_files;  // result files the run writes at least
  int status;
};

class ReproducibleTwice : public ::testing::TestWithParam<TwiceCase> {};

TEST_P(ReproducibleTwice, SameBytes) {
  testing::TempDir dir;
  ExpectReproducible(dir, GetParam().args, GetParam().args, GetParam().min_files,
                     GetParam().status);
}

INSTANTIATE_TEST_SUITE_P(
    Studies, ReproducibleTwice,
    ::testing::Values(TwiceCase{"PlantDemo",
                                "plant-demo --no-plots --fall-duration 0.1 --step-duration 0.05", 3,
                                0},
                      TwiceCase{"PlanWithSimulation", "plan --no-plots --simulate", 6, 0},
                      // Status 1: the goal is not reached in 3 s.
                      TwiceCase{"Navigate", "navigate --t-max 3 --no-plots --quiet", 6, 1}),
    [](const auto& p) { return std::string(p.param.name); });

// The accuracy and uub studies run their integrations on threads: --jobs 1
// and --jobs 2 give the same bytes.
TEST(Reproducible, AccuracyAcrossJobs) {
  testing::TempDir dir;
  testing::WriteText(dir.file("c.yaml"), R"(duration: 0.05
sample_interval: 0.01
reference:
  rtol: 1.0e-8
sweep:
  tolerances: [1.0e-4, 1.0e-5]
  steps: [2.0e-4]
inductance_sweep:
  values: [2.0e-2]
  duration: 0.01
  integrators: [cvode]
scenarios:
  duration: 0.1
  adaptive: [cvode]
)");
  const std::string args = "accuracy --quiet --no-plots --config " + dir.file("c.yaml");
  ExpectReproducible(dir, args + " --jobs 1", args + " --jobs 2", 4);
}

constexpr const char* kShortUub = R"(trials: 2
duration: 0.5
transient: 0.3
series_trials: 1
baselines: [pd_gravity]
reference:
  move_time: 0.3
bounds:
  pilot_trials: 1
kd_sweep:
  values: [5.0]
  trials: 1
)";

// The sweeps below test the sweep machinery: the fixed-base arm alone,
// without the damping probe (its verdict needs longer runs than these).
const std::string kShortUubArmOnly = std::string(kShortUub) +
                                     "subsystems: [arm_fixed_base]\nplant: {probe: 0}\n"
                                     "negative_controls:\n  names: []\n";

TEST(Reproducible, UubAcrossJobs) {
  testing::TempDir dir;
  // Every phase: the whole robot's runs and one run per negative control too.
  testing::WriteText(
      dir.file("c.yaml"),
      std::string(kShortUub) + "negative_controls:\n  names: [kd_hundredth]\n  trials: 1\n");
  const std::string args = "uub --quiet --no-plots --config " + dir.file("c.yaml");
  ExpectReproducible(dir, args + " --jobs 1", args + " --jobs 2", 7);
}

// excite, then identify on its log, then idloop (excite, identify, track).
TEST(Reproducible, ExciteIdentifyAndIdloop) {
  testing::TempDir dir;
  testing::WriteText(dir.file("e.yaml"),
                     "excitation: {base_frequency: 0.5, evaluations: 100}\n"
                     "run: {duration: 2.0, ramp_time: 0.5, rate: 500}\n");
  ExpectReproducible(dir, "excite --config " + dir.file("e.yaml"),
                     "excite --config " + dir.file("e.yaml"), 3);
  const std::string log = dir.file("run") + "/log.csv";
  ASSERT_EQ(testing::RunMobman("identify --log " + log + " --out " + dir.file("m1.yaml")).status,
            0);
  ASSERT_EQ(testing::RunMobman("identify --log " + log + " --out " + dir.file("m2.yaml")).status,
            0);
  EXPECT_TRUE(testing::ReadText(dir.file("m1.yaml")) == testing::ReadText(dir.file("m2.yaml")));
  testing::TempDir loop;
  testing::WriteText(loop.file("i.yaml"),
                     "excite:\n  excitation: {base_frequency: 0.5, evaluations: 100}\n"
                     "  run: {duration: 2.0, ramp_time: 0.5, rate: 500}\n"
                     "tracking: {trials: 1, duration: 1.5, transient: 0.5, laws: "
                     "[computed_torque]}\n");
  const std::string args = "idloop --quiet --config " + loop.file("i.yaml");
  ExpectReproducible(loop, args, args, 4);
}

// A sweep's processes at --jobs 1 and --jobs 2: the same tables, and every
// point's run directory the same.
TEST(Reproducible, SweepAcrossJobs) {
  testing::TempDir dir;
  testing::WriteText(dir.file("c.yaml"), kShortUubArmOnly);
  testing::WriteText(dir.file("s.yaml"),
                     "study: uub\nbase: c.yaml\ngrid:\n  seed: [1, 2, 3]\n"
                     "metrics: [complete, passed, worst_ultimate_error_over_bound]\n");
  const std::string args = "sweep --quiet --no-plots " + dir.file("s.yaml");
  ExpectReproducible(dir, args + " --jobs 1", args + " --jobs 2", 3 + 3 * 7);
}

// --- injected faults: a navigation run stops as documented ----------------

class NavigateFaults : public ::testing::Test {
 protected:
  // The default scenario with `extra` appended, and its roadmap learned once.
  std::string Scenario(const std::string& name, const std::string& extra) {
    const std::string path = dir_.file(name + ".yaml");
    testing::WriteText(path,
                       testing::ReadText(testing::DataDir() + "/scenarios/section5.yaml") + extra);
    return path;
  }
  std::string Roadmap() {
    const std::string map = dir_.file("learned") + "/roadmap.json";
    if (!fs::exists(map)) {
      testing::RunMobman("navigate --t-max 0.05 --no-plots --quiet --out " + dir_.file("learned"));
    }
    return map;
  }
  // Runs the scenario for 4 s; returns the summary (the outputs checked whole).
  nlohmann::json Run(const std::string& scenario, const std::string& out, int status = 1) {
    const testing::CommandResult r =
        testing::RunMobman("navigate --t-max 4 --no-plots --quiet --roadmap " + Roadmap() +
                           " --scenario " + scenario + " --out " + dir_.file(out));
    EXPECT_EQ(r.status, status) << r.out;
    for (const char* f : {"trajectory.csv", "events.csv", "scene.json", "summary.json"}) {
      EXPECT_TRUE(fs::exists(dir_.file(out) + "/" + f)) << f;
    }
    ExpectAllComplete(dir_.file(out));
    return Json(dir_.file(out) + "/summary.json");
  }
  // The last recorded time of trajectory.csv.
  double LastRecorded(const std::string& out) {
    const std::string traj = testing::ReadText(dir_.file(out) + "/trajectory.csv");
    const size_t last = traj.find_last_of('\n', traj.size() - 2);
    return std::stod(traj.substr(last + 1));
  }
  testing::TempDir dir_;
};

// The plant's right-hand side turns NaN at 1 s: CVODE retries smaller
// steps and gives up; what was recorded before stays valid.
TEST_F(NavigateFaults, NanFromThePlantEndsTheRunAsAnIntegratorFailure) {
  const nlohmann::json s = Run(Scenario("nan", "faults:\n  plant_nan_at: 1.0\n"), "nan");
  EXPECT_EQ(s["status"], "integrator_failed");
  EXPECT_THAT(s["message"].get<std::string>(), HasSubstr("at t = 1"));
  EXPECT_FALSE(s["reached_goal"].get<bool>());
  // Recorded up to the last instant before the fault (every 0.05 s).
  EXPECT_NEAR(LastRecorded("nan"), 1.0, 0.051);
}

// Noise in the right-hand side from 1 s: no step passes the error test and
// the step size collapses below closed_loop's minimum step (1e-10 s).
TEST_F(NavigateFaults, StepSizeCollapseEndsTheRunAsAnIntegratorFailure) {
  const nlohmann::json s = Run(Scenario("noise", "faults:\n  step_collapse_at: 1.0\n"), "noise");
  EXPECT_EQ(s["status"], "integrator_failed");
  EXPECT_THAT(s["message"].get<std::string>(), HasSubstr("at t = 1"));
  EXPECT_NEAR(LastRecorded("noise"), 1.0, 0.051);
}

// The arm's voltages reversed at 1 s (motors wired the wrong way round):
// the arm's tracking error passes closed_loop.divergence_arm_error.
TEST_F(NavigateFaults, ReversedArmVoltagesEndTheRunAsControllerDivergence) {
  const nlohmann::json s =
      Run(Scenario("reversed", "faults:\n  arm_voltage_reversed_at: 1.0\n"), "reversed");
  EXPECT_EQ(s["status"], "controller_diverged");
  EXPECT_THAT(s["message"].get<std::string>(), HasSubstr("divergence_arm_error"));
  // Positive feedback through the current loops saturates within
  // milliseconds; 0.2 rad of error takes at most half a second.
  EXPECT_GT(LastRecorded("reversed"), 1.0);
  EXPECT_LT(LastRecorded("reversed"), 1.5);
  EXPECT_THAT(testing::ReadText(dir_.file("reversed") + "/events.csv"),
              HasSubstr(",controller_diverged,"));
}

// The sonar returns NaN, infinity, negative and huge ranges from 1 s: the
// scans are not used, the platform stops, and after closed_loop.
// sensor_timeout (1 s) without a valid scan the run ends.
TEST_F(NavigateFaults, SonarGarbageStopsThePlatformThenTheRun) {
  const nlohmann::json s =
      Run(Scenario("garbage", "faults:\n  sonar_garbage_at: 1.0\n"), "garbage");
  EXPECT_EQ(s["status"], "sensor_failed");
  EXPECT_THAT(s["message"].get<std::string>(), HasSubstr("no valid sonar scan since t = "));
  // The last valid scan is before 1 s (the ring's rate is 10 Hz), the
  // timeout 1 s later, noticed within a planner period (0.05 s).
  EXPECT_GT(LastRecorded("garbage"), 1.85);
  EXPECT_LT(LastRecorded("garbage"), 2.15);
  const std::string events = testing::ReadText(dir_.file("garbage") + "/events.csv");
  EXPECT_THAT(events, HasSubstr(",sensor_invalid,"));
  EXPECT_THAT(events, HasSubstr(",sensor_failed,"));
  // Stopped: the velocity reference ramps to 0 in closed_loop.velocity_ramp
  // (0.4 s); 0.01 m/s is the platform controller's tracking error there.
  const std::string traj = testing::ReadText(dir_.file("garbage") + "/trajectory.csv");
  const size_t last = traj.find_last_of('\n', traj.size() - 2);
  std::stringstream row(traj.substr(last + 1));
  std::vector<double> v;
  for (std::string cell; std::getline(row, cell, ',');) v.push_back(std::stod(cell));
  EXPECT_LT(std::abs(v[4]), 0.01) << "speed at the end";  // columns t, x, y, theta, v
}

// The disk refuses writes beyond a size (RLIMIT_FSIZE, SIGXFSZ ignored):
// trajectory.csv stays under its temporary name, the summary says what
// happened, the exit status is 4.
TEST_F(NavigateFaults, ADiskThatRefusesWritesEndsTheRunWithStatus4) {
  const std::string map = Roadmap();
  ASSERT_TRUE(fs::exists(map));
  // Room for config.json and the roadmap's copy, then about 100 KiB:
  // trajectory.csv (about 25 KiB per simulated second) runs out at ~4 s.
  const auto limit_kib = fs::file_size(map) / 1024 + 100;
  const std::string out = dir_.file("full");
  const testing::CommandResult r = RunWithFileSizeLimit(
      "navigate --t-max 30 --no-plots --quiet --roadmap " + map + " --out " + out, limit_kib);
  const std::string& text = r.out;
  EXPECT_EQ(r.status, 4) << text;
  EXPECT_THAT(text, HasSubstr("results not written"));
  EXPECT_THAT(text, HasSubstr("trajectory.csv"));
  EXPECT_FALSE(fs::exists(out + "/trajectory.csv"));
  EXPECT_TRUE(fs::exists(out + "/trajectory.csv.partial"));
  const nlohmann::json s = Json(out + "/summary.json");
  EXPECT_EQ(s["status"], "output_failed");
  EXPECT_THAT(s["message"].get<std::string>(), HasSubstr("at t = "));
  ExpectAllComplete(out);
}

// Another study on a full disk: plant-demo's fall.csv (a row every 1 ms,
// about 600 bytes each: 0.2 s of it is 120 KB) passes 16 KiB; the study
// stops there with status 4.
TEST(FullDisk, PlantDemoStopsWithStatus4NamingTheFile) {
  testing::TempDir dir;
  const testing::CommandResult r = RunWithFileSizeLimit(
      "plant-demo --no-plots --fall-duration 0.2 --step-duration 0.05 --out " + dir.file("o"), 16);
  EXPECT_EQ(r.status, 4) << r.out;
  EXPECT_THAT(r.out, HasSubstr("results not written: output file"));
  EXPECT_THAT(r.out, HasSubstr("fall.csv"));
  EXPECT_FALSE(fs::exists(dir.file("o") + "/fall.csv"));
  ExpectAllComplete(dir.file("o"));
}

// --- runs killed at random moments -------------------------------------------

// Starts mobman with `args` in its own process group (so that a sweep's
// points can be told from the test), its output to /dev/null; the group's id.
pid_t StartInOwnGroup(const std::vector<std::string>& args) {
  std::vector<std::string> all = {MOBMAN_BINARY};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    const int null = open("/dev/null", O_WRONLY);
    dup2(null, 1);
    dup2(null, 2);
    execv(argv[0], argv.data());
    _exit(127);
  }
  if (pid > 0) setpgid(pid, pid);
  return pid;
}

// Starts mobman in its own process group (so that a sweep's points die with
// it), kills the group after `delay`, and reaps it.
void KillAfter(const std::vector<std::string>& args, std::chrono::milliseconds delay) {
  const pid_t pid = StartInOwnGroup(args);
  ASSERT_GT(pid, 0);
  std::this_thread::sleep_for(delay);
  kill(-pid, SIGKILL);
  int st = 0;
  waitpid(pid, &st, 0);
}

// The run's full duration, then five kills at seeded random moments in it:
// every file under its final name is whole.
void KillAtRandomMoments(const std::vector<std::string>& args, const testing::TempDir& dir) {
  std::vector<std::string> full = args;
  full.insert(full.end(), {"--out", dir.file("full")});
  const auto t0 = std::chrono::steady_clock::now();
  std::string line;
  for (const auto& a : full) line += " " + a;
  testing::RunMobman(line);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ExpectAllComplete(dir.file("full"));
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> when(0.0, wall);
  for (int k = 0; k < 5; ++k) {
    const std::string out = dir.file("killed" + std::to_string(k));
    std::vector<std::string> a = args;
    a.insert(a.end(), {"--out", out});
    const auto delay = std::chrono::milliseconds(long(1000 * when(rng)));
    KillAfter(a, delay);
    SCOPED_TRACE("killed after " + std::to_string(delay.count()) + " ms");
    if (fs::exists(out)) ExpectAllComplete(out);
  }
}

TEST(KilledRuns, NavigateNeverLeavesAFileThatLooksComplete) {
  testing::TempDir dir;
  KillAtRandomMoments({"navigate", "--t-max", "8", "--no-plots", "--quiet"}, dir);
}

TEST(KilledRuns, SweepNeverLeavesAFileThatLooksComplete) {
  testing::TempDir dir;
  testing::WriteText(dir.file("c.yaml"), kShortUubArmOnly);
  testing::WriteText(dir.file("s.yaml"),
                     "study: uub\nbase: c.yaml\ngrid:\n  seed: [1, 2, 3, 4]\n"
                     "metrics: [complete, passed]\n");
  KillAtRandomMoments({"sweep", dir.file("s.yaml"), "--jobs", "2", "--quiet", "--no-plots"}, dir);
}

// SIGINT (or SIGTERM) sent to a sweep alone, not to its process group, left
// its runs going on as orphans; now they stop with it.
TEST(KilledRuns, ASignalToASweepStopsItsRunsToo) {
  testing::TempDir dir;
  testing::WriteText(dir.file("s.yaml"),
                     "study: accuracy\ngrid:\n  duration: [10.0, 10.5]\n");  // ~1 min each
  const std::string out = dir.file("sweep");
  for (int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(sig);
    fs::remove_all(out);
    const pid_t pid = StartInOwnGroup(
        {"sweep", dir.file("s.yaml"), "--jobs", "2", "--quiet", "--no-plots", "--out", out});
    ASSERT_GT(pid, 0);
    // Both runs started (their logs exist).
    for (int k = 0; k < 100 && !fs::exists(out + "/logs/1.log"); ++k)
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::this_thread::sleep_for(std::chrono::seconds(1));
    kill(pid, sig);  // the sweep alone
    int st = 0;
    waitpid(pid, &st, 0);
    EXPECT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == sig) << st;
    // The runs got the signal too: the group empties (a hang's bound: the
    // runs end at the signal, here within milliseconds).
    bool gone = false;
    for (int k = 0; k < 50 && !gone; ++k) {
      gone = kill(-pid, 0) != 0 && errno == ESRCH;
      if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    EXPECT_TRUE(gone) << "a run of the sweep still runs";
    kill(-pid, SIGKILL);
    ExpectAllComplete(out);
  }
}

// A damaged sweep part (fields of the wrong type) is bad input, not an
// internal error.
TEST(DamagedInput, MergeRefusesAPartWhoseSweepJsonHasTheWrongTypes) {
  testing::TempDir dir;
  fs::create_directories(dir.file("part"));
  testing::WriteText(dir.file("part") + "/sweep.json", R"({"fingerprint": 3, "shard": [1]})");
  const testing::CommandResult r =
      testing::RunMobman("merge " + dir.file("part") + " --out " + dir.file("m"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("sweep.json' is not a sweep part's"));
}

// --- input limits --------------------------------------------------------

TEST(InputLimits, AFileBeyondTheTextLimitIsRefusedByName) {
  testing::TempDir dir;
  {
    std::ofstream big(dir.file("big.yaml"));
    const std::string line = "# " + std::string(1022, 'x') + "\n";
    for (size_t k = 0; k <= limits::kMaxTextFileBytes / line.size(); ++k) big << line;
  }
  const testing::CommandResult r = testing::RunMobman(
      "uub --quiet --config " + dir.file("big.yaml") + " --out " + dir.file("o"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("big.yaml': larger than the limit of 16 MiB"));
  EXPECT_FALSE(fs::exists(dir.file("o")));
}

// A device that never ends, or a FIFO without a writer (which blocked the
// open for ever), is not read: inputs are regular files.
TEST(InputLimits, AnEndlessDeviceOrAFifoIsRefusedNotReadForever) {
  testing::TempDir dir;
  const std::string fifo = dir.file("fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const auto& [flag, path, command] :
       std::vector<std::tuple<std::string, std::string, std::string>>{
           {"--scenario", "/dev/zero", "navigate"},
           {"--scenario", fifo, "navigate"},
           {"--log", fifo, "identify"}}) {
    SCOPED_TRACE(flag + " " + path);
    const testing::CommandResult r =
        testing::RunMobman(command + " " + flag + " " + path + " --out " + dir.file("o"));
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_THAT(r.out, HasSubstr("'" + path + "': is not a regular file"));
    EXPECT_FALSE(fs::exists(dir.file("o")));
  }
}

TEST(InputLimits, ALogLineBeyondTheLimitIsRefused) {
  testing::TempDir dir;
  testing::WriteText(dir.file("log.csv"),
                     "t," + std::string(limits::kMaxLogLineBytes + 10, 'q') + "\n0,1\n");
  const testing::CommandResult r =
      testing::RunMobman("identify --log " + dir.file("log.csv") + " --out " + dir.file("m.yaml"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("line 1: longer than the limit of 1 MiB"));
}

TEST(InputLimits, ANavigationRunRecordingTooManyInstantsIsRefusedBeforeItRuns) {
  testing::TempDir dir;
  // 4e4 s recorded every 0.01 s: 4e6 instants (the steps of run.dt =
  // 0.05 s are within their limit).
  const std::string scenario = dir.file("s.yaml");
  testing::WriteText(
      scenario,
      testing::ReplaceOnce(testing::ReadText(testing::DataDir() + "/scenarios/section5.yaml"),
                           "closed_loop:\n", "closed_loop:\n  record_interval: 0.01\n"));
  const testing::CommandResult r = testing::RunMobman("navigate --t-max 4e4 --quiet --scenario " +
                                                      scenario + " --out " + dir.file("o"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("recorded instants, more than the limit of 500000"));
  EXPECT_FALSE(fs::exists(dir.file("o")));
}

}  // namespace
}  // namespace mobman
