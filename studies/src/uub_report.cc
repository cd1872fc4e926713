// `mobman uub`'s files from its result (uub_report.h, docs/uub.md).
#include "uub_report.h"

#include <algorithm>
#include <cmath>

#include "envelope_json.h"

namespace mobman {

namespace {

using Json = nlohmann::ordered_json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Json Finite(double v) {
  if (std::isfinite(v)) return v;
  return nullptr;
}

Json BoundsJson(const UubConstants& k, const UubBounds& b) {
  Json j;
  j["constants"] = {{"epsilon_n", k.epsilon_n},
                    {"tau_dm", k.tau_dm},
                    {"z_m", k.z_m},
                    {"q_m", k.q_m},
                    {"c_x", k.c_x},
                    {"r_x", k.r_x},
                    {"hidden", k.hidden},
                    {"current_loop_torque", k.current_loop_torque},
                    {"inertia_condition", k.inertia_condition},
                    {"estimated", k.estimated}};
  j["C0"] = b.c0;
  j["C1"] = b.c1;
  j["C2"] = b.c2;
  j["kd_min"] = Finite(b.kd_min);
  j["initial_ball"] = b.initial_ball;
  j["initial_ball_corrected"] = b.initial_ball_corrected;
  j["bound_a"] = Finite(b.bound_a);
  j["bound_z_tilde"] = Finite(b.bound_z);
  j["kd_sufficient"] = b.kd_sufficient;
  j["kz_sufficient"] = b.kz_sufficient;
  j["warnings"] = b.warnings;
  return j;
}

Json PremisesJson(const std::vector<UubPremise>& ps) {
  Json premises = Json::object();
  for (const UubPremise& p : ps) {
    premises[p.name] = {{"description", p.description},
                        {"required", p.required},
                        {"actual", p.actual},
                        {"relation", p.at_least ? ">=" : "<="},
                        {"holds", p.evaluable() ? Json(p.holds()) : Json("not_evaluable")}};
    if (!std::isfinite(p.required)) premises[p.name]["required"] = nullptr;
    if (!std::isfinite(p.actual)) premises[p.name]["actual"] = nullptr;
  }
  return premises;
}

bool Applicable(const UubResult& r) { return r.theorem.verdict != UubVerdict::kNotApplicable; }

// Inside the theorem's bound on ||a|| and the weights' bound.
bool Inside(const UubResult& res, const UubRunMeasures& m) {
  return InsideUubBounds({m.ok, m.ultimate_error, m.weight_norm_ultimate}, res.bounds.bound_a,
                         res.weight_bound);
}

const std::vector<std::string> kTrialColumns = {
    "trial",          "subsystem",    "controller",    "status",          "payload",
    "mismatch",       "disturbance",  "initial_error", "in_ball",         "bound",
    "ultimate_error", "entered_at",   "settled_at",    "weight_norm_max", "weight_bound",
    "rms_error",      "peak_error",   "effort_rms",    "eta_ultimate",    "rho2_measured",
    "x1_norm_max",    "inside_bound", "pass",          "tight_error",     "tight_bound",
    "tight_pass",     "w_sup",        "w_bound",       "steps",           "rhs_evals"};

// One row of trials.csv. theorem: the row is the fixed-base MENN's (the
// paper's bound applies); tight: that subsystem's tight bound of trial k
// (null: none).
void TrialRow(CsvTable* csv, const UubResult& res, const UubRun& run, const std::string& subsystem,
              bool theorem, const TightBoundEvaluation* tight, size_t k) {
  const UubRunMeasures& r = run.measures;
  const bool platform = subsystem == "platform";
  const auto arm = [&](double v) { return platform ? kNaN : v; };
  const auto thm = [&](double v) { return theorem ? v : kNaN; };
  const UubTightMeasure& m = platform ? r.platform_tight : r.arm_tight;
  const double tight_pass = tight && tight->result.verdict != UubVerdict::kNotApplicable && r.ok
                                ? (tight->error[k] <= tight->bound[k] ? 1.0 : 0.0)
                                : kNaN;
  const double inside = Inside(res, r) ? 1.0 : 0.0;
  csv->rowText(
      {std::to_string(run.spec.index), subsystem,
       platform ? std::string("platform_menn") : ArmLawName(run.spec.law), r.ok ? "ok" : "failed"},
      {run.payload, run.mismatch, run.disturbance, arm(r.initial_error),
       arm(r.initial_error < res.admissible_ball ? 1.0 : 0.0), thm(res.bounds.bound_a),
       platform ? r.ev_ultimate : r.ultimate_error, thm(r.entered_at), arm(r.settled_at),
       arm(r.weight_norm_max), thm(res.weight_bound), platform ? r.ev_rms : r.rms_error,
       arm(r.peak_error), arm(r.effort_rms), arm(r.eta_ultimate), arm(r.rho2_measured),
       arm(r.x1_norm_max), thm(inside),
       // Passed only against a bound whose premises hold.
       theorem && Applicable(res) ? inside : kNaN, tight ? tight->error[k] : kNaN,
       tight ? tight->bound[k] : kNaN, tight_pass, tight ? m.w_sup : kNaN,
       tight ? tight->disturbance_bound : kNaN, static_cast<double>(run.steps),
       static_cast<double>(run.rhs_evals)});
}

CsvTable TrialsTable(const UubResult& res) {
  CsvTable csv;
  csv.columns = kTrialColumns;
  const TightBoundEvaluation& fixed = res.subsystems.front();
  for (size_t i = 0; i < res.trials.size(); ++i)
    TrialRow(&csv, res, res.trials[i], "arm_fixed_base", true, &fixed, i);
  for (const UubRun& b : res.baseline_runs)
    TrialRow(&csv, res, b, "arm_fixed_base", false, nullptr, 0);
  for (const TightBoundEvaluation& t : res.subsystems) {
    if (t.name == "arm_fixed_base") continue;
    for (size_t i = 0; i < res.mobile_trials.size(); ++i)
      TrialRow(&csv, res, res.mobile_trials[i], t.name, false, &t, i);
  }
  return csv;
}

Json PerTrialJson(const UubResult& res) {
  Json per_trial = Json::array();
  const TightBoundEvaluation& fixed = res.subsystems.front();
  for (size_t i = 0; i < res.trials.size(); ++i) {
    const UubRunMeasures& r = res.trials[i].measures;
    const bool ok = Inside(res, r);
    per_trial.push_back({{"trial", i},
                         {"status", res.trials[i].status()},
                         {"bound", Finite(res.bounds.bound_a)},
                         {"ultimate_error", Finite(r.ultimate_error)},
                         {"entered_at", Finite(r.entered_at)},
                         {"settled_at", Finite(r.settled_at)},
                         {"weight_norm_max", r.weight_norm_max},
                         {"initial_error", Finite(r.initial_error)},
                         {"inside_bound", ok},
                         {"pass", Applicable(res) ? Json(ok) : nullptr},
                         {"tight_error", Finite(fixed.error[i])},
                         {"tight_bound", Finite(fixed.bound[i])}});
  }
  return per_trial;
}

// A damping verdict (docs/uub.md, "The damping verdict") in summary.json.
Json DampingJson(const DampingEvaluation& d) {
  const auto finite = [](const std::vector<double>& v) {
    Json a = Json::array();
    for (double x : v) a.push_back(Finite(x));
    return a;
  };
  Json j = {{"verdict", ToString(d.verdict)},
            {"delivered", Finite(d.delivered)},
            {"standard_error", Finite(d.standard_error)},
            {"required", 1.0 - d.tolerance},
            {"paired", !d.design_fraction.empty()},
            {"runs", d.runs},
            {"runs_judged", d.completed},
            {"delivered_median", Finite(FiniteMedian(d.fraction))},
            {"per_run", finite(d.fraction)}};
  if (!d.design_fraction.empty()) j["design_per_run"] = finite(d.design_fraction);
  if (!d.reason.empty()) j["reason"] = d.reason;
  return j;
}

CsvTable NegativeControlsTable(const UubResult& res) {
  CsvTable csv;
  csv.columns = {"negative_control", "trial",       "status",     "payload", "kd",
                 "tight_error",      "tight_bound", "tight_pass", "w_sup",   "w_bound",
                 "ultimate_error",   "rms_error"};
  const int per = res.negativeControlTrials();
  for (size_t k = 0; k < res.negative_controls.size(); ++k) {
    const TightBoundEvaluation& t = res.negative_controls[k];
    const bool platform = IsPlatformNegativeControl(t.name);
    for (int i = 0; i < per; ++i) {
      const UubRun& run = res.negative_runs[k * per + i];
      const UubRunMeasures& r = run.measures;
      csv.rowText({t.name, std::to_string(run.spec.index), r.ok ? "ok" : "failed"},
                  {run.payload, run.spec.kd, t.error[i], t.bound[i],
                   r.ok ? (t.error[i] <= t.bound[i] ? 1.0 : 0.0) : kNaN,
                   platform ? r.platform_tight.w_sup : r.arm_tight.w_sup, t.disturbance_bound,
                   platform ? r.ev_ultimate : r.ultimate_error, platform ? r.ev_rms : r.rms_error});
    }
  }
  return csv;
}

Json NegativeControlsJson(const UubResult& res) {
  Json out = Json::array();
  for (size_t k = 0; k < res.negative_controls.size(); ++k) {
    const TightBoundEvaluation& t = res.negative_controls[k];
    Json entry = {{"name", t.name},
                  {"description", UubNegativeControlDescription(t.name)},
                  {"verdict", ToString(t.result.verdict)},
                  {"trials", t.result.trials},
                  {"trials_violating", t.result.outside},
                  {"trials_incomplete", t.result.incomplete},
                  {"error_over_bound_median", Finite(t.tightness_median)},
                  {"error_over_bound_max", Finite(t.tightness_max)},
                  {"detected", res.negativeControlDetected(k)}};
    if (!t.result.failed_premises.empty()) entry["failed_premises"] = t.result.failed_premises;
    if (k < res.negative_damping.size()) entry["damping"] = DampingJson(res.negative_damping[k]);
    out.push_back(entry);
  }
  return out;
}

CsvTable SeriesTable(const UubResult& res) {
  CsvTable series;
  series.columns = {"trial", "t", "norm_a", "weight_norm", "norm_e"};
  for (size_t i = 0; i < res.trials.size(); ++i)
    for (const auto& row : res.trials[i].measures.series)
      series.row({static_cast<double>(i), row[0], row[1], row[2], row[3]});
  return series;
}

// kd_sweep.csv and summary.json's kd_sweep.
std::pair<CsvTable, Json> KdSweep(const UubResult& res) {
  const UubConfig& c = res.config;
  CsvTable sweep;
  sweep.columns = {"kd",   "bound", "ultimate_error_max", "ultimate_error_mean", "rms_error_mean",
                   "runs", "failed"};
  Json json = Json::array();
  const int per_kd = std::min(c.kd_sweep_trials, c.trials);
  for (size_t g = 0; g < c.kd_sweep.size(); ++g) {
    double mx = 0.0, sum = 0.0, rms = 0.0;
    int ok = 0, failed = 0;
    for (int i = 0; i < per_kd; ++i) {
      const UubRunMeasures& r = res.kd_sweep_runs[g * per_kd + i].measures;
      if (!r.ok) {
        ++failed;
        continue;
      }
      mx = std::max(mx, r.ultimate_error);
      sum += r.ultimate_error;
      rms += r.rms_error;
      ++ok;
    }
    const double mean = ok ? sum / ok : kNaN;
    const double bound = res.kd_sweep_bounds[g].bound_a;
    sweep.row({c.kd_sweep[g], bound, ok ? mx : kNaN, mean, ok ? rms / ok : kNaN,
               static_cast<double>(ok + failed), static_cast<double>(failed)});
    json.push_back({{"kd", c.kd_sweep[g]},
                    {"bound", Finite(bound)},
                    {"ultimate_error_max", Finite(ok ? mx : kNaN)},
                    {"ultimate_error_mean", Finite(mean)},
                    {"failed", failed}});
  }
  return {sweep, json};
}

// The tracking numbers of a controller over its runs.
Json ControllerStats(const std::vector<const UubRun*>& rs) {
  double rms = 0, peak = 0, effort = 0, worst_rms = 0;
  int ok = 0;
  for (const UubRun* run : rs) {
    const UubRunMeasures& r = run->measures;
    if (!r.ok) continue;
    rms += r.rms_error;
    peak += r.peak_error;
    effort += r.effort_rms;
    worst_rms = std::max(worst_rms, r.rms_error);
    ++ok;
  }
  return Json{{"runs", rs.size()},
              {"completed", ok},
              {"tracking_rms_mean", Finite(ok ? rms / ok : kNaN)},
              {"tracking_rms_worst", Finite(ok ? worst_rms : kNaN)},
              {"peak_error_ultimate_mean", Finite(ok ? peak / ok : kNaN)},
              {"effort_rms_mean", Finite(ok ? effort / ok : kNaN)}};
}

// Controllers side by side on the same trials, and the worst-case
// comparison: the trials with the largest payload (>= 1 kg) under the full
// mismatch.
std::pair<Json, Json> ControllersJson(const UubResult& res) {
  Json controllers;
  std::vector<const UubRun*> menn;
  for (const UubRun& r : res.trials) menn.push_back(&r);
  controllers["menn"] = ControllerStats(menn);
  const size_t nb = res.baselines.size();
  for (size_t b = 0; b < nb; ++b) {
    std::vector<const UubRun*> rs;
    for (size_t i = b; i < res.baseline_runs.size(); i += nb) rs.push_back(&res.baseline_runs[i]);
    controllers[ArmLawName(res.baselines[b])] = ControllerStats(rs);
  }
  Json comparison;
  for (size_t b = 0; b < nb; ++b) {
    double menn_rms = 0, base_rms = 0;
    int count = 0;
    for (size_t i = 0; i < res.trials.size(); ++i) {
      const UubRunMeasures& m = res.trials[i].measures;
      const UubRunMeasures& r = res.baseline_runs[i * nb + b].measures;
      if (!m.ok || !r.ok || res.trials[i].payload < 1.0) continue;
      menn_rms += m.rms_error;
      base_rms += r.rms_error;
      ++count;
    }
    comparison[ArmLawName(res.baselines[b])] = {
        {"trials_with_payload_at_least_1kg", count},
        {"menn_rms_over_baseline_rms", Finite(count ? menn_rms / base_rms : kNaN)}};
  }
  return {controllers, comparison};
}

// summary.json's damping_power: how large a loss of the arm's damping the
// damping verdict detects on the negative controls' plants.
Json DampingPowerJson(const UubResult& res) {
  Json losses = Json::array();
  for (size_t k = 0; k < res.damping_power.size(); ++k) {
    const DampingEvaluation& d = res.damping_power[k];
    losses.push_back({{"loss", res.config.damping_losses[k]},
                      {"kd", res.power_runs[k * res.negativeControlTrials()].spec.kd},
                      {"delivered", Finite(d.delivered)},
                      {"standard_error", Finite(d.standard_error)},
                      {"verdict", ToString(d.verdict)},
                      {"detected", d.verdict == UubVerdict::kViolated}});
  }
  return {{"tolerance", res.config.damping_tolerance},
          {"trials", res.negativeControlTrials()},
          {"losses", losses},
          {"smallest_loss_detected", Finite(res.dampingPowerDetected())}};
}

Json SubsystemsJson(const UubResult& res) {
  Json out = Json::object();
  for (size_t k = 0; k < res.subsystems.size(); ++k) {
    const TightBoundEvaluation& t = res.subsystems[k];
    out[t.name] = {
        {"trials", t.result.trials},
        {"tight_passed",
         t.result.verdict == UubVerdict::kNotApplicable ? Json(nullptr) : Json(t.passed)},
        {"tight_violated", t.result.outside},
        {"trials_incomplete", t.result.incomplete},
        {"tightness_median", Finite(t.tightness_median)},
        {"tightness_min", Finite(t.tightness_min)},
        {"tightness_max", Finite(t.tightness_max)},
        {"verdict", ToString(t.result.verdict)},
        {"failed_premises", t.result.failed_premises},
        {"disturbance_bound", Finite(t.disturbance_bound)},
        {"trials_beyond_disturbance_bound", t.beyond_disturbance_bound},
        {"pilots_completed", t.pilots_completed},
        {"premises", PremisesJson(t.result.premises)},
        {"bound",
         "sup_{t >= transient} ||x||_M <= nu(t_w) exp(-rate (transient - t_w)) + "
         "disturbance_bound / rate, t_w = transient / 2 (docs/control.md, [D13])"}};
    if (k < res.subsystem_damping.size())
      out[t.name]["damping"] = DampingJson(res.subsystem_damping[k]);
  }
  return out;
}

// summary.json's counts of the theorem's trials: passed and failed (only
// when the theorem applies: against a bound whose premises fail, a trial
// inside it proves nothing) and the numerical failures of every subsystem.
void AddTrialCounts(const UubResult& res, Json* summary) {
  int n_pass = 0, n_fail = 0, n_numerical = 0;
  double worst = 0.0;
  for (const UubRun& run : res.trials) {
    if (Applicable(res)) (Inside(res, run.measures) ? n_pass : n_fail)++;
    if (!run.ok()) ++n_numerical;
    if (run.ok()) worst = std::max(worst, run.measures.ultimate_error);
  }
  for (const TightBoundEvaluation& t : res.subsystems) {
    if (t.name == "arm_fixed_base") continue;
    for (const UubRun& run : res.mobile_trials) n_numerical += !run.ok();
  }
  (*summary)["passed"] = Applicable(res) ? Json(n_pass) : nullptr;
  (*summary)["failed"] = Applicable(res) ? Json(n_fail) : nullptr;
  (*summary)["numerical_failures"] = n_numerical;
  // How far inside the bound the worst trial stayed (1: on it).
  (*summary)["worst_ultimate_error_over_bound"] = Finite(worst / res.bounds.bound_a);
}

// Where the whole robot's references came from, its limits, and the
// envelope its trials covered (what a navigate monitor certifies against).
void AddEnvelope(const UubResult& res, Json* summary) {
  if (res.mobile_trials.empty()) return;
  const UubEnvelopeSource& s = res.envelope_source;
  const auto vec = [](const Eigen::VectorXd& v) {
    return Json(std::vector<double>(v.data(), v.data() + v.size()));
  };
  if (s.enabled) {
    const EnvelopeLimits& L = s.limits;
    (*summary)["envelope_source"] = {{"scenario", res.config.envelope_scenario},
                                     {"max_speed", L.max_speed},
                                     {"max_reverse_speed", L.max_reverse_speed},
                                     {"max_yaw_rate", L.max_yaw_rate},
                                     {"max_accel", L.max_accel},
                                     {"max_yaw_accel", L.max_yaw_accel},
                                     {"velocity_ramp", L.velocity_ramp},
                                     {"planner_dt", L.planner_dt},
                                     {"arm_max_speed", L.arm_max_speed},
                                     {"arm_min_move_time", L.arm_min_move_time},
                                     {"arm_low", vec(L.arm_low)},
                                     {"arm_high", vec(L.arm_high)},
                                     {"force_bound", vec(L.force_bound)},
                                     {"force_rate", vec(L.force_rate)}};
  } else {
    (*summary)["envelope_source"] = {{"scenario", "none"}};
  }
  if (!s.runs.empty()) {
    // The recorded runs replayed, and which run each trial replayed from when.
    Json runs = Json::array(), replays = Json::array();
    for (const RecordedRun& r : s.runs) runs.push_back(r.path);
    for (const UubRun& r : res.mobile_trials) {
      replays.push_back(
          {{"trial", r.spec.index}, {"run", r.replay_path}, {"offset", r.replay_offset}});
    }
    (*summary)["envelope_source"]["from_runs"] = res.config.envelope_from_runs;
    (*summary)["envelope_source"]["runs"] = runs;
    (*summary)["envelope_source"]["replays"] = replays;
  }
  (*summary)["envelope_covered"] = EnvelopeJson(res.envelope_covered);
  // Certified: every whole-robot subsystem's tight bound holds on it.
  bool certified = true;
  Json verdicts = Json::object();
  for (size_t k = 0; k < res.subsystems.size(); ++k) {
    const TightBoundEvaluation& t = res.subsystems[k];
    if (t.name == "arm_fixed_base") continue;
    verdicts[t.name] = ToString(t.result.verdict);
    certified = certified && t.result.verdict == UubVerdict::kHolds;
    // The damping verdict too, where the study measured it.
    if (k < res.subsystem_damping.size() &&
        res.subsystem_damping[k].verdict != UubVerdict::kNotApplicable) {
      verdicts[t.name + "_damping"] = ToString(res.subsystem_damping[k].verdict);
      certified = certified && res.subsystem_damping[k].verdict == UubVerdict::kHolds;
    }
  }
  (*summary)["robot"] = res.robot;
  (*summary)["envelope_certified"] = certified;
  (*summary)["envelope_verdicts"] = verdicts;
}

// envelope.json: the summary's envelope part, what navigate's monitor reads.
Json EnvelopeFileJson(const Json& summary) {
  if (!summary.contains("envelope_covered")) return nullptr;
  Json e;
  e["study"] = "uub";
  for (const char* key : {"trials", "seed", "robot", "envelope_certified", "envelope_verdicts",
                          "envelope_source", "envelope_covered"})
    e[key] = summary[key];
  return e;
}

Json SummaryJson(const UubResult& res, const Json& bounds, const Json& kd_sweep) {
  const UubConfig& c = res.config;
  const UubTheoremResult& th = res.theorem;
  const UubConstantsEstimate& est = res.estimate;
  Json summary;
  summary["study"] = "uub";
  summary["complete"] = true;
  summary["trials"] = c.trials;
  summary["seed"] = c.seed;
  summary["theorem"] = {
      {"verdict", ToString(th.verdict)},    {"failed_premises", th.failed_premises},
      {"trials_inside_bound", th.inside},   {"trials_outside_bound", th.outside},
      {"trials_incomplete", th.incomplete}, {"premises", PremisesJson(th.premises)}};
  AddTrialCounts(res, &summary);
  summary["bounds"] = bounds;
  summary["bounds"]["estimation"] = {
      {"pilot_trials", c.pilot_trials},           {"fit_samples", est.fit_samples},
      {"fit_residual_max", est.fit_residual_max}, {"fit_residual_rms", est.fit_rms},
      {"ideal_weight_norm_fit", est.z_fit},       {"margin", c.margin},
      {"pilot_failures", est.pilot_failures}};
  const UubAssumptionChecks& a = res.assumptions;
  summary["assumption_checks"] = {{"rho2",
                                   {{"value", c.controller.current.rho2},
                                    {"measured_max", a.rho2_max},
                                    {"trials_exceeding", a.rho2_exceeded}}},
                                  {"r_x",
                                   {{"value", est.constants.r_x},
                                    {"x1_norm_max", a.x1_max},
                                    {"trials_outside", a.x1_outside}}}};
  summary["warnings"] = res.warnings;
  summary["trial_warnings"] = res.trial_warnings;
  summary["subsystems"] = SubsystemsJson(res);
  summary["negative_controls"] = NegativeControlsJson(res);
  summary["negative_controls_detected"] = res.negativeControlsDetected();
  if (!res.damping_power.empty()) summary["damping_power"] = DampingPowerJson(res);
  summary["per_trial"] = PerTrialJson(res);
  const auto [controllers, comparison] = ControllersJson(res);
  summary["controllers"] = controllers;
  summary["menn_vs_baselines_heavy_payload"] = comparison;
  summary["kd_sweep"] = kd_sweep;
  AddEnvelope(res, &summary);
  return summary;
}

}  // namespace

Json UubTimingJson(const UubResult& res) {
  Json trial_walls = Json::array();
  for (const UubRun& run : res.trials) trial_walls.push_back(run.wall_s);
  const UubPhaseTimes& w = res.wall_s;
  return {{"phases_wall_s",
           {{"total", w.total},
            {"pilots", w.pilots},
            {"trials", w.trials},
            {"baselines", w.baselines},
            {"kd_sweep", w.kd_sweep},
            {"whole_robot", w.whole_robot},
            {"negative_controls", w.negative_controls}}},
          {"trial_wall_s", trial_walls}};
}

UubReport MakeUubReport(const UubResult& res) {
  UubReport r;
  r.trials = TrialsTable(res);
  r.negative_controls = NegativeControlsTable(res);
  r.series = SeriesTable(res);
  Json kd_json;
  std::tie(r.kd_sweep, kd_json) = KdSweep(res);
  r.bounds = BoundsJson(res.estimate.constants, res.bounds);
  r.bounds["weight_norm_bound"] = Finite(res.weight_bound);
  r.summary = SummaryJson(res, r.bounds, kd_json);
  r.envelope = EnvelopeFileJson(r.summary);
  r.timing = UubTimingJson(res);
  return r;
}

void WriteUub(const UubResult& result, const std::string& dir, bool plots) {
  const UubReport r = MakeUubReport(result);
  WriteCsv(dir + "/trials.csv", r.trials);
  WriteCsv(dir + "/negative_controls.csv", r.negative_controls);
  WriteCsv(dir + "/series.csv", r.series);
  WriteCsv(dir + "/kd_sweep.csv", r.kd_sweep);
  WriteJson(dir + "/bounds.json", r.bounds);
  if (!r.envelope.is_null()) WriteJson(dir + "/envelope.json", r.envelope);
  Json summary = r.summary;
  summary["plots"] = plots ? RunPlotScript("plot_uub.py", dir) : "skipped (--no-plots)";
  WriteJson(dir + "/summary.json", summary);
}

}  // namespace mobman
