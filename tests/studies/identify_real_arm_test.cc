// Identification of a real robot's arm (issue 19): a fixed-base 7-joint arm
// from its URDF alone (the Franka Emika Panda's published kinematics and
// identified inertial data, tests/data/panda_arm.urdf), the friction real
// joints have, a physically consistent fit that predicts as well as the
// unconstrained one, validation windows, and the bad inputs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <sstream>

#include "identify.h"
#include "mobman/identification/base_parameters.h"
#include "mobman/identification/ceres_estimate.h"
#include "mobman/identification/friction_model.h"
#include "mobman/identification/least_squares.h"
#include "mobman/identification/synthetic_log.h"
#include "mobman/model/parametric_model.h"
#include "mobman/model/plant.h"
#include "mobman/model/robot_description.h"
#include "support/test_support.h"

namespace mobman {
namespace {

using ::testing::HasSubstr;

std::string TestData(const std::string& f) { return testing::DataDir() + "/../tests/data/" + f; }

const RobotDescription& Panda() {
  static const RobotDescription r = LoadRobotDescription(TestData("panda_arm.urdf"), "");
  return r;
}

TEST(FixedBaseArm, TheUrdfAloneIsASevenJointArmWithItsToolMerged) {
  const RobotDescription& r = Panda();
  EXPECT_FALSE(r.has_platform);
  EXPECT_FALSE(r.has_motors);
  const ArmStructure arm = BuildArmStructure(r);
  ASSERT_EQ(arm.n(), 7);
  const Eigen::VectorXd pi = StandardParameters(r, arm);
  // Link 7 carries the massless flange and the 0.5 kg tool (fixed joints
  // merged): Gaz et al.'s 0.735522 kg plus 0.5 kg, exactly.
  EXPECT_NEAR(pi[60], 0.735522 + 0.5, 1e-12);
  // The URDF's limits are the arm's: joint 4 of the Panda is [-3.0718, -0.0698].
  EXPECT_DOUBLE_EQ(arm.q_lower[3], -3.0718);
  EXPECT_DOUBLE_EQ(arm.q_upper[3], -0.0698);
  EXPECT_DOUBLE_EQ(r.joint("panda_joint5").effort_limit, 12.0);
  EXPECT_DOUBLE_EQ(r.joint("panda_joint5").velocity_limit, 2.61);
  // Without motors: no rotor, no friction known, gear 1.
  EXPECT_EQ(pi.tail(21).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(arm.gear_ratio[6], 1.0);
}

TEST(FixedBaseArm, WithMotorsAndNoPlatformThePlantIsWeldedAndMatchesTheParametricModel) {
  const RobotDescription r =
      LoadRobotDescription(TestData("panda_arm.urdf"), TestData("panda_actuation.yaml"));
  EXPECT_FALSE(r.has_platform);
  const Plant plant(r, PlantOptions{});
  EXPECT_TRUE(plant.fixedBase());
  ASSERT_EQ(plant.numSpeeds(), 7);
  const ArmStructure arm = BuildArmStructure(r);
  const Eigen::VectorXd pi = StandardParameters(r, arm);
  const Eigen::VectorXd q = (Eigen::VectorXd(7) << 0.3, -0.4, 0.2, -1.8, 0.5, 1.6, -0.3).finished();
  SimTK::State s = plant.defaultState();
  plant.setConfiguration(s, q);
  plant.setSpeeds(s, Eigen::VectorXd::Zero(7));
  const Eigen::MatrixXd M = plant.massMatrix(s);
  const Eigen::MatrixXd Mp = MassMatrix<double>(arm, pi, q);
  // The same model two ways (Simbody, recursive Newton-Euler): round-off.
  EXPECT_LT((M - Mp).norm(), 1e-9 * Mp.norm());
}

// The truth of the synthetic tests: the Panda's links, with friction.
struct Truth {
  ArmStructure arm = BuildArmStructure(Panda());
  Eigen::VectorXd pi = [this] {
    Eigen::VectorXd p = StandardParameters(Panda(), arm);
    for (int j = 0; j < 7; ++j) {
      p[11 * 7 + j] = 0.05 + 0.02 * j;  // viscous [N m s/rad]
      p[12 * 7 + j] = 0.4 - 0.03 * j;   // symmetric part of Coulomb [N m]
    }
    return p;
  }();
};

// 30 s at 200 Hz with Gaussian noise of this size on every joint [N m].
RealisticLogOptions ThirtySeconds(int n, double noise) {
  RealisticLogOptions o;
  o.seconds = 30.0;
  o.rate = 200.0;
  o.noise = Eigen::VectorXd::Constant(n, noise);
  return o;
}

TEST(RealFriction, AsymmetricCoulombAndOffsetsAreRecoveredWithinThreeStandardDeviations) {
  const Truth t;
  const int n = 7;
  RealisticLogOptions o = ThirtySeconds(n, 0.05);
  // Per-direction Coulomb: fc+ and fc- differ by up to 0.2 N m, and a
  // torque offset on joints 1-3 (which the data see as the same constant).
  o.coulomb_positive.resize(n);
  o.coulomb_negative.resize(n);
  o.offset = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < n; ++j) {
    o.coulomb_positive[j] = t.pi[12 * n + j] + 0.03 * (j + 1) / 2.0;
    o.coulomb_negative[j] = t.pi[12 * n + j] - 0.03 * (j + 1) / 2.0;
    if (j < 3) o.offset[j] = 0.3 - 0.2 * j;
  }
  o.slow_depth = 0.9;
  o.seed = 11;
  const MotionLog log = RealisticArmLog(t.arm, t.pi, o);
  const FrictionModel friction = ParseFrictionModel("asymmetric", t.arm.joint_names, "--friction");
  const BaseParameters base =
      WithFriction(ComputeBaseParameters(t.arm, t.arm.q_lower, t.arm.q_upper), t.arm, friction);
  const Regression data = StackRegression(t.arm, base, log);
  CeresOptions co;
  co.loss = RobustLoss::kNone;
  const CeresEstimate e = EstimateCeres(data, base, co, "synthetic");
  // The truth's base parameters: dfc_j = (fc+ - fc-) / 2 + offset_j.
  Eigen::VectorXd ext(t.arm.numParameters() + n);
  ext << t.pi, Eigen::VectorXd::Zero(n);
  for (int j = 0; j < n; ++j)
    ext[t.arm.numParameters() + j] =
        0.5 * (o.coulomb_positive[j] - o.coulomb_negative[j]) + o.offset[j];
  const Eigen::VectorXd truth = base.FromStandard(ext);
  int beyond = 0;
  for (int k = 0; k < base.rank; ++k) {
    const double z = std::abs(e.theta[k] - truth[k]) / e.std_dev[k];
    beyond += z > 3.0;
    EXPECT_LT(z, 4.0) << base.names[k];
  }
  // Gaussian errors: 0.27 % of the base parameters beyond 3 sigma on
  // average; more than 2 of ~70 means the standard deviations are wrong.
  EXPECT_LE(beyond, 2) << "of " << base.rank;
}

// The default (chosen) estimate on a log of known parameters: offsets on
// joints 1-3 only and Gaussian noise. The choice gives those joints their
// offset, and the chosen estimate's base parameters are the truth's within
// their standard deviations.
TEST(RealFriction, TheChosenEstimateRecoversKnownParametersWithinItsStandardDeviations) {
  const Truth t;
  const int n = 7;
  RealisticLogOptions o = ThirtySeconds(n, 0.05);
  o.offset = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < 3; ++j) o.offset[j] = 0.3 - 0.2 * j + (j == 1 ? 0.3 : 0.0);
  o.seed = 12;
  testing::TempDir dir;
  WriteTorqueLogCsv(RealisticArmLog(t.arm, t.pi, o), dir.file("log.csv"));
  IdentifyOptions io;
  io.decimate = 1;  // every sample: the noise as generated, independent
  std::ostringstream report;
  const IdentifyResult r =
      IdentifyToFile(Panda(), dir.file("log.csv"), "", io, dir.file("m.yaml"), report);
  ASSERT_TRUE(r.friction_chosen && r.method_chosen);
  for (int j = 0; j < 3; ++j) EXPECT_EQ(r.friction_models[size_t(j)], "coulomb+offset") << j;
  // The truth in the chosen base: the offsets in their constant columns.
  Eigen::VectorXd ext = Eigen::VectorXd::Zero(r.base.numStandard());
  ext.head(t.arm.numParameters()) = t.pi;
  int c = 0;
  for (int j = 0; j < n; ++j)
    if (r.friction_models[size_t(j)] == "coulomb+offset")
      ext[r.base.constantColumnIndex(c++)] = o.offset[j];
  const Eigen::VectorXd truth = r.base.FromStandard(ext);
  int beyond = 0;
  for (int k = 0; k < r.base.rank; ++k) {
    const double z = std::abs(r.theta[k] - truth[k]) / r.std_dev[k];
    beyond += z > 3.0;
    EXPECT_LT(z, 4.5) << r.base.names[size_t(k)];
  }
  // As above: more than 3 of ~70 beyond 3 sigma means the deviations are wrong.
  EXPECT_LE(beyond, 3) << "of " << r.base.rank << "; " << report.str();
}

TEST(RealFriction, TheSigmoidModelIsFittedInCeres) {
  const Truth t;
  const int n = 7;
  RealisticLogOptions o = ThirtySeconds(n, 0.02);
  // Gaz et al.'s form on the wrist joints (values of its size: f1 about
  // 0.5 N m, f2 about 10 s/rad, f3 a few hundredths of a rad/s).
  o.sigmoid_f1 = Eigen::VectorXd::Zero(n);
  o.sigmoid_f2 = Eigen::VectorXd::Ones(n);
  o.sigmoid_f3 = Eigen::VectorXd::Zero(n);
  std::string spec = "coulomb";
  for (int j = 4; j < n; ++j) {
    o.sigmoid_f1[j] = 0.6;
    o.sigmoid_f2[j] = 8.0 + 2 * j;
    o.sigmoid_f3[j] = 0.03 - 0.02 * (j - 4);
    spec += "," + t.arm.joint_names[j] + "=sigmoid";
  }
  const Eigen::VectorXd pi = t.pi;
  o.seed = 12;
  // The wrist joints' tanh term replaced by the sigmoid.
  const MotionLog log = [&] {
    RealisticLogOptions p = o;
    p.sigmoid_f1.resize(0);
    MotionLog base_log = RealisticArmLog(t.arm, pi, p);
    for (int k = 0; k < base_log.rows(); ++k) {
      for (int j = 4; j < n; ++j) {
        const double qd = base_log.dq(k, j);
        base_log.tau(k, j) +=
            -pi[12 * n + j] * std::tanh(qd / t.arm.coulomb_smoothing_speed) +
            SigmoidFriction(qd, o.sigmoid_f1[j], o.sigmoid_f2[j], o.sigmoid_f3[j]);
      }
    }
    return base_log;
  }();
  const FrictionModel friction = ParseFrictionModel(spec, t.arm.joint_names, "--friction");
  const BaseParameters base =
      WithFriction(ComputeBaseParameters(t.arm, t.arm.q_lower, t.arm.q_upper), t.arm, friction);
  const Regression data = StackRegression(t.arm, base, log);
  const CeresEstimate e = EstimateCeres(data, base, CeresOptions{}, "synthetic");
  ASSERT_EQ(e.sigmoid.size(), 6);
  for (int s = 0; s < 3; ++s) {
    const int j = 4 + s;
    EXPECT_NEAR(e.theta[base.sigmoid_column[j]], o.sigmoid_f1[j],
                3 * e.std_dev[base.sigmoid_column[j]] + 1e-3)
        << "f1 of " << t.arm.joint_names[j];
    EXPECT_NEAR(e.sigmoid[2 * s], o.sigmoid_f2[j], 3 * e.sigmoid_std_dev[2 * s] + 1e-3)
        << "f2 of " << t.arm.joint_names[j];
    EXPECT_NEAR(e.sigmoid[2 * s + 1], o.sigmoid_f3[j], 3 * e.sigmoid_std_dev[2 * s + 1] + 1e-4)
        << "f3 of " << t.arm.joint_names[j];
  }
  // What the sigmoid is for: it predicts better than the tanh shape it
  // replaces (the linear estimate, same columns).
  const LinearEstimate ols = EstimateLeastSquares(data, base, false, "synthetic");
  for (int j = 4; j < n; ++j) EXPECT_LT(e.residual_rms[j], ols.residual_rms[j]) << j;
}

// A log as a real arm records it (at 500 Hz here, to keep the test short):
// sensor noise,
// an unmodelled position ripple, torque offsets, slow segments, quantised
// encoders and derivatives left to the filter.
MotionLog RealLog(const Truth& t, std::uint64_t seed, double seconds) {
  const int n = 7;
  RealisticLogOptions o;
  o.seconds = seconds;
  o.rate = 500.0;
  o.noise = Eigen::VectorXd::Constant(n, 0.08);
  o.offset = (Eigen::VectorXd(n) << 0.4, -0.6, 0.2, 0.5, -0.1, 0.15, -0.05).finished();
  o.ripple = Eigen::VectorXd::Constant(n, 0.04);
  o.slow_depth = 0.9;
  o.encoder_counts = 1e5;
  o.with_derivatives = false;
  o.seed = seed;
  return RealisticArmLog(t.arm, t.pi, o);
}

TEST(ConsistentFit, PredictsWithinTenPercentOfTheUnconstrainedFitOnEveryJoint) {
  const Truth t;
  testing::TempDir dir;
  WriteTorqueLogCsv(RealLog(t, 21, 30.0), dir.file("train.csv"));
  WriteTorqueLogCsv(RealLog(t, 22, 15.0), dir.file("validate.csv"));
  IdentifyOptions o;
  o.consistent = true;
  o.friction = "coulomb+offset";
  std::ostringstream report;
  const IdentifyResult r = IdentifyToFile(Panda(), dir.file("train.csv"), dir.file("validate.csv"),
                                          o, dir.file("model.yaml"), report);
  ASSERT_EQ(r.validation_rms_consistent.size(), 7) << report.str();
  for (int j = 0; j < 7; ++j) {
    EXPECT_LE(r.validation_rms_consistent[j], 1.10 * r.validation_rms_unconstrained[j])
        << "joint " << j + 1 << "\n"
        << report.str();
  }
}

TEST(Validation, AWindowOfAPeriodicLogWarnsThatItTestsMemory) {
  const Truth t;
  testing::TempDir dir;
  RealisticLogOptions o;
  o.seconds = 24.0;
  o.rate = 200.0;
  o.noise = Eigen::VectorXd::Constant(7, 0.02);
  o.period = 4.0;  // every harmonic a multiple of 0.25 Hz: periodic
  o.seed = 31;
  WriteTorqueLogCsv(RealisticArmLog(t.arm, t.pi, o), dir.file("periodic.csv"));
  IdentifyOptions io;
  io.window_t0 = 10.0;
  io.window_t1 = 12.0;
  std::ostringstream report;
  const IdentifyResult r =
      IdentifyToFile(Panda(), dir.file("periodic.csv"), "", io, dir.file("m.yaml"), report);
  EXPECT_NEAR(r.detected_period, 4.0, 0.05);
  EXPECT_THAT(report.str(), HasSubstr("tests memory, not physics"));
  EXPECT_EQ(r.validation_torque_rms.size(), 7);
  // Negative control: a window longer than the period does not warn.
  io.window_t0 = 8.0;
  io.window_t1 = 13.0;
  std::ostringstream quiet;
  IdentifyToFile(Panda(), dir.file("periodic.csv"), "", io, dir.file("m2.yaml"), quiet);
  EXPECT_THAT(quiet.str(), ::testing::Not(HasSubstr("tests memory")));
}

// The description's own model checked against the log: a log of the
// Panda's own inertial data (no friction) is predicted by it to the noise,
// no warning; a description with link 3 five times too heavy (the negative
// control) predicts the joints that carry it many times worse than the
// estimate, and the warning names them.
TEST(Validation, AWrongDescriptionIsWarnedAboutAndTheRightOneIsNot) {
  const ArmStructure arm = BuildArmStructure(Panda());
  testing::TempDir dir;
  RealisticLogOptions o;
  o.seconds = 20.0;
  o.rate = 200.0;
  o.noise = Eigen::VectorXd::Constant(7, 0.05);
  o.seed = 41;
  WriteTorqueLogCsv(RealisticArmLog(arm, StandardParameters(Panda(), arm), o), dir.file("log.csv"));
  std::string urdf = testing::ReadText(TestData("panda_arm.urdf"));
  const std::string mass = "<mass value=\"3.228604\"/>";  // panda_link3's
  ASSERT_NE(urdf.find(mass), std::string::npos);
  urdf.replace(urdf.find(mass), mass.size(), "<mass value=\"16.14302\"/>");
  testing::WriteText(dir.file("wrong.urdf"), urdf);
  const auto description_warnings = [&](const RobotDescription& robot) {
    std::ostringstream report;
    const IdentifyResult r = IdentifyToFile(robot, dir.file("log.csv"), "", IdentifyOptions{},
                                            dir.file("m.yaml"), report);
    std::ostringstream all;
    for (const std::string& w : r.warnings)
      if (w.find("description's own model") != std::string::npos) all << w << "\n";
    return all.str();
  };
  EXPECT_EQ(description_warnings(Panda()), "");
  const std::string wrong = description_warnings(LoadRobotDescription(dir.file("wrong.urdf"), ""));
  // Joint 2 carries link 3: 12 N m of error against the estimate's 0.02.
  EXPECT_THAT(wrong, HasSubstr("joint 'panda_joint2': the description's own model predicts it"));
  EXPECT_THAT(wrong, HasSubstr("times the estimate's error"));
  EXPECT_THAT(wrong, ::testing::Not(HasSubstr("joint 'panda_joint6'")));  // not below link 3
  EXPECT_THAT(wrong, ::testing::Not(HasSubstr("estimate predicts it worse")));
}

// Several logs in one fit: two trajectories, each starting at t = 0 (joined
// into one log their times would not increase), each filtered on its own;
// two validation logs predicted together. Every joint's prediction of the
// held-out trajectories is at the sensor noise (0.05 N m before the
// filter), and a window cannot be held out of two logs.
TEST(IdentifyCommand, SeveralLogsAreOneFit) {
  const Truth t;
  testing::TempDir dir;
  for (const auto& [name, seed] :
       {std::pair<std::string, int>{"a", 51}, {"b", 52}, {"c", 53}, {"d", 54}}) {
    WriteTorqueLogCsv(RealLog(t, seed, 10.0), dir.file(name + ".csv"));
  }
  const testing::CommandResult r = testing::RunMobman(
      "identify --robot " + TestData("panda_arm.urdf") + " --log " + dir.file("a.csv") + " --log " +
      dir.file("b.csv") + " --validate " + dir.file("c.csv") + " --validate " + dir.file("d.csv") +
      " --out " + dir.file("m.yaml"));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr(dir.file("a.csv") + ", " + dir.file("b.csv") + ": "));
  const YAML::Node m = YAML::LoadFile(dir.file("m.yaml"));
  EXPECT_EQ(m["logs"].size(), 2u);
  EXPECT_EQ(m["validation_logs"].size(), 2u);
  for (const double v : m["validation_rms"].as<std::vector<double>>()) EXPECT_LT(v, 0.1);
  // Both logs' rows are fitted: twice those of one of them (the same length).
  ASSERT_EQ(testing::RunMobman("identify --robot " + TestData("panda_arm.urdf") + " --log " +
                               dir.file("a.csv") + " --out " + dir.file("one.yaml"))
                .status,
            0);
  EXPECT_EQ(m["samples_used"].as<int>(),
            2 * YAML::LoadFile(dir.file("one.yaml"))["samples_used"].as<int>());
  const testing::CommandResult window = testing::RunMobman(
      "identify --robot " + TestData("panda_arm.urdf") + " --log " + dir.file("a.csv") + " --log " +
      dir.file("b.csv") + " --validate-window 2 4 --out " + dir.file("w.yaml"));
  EXPECT_EQ(window.status, 2);
  EXPECT_THAT(window.out, HasSubstr("--validate-window with 2 training logs"));
}

