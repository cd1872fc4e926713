// `mobman idloop` on a shortened configuration: excitation, identification
// from the written log, tracking with the prior, identified and true models.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "mobman/model/nominal_model.h"
#include "support/test_support.h"

namespace mobman {
namespace {

using ::testing::HasSubstr;

TEST(IdloopCommand, TheIdentifiedModelTracksLikeTheTruth) {
  testing::TempDir dir;
  testing::WriteText(dir.file("idloop.yaml"),
                     "excite:\n"
                     "  excitation: {base_frequency: 0.25, evaluations: 100}\n"
                     "  run: {duration: 8.0, ramp_time: 1.0, rate: 500}\n"
                     "tracking: {trials: 1, duration: 3.0, laws: [computed_torque]}\n");
  const std::string run = dir.file("run");
  const testing::CommandResult r =
      testing::RunMobman("idloop --quiet --config " + dir.file("idloop.yaml") + " --out " + run);
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* f : {"config.json", "excitation_log.csv", "truth.yaml", "identified_model.yaml",
                        "identify.txt", "trials.csv", "summary.json"})
    EXPECT_TRUE(std::filesystem::exists(run + "/" + f)) << f;
  const auto s = nlohmann::json::parse(testing::ReadText(run + "/summary.json"));
  EXPECT_EQ(s["status"], "ok");
  const auto& ct = s["tracking"]["computed_torque"];
  // The prior does not know the 0.5 kg payload: computed torque with it
  // leaves a gravity error of ~0.07 rad; with the identified model the error
  // is the truth's (~5e-4 rad). 0.2 and 1.5 leave wide margins for both.
  EXPECT_LT(ct["identified_over_prior"].get<double>(), 0.2) << ct.dump();
  EXPECT_LT(ct["identified_over_truth"].get<double>(), 1.5) << ct.dump();
  EXPECT_GE(s["identification"]["true_base_parameters_within_3_std_dev_fraction"].get<double>(),
            0.85);
}

// The controllers' default nominal arm in navigate: the shipped model is
// what the idloop pipeline makes with its shipped configuration (so it can
// be remade and checked), and it is not the truth.
TEST(IdloopCommand, TheShippedIdentifiedModelIsWhatThePipelineMakes) {
  testing::TempDir dir;
  const std::string models = testing::DataDir() + "/models/";
  const std::string run = dir.file("run");
  const testing::CommandResult r = testing::RunMobman("idloop --quiet --config " + models +
                                                      "rv-m1-identified.idloop.yaml --out " + run);
  ASSERT_EQ(r.status, 0) << r.out;
  const YAML::Node made = YAML::LoadFile(run + "/identified_model.yaml");
  const YAML::Node shipped = YAML::LoadFile(models + "rv-m1-identified.yaml");
  const auto a = made["standard_parameters"].as<std::vector<double>>();
  const auto b = shipped["standard_parameters"].as<std::vector<double>>();
  ASSERT_EQ(a.size(), b.size());
  // The same build computes the same bits; another compiler's rounding
  // (the sanitizer build) moves Ceres' optimum by far less than 1e-6.
  for (size_t i = 0; i < a.size(); ++i)
    EXPECT_NEAR(a[i], b[i], 1e-6 * std::abs(b[i]) + 1e-9) << "standard parameter " << i;
  // Not the truth: the identified arm's mass matrix differs from the
  // description's (by identification error, below 5 % here), at a posture.
  const RobotDescription& robot = testing::DefaultRobot();
  const NominalArmModel truth = MakeNominalArmModel(robot, 0.0);
  const NominalArmModel identified = LoadNominalArmModel(models + "rv-m1-identified.yaml", robot);
  const Eigen::VectorXd q = (Eigen::VectorXd(5) << 0.3, 0.5, 1.0, -0.4, 0.2).finished();
  const double rel =
      (identified.massMatrix(q) - truth.massMatrix(q)).norm() / truth.massMatrix(q).norm();
  EXPECT_GT(rel, 1e-6);
  EXPECT_LT(rel, 0.05);
}

TEST(IdloopCommand, BadConfigurationsAreOneLine) {
  testing::TempDir dir;
  testing::WriteText(dir.file("a.yaml"), "excite: {run: {rate: -1}}\n");
  testing::CommandResult r =
      testing::RunMobman("idloop --config " + dir.file("a.yaml") + " --out " + dir.file("o"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("run.rate must be > 0"));
  testing::WriteText(dir.file("b.yaml"), "tracking: {laws: [lqr]}\n");
  r = testing::RunMobman("idloop --config " + dir.file("b.yaml") + " --out " + dir.file("o"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("lqr"));
  testing::WriteText(dir.file("c.yaml"), "excite: {excitation: {harmonic: 3}}\n");
  r = testing::RunMobman("idloop --config " + dir.file("c.yaml") + " --out " + dir.file("o"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("unknown key 'excite.excitation.harmonic'"));
}

}  // namespace
}  // namespace mobman
