// `mobman uub`'s result as its files: the tables and the summary
// (docs/uub.md, "Outputs"). WriteUub and the Python module use it.
#ifndef MOBMAN_STUDIES_UUB_REPORT_H_
#define MOBMAN_STUDIES_UUB_REPORT_H_

#include <nlohmann/json.hpp>

#include "output.h"
#include "uub.h"

namespace mobman {

/// The study's tables and summaries, as the files hold them.
struct UubReport {
  CsvTable trials;                 ///< trials.csv: every trial of every subsystem and controller
  CsvTable negative_controls;      ///< negative_controls.csv: one row per run
  CsvTable series;                 ///< series.csv: ||a(t)|| of the first trials
  CsvTable kd_sweep;               ///< kd_sweep.csv
  nlohmann::ordered_json bounds;   ///< bounds.json
  nlohmann::ordered_json summary;  ///< summary.json without "plots"
  /// envelope.json: the envelope the whole robot's trials covered and
  /// whether the study certified it (null: no whole-robot trials).
  nlohmann::ordered_json envelope;
  /// resources.json's study part: the phases' and the trials' wall times.
  nlohmann::ordered_json timing;
};

/// resources.json's study part of a result: the phases' and the MENN
/// trials' wall times [s].
nlohmann::ordered_json UubTimingJson(const UubResult& result);

/// The files' contents of a result.
UubReport MakeUubReport(const UubResult& result);

}  // namespace mobman

#endif  // MOBMAN_STUDIES_UUB_REPORT_H_
