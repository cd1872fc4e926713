// `mobman accuracy`: configuration, outputs and the ordering of methods on a
// shortened scenario.
#include "accuracy.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "mobman/model/parametric_model.h"
#include "mobman/model/robot_description.h"
#include "support/test_support.h"

namespace mobman {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

std::string ConfigError(const std::string& yaml) {
  return testing::ConfigErrorOf(LoadAccuracyConfig, yaml);
}

TEST(AccuracyConfig, BadValuesNameTheField) {
  EXPECT_THAT(ConfigError("sweep:\n  tolerances: [1.0e-4, -1]\n"),
              HasSubstr("accuracy.sweep.tolerances = -1, must be > 0 and < 1"));
  EXPECT_THAT(ConfigError("reference:\n  rtol: .nan\n"),
              HasSubstr("accuracy.reference.rtol = nan"));
  EXPECT_THAT(ConfigError("sweep:\n  adaptive: [cvode, verlet]\n"),
              AllOf(HasSubstr("unknown integrator 'verlet'"), HasSubstr("rk-merson")));
  EXPECT_THAT(ConfigError("sweep:\n  adaptive: [euler]\n"), HasSubstr("is fixed-step"));
  EXPECT_THAT(ConfigError("duration: 1.0\nsample_interval: 2.0\n"),
              HasSubstr("sample_interval = 2, must be <= duration"));
  EXPECT_THAT(ConfigError("duration: 0\n"), HasSubstr("accuracy.duration = 0, must be > 0"));
  EXPECT_THAT(ConfigError("sweep:\n  tolerance: [1.0e-4]\n"),
              AllOf(HasSubstr("line 2"), HasSubstr("unknown key 'sweep.tolerance'")));
  EXPECT_THAT(ConfigError("sweep:\n  max_steps: many\n"),
              HasSubstr("sweep.max_steps has the wrong type"));
  EXPECT_THAT(ConfigError("duration: [1\n"), HasSubstr("not valid YAML"));
  EXPECT_THAT(ConfigError("rotor_models:\n  compare: [massless]\n"),
              AllOf(HasSubstr("rotor_models.compare: unknown rotor model 'massless'"),
                    HasSubstr("bodies, armature or gyrostat")));
  EXPECT_THAT(ConfigError("rotor_models:\n  compare: [armature, armature]\n"),
              HasSubstr("rotor_models.compare lists 'armature' twice"));
  EXPECT_THAT(ConfigError("rotor_models:\n  integrators: [rk4]\n"),
              HasSubstr("rotor_models.integrators: 'rk4' is fixed-step"));
  EXPECT_THAT(ConfigError("rotor_models:\n  rtol: 2\n"),
              HasSubstr("accuracy.rotor_models.rtol = 2, must be > 0 and < 1"));
  EXPECT_THAT(ConfigError("sweep:\n  cvode_newton_coefficient: 0\n"),
              HasSubstr("accuracy.sweep.cvode_newton_coefficient = 0, must be > 0"));
  EXPECT_THAT(ConfigError("scenarios:\n  names: [arm_into_wall]\n"),
              AllOf(HasSubstr("scenarios.names: unknown scenario 'arm_into_wall'"),
                    HasSubstr("arm_into_stop, turn_near_saturation")));
  EXPECT_THAT(ConfigError("scenarios:\n  names: [arm_into_stop, arm_into_stop]\n"),
              HasSubstr("scenarios.names lists 'arm_into_stop' twice"));
  EXPECT_THAT(ConfigError("scenarios:\n  duration: -1\n"),
              HasSubstr("accuracy.scenarios.duration = -1, must be > 0"));
  EXPECT_THAT(ConfigError("scenarios:\n  adaptive: [rk4]\n"),
              HasSubstr("scenarios.adaptive: 'rk4' is not an adaptive integrator"));
}

// A study of CVODE alone, its own scenario 0.1 s, the further scenarios
// `scenario_duration` long.
AccuracyConfig CvodeWithScenarios(double scenario_duration) {
  AccuracyConfig c;
  c.duration = 0.1;
  c.adaptive = {"cvode"};
  c.tolerances = {1e-4, 1e-6};
  c.fixed.clear();
  c.l_values.clear();
  c.rotor_models.clear();
  c.rotor_integrators.clear();
  c.scenario_duration = scenario_duration;
  c.scenario_adaptive = {"cvode"};
  return c;
}

// The further scenarios do what they are named for: the shoulder and the
// elbow end in their stops, the platform turns with its wheels at 0.95 of
// their limit; each has its own verdicts and sweep.
TEST(AccuracyStudy, FurtherScenariosDriveTheArmIntoItsStopsAndTurnNearSaturation) {
  const RobotDescription& robot = testing::DefaultRobot();
  const AccuracyResult r = RunAccuracy(CvodeWithScenarios(1.5), robot);
  ASSERT_TRUE(r.complete) << r.failure;
  ASSERT_EQ(r.scenarios.size(), 2u);
  for (const AccuracyScenarioOutcome& s : r.scenarios) {
    ASSERT_TRUE(s.complete) << s.name << ": " << s.failure;
    ASSERT_EQ(s.runs.size(), 4u);  // the reference, the check, two tolerances
    EXPECT_EQ(s.proportionality.size(), 1u);
    EXPECT_NE(s.proportionality[0].second.verdict, "not_applicable") << s.name;
    EXPECT_FALSE(s.description.empty());
  }
  const ArmStructure arm = BuildArmStructure(robot);
  const Trajectory& stop = r.scenarios[0].runs[0].result;  // its reference
  EXPECT_EQ(r.scenarios[0].name, "arm_into_stop");
  EXPECT_DOUBLE_EQ(stop.t.back(), 1.5);
  for (int j : {1, 2}) {
    // In the stop at the end, at rest: past the limit (the stop is a
    // 2000 N m/rad spring; the saturated PD and gravity push the shoulder
    // 0.044 rad into it, measured) and held well short of the goal 0.3 rad
    // past it; its speed under 0.05 rad/s.
    const double q = stop.q.back()[3 + j], limit = arm.q_upper[j];
    EXPECT_GT(q, limit) << arm.joint_names[size_t(j)];
    EXPECT_LT(q, limit + 0.15) << arm.joint_names[size_t(j)];
    EXPECT_LT(std::abs(stop.nu.back().tail(arm.n())[j]), 0.05) << arm.joint_names[size_t(j)];
  }
  const AccuracyScenarioOutcome& turn = r.scenarios[1];
  EXPECT_EQ(turn.name, "turn_near_saturation");
  EXPECT_DOUBLE_EQ(turn.config.wheel_right_volts, 0.95 * 24.0);  // the wheels' 24 V limit
  EXPECT_DOUBLE_EQ(turn.config.wheel_left_volts, -0.95 * 24.0);
  // Turning on the spot: the heading moves by over a radian in 1.5 s and
  // the platform's origin by under a centimetre per radian of it.
  const Eigen::VectorXd& end = turn.runs[0].result.q.back();
  EXPECT_GT(std::abs(end[2]), 1.0);
  EXPECT_LT(std::hypot(end[0], end[1]), 0.01 * std::abs(end[2]));
}

// CVODE locates where the model switches: in arm_into_stop the elbow's PD
// command leaves its saturation and then the elbow enters its upper stop
// (measured at 0.17 and 0.30 s), each a kink it restarts at; the stop's
// event lies between the reference's samples on either side of the limit,
// and the run at 1e-6 finds every event the reference found within 5 ms
// (measured 0.7 ms on the 3 s scenario). The negative control: with
// locate_events off the same run crosses the limit and locates nothing.
TEST(AccuracyStudy, CvodeLocatesTheStopAndTheSaturationAndRestartsThere) {
  AccuracyConfig c = CvodeWithScenarios(0.35);
  c.scenario_names = {"arm_into_stop"};
  c.tolerances = {1e-6};
  const RobotDescription& robot = testing::DefaultRobot();
  const AccuracyResult r = RunAccuracy(c, robot);
  ASSERT_TRUE(r.complete) << r.failure;
  const AccuracyScenarioOutcome& s = r.scenarios.at(0);
  const Trajectory& ref = s.runs.at(0).result;
  ASSERT_TRUE(ref.events_located);
  const double limit = BuildArmStructure(robot).q_upper[2];  // the elbow
  bool stop = false, saturation = false;
  for (const LocatedEvent& e : ref.events) {
    const SwitchingFunction& f = s.switching_functions.at(size_t(e.index));
    if (f.name == "elbow lower saturation" || f.name == "elbow upper saturation") {
      saturation = true;
      EXPECT_TRUE(e.restarted);
    }
    if (f.name != "elbow upper stop") continue;
    stop = true;
    EXPECT_EQ(e.direction, 1);
    EXPECT_TRUE(e.restarted);
    const size_t k = size_t(e.t / c.sample_interval);  // the sample before it
    EXPECT_LT(ref.q.at(k)[5], limit);
    EXPECT_GT(ref.q.at(k + 1)[5], limit);
  }
  EXPECT_TRUE(stop);
  EXPECT_TRUE(saturation);
  const AccuracyRun& fine = s.runs.at(2);  // the sweep at 1e-6
  ASSERT_EQ(fine.tolerance, 1e-6);
  EXPECT_EQ(fine.event_agreement.matched, fine.event_agreement.reference);
  EXPECT_GT(fine.event_agreement.reference, 2);
  EXPECT_LT(fine.event_agreement.max_time_error, 5e-3);

  c.locate_events = false;
  const AccuracyResult off = RunAccuracy(c, robot);
  ASSERT_TRUE(off.complete) << off.failure;
  const Trajectory& unlocated = off.scenarios.at(0).runs.at(0).result;
  EXPECT_FALSE(unlocated.events_located);
  EXPECT_TRUE(unlocated.events.empty());
  EXPECT_GT(unlocated.q.back()[5], limit);  // the elbow is in its stop all the same
}

// The further scenarios inherit the study's reference: a coarse one makes
// their verdicts fail as it makes the study's (the negative control of the
// scenarios' verdicts).
TEST(AccuracyStudy, ACoarseReferenceViolatesTheFurtherScenariosProportionalityToo) {
  AccuracyConfig c = CvodeWithScenarios(0.3);
  c.reference_rtol = 1e-5;
  c.tolerances = {1e-5, 1e-6, 1e-7};
  const AccuracyResult r = RunAccuracy(c, testing::DefaultRobot());
  ASSERT_TRUE(r.complete) << r.failure;
  for (const AccuracyScenarioOutcome& s : r.scenarios)
    EXPECT_EQ(s.proportionality.at(0).second.verdict, "violated") << s.name;
}

// --scenario-seed: the same seed, the same scenario; another, another; every
// drawn value within its limits.
TEST(AccuracyStudy, ADrawnScenarioIsReproducibleAndWithinTheLimits) {
  const RobotDescription& robot = testing::DefaultRobot();
  const ArmStructure arm = BuildArmStructure(robot);
  const AccuracyConfig base;
  EXPECT_EQ(DrawAccuracyScenario(base, 3, robot).arm_goal,
            DrawAccuracyScenario(base, 3, robot).arm_goal);
  EXPECT_NE(DrawAccuracyScenario(base, 3, robot).arm_goal,
            DrawAccuracyScenario(base, 4, robot).arm_goal);
  for (unsigned seed = 0; seed < 50; ++seed) {
    const AccuracyConfig s = DrawAccuracyScenario(base, seed, robot);
    ASSERT_EQ(s.arm_goal.size(), size_t(arm.n()));
    for (int j = 0; j < arm.n(); ++j) {
      EXPECT_GE(s.arm_goal[size_t(j)], arm.q_lower[j] + 0.1 - 1e-12);
      EXPECT_LE(s.arm_goal[size_t(j)], arm.q_upper[j] - 0.1 + 1e-12);
    }
    EXPECT_LE(std::abs(s.wheel_right_volts), 0.9 * 24.0);
    EXPECT_LE(std::abs(s.wheel_left_volts), 0.9 * 24.0);
    EXPECT_GE(s.payload, 0.0);
    EXPECT_LE(s.payload, 1.2);
    EXPECT_EQ(s.q0, base.q0);  // the start is the study's
  }
}

// A 0.3 s version of the default study: every integrator, two settings each,
// an explicit Euler step beyond its stability limit and a short inductance
// sweep. About 15 s on two cores.
TEST(AccuracyStudy, ShortScenarioWritesResultsAndRanksMethods) {
  testing::TempDir dir;
  testing::WriteText(dir.file("c.yaml"), R"(duration: 0.3
sample_interval: 0.05
reference:
  rtol: 1.0e-9
sweep:
  tolerances: [1.0e-4, 1.0e-6]
  steps: [6.0e-4, 1.0e-4]
inductance_sweep:
  values: [2.0e-2, 2.0e-5]
  duration: 0.02
  integrators: [cvode, rk-merson]
scenarios:
  duration: 0.1
  adaptive: [cvode]
)");
  const std::string out = dir.file("run");
  const testing::CommandResult r = testing::RunMobman(
      "accuracy --quiet --no-plots --jobs 2 --config " + dir.file("c.yaml") + " --out " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* f : {"work_precision.csv", "inductance_sweep.csv", "rotor_models.csv",
                        "scenarios.csv", "events.csv", "config.json", "summary.json"})
    EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
  // The further scenarios: each its verdict, printed and in summary.json,
  // and its sweep's rows (two tolerances each).
  EXPECT_THAT(r.out, HasSubstr("scenario arm_into_stop, cvode: "));
  EXPECT_THAT(r.out, HasSubstr("scenario turn_near_saturation, cvode: "));
  {
    const auto s = nlohmann::json::parse(testing::ReadText(out + "/summary.json"));
    ASSERT_EQ(s["scenarios"].size(), 2u);
    EXPECT_EQ(s["scenarios"][0]["name"], "arm_into_stop");
    EXPECT_TRUE(s["scenarios"][1]["proportionality"].contains("cvode"));
    const std::string sc = testing::ReadText(out + "/scenarios.csv");
    EXPECT_EQ(std::count(sc.begin(), sc.end(), '\n'), 1 + 2 * 2);
    // The located events: the reference's (CVODE) by kind, each CVODE
    // sweep run's agreement with them; every event a row of events.csv.
    const auto& ev = s["events"];
    EXPECT_TRUE(ev["reference_located"].get<bool>());
    EXPECT_GT(ev["reference"]["by_kind"]["voltage_saturation"].get<int>(), 0);
    EXPECT_EQ(ev["sweep"].size(), 2u);  // CVODE's two tolerances
    EXPECT_TRUE(s["scenarios"][0]["events"].contains("reference"));
    const std::string events = testing::ReadText(out + "/events.csv");
    EXPECT_EQ(events.substr(0, events.find('\n')),
              "scenario,run,integrator,tolerance,step,inductance,rotor_model,event,kind,direction,"
              "restarted,t");
    EXPECT_NE(events.find("own,reference,cvode,"), std::string::npos);
    EXPECT_NE(events.find("arm_into_stop,reference,cvode,"), std::string::npos);
  }
  const std::string csv = testing::ReadText(out + "/work_precision.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "integrator,tolerance,step,error,error_q,error_u,error_current,constraint_error,"
            "rhs_evals,steps,estimated_error");
  // The error along every sweep run: its largest value is the run's error.
  const std::string hist = testing::ReadText(out + "/error_history.csv");
  EXPECT_EQ(hist.substr(0, hist.find('\n')),
            "integrator,tolerance,step,t,error,error_q,error_u,error_current,constraint_error");
  double cvode_max = 0.0;
  int cvode_samples = 0;
  std::istringstream lines(hist);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("cvode,1e-06,,", 0) != 0) continue;
    ++cvode_samples;
    size_t at = 0;
    for (int k = 0; k < 4; ++k) at = line.find(',', at) + 1;
    cvode_max = std::max(cvode_max, std::stod(line.substr(at, line.find(',', at) - at)));
  }
  EXPECT_EQ(cvode_samples, 7);  // 0, 0.05, ..., 0.3 s
  const auto s = nlohmann::json::parse(testing::ReadText(out + "/summary.json"));
  // The reference is checked by a second, different method.
  EXPECT_LT(s["reference"]["agreement_relative"].get<double>(), 1e-6);
  // Explicit Euler at 6e-4 s is beyond the stability limit of the ~0.15 ms
  // electrical time constants: reported as a failure, not dropped.
  bool euler_failed = false;
  for (const auto& f : s["failures"])
    euler_failed |= f["integrator"] == "euler" && f["step"].get<double>() == 6e-4;
  EXPECT_TRUE(euler_failed) << s["failures"].dump();
  // The stiff electrics: CVODE at 1e-6 is more accurate than RK-Merson at
  // 1e-4 and needs fewer right-hand sides (RK-Merson is stability-limited).
  const auto& cv = s["integrators"]["cvode"][1];
  EXPECT_EQ(cvode_max, cv["observed_error"].get<double>());
  // The verdicts of the sweep: each adaptive integrator's tolerance
  // proportionality, and the reference-free estimate (the 1e-4 run against
  // the 1e-5 run: there is none, so no verdict).
  for (const char* m : {"cvode", "rk-merson", "cpodes", "semi-explicit-euler2"}) {
    EXPECT_TRUE(s["proportionality"].contains(m)) << m;
    EXPECT_EQ(s["error_estimate"][m]["verdict"], "not_applicable") << m;
  }
  const auto& rk = s["integrators"]["rk-merson"][0];
  EXPECT_LT(cv["observed_error"].get<double>(), 10 * rk["observed_error"].get<double>());
  EXPECT_LT(cv["rhs_evals"].get<double>(), rk["rhs_evals"].get<double>());
  // Euler's observed order is 1 (within 0.3) when both runs complete; here
  // the coarse one failed, so no order is claimed for it.
  EXPECT_FALSE(s["integrators"]["euler"][1].contains("observed_order"));
  const double fastest = s["stiffness"]["linearised"][0]["fastest_decay_rate_per_s"].get<double>();
  EXPECT_GT(fastest, 1e3);  // electrical: r / L ~ 4000-6700 1/s
  EXPECT_GT(s["stiffness"]["linearised"][0]["stiffness_ratio"].get<double>(), 100.0);
  // The rotor models against the gyrostat reference (the shipped robot's).
  // The rotor bodies have the gyrostat's dynamics: their difference is the
  // two integrations' at the reference tolerance 1e-9, far below the
  // armature's, which is its own error, not the integration's, and below
  // 1e-2 on 0.3 s (1e-3 measured on 1 s of the default scenario,
  // docs/model.md#rotor-models).
  const std::string rcsv = testing::ReadText(out + "/rotor_models.csv");
  EXPECT_EQ(rcsv.substr(0, rcsv.find('\n')),
            "rotor_model,integrator,tolerance,error,error_q,error_u,error_current,rhs_evals,steps");
  ASSERT_EQ(s["rotor_models"]["robot"], "gyrostat");
  const auto& bodies = s["rotor_models"]["compared"][0];
  ASSERT_EQ(bodies["rotor_model"], "bodies");
  EXPECT_LT(bodies["model_error"]["relative"].get<double>(), 1e-6);
  const auto& armature = s["rotor_models"]["compared"][1];
  ASSERT_EQ(armature["rotor_model"], "armature");
  EXPECT_FALSE(armature["same_as_robot"].get<bool>());
  const double model_error = armature["model_error"]["relative"].get<double>();
  EXPECT_GT(model_error, 1e-7);
  EXPECT_LT(model_error, 1e-2);
  EXPECT_TRUE(armature["at_rtol"]["cvode"]["complete"].get<bool>());
  EXPECT_GT(armature["at_rtol"]["cvode"]["robot_rhs_evals"].get<double>(), 0.0);
}