TEST(IdentifyCommand, AFixedBaseArmFromItsUrdfAloneWithValidationFigure) {
  const Truth t;
  testing::TempDir dir;
  WriteTorqueLogCsv(RealLog(t, 41, 12.0), dir.file("log.csv"));
  // A link planted under the figure's temporary name is removed, not written
  // through (matplotlib opened it with O_CREAT | O_TRUNC).
  testing::WriteText(dir.file("victim"), "precious\n");
  std::filesystem::create_symlink(dir.file("victim"), dir.file("model.validation.png.partial"));
  const testing::CommandResult r = testing::RunMobman(
      "identify --robot " + TestData("panda_arm.urdf") + " --log " + dir.file("log.csv") +
      " --friction coulomb+offset --validate-window 4 8 --out " + dir.file("model.yaml"));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("validation RMS relative to the measured torque's RMS"));
  EXPECT_THAT(r.out, HasSubstr("tau0 = "));
  EXPECT_TRUE(std::filesystem::exists(dir.file("model.validation.csv")));
  EXPECT_TRUE(std::filesystem::exists(dir.file("model.validation.png"))) << r.out;
  EXPECT_EQ(testing::ReadText(dir.file("victim")), "precious\n");
  EXPECT_FALSE(std::filesystem::is_symlink(dir.file("model.validation.png")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("model.validation.png.partial")));
}

