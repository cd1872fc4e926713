// `mobman accuracy`'s files from its result (accuracy_report.h,
// docs/accuracy.md).
#include "accuracy_report.h"

#include <cmath>
#include <map>

namespace mobman {

namespace {

using Json = nlohmann::ordered_json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Tolerance(const AccuracyRun& j) { return j.step > 0 ? "" : FormatNumber(j.tolerance); }
std::string Step(const AccuracyRun& j) { return j.step > 0 ? FormatNumber(j.step) : ""; }

CsvTable TimingTable(const AccuracyResult& r) {
  CsvTable tm;
  tm.columns = {"kind", "integrator", "tolerance", "step", "inductance", "rotor_model", "wall_s"};
  for (const AccuracyRun& j : r.runs) {
    const bool inductance = j.kind == AccuracyRunKind::kInductanceReference ||
                            j.kind == AccuracyRunKind::kInductanceSweep;
    tm.rowText({ToString(j.kind), j.method, Tolerance(j), Step(j),
                inductance ? FormatNumber(j.inductance) : "",
                j.rotor_model.empty() ? r.robot_rotor_model : j.rotor_model},
               {j.result.wall_s});
  }
  for (const AccuracyScenarioOutcome& s : r.scenarios) {
    for (const AccuracyRun& j : s.runs) {
      tm.rowText({s.name + ":" + ToString(j.kind), j.method, Tolerance(j), Step(j), "",
                  r.robot_rotor_model},
                 {j.result.wall_s});
    }
  }
  return tm;
}

// The sweep's runs per integrator, in the study's order.
std::map<std::string, std::vector<const AccuracyRun*>> SweepByMethod(const AccuracyResult& r) {
  std::map<std::string, std::vector<const AccuracyRun*>> by;
  for (const AccuracyRun& j : r.runs)
    if (j.kind == AccuracyRunKind::kSweep) by[j.method].push_back(&j);
  return by;
}

CsvTable WorkPrecisionTable(const AccuracyResult& r) {
  CsvTable wp;
  wp.columns = {"integrator", "tolerance", "step",           "error",
                "error_q",    "error_u",   "error_current",  "constraint_error",
                "rhs_evals",  "steps",     "estimated_error"};
  for (const AccuracyRun& j : r.runs) {
    if (j.kind != AccuracyRunKind::kSweep) continue;
    const TrajectoryError& e = j.error;
    const bool ok = j.result.complete;
    wp.rowText({j.method, Tolerance(j), Step(j)},
               {ok ? e.relative : kNaN, ok ? e.q : kNaN, ok ? e.nu : kNaN, ok ? e.current : kNaN,
                ok ? e.constraint : kNaN, double(j.result.statistics.rhs_evals),
                double(j.result.statistics.steps), j.estimated_error});
  }
  return wp;
}

// error_history.csv: the sweep's error against the reference at every
// sample of every run, so that where an error is born is visible.
CsvTable ErrorHistoryTable(const AccuracyResult& r) {
  CsvTable h;
  h.columns = {"integrator",    "tolerance",       "step", "t", "error", "error_q", "error_u",
               "error_current", "constraint_error"};
  for (const AccuracyRun& j : r.runs) {
    for (const ErrorSample& e : j.history)
      h.rowText({j.method, Tolerance(j), Step(j)},
                {e.t, e.relative, e.q, e.nu, e.current, e.constraint});
  }
  return h;
}

// summary.json's proportionality: each adaptive integrator's verdict.
Json ProportionalityJson(
    const std::vector<std::pair<std::string, ProportionalityVerdict>>& verdicts,
    const AccuracyConfig& c) {
  Json out = Json::object();
  for (const auto& [method, v] : verdicts) {
    out[method] = {{"verdict", v.verdict},
                   {"breaks_at", std::isnan(v.breaks_at) ? Json(nullptr) : Json(v.breaks_at)},
                   {"reason", v.reason},
                   {"worst_error_over_tolerance",
                    std::isnan(v.worst_ratio) ? Json(nullptr) : Json(v.worst_ratio)},
                   {"constant", c.proportionality}};
  }
  return out;
}

// summary.json's error_estimate: per adaptive integrator, whether the
// reference-free estimate is within 10x of the true error on every run.
Json EstimateJson(
    const std::vector<std::pair<std::string, std::pair<std::string, double>>>& verdicts) {
  Json out = Json::object();
  for (const auto& [method, v] : verdicts) {
    out[method] = {{"verdict", v.first},
                   {"worst_factor", std::isfinite(v.second) ? Json(v.second) : Json(nullptr)},
                   {"within", 10.0},
                   {"method", "the difference to the run at a tenth of the tolerance"}};
  }
  return out;
}

// Per integrator: observed vs requested accuracy, observed order.
Json IntegratorsJson(const AccuracyResult& r) {
  Json per = Json::object();
  for (const auto& [m, runs] : SweepByMethod(r)) {
    Json rows = Json::array();
    for (size_t k = 0; k < runs.size(); ++k) {
      const AccuracyRun& j = *runs[k];
      Json row = {{"requested", j.step > 0 ? j.step : j.tolerance},
                  {"observed_error", j.result.complete ? j.error.relative : kNaN},
                  {"estimated_error", j.estimated_error},
                  {"complete", j.result.complete},
                  {"rhs_evals", j.result.statistics.rhs_evals}};
      const AccuracyRun* prev = k > 0 ? runs[k - 1] : nullptr;
      if (j.step > 0 && prev && prev->result.complete && j.result.complete &&
          j.error.relative > 0 && prev->error.relative > 0) {
        row["observed_order"] =
            std::log(prev->error.relative / j.error.relative) / std::log(prev->step / j.step);
      }
      rows.push_back(row);
    }
    per[m] = rows;
  }
  return per;
}

std::vector<WorkPrecisionPoint> Sweep(const std::vector<const AccuracyRun*>& runs) {
  std::vector<WorkPrecisionPoint> s;
  for (const AccuracyRun* j : runs)
    s.push_back({j->result.complete, j->error.relative, double(j->result.statistics.rhs_evals),
                 j->result.wall_s});
  return s;
}

// The numbers to reach: CVODE vs RK-Merson at relative error 1e-6, in RHS
// evaluations (targets) and wall time (timing, what the machine measured).
void Targets(const AccuracyResult& r, Json* targets, Json* timing) {
  const auto by = SweepByMethod(r);
  *targets = Json::object();
  if (by.count("cvode") && by.count("rk-merson")) {
    const auto cv = CostAtError(Sweep(by.at("cvode")), 1e-6);
    const auto rk = CostAtError(Sweep(by.at("rk-merson")), 1e-6);
    (*targets)["at_error"] = 1e-6;
    (*targets)["cvode_rhs_evals"] = cv.first;
    (*targets)["rk_merson_rhs_evals"] = rk.first;
    (*targets)["rhs_ratio_rk_merson_over_cvode"] = rk.first / cv.first;
    (*targets)["goal_rhs_ratio_at_least"] = 20.0;
    (*timing)["at_error"] = 1e-6;
    (*timing)["wall_ratio_rk_merson_over_cvode"] = rk.second / cv.second;
    (*timing)["goal_wall_ratio_at_least"] = 10.0;
    (*timing)["note"] = r.jobs > 1 ? "wall times measured with runs sharing the cores (--jobs > 1)"
                                   : "wall times measured one run at a time";
  }
  if (!by.count("cvode")) return;
  for (const AccuracyRun* j : by.at("cvode")) {
    if (j->tolerance == 1e-6 && j->result.complete) {
      (*timing)["cvode_rtol_1e-6_realtime_factor"] = r.config.duration / j->result.wall_s;
      (*timing)["goal_realtime_factor_at_least"] = 50.0;
    }
  }
}

// inductance_sweep.csv and summary.json's inductance_sweep.
std::pair<CsvTable, Json> InductanceSweep(const AccuracyResult& r) {
  CsvTable ls;
  ls.columns = {"inductance", "integrator", "tolerance", "step", "error", "rhs_evals", "steps"};
  Json lsum = Json::array();
  for (double L : r.config.l_values) {
    for (const AccuracyRun& j : r.runs) {
      if (j.kind != AccuracyRunKind::kInductanceSweep || j.inductance != L) continue;
      const double err = j.error.relative;
      ls.rowText({FormatNumber(L), j.method, Tolerance(j), Step(j)},
                 {err, double(j.result.statistics.rhs_evals), double(j.result.statistics.steps)});
      lsum.push_back({{"inductance", L},
                      {"integrator", j.method},
                      {"error", std::isfinite(err) ? err : kNaN},
                      {"rhs_evals", j.result.statistics.rhs_evals},
                      {"complete", j.result.complete},
                      {"failure", j.result.failure}});
    }
  }
  return {ls, lsum};
}

// The robot's own model's run of `method` at rotor_rtol (the sweep's, or a
// rotor-sweep of the robot's model).
const AccuracyRun* OwnRun(const AccuracyResult& r, const std::string& method) {
  for (const AccuracyRun& j : r.runs) {
    if ((j.kind == AccuracyRunKind::kSweep ||
         (j.kind == AccuracyRunKind::kRotorSweep && j.rotor_model.empty())) &&
        j.method == method && j.step == 0 && j.tolerance == r.config.rotor_rtol) {
      return &j;
    }
  }
  return nullptr;
}

Json Failure(const AccuracyRun& j, const std::string& rotor_model) {
  Json f = {{"integrator", j.method}, {"tolerance", j.tolerance}};
  if (rotor_model.empty()) {
    f["step"] = j.step;
  } else {
    f["rotor_model"] = rotor_model;
  }
  f["what"] = j.result.failure;
  f["reached_s"] = j.result.end_time;
  return f;
}

// The rotor models' comparison: rotor_models.csv, summary.json's entries,
// their wall-time ratios, and the failed runs they add.
struct RotorReport {
  CsvTable table;
  Json compared = Json::array();
  Json timing = Json::object();
  Json failures = Json::array();
};

Json RotorRow(const std::string& model, const AccuracyRun& j, RotorReport* out) {
  const TrajectoryError& e = j.error;
  const bool ok = j.result.complete;
  out->table.rowText(
      {model, j.method, FormatNumber(j.tolerance)},
      {ok ? e.relative : kNaN, ok ? e.q : kNaN, ok ? e.nu : kNaN, ok ? e.current : kNaN,
       double(j.result.statistics.rhs_evals), double(j.result.statistics.steps)});
  Json row = {{"integrator", j.method},
              {"rtol", j.tolerance},
              {"complete", ok},
              {"error_relative", ok ? e.relative : kNaN},
              {"error_q", ok ? e.q : kNaN},
              {"rhs_evals", j.result.statistics.rhs_evals},
              {"steps", j.result.statistics.steps}};
  if (!ok) {
    row["failure"] = j.result.failure;
    out->failures.push_back(Failure(j, model));
  }
  return row;
}

// One compared model: its error against the reference (the model's error,
// the integration's being ~rtol 1e-10) and its cost next to the robot's own
// model's at rotor_rtol.
void RotorModelEntry(const AccuracyResult& r, const std::string& model, RotorReport* out) {
  const std::string& own = r.robot_rotor_model;
  // The robot's own model compared with itself: its "model error" is the
  // integration's, and the entry says so.
  Json entry = {{"rotor_model", model}, {"same_as_robot", model == own}};
  Json at = Json::object(), wall = Json::object();
  for (const AccuracyRun& j : r.runs) {
    if (j.rotor_model != model) continue;
    if (j.kind == AccuracyRunKind::kRotorReference) {
      const TrajectoryError& e = j.error;
      entry["model_error"] = {{"complete", j.result.complete},
                              {"relative", j.result.complete ? e.relative : kNaN},
                              {"q", e.q},
                              {"u", e.nu},
                              {"current", e.current},
                              {"rhs_evals", j.result.statistics.rhs_evals}};
      if (!j.result.complete) entry["model_error"]["failure"] = j.result.failure;
      RotorRow(model, j, out);
    } else if (j.kind == AccuracyRunKind::kRotorSweep) {
      Json row = RotorRow(model, j, out);
      if (const AccuracyRun* base = OwnRun(r, j.method)) {
        // The robot's own model at the same rtol (summary.json's
        // rotor_models.robot names it).
        row["robot_rhs_evals"] = base->result.statistics.rhs_evals;
        if (base->result.complete && j.result.complete && j.result.wall_s > 0)
          wall[j.method] = base->result.wall_s / j.result.wall_s;
      }
      at[j.method] = row;
    }
  }
  entry["at_rtol"] = at;
  out->compared.push_back(entry);
  out->timing[model] = {{"wall_ratio_" + own + "_over_" + model, wall}};
}

RotorReport RotorModels(const AccuracyResult& r) {
  RotorReport out;
  out.table.columns = {"rotor_model", "integrator",    "tolerance", "error", "error_q",
                       "error_u",     "error_current", "rhs_evals", "steps"};
  for (const std::string& m : r.config.rotor_integrators) {
    if (const AccuracyRun* j = OwnRun(r, m)) RotorRow(r.robot_rotor_model, *j, &out);
  }
  for (const std::string& model : r.config.rotor_models) RotorModelEntry(r, model, &out);
  return out;
}

// The sweep's failed runs, then the rotor comparison's.
Json Failures(const AccuracyResult& r, const RotorReport& rotors) {
  Json failures = Json::array();
  for (const AccuracyRun& j : r.runs)
    if (j.kind == AccuracyRunKind::kSweep && !j.result.complete) failures.push_back(Failure(j, ""));
  for (const Json& f : rotors.failures) failures.push_back(f);
  return failures;
}

Json StiffnessJson(const LinearisedStiffness& s) {
  Json eig = Json::array();
  for (const std::complex<double>& l : s.eigenvalues) eig.push_back({l.real(), l.imag()});
  return {{"time_s", s.time},
          {"fastest_decay_rate_per_s", s.fastest_decay_rate},
          {"slowest_decay_rate_per_s", s.slowest_decay_rate},
          {"stiffness_ratio", s.stiffness_ratio()},
          {"eigenvalues_re_im", eig}};
}

Json StiffnessSection(const AccuracyResult& r) {
  Json linearised = Json::array();
  for (const LinearisedStiffness& s : r.stiffness) linearised.push_back(StiffnessJson(s));
  Json electrical = Json::object(), mechanical = Json::object();
  for (const auto& [joint, tc] : r.electrical_time_constants) electrical[joint] = tc;
  for (const auto& [joint, tc] : r.mechanical_time_constants) mechanical[joint] = tc;
  return {{"linearised", linearised},
          {"electrical_time_constants_s", electrical},
          {"mechanical_time_constants_s", mechanical}};
}

Json ReferenceJson(const AccuracyResult& r) {
  const AccuracyRun& ref = r.reference();
  const AccuracyRun& check = r.check();
  const TrajectoryError& agreement = check.error;
  return {{"integrator", "cvode"},
          {"rtol", r.config.reference_rtol},
          {"rhs_evals", ref.result.statistics.rhs_evals},
          {"check_integrator", "cpodes"},
          {"check_complete", check.result.complete},
          {"agreement_relative", check.result.complete ? agreement.relative : kNaN},
          {"agreement_q", agreement.q},
          {"agreement_u", agreement.nu},
          {"agreement_current", agreement.current}};
}

// summary.json's scenarios: each further scenario, what it exercises, its
// verdicts and its sweep's errors.
Json ScenariosJson(const AccuracyResult& r) {
  Json out = Json::array();
  for (const AccuracyScenarioOutcome& s : r.scenarios) {
    Json runs = Json::array();
    for (const AccuracyRun& j : s.runs) {
      if (j.kind != AccuracyRunKind::kSweep) continue;
      runs.push_back({{"integrator", j.method},
                      {"tolerance", j.tolerance},
                      {"error", j.result.complete ? Json(j.error.relative) : Json(nullptr)},
                      {"complete", j.result.complete},
                      {"rhs_evals", j.result.statistics.rhs_evals}});
    }
    out.push_back(
        {{"name", s.name},
         {"exercises", s.description},
         {"duration", s.config.duration},
         {"arm_goal", s.config.arm_goal},
         {"wheel_volts_right_left", {s.config.wheel_right_volts, s.config.wheel_left_volts}},
         {"complete", s.complete},
         {"failure", s.failure},
         {"proportionality", ProportionalityJson(s.proportionality, s.config)},
         {"error_estimate", EstimateJson(s.estimate_verdicts)},
         {"events", AccuracyEventsJson(s.switching_functions, s.runs, s.config.locate_events)},
         {"runs", runs}});
  }
  return out;
}

// scenarios.csv: the further scenarios' sweeps, one row per run.
CsvTable ScenariosTable(const AccuracyResult& r) {
  CsvTable t;
  t.columns = {"scenario", "integrator",    "tolerance", "error", "error_q",
               "error_u",  "error_current", "rhs_evals", "steps", "estimated_error"};
  for (const AccuracyScenarioOutcome& s : r.scenarios) {
    for (const AccuracyRun& j : s.runs) {
      if (j.kind != AccuracyRunKind::kSweep) continue;
      const bool ok = j.result.complete;
      const TrajectoryError& e = j.error;
      t.rowText({s.name, j.method, Tolerance(j)},
                {ok ? e.relative : kNaN, ok ? e.q : kNaN, ok ? e.nu : kNaN, ok ? e.current : kNaN,
                 double(j.result.statistics.rhs_evals), double(j.result.statistics.steps),
                 j.estimated_error});
    }
  }
  return t;
}

}  // namespace

int AccuracyResult::failedRuns() const {
  return complete ? static_cast<int>(Failures(*this, RotorModels(*this)).size()) : 0;
}

AccuracyReport MakeAccuracyReport(const AccuracyResult& r) {
  AccuracyReport rep;
  rep.timing_table = TimingTable(r);
  // --jobs is how the study ran, not what it computed: here, not in config.json.
  rep.timing = {{"jobs", r.jobs},
                {"runs_wall_s", r.runs_wall_s},
                {"reference_wall_s", r.reference().result.wall_s}};
  if (!r.complete) {
    rep.summary = {{"study", "accuracy"},
                   {"complete", false},
                   {"failure", "the reference solution (CVODE at rtol " +
                                   FormatNumber(r.config.reference_rtol) +
                                   ") failed: " + r.reference().result.failure},
                   {"reference_reached_s", r.reference().result.end_time}};
    return rep;
  }
  rep.work_precision = WorkPrecisionTable(r);
  rep.scenarios = ScenariosTable(r);
  rep.events = AccuracyEventsTable(r);
  rep.error_history = ErrorHistoryTable(r);
  Json targets;
  Targets(r, &targets, &rep.timing);
  Json lsum;
  std::tie(rep.inductance_sweep, lsum) = InductanceSweep(r);
  const RotorReport rotors = RotorModels(r);
  rep.rotor_models = rotors.table;
  rep.timing["rotor_models"] = rotors.timing;
  const Json failures = Failures(r, rotors);
  rep.summary = {
      {"study", "accuracy"},
      {"complete", true},
      {"runs", r.runs.size()},
      {"failed_runs", failures.size()},
      {"reference", ReferenceJson(r)},
      {"integrators", IntegratorsJson(r)},
      {"proportionality", ProportionalityJson(r.proportionality, r.config)},
      {"error_estimate", EstimateJson(r.estimate_verdicts)},
      {"events", AccuracyEventsJson(r.switching_functions, r.runs, r.config.locate_events)},
      {"scenarios", ScenariosJson(r)},
      {"targets", targets},
      {"stiffness", StiffnessSection(r)},
      {"inductance_sweep", lsum},
      {"rotor_models",
       {{"robot", r.robot_rotor_model},
        {"rtol", r.config.rotor_rtol},
        {"compared", rotors.compared}}},
      {"failures", failures}};
  return rep;
}

std::string WriteAccuracy(const AccuracyReport& r, bool complete, const std::string& dir,
                          bool plots) {
  WriteCsv(dir + "/timing.csv", r.timing_table);
  if (!complete) {
    WriteJson(dir + "/summary.json", r.summary);
    return "skipped (incomplete)";
  }
  WriteCsv(dir + "/work_precision.csv", r.work_precision);
  WriteCsv(dir + "/inductance_sweep.csv", r.inductance_sweep);
  WriteCsv(dir + "/rotor_models.csv", r.rotor_models);
  WriteCsv(dir + "/error_history.csv", r.error_history);
  WriteCsv(dir + "/scenarios.csv", r.scenarios);
  WriteCsv(dir + "/events.csv", r.events);
  Json summary = r.summary;
  const std::string status =
      plots ? RunPlotScript("plot_accuracy.py", dir) : "skipped (--no-plots)";
  summary["plots"] = status;
  WriteJson(dir + "/summary.json", summary);
  return status;
}

}  // namespace mobman