// The tolerance-proportionality verdict's negative control: against a
// reference at rtol 1e-5, the runs at 1e-6 and 1e-7 measure the reference's
// own error (about 1e-5), which is far more than 30 times their tolerance.
// CVODE alone over `sweep` (the rest of a configuration before it), with
// the shortest inductance sweep and no other rotor model: the summary.
nlohmann::json CvodeOnlySummary(const testing::TempDir& dir, const std::string& name,
                                const std::string& head) {
  testing::WriteText(dir.file(name + ".yaml"), head + R"(  fixed: []
inductance_sweep:
  values: [2.0e-2]
  duration: 0.01
  integrators: [cvode]
rotor_models:
  compare: [gyrostat]
scenarios:
  names: []
)");
  const std::string out = dir.file("run-" + name);
  const testing::CommandResult r =
      testing::RunMobman("accuracy --quiet --no-plots --jobs 2 --config " +
                         dir.file(name + ".yaml") + " --out " + out);
  EXPECT_EQ(r.status, 0) << r.out;
  return nlohmann::json::parse(testing::ReadText(out + "/summary.json"));
}

TEST(AccuracyStudy, ACoarseReferenceViolatesToleranceProportionality) {
  testing::TempDir dir;
  const auto s = CvodeOnlySummary(dir, "coarse", R"(duration: 0.3
reference:
  rtol: 1.0e-5
sweep:
  adaptive: [cvode]
  tolerances: [1.0e-5, 1.0e-6, 1.0e-7]
)");
  const auto& v = s["proportionality"]["cvode"];
  EXPECT_EQ(v["verdict"], "violated") << v.dump();
  EXPECT_LE(v["breaks_at"].get<double>(), 1e-6);
  EXPECT_GT(v["worst_error_over_tolerance"].get<double>(), 30.0);
}

