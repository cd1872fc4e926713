// Shared fixtures and helpers of the test suites.
#ifndef MOBMAN_TESTS_SUPPORT_TEST_SUPPORT_H_
#define MOBMAN_TESTS_SUPPORT_TEST_SUPPORT_H_

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "mobman/model/robot_description.h"

namespace mobman::testing {

inline std::string DataDir() { return MOBMAN_DATA_DIR; }
inline std::string RobotUrdf() { return DataDir() + "/robots/rv_m1_platform.urdf"; }
inline std::string RobotActuation() { return DataDir() + "/robots/rv_m1_actuation.yaml"; }

inline const RobotDescription& DefaultRobot() {
  static const RobotDescription robot = LoadRobotDescription(RobotUrdf(), RobotActuation());
  return robot;
}

/// The default robot with the rotor model m (the shipped actuation file
/// has RotorModel::kGyrostat).
inline const RobotDescription& DefaultRobotWith(RotorModel m) {
  auto with = [](RotorModel model) {
    RobotDescription r = DefaultRobot();
    r.rotor_model = model;
    return r;
  };
  static const RobotDescription robots[] = {with(RotorModel::kBodies), with(RotorModel::kArmature),
                                            with(RotorModel::kGyrostat)};
  return robots[m == RotorModel::kBodies ? 0 : m == RotorModel::kArmature ? 1 : 2];
}
/// Rotor bodies geared to the joints (RotorModel::kBodies).
inline const RobotDescription& BodiesRobot() { return DefaultRobotWith(RotorModel::kBodies); }
/// The rotors as armature (RotorModel::kArmature).
inline const RobotDescription& ArmatureRobot() { return DefaultRobotWith(RotorModel::kArmature); }
/// The rotors as gyrostats (RotorModel::kGyrostat, the shipped file's).
inline const RobotDescription& GyrostatRobot() { return DefaultRobotWith(RotorModel::kGyrostat); }

/// Compares two matrices entry by entry with an absolute tolerance; on
/// failure reports the index, both values and the difference.
inline ::testing::AssertionResult CompareMatrices(const Eigen::MatrixXd& a,
                                                  const Eigen::MatrixXd& b, double tolerance) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "sizes differ: " << a.rows() << "x" << a.cols()
                                         << " vs " << b.rows() << "x" << b.cols();
  }
  for (int i = 0; i < a.rows(); ++i) {
    for (int j = 0; j < a.cols(); ++j) {
      const double d = std::abs(a(i, j) - b(i, j));
      if (!(d <= tolerance)) {
        return ::testing::AssertionFailure()
               << "entry (" << i << ", " << j << "): " << a(i, j) << " vs " << b(i, j)
               << ", difference " << d << " > tolerance " << tolerance;
      }
    }
  }
  return ::testing::AssertionSuccess();
}

/// Whether two difference-quotient Jacobians of f at y (column-major,
/// n = y.size()) agree to rounding. The solver's increment of column j is
/// inc_j = sqrt(eps) max(|y_j|, atol_j / rtol); each evaluation of f is
/// exact to about eps |f|, so a quotient to eps |f| / inc_j; two quotients
/// of two evaluations each and a constrained solve (G M^-1 G^T conditioned
/// ~1e2 on the robot) make 1000 eps |f| / inc_j the bound of a column.
inline ::testing::AssertionResult JacobiansAgreeToRounding(
    const std::vector<double>& a, const std::vector<double>& b, const std::vector<double>& y,
    const std::vector<double>& f, const std::vector<double>& atol, double rtol) {
  const int n = static_cast<int>(y.size());
  const double eps = std::numeric_limits<double>::epsilon();
  const double fnorm = Eigen::Map<const Eigen::VectorXd>(f.data(), n).norm();
  for (int j = 0; j < n; ++j) {
    const double inc = std::sqrt(eps) * std::max(std::abs(y[j]), atol[j] / rtol);
    const double bound = 1000.0 * eps * fnorm / inc;
    const Eigen::Map<const Eigen::VectorXd> ca(a.data() + static_cast<long>(n) * j, n);
    const Eigen::Map<const Eigen::VectorXd> cb(b.data() + static_cast<long>(n) * j, n);
    const double d = (ca - cb).norm();
    if (!(d <= bound)) {
      return ::testing::AssertionFailure() << "column " << j << " (norm " << ca.norm()
                                           << "): difference " << d << " > bound " << bound;
    }
  }
  return ::testing::AssertionSuccess();
}

/// A scratch directory removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    std::string templ = (std::filesystem::temp_directory_path() / "mobman_test_XXXXXX").string();
    path_ = mkdtemp(templ.data());
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string file(const std::string& name) const { return path_ + "/" + name; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

inline std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

inline void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

/// Replaces the first occurrence of `from` by `to` (which must occur).
inline std::string ReplaceOnce(std::string text, const std::string& from, const std::string& to) {
  const size_t pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << "fixture text not found: " << from;
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

/// Random arm configuration inside the joint ranges (seeded by the caller).
inline Eigen::VectorXd RandomArmConfiguration(const RobotDescription& robot, std::mt19937& rng) {
  std::vector<std::string> names = robot.armJoints();
  Eigen::VectorXd q(names.size());
  for (size_t i = 0; i < names.size(); ++i) {
    const Joint& j = robot.joint(names[i]);
    std::uniform_real_distribution<double> d(j.lower, j.upper);
    q[i] = d(rng);
  }
  return q;
}

/// The message of the InputError that fn() throws ("no error" if none).
template <typename Fn>
std::string InputErrorOf(Fn fn) {
  try {
    fn();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

/// The message of the InputError that loading `yaml` as a configuration
/// file and validating it throws ("no error" if none): load(path) returns a
/// configuration with a Validate() method.
template <typename Load>
std::string ConfigErrorOf(Load load, const std::string& yaml) {
  TempDir dir;
  WriteText(dir.file("c.yaml"), yaml);
  try {
    load(dir.file("c.yaml")).Validate();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

/// Output and exit status of the mobman program.
struct CommandResult {
  int status = -1;
  std::string out;  ///< stdout and stderr
};

/// Runs the mobman program with exactly these arguments (no shell between:
/// a payload reaches mobman as it is), with `env` ("NAME=value") added to
/// the environment. Output (stdout and stderr) and exit status; a death by a
/// signal is status 128 + the signal.
inline CommandResult RunMobmanArgv(const std::vector<std::string>& args,
                                   const std::vector<std::string>& env = {}) {
  int fds[2];
  if (pipe(fds) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(fds[1], 1);
    dup2(fds[1], 2);
    close(fds[0]);
    close(fds[1]);
    for (const std::string& e : env) putenv(const_cast<char*>(e.c_str()));
    std::vector<char*> argv = {const_cast<char*>(MOBMAN_BINARY)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(fds[1]);
  CommandResult r;
  char buf[4096];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) r.out.append(buf, size_t(n));
  close(fds[0]);
  int st = 0;
  waitpid(pid, &st, 0);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return r;
}

/// Runs the mobman program with the arguments (a shell word list).
inline CommandResult RunMobman(const std::string& args) {
  const std::string cmd = std::string(MOBMAN_BINARY) + " " + args + " 2>&1";
  CommandResult r;
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

}  // namespace mobman::testing

#endif  // MOBMAN_TESTS_SUPPORT_TEST_SUPPORT_H_
