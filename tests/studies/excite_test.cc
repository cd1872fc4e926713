// `mobman excite` end to end: a short excitation run on the plant, its log
// identified, the estimate compared with the run's truth.
#include "excite.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "mobman/identification/base_parameters.h"
#include "mobman/identification/motion_log.h"
#include "mobman/model/parametric_model.h"
#include "support/test_support.h"
#include "yaml_config.h"

namespace mobman {
namespace {

using ::testing::HasSubstr;

// 8 s at 500 Hz, period 4 s, a short search: about 2 s of work.
const char* kShortRun =
    "excitation: {base_frequency: 0.25, evaluations: 100}\n"
    "run: {duration: 8.0, ramp_time: 1.0, rate: 500}\n";

TEST(ExciteCommand, WritesALogWhoseIdentificationFindsTheTruth) {
  testing::TempDir dir;
  testing::WriteText(dir.file("excite.yaml"), kShortRun);
  const std::string run = dir.file("run");
  const testing::CommandResult r =
      testing::RunMobman("excite --config " + dir.file("excite.yaml") + " --out " + run);
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* f : {"log.csv", "truth.yaml", "config.json", "summary.json"})
    EXPECT_TRUE(std::filesystem::exists(run + "/" + f)) << f;
  const ArmStructure arm = BuildArmStructure(testing::DefaultRobot());
  const MotionLog log = ReadMotionLog(run + "/log.csv", arm.joint_names);
  EXPECT_EQ(log.effort, EffortKind::kCurrent);
  EXPECT_EQ(log.rows(), 4001);
  EXPECT_TRUE(log.dq_derived && log.ddq_derived);
  EXPECT_EQ(log.voltage.cols(), arm.n());

  const std::string model = dir.file("model.yaml");
  const testing::CommandResult id =
      testing::RunMobman("identify --log " + run + "/log.csv --out " + model);
  ASSERT_EQ(id.status, 0) << id.out;
  // The truth's base parameters against the estimate and its deviations.
  const YAML::Node truth = YAML::LoadFile(run + "/truth.yaml");
  const auto pi = truth["standard_parameters"].as<std::vector<double>>();
  const BaseParameters base = ComputeBaseParameters(arm, arm.q_lower, arm.q_upper);
  const Eigen::VectorXd theta_true =
      base.FromStandard(Eigen::Map<const Eigen::VectorXd>(pi.data(), pi.size()));
  const YAML::Node est = YAML::LoadFile(model)["base_parameters"];
  ASSERT_EQ(static_cast<int>(est.size()), base.rank);
  int inside = 0;
  for (int k = 0; k < base.rank; ++k) {
    const double v = est[k]["value"].as<double>(), sd = est[k]["std_dev"].as<double>();
    inside += std::abs(v - theta_true[k]) <= 3.0 * sd;
  }
  // The plant is the model the regressor describes; what is left is sensor
  // noise (Gaussian: 99.7 % within 3 sd), encoder quantisation and the
  // derivative filter's small bias: most, not all, parameters must be in.
  EXPECT_GE(inside, 0.85 * base.rank) << inside << " of " << base.rank;

  // Torque constants: an actuation file whose K_T are 30 % off. With
  // --torque-constant back-emf the log's voltages give K_e and K_T = K_e
  // (the plant's motors have K_T = K_e): the true values come back.
  std::string actuation = testing::ReadText(testing::RobotActuation());
  for (const char* kt : {"0.035", "0.040", "0.030", "0.025"}) {
    const std::string from = "torque_constant: " + std::string(kt);
    const std::string to = "torque_constant: " + FormatNumber(1.3 * std::stod(kt));
    for (size_t at = actuation.find(from); at != std::string::npos; at = actuation.find(from, at))
      actuation.replace(at, from.size(), to);
  }
  testing::WriteText(dir.file("wrong_kt.yaml"), actuation);
  const std::string kt_model = dir.file("kt.yaml");
  const testing::CommandResult kt = testing::RunMobman(
      "identify --log " + run + "/log.csv --actuation " + dir.file("wrong_kt.yaml") + " --robot " +
      testing::RobotUrdf() + " --torque-constant back-emf --out " + kt_model);
  ASSERT_EQ(kt.status, 0) << kt.out;
  const YAML::Node motors = YAML::LoadFile(kt_model)["motors"];
  for (const std::string& j : arm.joint_names) {
    const double truth_kt = testing::DefaultRobot().motorFor(j).torque_constant;
    // K_e from eq. (4) with 0.01 A current noise: 1e-3 relative (measured
    // 1e-5 to 2e-4 on this log).
    EXPECT_NEAR(motors[j]["torque_constant"].as<double>(), truth_kt, 1e-3 * truth_kt) << j;
  }
}

TEST(ExciteCommand, BadConfigurationsAreOneLine) {
  testing::TempDir dir;
  testing::WriteText(dir.file("a.yaml"), "run: {duration: 2, ramptime: 1}\n");
  testing::CommandResult r =
      testing::RunMobman("excite --config " + dir.file("a.yaml") + " --out " + dir.file("o"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("unknown key"));
  EXPECT_THAT(r.out, HasSubstr("ramptime"));
  testing::WriteText(dir.file("b.yaml"), "excitation: {range_margin: 2.0}\n");
  r = testing::RunMobman("excite --config " + dir.file("b.yaml") + " --out " + dir.file("o"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("leaves no range for joint"));
  testing::WriteText(dir.file("c.yaml"), "run: {duration: 1, ramp_time: 2}\n");
  r = testing::RunMobman("excite --config " + dir.file("c.yaml") + " --out " + dir.file("o"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("run.duration = 1 s, need > run.ramp_time = 2 s"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("o") + "/log.csv"));
}

}  // namespace
}  // namespace mobman