TEST(IdentifyCommand, RealRobotBadInputsAreOneLineWithStatusTwo) {
  testing::TempDir dir;
  auto one_line = [](const testing::CommandResult& r, const std::string& what) {
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_THAT(r.out, HasSubstr(what));
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  };
  const std::string urdf = testing::ReadText(TestData("panda_arm.urdf"));
  // A closed chain: link 7 also hangs from link 5.
  testing::WriteText(dir.file("closed.urdf"),
                     testing::ReplaceOnce(urdf, "</robot>",
                                          "  <joint name=\"loop\" type=\"fixed\">\n"
                                          "    <parent link=\"panda_link5\"/>\n"
                                          "    <child link=\"panda_link7\"/>\n"
                                          "  </joint>\n</robot>"));
  one_line(testing::RunMobman("identify --robot " + dir.file("closed.urdf") +
                              " --log x.csv --out " + dir.file("m.yaml")),
           "link 'panda_link7' is the child of a second joint ('loop')");
  // A mobile base where a fixed base is asked for: the shipped platform
  // URDF without its actuation file.
  one_line(testing::RunMobman("identify --robot " + testing::RobotUrdf() + " --log x.csv --out " +
                              dir.file("m.yaml")),
           "a mobile base needs the actuation file's platform section");
  // A log that covers only some of the arm's joints.
  testing::WriteText(dir.file("part.csv"), "t,q_panda_joint1,tau_panda_joint1\n0,0,0\n0.1,0,0\n");
  one_line(testing::RunMobman("identify --robot " + TestData("panda_arm.urdf") + " --log " +
                              dir.file("part.csv") + " --out " + dir.file("m.yaml")),
           "q_panda_joint2");
  // A joint that does not move.
  const Truth t;
  MotionLog still = RealLog(t, 51, 4.0);
  still.q.col(5).setConstant(1.0);
  WriteTorqueLogCsv(still, dir.file("still.csv"));
  one_line(testing::RunMobman("identify --robot " + TestData("panda_arm.urdf") + " --log " +
                              dir.file("still.csv") + " --out " + dir.file("m.yaml")),
           "joint 'panda_joint6': does not move");
  // An unknown joint in the friction model, and asymmetric with offset.
  one_line(testing::RunMobman("identify --robot " + TestData("panda_arm.urdf") + " --log " +
                              dir.file("still.csv") + " --friction wrist=sigmoid --out " +
                              dir.file("m.yaml")),
           "no joint 'wrist'");
  one_line(testing::RunMobman("identify --robot " + TestData("panda_arm.urdf") + " --log " +
                              dir.file("still.csv") + " --friction asymmetric+offset --out " +
                              dir.file("m.yaml")),
           "choose one");
  EXPECT_FALSE(std::filesystem::exists(dir.file("m.yaml")));
}

