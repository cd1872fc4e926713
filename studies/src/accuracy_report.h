// `mobman accuracy`'s result as its files (docs/accuracy.md, "Outputs"):
// the program and the Python module use it.
#ifndef MOBMAN_STUDIES_ACCURACY_REPORT_H_
#define MOBMAN_STUDIES_ACCURACY_REPORT_H_

#include <nlohmann/json.hpp>
#include <string>

#include "accuracy.h"
#include "output.h"

namespace mobman {

/// The study's tables and summaries, as the files hold them.
struct AccuracyReport {
  CsvTable work_precision;         ///< work_precision.csv
  CsvTable inductance_sweep;       ///< inductance_sweep.csv
  CsvTable rotor_models;           ///< rotor_models.csv
  CsvTable error_history;          ///< error_history.csv: the sweep's error along each run
  CsvTable scenarios;              ///< scenarios.csv: the further scenarios' sweeps
  CsvTable events;                 ///< events.csv: every run's located events
  CsvTable timing_table;           ///< timing.csv: each run's wall time
  nlohmann::ordered_json summary;  ///< summary.json without "plots"
  /// What the machine measured (resources.json's study part).
  nlohmann::ordered_json timing;
};

/// events.csv: every event every run located, the study's own runs
/// (scenario "own") and then each further scenario's.
CsvTable AccuracyEventsTable(const AccuracyResult& result);
/// summary.json's `events` of one scenario's runs (the reference first):
/// the switching functions, the reference's events by kind, each sweep
/// run's agreement with them.
nlohmann::ordered_json AccuracyEventsJson(const std::vector<SwitchingFunction>& functions,
                                          const std::vector<AccuracyRun>& runs, bool locate);

/// The files' contents of a result (an incomplete one has the timing and
/// the summary only).
AccuracyReport MakeAccuracyReport(const AccuracyResult& result);

/// Writes timing.csv, work_precision.csv, inductance_sweep.csv,
/// rotor_models.csv, error_history.csv, scenarios.csv, events.csv and summary.json into dir (only
/// timing.csv and the summary if the result is not complete), and the figures if plots; returns the
/// figures' status ("written", "skipped ...", "failed: ...").
std::string WriteAccuracy(const AccuracyReport& report, bool complete, const std::string& dir,
                          bool plots);

}  // namespace mobman

#endif  // MOBMAN_STUDIES_ACCURACY_REPORT_H_
