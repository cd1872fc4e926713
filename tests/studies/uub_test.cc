// `mobman uub`: configuration, outputs, warnings and the reproducibility of a
// shortened study.
#include "uub.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "mobman/model/robot_description.h"
#include "support/test_support.h"
#include "uub_report.h"

namespace mobman {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

std::string ConfigError(const std::string& yaml) {
  return testing::ConfigErrorOf(LoadUubConfig, yaml);
}

TEST(UubConfig, BadValuesNameTheField) {
  EXPECT_THAT(ConfigError("controller:\n  kd: -1\n"),
              HasSubstr("Invalid option: arm.kd = -1, must be > 0"));
  EXPECT_THAT(ConfigError("controller:\n  current:\n    kp: 0\n"),
              HasSubstr("arm.current.kp = 0, must be > 0"));
  EXPECT_THAT(ConfigError("controller:\n  menn:\n    hidden: 0\n"),
              HasSubstr("controller.menn.hidden = 0, must be > 0"));
  EXPECT_THAT(ConfigError("controller:\n  lambda: 0\n"),
              HasSubstr("uub.controller.lambda = 0, must be > 0"));
  EXPECT_THAT(ConfigError("plant:\n  mismatch: 1.5\n"),
              HasSubstr("plant.mismatch = 1.5, must be in [0, 1)"));
  EXPECT_THAT(ConfigError("duration: 2\ntransient: 3\n"),
              HasSubstr("transient = 3, must be >= 0 and < duration"));
  EXPECT_THAT(ConfigError("reference:\n  goal: [0, 0, .nan, 0, 0]\n"), HasSubstr("not finite"));
  EXPECT_THAT(ConfigError("baselines: [pid]\n"), HasSubstr("unknown controller 'pid'"));
  EXPECT_THAT(ConfigError("controler:\n  kd: 1\n"),
              AllOf(HasSubstr("line 1"), HasSubstr("unknown key 'controler'")));
  EXPECT_THAT(ConfigError("bounds:\n  z_m: lots\n"), HasSubstr("bounds.z_m has the wrong type"));
  EXPECT_THAT(ConfigError("subsystems: [arm_fixed_base, wheels]\n"),
              HasSubstr("subsystems: 'wheels' is not one of"));
  EXPECT_THAT(ConfigError("subsystems: [platform]\n"),
              HasSubstr("subsystems must include arm_fixed_base"));
  EXPECT_THAT(ConfigError("negative_controls:\n  names: [no_motors]\n"),
              HasSubstr("negative_controls.names: 'no_motors' is not one of"));
  EXPECT_THAT(ConfigError("subsystems: [arm_fixed_base]\n"),
              HasSubstr("'platform_gains_hundredth' breaks the platform controller"));
  EXPECT_THAT(ConfigError("platform:\n  reference:\n    v: [0.3]\n"),
              HasSubstr("platform.reference: times, v and omega must be non-empty lists of equal"));
  // The segments themselves (VelocityReference::Validate, as the Python
  // module's PlatformController checks them).
  EXPECT_THAT(ConfigError("platform:\n  reference:\n    times: [1, 2, 3]\n"),
              HasSubstr("uub.platform.reference.times must start at 0"));
  EXPECT_THAT(ConfigError("platform:\n  reference:\n    ramp_time: -1\n"),
              HasSubstr("uub.platform.reference.ramp_time = -1, must be > 0"));
  EXPECT_THAT(ConfigError("platform:\n  controller:\n    k_v: 0\n"),
              HasSubstr("platform.k_v = 0, must be > 0"));
  EXPECT_THAT(ConfigError("integrator:\n  whole_robot_max_order: 7\n"),
              HasSubstr("integrator.whole_robot_max_order = 7, must be 1..5"));
  EXPECT_THAT(ConfigError("integrator:\n  max_jacobian_age: 0\n"),
              HasSubstr("integrator.max_jacobian_age = 0, must be >= 1"));
  EXPECT_THAT(ConfigError("integrator:\n  max_newton_iterations: 101\n"),
              HasSubstr("integrator.max_newton_iterations = 101, must be 1..100"));
}

// A shortened study: 3 trials of 1.5 s, one baseline, a two-gain sweep.
std::string ShortConfig(const std::string& extra = "") {
  return R"(trials: 3
duration: 1.5
transient: 1.0
series_trials: 2
baselines: [pd_gravity]
reference:
  move_time: 1.0
bounds:
  pilot_trials: 1
kd_sweep:
  values: [5.0, 20.0]
  trials: 1
subsystems: [arm_fixed_base]
negative_controls:
  names: []
)" + extra;
}

