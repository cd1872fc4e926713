// `mobman uub --from-runs DIR`: the whole robot's trials replay the
// references of recorded navigate runs (their trajectory.csv's v_d, omega_d
// and arm joint references; docs/uub.md, "Operating envelope").
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <sstream>

#include "mobman/model/input_limits.h"
#include "trajectory_csv.h"
#include "uub.h"

namespace mobman {

namespace {

namespace fs = std::filesystem;

// trajectory.csv files of DIR: its own, its run directories', a sweep's
// points' (sorted: the trials' assignment does not depend on the listing).
std::vector<std::string> TrajectoryFiles(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError("uub: --from-runs '" + dir + "': not a directory");
  std::vector<std::string> files;
  const auto add = [&](const fs::path& d) {
    if (fs::is_regular_file(d / "trajectory.csv", ec))
      files.push_back((d / "trajectory.csv").string());
  };
  add(dir);
  for (const fs::path& sub : {fs::path(dir), fs::path(dir) / "points"}) {
    if (!fs::is_directory(sub, ec)) continue;
    for (const auto& e : fs::directory_iterator(sub, ec))
      if (e.is_directory(ec)) add(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    throw InputError("uub: --from-runs '" + dir +
                     "': no trajectory.csv in it, in its subdirectories or in points/*/ (a "
                     "mobman navigate run directory, a directory of them or a sweep's)");
  }
  return files;
}

RecordedRun ReadTrajectory(const std::string& path, const std::vector<std::string>& joints) {
  std::vector<std::string> wanted = {"t", "v_d", "omega_d"};
  for (const std::string& j : joints) wanted.push_back(j + "_d");
  const std::vector<std::vector<double>> rows =
      ReadTrajectoryColumns(path, wanted, "uub: --from-runs: '" + path + "'");
  RecordedRun r;
  r.path = path;
  const Eigen::Index T = static_cast<Eigen::Index>(rows.size()), n = Eigen::Index(joints.size());
  r.t.resize(T);
  r.platform.resize(2, T);
  r.arm.resize(n, T);
  for (Eigen::Index i = 0; i < T; ++i) {
    const auto& row = rows[size_t(i)];
    r.t[i] = row[0];
    r.platform(0, i) = row[1];
    r.platform(1, i) = row[2];
    for (Eigen::Index j = 0; j < n; ++j) r.arm(j, i) = row[size_t(3 + j)];
  }
  return r;
}

}  // namespace

std::vector<RecordedRun> LoadRecordedRuns(const std::string& dir,
                                          const std::vector<std::string>& joints) {
  std::vector<RecordedRun> runs;
  for (const std::string& f : TrajectoryFiles(dir)) runs.push_back(ReadTrajectory(f, joints));
  return runs;
}

UubReplay UubReplayOf(const UubEnvelopeSource& e, const UubConfig& c, int index,
                      std::uint64_t seed) {
  UubReplay r;
  r.run = static_cast<size_t>(index) % e.runs.size();
  const RecordedRun& run = e.runs[r.run];
  const double span = run.t[run.t.size() - 1] - run.t[0] - c.duration;
  std::mt19937_64 rng(seed);
  r.offset = run.t[0] + (span > 0 ? span * std::uniform_real_distribution<double>(0, 1)(rng) : 0.0);
  return r;
}

}  // namespace mobman
