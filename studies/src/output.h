// Result files of the studies: run directories that never overwrite what
// the user has, files written under a temporary name and renamed when
// complete (an interrupted run never leaves a file that looks complete).
#ifndef MOBMAN_STUDIES_OUTPUT_H_
#define MOBMAN_STUDIES_OUTPUT_H_

#include <chrono>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "mobman/model/atomic_file.h"
#include "mobman/model/errors.h"
#include "mobman/model/format.h"

namespace mobman {

/// Creates the run directory. With `explicit_path` an existing non-empty
/// directory is an error unless `force`; without it (the study's default
/// name), the first free name "<dir>", "<dir>-2", "<dir>-3", ... is taken.
/// Returns the directory used. Throws InputError with the path on failure.
std::string PrepareRunDirectory(const std::string& dir, bool explicit_path, bool force);

/// Empty if a result may be written to `path`: nothing is there, or a
/// regular file (or a link, which the writer replaces) and `force`. Else
/// what is wrong, naming the path and `force_flag` ("'m.yaml' exists; pass
/// --force to overwrite it"); a device, a directory or a FIFO is refused
/// even with `force` (the rename would replace it).
std::string ExistingOutputProblem(const std::string& path, bool force,
                                  const std::string& force_flag);

/// A CSV field as RFC 4180 writes it: quoted (with its quotes doubled) if it
/// holds a comma, a quote, a line break or leading or trailing spaces, as
/// it is otherwise.
std::string CsvField(const std::string& text);
/// The field always quoted, its quotes doubled (RFC 4180).
std::string CsvQuoted(const std::string& text);

/// CSV with a header row; numbers printed with 17 significant digits so a
/// double round-trips. Column names and text cells are written by CsvField.
class CsvWriter {
 public:
  /// Opens path's temporary file and writes the header.
  CsvWriter(const std::string& path, const std::vector<std::string>& columns);
  /// A row of numbers (17 significant digits); throws std::logic_error if
  /// it has the wrong width.
  void row(const std::vector<double>& values);
  /// A row whose first columns are text (quoted where CsvField must).
  void rowText(const std::vector<std::string>& text, const std::vector<double>& values);
  void commit() { file_.commit(); }      ///< renames the file into place
  size_t columns() const { return n_; }  ///< the header's width

 private:
  AtomicFile file_;
  size_t n_;
};

/// A CSV table in memory (what a study's Run function returns): the
/// columns, and rows whose first cells may be text. WriteCsv writes it as
/// CsvWriter does.
struct CsvTable {
  std::vector<std::string> columns;            ///< the header
  std::vector<std::vector<std::string>> text;  ///< per row, its leading text cells
  std::vector<std::vector<double>> values;     ///< per row, its numbers
  /// A row of numbers; throws std::logic_error if it has the wrong width.
  void row(const std::vector<double>& v) { rowText({}, v); }
  /// A row whose first cells are text.
  void rowText(const std::vector<std::string>& t, const std::vector<double>& v);
  size_t rows() const { return values.size(); }  ///< the number of rows
};

/// The table as the CSV text WriteCsv writes.
std::string CsvText(const CsvTable& table);

/// Writes the table to path (atomically, as CsvWriter).
void WriteCsv(const std::string& path, const CsvTable& table);

/// Runs the program argv[0] with the arguments argv[1..] (posix_spawn, no
/// shell: no argument is ever interpreted) and waits for it. Its output goes
/// to `log` (created without following a symbolic link) if not empty, to
/// this process's otherwise. Returns its exit status, 128 + the signal that
/// ended it, or -1 (with *error set) if it could not be started.
int RunProgram(const std::vector<std::string>& argv, const std::string& log = "",
               std::string* error = nullptr);

/// SIGINT and SIGTERM end the program as they do by default (what is not
/// complete stays `*.partial`), and first reach every program RunProgram
/// started and is waiting for (a sweep's runs, a figure's script), which a
/// signal sent to this process alone left running.
void ForwardStopSignalsToChildren();

/// Runs `studies/scripts/<script>` with /usr/bin/python3 on the run directory
/// (MOBMAN_DATA_DIR overrides the data directory). Returns "written", or
/// "failed: <why>" for the summary, and then also warns on stderr.
std::string RunPlotScript(const std::string& script, const std::string& run_dir);

/// The shared libraries this process computes with whose choice can change
/// results in the last bits: the paths of the loaded libblas and liblapack
/// ("not loaded" if none), for config.json.
nlohmann::ordered_json RuntimeLibrariesJson();

/// The configuration with the program's "version" and "commit" (provenance.h)
/// right after its "study" key (or first): every config.json gets them.
nlohmann::ordered_json WithProvenance(const nlohmann::ordered_json& config);

/// Writes JSON (indented, keys in insertion order of nlohmann::ordered_json).
void WriteJson(const std::string& path, const nlohmann::ordered_json& value);

/// Runs `write` (a result file's writer); if the disk refuses it
/// (OutputError), writes `dir`/summary.json saying so (`status`
/// "output_failed" and the message), if that still fits, and rethrows: a
/// run stopped by a full disk or `ulimit -f` says why in its summary.
void WriteOrRecordFailure(const std::string& dir, const std::function<void()>& write);

/// What the machine measured while a study ran: wall and CPU time and peak
/// memory. These are the only numbers of a run that differ from one run to
/// the next, so they go to resources.json, never into the result files
/// (which are byte-identical for the same inputs: docs/reliability.md).
class ResourceMeter {
 public:
  ResourceMeter();  ///< starts the wall clock
  double wallSeconds() const;
  /// {"wall_s", "cpu_s", "peak_rss_mib", "children_peak_rss_mib"}: the
  /// process's peak resident memory so far and its children's largest.
  nlohmann::ordered_json json() const;

 private:
  std::chrono::steady_clock::time_point start_;
};

/// Peak resident memory of this process so far [MiB] (getrusage).
double PeakRssMib();

/// Writes `<dir>/resources.json`: the meter's numbers and the study's own
/// timings (wall time per run, real-time factors, ...).
void WriteResources(const std::string& dir, const ResourceMeter& meter,
                    const nlohmann::ordered_json& timings = nlohmann::ordered_json::object());

}  // namespace mobman

#endif  // MOBMAN_STUDIES_OUTPUT_H_