TEST(UubStudy, ShortStudyWritesEveryResultAndWarnsWhereTheTheoremDoesNotApply) {
  testing::TempDir dir;
  testing::WriteText(dir.file("c.yaml"), ShortConfig());
  const std::string out = dir.file("run");
  const testing::CommandResult r = testing::RunMobman("uub --quiet --no-plots --jobs 2 --config " +
                                                      dir.file("c.yaml") + " --out " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* f :
       {"trials.csv", "series.csv", "kd_sweep.csv", "bounds.json", "config.json", "summary.json"})
    EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
  // K_D = 10 is far below the theorem's K_D,min: a warning, not an error.
  EXPECT_THAT(r.out, HasSubstr("warning: K_D = 10 < K_D,min"));
  // 1.25 s from t_w on cannot separate the probe's frequencies (2.5 s
  // needed): the damping verdict does not apply, and says why.
  EXPECT_THAT(r.out, HasSubstr("arm_fixed_base: the damping verdict does not apply (the window"));
  const auto s = nlohmann::json::parse(testing::ReadText(out + "/summary.json"));
  EXPECT_EQ(s["trials"], 3);
  // With K_D and K_z far below what eqs. (37)-(38) require, the theorem does
  // not apply: no trial is counted as passed or failed against its bound.
  EXPECT_EQ(s["theorem"]["verdict"], "not_applicable");
  EXPECT_EQ(s["theorem"]["premises"]["kd"]["holds"], false);
  EXPECT_EQ(s["theorem"]["premises"]["kz"]["holds"], false);
  EXPECT_THAT(s["theorem"]["failed_premises"][0].get<std::string>(), HasSubstr("kd: required >= "));
  EXPECT_TRUE(s["passed"].is_null() && s["failed"].is_null());
  EXPECT_EQ(s["theorem"]["trials_inside_bound"].get<int>() +
                s["theorem"]["trials_outside_bound"].get<int>(),
            3);
  ASSERT_EQ(s["per_trial"].size(), 3u);
  for (const auto& t : s["per_trial"]) {
    EXPECT_TRUE(t.contains("bound") && t.contains("ultimate_error") && t.contains("entered_at"));
    EXPECT_EQ(t["status"], "ok");
    // The bound of the theorem is conservative: every trial is inside it.
    EXPECT_LT(t["ultimate_error"].get<double>(), t["bound"].get<double>());
  }
  EXPECT_EQ(s["subsystems"]["arm_fixed_base"]["damping"]["verdict"], "not_applicable");
  const auto& k = s["bounds"]["constants"]["estimated"];
  EXPECT_NE(std::find(k.begin(), k.end(), "epsilon_n"), k.end());
  EXPECT_GT(s["bounds"]["kd_min"].get<double>(), 10.0);
  // The sweep: the bound shrinks as 1 / K_D.
  ASSERT_EQ(s["kd_sweep"].size(), 2u);
  EXPECT_NEAR(s["kd_sweep"][0]["bound"].get<double>() / s["kd_sweep"][1]["bound"].get<double>(),
              4.0, 1e-9);
  const std::string csv = testing::ReadText(out + "/trials.csv");
  EXPECT_EQ(
      csv.substr(0, csv.find('\n')),
      "trial,subsystem,controller,status,payload,mismatch,disturbance,initial_error,in_ball,bound,"
      "ultimate_error,entered_at,settled_at,weight_norm_max,weight_bound,rms_error,peak_error,"
      "effort_rms,eta_ultimate,rho2_measured,x1_norm_max,inside_bound,pass,tight_error,"
      "tight_bound,tight_pass,w_sup,w_bound,steps,rhs_evals");
  EXPECT_TRUE(s["controllers"].contains("menn") && s["controllers"].contains("pd_gravity"));
}