// Where CVODE's tolerance proportionality broke, and its treatment: the
// joints' smooth Coulomb friction, steep around zero speed, where every
// joint and wheel starts, with CVODE's default Newton convergence
// coefficient 0.1. Over the first 2 s of the default scenario CVODE's error
// at rtol 1e-6 is then above its error at 1e-5 (measured 3.7e-5 against
// 2.4e-5); without the friction it falls with the tolerance (3.8e-6 against
// 3.5e-5). A Jacobian formed at every step cures it (4.4e-6; 5 times the
// work): the corrector, iterating with a Jacobian formed before the steep
// region, stops at 0.1 of the error test's tolerance on an estimate of its
// own error that is wrong there. The study's coefficient, 0.001, makes the
// corrector's error negligible: the error falls again (4.4e-6 at 1e-6; 1.3
// times the work). The default 0.1 is the treatment's negative control.
TEST(AccuracyStudy, TheFrictionsZeroSpeedRegionBreaksCvodeUnlessTheNewtonIterationIsTight) {
  testing::TempDir dir;
  const auto verdict = [&](const std::string& friction, const std::string& coefficient) {
    return CvodeOnlySummary(dir, friction + coefficient,
                            "duration: 2.0\nscenario:\n  friction: " + friction +
                                "\nsweep:\n  adaptive: [cvode]\n"
                                "  tolerances: [1.0e-5, 1.0e-6]\n"
                                "  cvode_newton_coefficient: " +
                                coefficient + "\n")["proportionality"]["cvode"]["verdict"];
  };
  EXPECT_EQ(verdict("true", "0.1"), "violated");
  EXPECT_EQ(verdict("false", "0.1"), "holds");
  EXPECT_EQ(verdict("true", "0.001"), "holds");
}