// The other commands of a fixed-base arm with motors (the actuation file
// without a platform section): model inspect, excite, idloop and uub's arm
// subsystem, each on short settings.
TEST(FixedBaseArm, InspectExciteIdloopAndUubRunOnASevenJointArm) {
  testing::TempDir dir;
  const std::string robot =
      " --robot " + TestData("panda_arm.urdf") + " --actuation " + TestData("panda_actuation.yaml");
  const testing::CommandResult inspect =
      testing::RunMobman("model inspect --json --q 0,0,0,-1.5,0,1.5,0" + robot);
  ASSERT_EQ(inspect.status, 0) << inspect.out;
  EXPECT_THAT(inspect.out, HasSubstr("\"panda_joint7\""));
  // No footprint (the base link has no collision box): no margin, null.
  EXPECT_THAT(inspect.out, HasSubstr("\"stability_margin\": null"));

  testing::WriteText(dir.file("excite.yaml"),
                     "excitation: {harmonics: 3, evaluations: 50}\n"
                     "run: {duration: 2.0, ramp_time: 0.5, rate: 200}\n");
  const testing::CommandResult excite = testing::RunMobman(
      "excite --config " + dir.file("excite.yaml") + " --out " + dir.file("ex") + robot);
  ASSERT_EQ(excite.status, 0) << excite.out;
  EXPECT_TRUE(std::filesystem::exists(dir.file("ex/log.csv")));
  EXPECT_THAT(testing::ReadText(dir.file("ex/summary.json")), HasSubstr("measured_effort"));

  testing::WriteText(dir.file("idloop.yaml"),
                     "excite:\n  excitation: {harmonics: 3, evaluations: 50}\n"
                     "  run: {duration: 4.0, rate: 200}\n"
                     "identify: {method: ceres, consistent: true}\n"
                     "tracking: {trials: 1, duration: 0.5, transient: 0.2, laws: "
                     "[computed_torque]}\n");
  const testing::CommandResult idloop = testing::RunMobman(
      "idloop --quiet --config " + dir.file("idloop.yaml") + " --out " + dir.file("il") + robot);
  ASSERT_EQ(idloop.status, 0) << idloop.out;
  EXPECT_TRUE(std::filesystem::exists(dir.file("il/identified_model.yaml")));

  const std::string reference =
      "duration: 2.0\ntransient: 0.5\nreference:\n  start: [0, 0, 0, -1.5, 0, 1.5, 0]\n"
      "  goal: [0.5, 0.3, 0.3, -1.2, 0.4, 1.8, 0.4]\n  move_time: 1.0\n"
      "  sine_amplitude: [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]\n"
      "  sine_frequency: 0.4\n"
      "bounds: {pilot_trials: 2}\nkd_sweep: {values: [10.0], trials: 1}\n";
  testing::WriteText(dir.file("uub.yaml"), reference +
                                               "subsystems: [arm_fixed_base]\n"
                                               "negative_controls: {names: [kd_hundredth], "
                                               "trials: 1}\n");
  testing::WriteText(dir.file("uub_whole.yaml"), reference);
  const testing::CommandResult uub =
      testing::RunMobman("uub --config " + dir.file("uub.yaml") + " --trials 1 --no-plots --out " +
                         dir.file("uub") + robot);
  ASSERT_EQ(uub.status, 0) << uub.out;
  EXPECT_THAT(uub.out, HasSubstr("arm_fixed_base: tight bound"));
  // The platform's subsystems need a platform: one line, status 2.
  const testing::CommandResult whole =
      testing::RunMobman("uub --config " + dir.file("uub_whole.yaml") +
                         " --trials 2 --no-plots --out " + dir.file("uub2") + robot);
  EXPECT_EQ(whole.status, 2) << whole.out;
  EXPECT_THAT(whole.out, HasSubstr("a fixed-base arm"));
}

}  // namespace
}  // namespace mobman