TEST(UubStudy, TheTightBoundHoldsOnEverySubsystemAndTheNegativeControlsViolateIt) {
  // Two trials of 5 s per subsystem (the tight bound's t_w = 1.5 s, its
  // ultimate error from 3 s), two pilots per plant, every negative control on
  // the first two trials' plants.
  testing::TempDir dir;
  testing::WriteText(dir.file("c.yaml"), R"(trials: 2
duration: 5.0
transient: 3.0
series_trials: 0
baselines: []
bounds:
  pilot_trials: 2
kd_sweep:
  values: []
  trials: 0
negative_controls:
  trials: 2
)");
  const std::string out = dir.file("run");
  const testing::CommandResult r = testing::RunMobman("uub --quiet --no-plots --jobs 2 --config " +
                                                      dir.file("c.yaml") + " --out " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto s = nlohmann::json::parse(testing::ReadText(out + "/summary.json"));
  for (const char* name : {"arm_fixed_base", "arm_on_platform", "platform"}) {
    SCOPED_TRACE(name);
    const auto& sub = s["subsystems"][name];
    EXPECT_EQ(sub["verdict"], "holds");
    EXPECT_EQ(sub["trials"], 2);
    EXPECT_EQ(sub["tight_passed"], 2);
    // Within 20x of what the plant does (0.20, 0.15 and 0.094 measured on
    // this run; the whole robot's disturbance bound comes from pilots at
    // the envelope's corners, stops from full speed among them, so a
    // random trial sits further below it); at most 1, since the bound held.
    EXPECT_GE(sub["tightness_median"].get<double>(), 0.05);
    EXPECT_LE(sub["tightness_max"].get<double>(), 1.0);
    for (const auto& [premise, p] : sub["premises"].items()) EXPECT_EQ(p["holds"], true) << premise;
  }
  // Each broken loop leaves the design's bound (measured: largest error /
  // bound 3.2, 11.9, 1.4 and, for the platform's, 1.3), so the verification
  // can tell it from the design.
  std::map<std::string, nlohmann::json> controls;
  for (const auto& n : s["negative_controls"]) controls[n["name"]] = n;
  ASSERT_EQ(controls.size(), 5u);
  for (const char* name :
       {"adaptation_off", "kd_hundredth", "disturbance_beyond_bound", "platform_gains_hundredth"}) {
    EXPECT_EQ(controls[name]["verdict"], "violated") << name;
    EXPECT_GE(controls[name]["trials_violating"].get<int>(), 1) << name;
    EXPECT_EQ(controls[name]["detected"], true) << name;
  }
  // The robust term's sign costs 2 K_z (||Z_hat|| + z_max) of the arm's
  // damping: the error grows by a third, inside a bound 2.4 times above it,
  // so the tight bound cannot see it; the damping verdict does, paired with
  // the design on the same two plants (measured 0.801 +- 0.003 of the
  // design's damping delivered, 0.9 required).
  const auto& sign = controls["robust_sign_as_printed"];
  EXPECT_EQ(sign["damping"]["verdict"], "violated");
  EXPECT_LT(sign["damping"]["delivered"].get<double>(), 0.85);
  EXPECT_EQ(sign["detected"], true);
  EXPECT_EQ(s["negative_controls_detected"].get<int>(), 5);
  EXPECT_THAT(r.out, Not(HasSubstr("cannot tell this broken loop from the design")));
  // The design is never found to lose damping. On two trials of 3.5 s
  // measured windows its verdict holds (the arm: 1.15 +- 0.087 and
  // 1.33 +- 0.14) or is inconclusive (the platform: 1.11 +- 0.14 straddles
  // 0.9), and says so.
  for (const char* name : {"arm_fixed_base", "arm_on_platform", "platform"}) {
    const auto& d = s["subsystems"][name]["damping"];
    EXPECT_NE(d["verdict"], "violated") << name;
    EXPECT_NE(d["verdict"], "not_applicable") << name;
    EXPECT_EQ(d["runs_judged"], 2) << name;
    EXPECT_GT(d["standard_error"].get<double>(), 0.0) << name;
  }
  // The verdict's power: the design less a fraction L of its arm damping
  // delivers about 1 - L of the design's on the same plants (measured
  // 0.956, 0.913, 0.867, 0.825, 0.740 for L = 0.05 ... 0.3: the friction's
  // share of the damping does not scale with K_D), within 0.05 of it; the
  // 20 % and 30 % losses are detected, the 5 % loss holds.
  const auto& power = s["damping_power"]["losses"];
  ASSERT_EQ(power.size(), 5u);
  for (const auto& p : power) {
    EXPECT_NEAR(p["delivered"].get<double>(), 1.0 - p["loss"].get<double>(), 0.05) << p["loss"];
    if (p["loss"].get<double>() >= 0.2) {
      EXPECT_EQ(p["verdict"], "violated") << p["loss"];
    }
    if (p["loss"].get<double>() <= 0.05) {
      EXPECT_EQ(p["verdict"], "holds") << p["loss"];
    }
  }
  // One row per trial and subsystem, and one per negative-control run.
  const std::string csv = testing::ReadText(out + "/trials.csv");
  for (const char* row : {"\n0,arm_fixed_base,menn,ok,", "\n1,arm_on_platform,menn,ok,",
                          "\n1,platform,platform_menn,ok,"})
    EXPECT_THAT(csv, HasSubstr(row));
  const std::string negative = testing::ReadText(out + "/negative_controls.csv");
  EXPECT_EQ(std::count(negative.begin(), negative.end(), '\n'), 1 + 5 * 2);
}

TEST(UubStudy, TheWholeRobotsTrialsCoverTheNavigationsEnvelopeAndTheBoundsHoldOnIt) {
  // Two whole-robot trials of 10 s (about six planner-like segments each);
  // without the damping probe, which triples the integrator's steps and has
  // its own test above.
  testing::TempDir dir;
  testing::WriteText(dir.file("c.yaml"), R"(trials: 2
plant: {probe: 0}
series_trials: 0
baselines: []
bounds:
  pilot_trials: 2
kd_sweep:
  values: []
  trials: 0
negative_controls:
  names: []
)");
  const std::string out = dir.file("run");
  const testing::CommandResult r = testing::RunMobman("uub --quiet --no-plots --jobs 2 --config " +
                                                      dir.file("c.yaml") + " --out " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto s = nlohmann::json::parse(testing::ReadText(out + "/summary.json"));
  for (const char* name : {"arm_on_platform", "platform"})
    EXPECT_EQ(s["subsystems"][name]["verdict"], "holds") << name;
  // The trials drew their references within the shipped scenario's planner
  // limits (plus the 10 % margin): a spot turn at the planner's 1 rad/s
  // with the shoulder moving, and the artificial force at the arm planner's
  // bound on every joint while turning (measured: 1.1 rad/s, the shoulder
  // at 0.66 rad/s, every force at its bound). The envelope is certified.
  const auto& covered = s["envelope_covered"]["turning"];
  EXPECT_GE(covered["omega"].get<double>(), 1.0);
  EXPECT_GE(covered["arm_speed"][1].get<double>(), 0.3);
  const auto& source = s["envelope_source"];
  EXPECT_EQ(source["scenario"], "section5");
  for (int j = 0; j < 5; ++j) {
    const double planner_bound = source["force_bound"][j].get<double>() / 1.1;
    EXPECT_GE(covered["force"][j].get<double>(), planner_bound) << j;
  }
  EXPECT_EQ(s["envelope_certified"], true);
  const auto file = nlohmann::json::parse(testing::ReadText(out + "/envelope.json"));
  EXPECT_EQ(file["envelope_covered"], s["envelope_covered"]);
  EXPECT_EQ(file["robot"], "rv_m1_platform");
}

// --from-runs: the whole robot's trials replay a recorded navigate run's
// references (the run's own envelope covers what the trials were driven
// with); a directory without runs or a file without a reference column is
// one message naming it.
TEST(UubStudy, TheWholeRobotReplaysRecordedNavigateRuns) {
  testing::TempDir dir;
  const std::string runs = dir.file("runs");
  std::filesystem::create_directories(runs);
  const testing::CommandResult nav =
      testing::RunMobman("navigate --t-max 20 --no-plots --quiet --out " + runs + "/a");
  ASSERT_EQ(nav.status, 1) << nav.out;  // not at the goal after 20 s
  testing::WriteText(dir.file("c.yaml"), R"(trials: 1
duration: 6.0
transient: 3.0
series_trials: 0
baselines: []
bounds:
  pilot_trials: 1
kd_sweep:
  values: []
  trials: 0
negative_controls:
  names: []
)");
  const std::string out = dir.file("run");
  const std::string uub = "uub --quiet --no-plots --jobs 2 --config " + dir.file("c.yaml");
  const testing::CommandResult r =
      testing::RunMobman(uub + " --from-runs " + runs + " --out " + out);
  ASSERT_LE(r.status, 1) << r.out;
  const auto s = nlohmann::json::parse(testing::ReadText(out + "/summary.json"));
  const auto& src = s["envelope_source"];
  ASSERT_EQ(src["runs"].size(), 1u);
  EXPECT_EQ(src["runs"][0], runs + "/a/trajectory.csv");
  ASSERT_EQ(src["replays"].size(), 1u);
  const double offset = src["replays"][0]["offset"].get<double>();
  // A 6 s window of the 20 s recording.
  EXPECT_GE(offset, 0.0);
  EXPECT_LE(offset, 14.0);
  // The trial was driven with the recording's references: within the run's
  // own envelope (the spline through its records overshoots them by a
  // little: 2 % allowed), and no artificial force (not recorded).
  const auto run = nlohmann::json::parse(testing::ReadText(runs + "/a/summary.json"));
  const auto& covered = s["envelope_covered"]["all"];
  EXPECT_LE(covered["v"].get<double>(), 1.02 * run["envelope"]["all"]["v"].get<double>());
  EXPECT_LE(covered["omega"].get<double>(), 1.02 * run["envelope"]["all"]["omega"].get<double>());
  EXPECT_GT(covered["v"].get<double>(), 0.05);  // it moved
  EXPECT_EQ(covered["force"].size(), 0u);
  // Bad input, before any run.
  std::filesystem::create_directories(dir.file("empty"));
  const testing::CommandResult none =
      testing::RunMobman(uub + " --from-runs " + dir.file("empty") + " --out " + dir.file("x"));
  EXPECT_EQ(none.status, 2);
  EXPECT_THAT(none.out, HasSubstr("'" + dir.file("empty") + "': no trajectory.csv in it"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("x")));
  std::string traj = testing::ReadText(runs + "/a/trajectory.csv");
  traj.replace(traj.find(",shoulder_d,"), 12, ",shoulder_x,");
  testing::WriteText(runs + "/a/trajectory.csv", traj);
  const testing::CommandResult col =
      testing::RunMobman(uub + " --from-runs " + runs + " --out " + dir.file("y"));
  EXPECT_EQ(col.status, 2);
  EXPECT_THAT(col.out, HasSubstr("trajectory.csv': no column 'shoulder_d'"));
}

// The certification's negative control: a study whose whole-robot verdict
// is not `holds` certifies nothing (envelope_certified false, which
// navigate refuses); the same result with its verdicts as run certifies.
TEST(UubStudy, AnEnvelopeIsCertifiedOnlyWhenEveryWholeRobotVerdictHolds) {
  testing::TempDir dir;
  testing::WriteText(dir.file("c.yaml"), R"(trials: 1
duration: 2.0
transient: 1.0
series_trials: 0
baselines: []
bounds:
  pilot_trials: 1
kd_sweep:
  values: []
  trials: 0
negative_controls:
  names: []
)");
  const UubConfig c = LoadUubConfig(dir.file("c.yaml"));
  const RobotDescription& robot = testing::DefaultRobot();
  const UubResult res = RunUub(c, robot, LoadUubNominalModel(c, robot), {2, {}});
  ASSERT_EQ(res.subsystems.size(), 3u);
  const bool held = res.subsystems[1].result.verdict == UubVerdict::kHolds &&
                    res.subsystems[2].result.verdict == UubVerdict::kHolds;
  EXPECT_EQ(MakeUubReport(res).envelope["envelope_certified"], held);
  for (size_t k : {1, 2}) {
    UubResult broken = res;
    broken.subsystems[k].result.verdict = UubVerdict::kViolated;
    const auto envelope = MakeUubReport(broken).envelope;
    EXPECT_EQ(envelope["envelope_certified"], false) << broken.subsystems[k].name;
    EXPECT_EQ(envelope["envelope_verdicts"][broken.subsystems[k].name], "violated");
  }
}

// The shipped certified envelope is the shipped study's: its references'
// limits are those the shipped configuration draws from the shipped
// scenario today (a scenario or configuration change that moves them makes
// it stale: regenerate it, docs/uub.md#operating-envelope).
TEST(UubStudy, TheShippedCertifiedEnvelopeIsOfTheShippedConfiguration) {
  const auto shipped = nlohmann::json::parse(testing::ReadText(
      std::string(MOBMAN_SOURCE_DIR) + "/studies/models/certified-envelope.json"));
  const UubConfig c = LoadUubConfig(std::string(MOBMAN_SOURCE_DIR) + "/studies/configs/uub.yaml");
  const RobotDescription robot = testing::DefaultRobot();
  const UubEnvelopeSource e = UubEnvelopeFrom(c, robot, LoadUubNominalModel(c, robot));
  const auto& src = shipped["envelope_source"];
  EXPECT_EQ(shipped["trials"], c.trials);
  EXPECT_EQ(shipped["envelope_certified"], true);
  EXPECT_DOUBLE_EQ(src["max_yaw_rate"].get<double>(), e.limits.max_yaw_rate);
  EXPECT_DOUBLE_EQ(src["max_speed"].get<double>(), e.limits.max_speed);
  EXPECT_DOUBLE_EQ(src["velocity_ramp"].get<double>(), e.limits.velocity_ramp);
  EXPECT_DOUBLE_EQ(src["arm_max_speed"].get<double>(), e.limits.arm_max_speed);
  for (int j = 0; j < e.limits.force_bound.size(); ++j) {
    EXPECT_DOUBLE_EQ(src["force_bound"][j].get<double>(), e.limits.force_bound[j]) << j;
    EXPECT_DOUBLE_EQ(src["arm_low"][j].get<double>(), e.limits.arm_low[j]) << j;
    EXPECT_DOUBLE_EQ(src["arm_high"][j].get<double>(), e.limits.arm_high[j]) << j;
  }
}

TEST(UubStudy, SameSeedGivesTheSameTrialsWhateverTheJobs) {
  testing::TempDir dir;
  testing::WriteText(dir.file("c.yaml"), ShortConfig("initial_error:\n  scale: 1.5\n"));
  const auto run = [&](const std::string& name, int jobs) {
    const std::string out = dir.file(name);
    const testing::CommandResult r =
        testing::RunMobman("uub --quiet --no-plots --jobs " + std::to_string(jobs) +
                           " --trials 2 --config " + dir.file("c.yaml") + " --out " + out);
    EXPECT_EQ(r.status, 0) << r.out;
    return std::make_pair(r.out, nlohmann::json::parse(testing::ReadText(out + "/summary.json")));
  };
  const auto [out1, a] = run("a", 1);
  const auto [out2, b] = run("b", 2);
  // Outside the ball the theorem does not apply: said, and the trial kept.
  EXPECT_THAT(out1, HasSubstr("start outside the admissible ball"));
  ASSERT_EQ(a["per_trial"].size(), 2u);
  EXPECT_EQ(a["per_trial"], b["per_trial"]);
  EXPECT_EQ(a["bounds"], b["bounds"]);
}

TEST(UubStudy, AnIdentifiedNominalModelIsUsedAndRecorded) {
  testing::TempDir dir;
  testing::WriteText(dir.file("c.yaml"), ShortConfig("nominal_model: identified\n"));
  const std::string out = dir.file("run");
  const testing::CommandResult r = testing::RunMobman(
      "uub --quiet --no-plots --trials 1 --config " + dir.file("c.yaml") + " --out " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto config = nlohmann::json::parse(testing::ReadText(out + "/config.json"));
  EXPECT_THAT(config["nominal_model"].get<std::string>(),
              ::testing::EndsWith("/models/rv-m1-identified.yaml"));
  // A file that is not there: one line naming it, before anything runs.
  testing::WriteText(dir.file("bad.yaml"), "nominal_model: missing-model.yaml\n");
  const testing::CommandResult bad =
      testing::RunMobman("uub --config " + dir.file("bad.yaml") + " --out " + dir.file("o"));
  EXPECT_EQ(bad.status, 2) << bad.out;
  EXPECT_THAT(bad.out, HasSubstr(dir.file("missing-model.yaml")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("o")));
}

TEST(UubStudy, BadConfigurationIsOneLineAndNoRunDirectory) {
  testing::TempDir dir;
  testing::WriteText(dir.file("c.yaml"), "controller:\n  kd: 0\n");
  const testing::CommandResult r =
      testing::RunMobman("uub --config " + dir.file("c.yaml") + " --out " + dir.file("run"));
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "mobman: error: Invalid option: arm.kd = 0, must be > 0\n");
  EXPECT_FALSE(std::filesystem::exists(dir.file("run")));
}

}  // namespace
}  // namespace mobman
