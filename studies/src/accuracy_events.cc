// The accuracy study's located events as files: events.csv and
// summary.json's `events` (docs/accuracy.md, "Events").
#include <map>

#include "accuracy_report.h"

namespace mobman {
namespace {

using Json = nlohmann::ordered_json;

void EventRows(const std::string& scenario, const std::vector<SwitchingFunction>& functions,
               const std::vector<AccuracyRun>& runs, CsvTable* t) {
  for (const AccuracyRun& j : runs) {
    for (const LocatedEvent& e : j.result.events) {
      const SwitchingFunction& f = functions.at(e.index);
      t->rowText({scenario, ToString(j.kind), j.method, j.step > 0 ? "" : FormatNumber(j.tolerance),
                  j.step > 0 ? FormatNumber(j.step) : "",
                  j.inductance > 0 ? FormatNumber(j.inductance) : "", j.rotor_model, f.name, f.kind,
                  e.direction > 0 ? "rising" : "falling", e.restarted ? "true" : "false"},
                 {e.t});
    }
  }
}

}  // namespace

CsvTable AccuracyEventsTable(const AccuracyResult& r) {
  CsvTable t;
  t.columns = {"scenario",    "run",   "integrator", "tolerance", "step",      "inductance",
               "rotor_model", "event", "kind",       "direction", "restarted", "t"};
  EventRows("own", r.switching_functions, r.runs, &t);
  for (const AccuracyScenarioOutcome& s : r.scenarios)
    EventRows(s.name, s.switching_functions, s.runs, &t);
  return t;
}

Json AccuracyEventsJson(const std::vector<SwitchingFunction>& functions,
                        const std::vector<AccuracyRun>& runs, bool locate) {
  const AccuracyRun& ref = runs.front();
  Json by_kind = Json::object();
  for (const SwitchingFunction& f : functions) by_kind[f.kind] = 0;
  int restarts = 0;
  for (const LocatedEvent& e : ref.result.events) {
    by_kind[functions.at(e.index).kind] = by_kind[functions.at(e.index).kind].get<int>() + 1;
    restarts += e.restarted ? 1 : 0;
  }
  Json sweep = Json::array();
  for (const AccuracyRun& j : runs) {
    if (j.kind != AccuracyRunKind::kSweep || !j.result.events_located) continue;
    const EventAgreement& a = j.event_agreement;
    sweep.push_back({{"integrator", j.method},
                     {"tolerance", j.tolerance},
                     {"events", j.result.events.size()},
                     {"matched", a.matched},
                     {"missed", a.reference - a.matched},
                     {"extra", a.extra},
                     {"max_time_error_s", a.max_time_error},
                     {"kinks_missed", j.kink_agreement.reference - j.kink_agreement.matched},
                     {"kinks_max_time_error_s", j.kink_agreement.max_time_error}});
  }
  Json list = Json::array();
  for (const SwitchingFunction& f : functions)
    list.push_back({{"name", f.name}, {"kind", f.kind}, {"kink", f.kink}});
  return {{"locate_events", locate},
          {"reference_located", ref.result.events_located},
          {"switching_functions", list},
          {"reference",
           {{"events", ref.result.events.size()}, {"restarts", restarts}, {"by_kind", by_kind}}},
          {"sweep", sweep}};
}

}  // namespace mobman