TEST(AccuracyStudy, FailedReferenceIsReportedNotHidden) {
  testing::TempDir dir;
  testing::WriteText(dir.file("c.yaml"), R"(duration: 0.1
sweep:
  adaptive: [cvode]
  tolerances: [1.0e-4]
  fixed: []
  max_steps: 3
inductance_sweep:
  values: [2.0e-2]
  duration: 0.01
  integrators: [cvode]
)");
  const std::string out = dir.file("run");
  const testing::CommandResult r = testing::RunMobman("accuracy --quiet --no-plots --config " +
                                                      dir.file("c.yaml") + " --out " + out);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("the reference solution failed at t = "));
  const auto s = nlohmann::json::parse(testing::ReadText(out + "/summary.json"));
  EXPECT_FALSE(s["complete"].get<bool>());
  EXPECT_THAT(s["failure"].get<std::string>(), HasSubstr("CV_TOO_MUCH_WORK"));
}

TEST(AccuracyStudy, BadConfigurationIsOneLineBeforeAnythingRuns) {
  testing::TempDir dir;
  testing::WriteText(dir.file("c.yaml"), "sweep:\n  steps: [20.0]\n");
  const std::string out = dir.file("run");
  const testing::CommandResult r =
      testing::RunMobman("accuracy --no-plots --config " + dir.file("c.yaml") + " --out " + out);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("sweep.steps contains 20 s, longer than the run (10 s)"));
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace mobman
