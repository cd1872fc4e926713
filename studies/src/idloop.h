// `mobman idloop`: identification closing the loop; its configuration and
// the configuration's schema (the study itself is in idloop.cc).
#ifndef MOBMAN_STUDIES_IDLOOP_H_
#define MOBMAN_STUDIES_IDLOOP_H_

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "excite.h"
#include "identify.h"
#include "output.h"

namespace mobman {

/// The study's configuration; studies/configs/idloop.yaml gives its values.
struct IdloopConfig {
  ExciteConfig excite;  ///< the excitation run (the sections of excite.yaml)
  /// As `mobman identify`'s options, with a physically consistent estimate
  /// (the controller needs a physical arm).
  IdentifyOptions identify = [] {
    IdentifyOptions o;
    o.consistent = true;
    // The study's truth and its comparison are of the coulomb model (13 n
    // standard parameters, no constant columns): not chosen by the data.
    o.method = "ceres";
    o.friction = "coulomb";
    return o;
  }();
  int trials = 4;          ///< tracking trials (fresh references)
  long seed = 3;           ///< the references' draws
  double duration = 8.0;   ///< per tracking run [s]
  double transient = 1.0;  ///< RMS over t >= transient [s]
  std::vector<std::string> laws = {"computed_torque", "menn"};  ///< arm laws compared
  double move_time = 3.0;                                       ///< minimum-jerk move [s]
  double sine_amplitude = 0.15;                                 ///< [rad], every joint
  double sine_frequency = 0.4;                                  ///< [Hz]
  double range_margin = 0.3;  ///< references stay this far inside the limits [rad]
  double rtol = 1e-5;         ///< CVODE's relative tolerance of the tracking runs
  void Validate() const;      ///< throws InputError naming the key
};

/// The schema of IdloopConfig (yaml_config.h): the excite section holds
/// excite's schema, identify mobman identify's options, tracking the rest.
template <class Visitor, class Config>
void VisitIdloopConfig(Visitor& v, Config& c) {
  v.section("excite", [&] { VisitExciteConfig(v, c.excite); });
  v.section("identify", [&] {
    v.field("method", c.identify.method);
    v.field("loss", c.identify.loss);
    v.field("loss_scale", c.identify.loss_scale);
    v.field("consistent", c.identify.consistent);
    v.field("prior_weight", c.identify.prior_weight);
    v.field("cutoff", c.identify.cutoff_hz);
    v.field("skip", c.identify.skip_s);
    v.field("friction", c.identify.friction);
    v.field("decimate", c.identify.decimate);
  });
  v.section("tracking", [&] {
    v.field("trials", c.trials);
    v.field("seed", c.seed);
    v.field("duration", c.duration);
    v.field("transient", c.transient);
    v.field("laws", c.laws);
    v.field("move_time", c.move_time);
    v.field("sine_amplitude", c.sine_amplitude);
    v.field("sine_frequency", c.sine_frequency);
    v.field("range_margin", c.range_margin);
    v.field("rtol", c.rtol);
  });
}

/// Reads a configuration (sections excite, identify, tracking; missing keys
/// keep their defaults). Throws InputError naming the file, the line and
/// the key, including for an unknown key.
IdloopConfig LoadIdloopConfig(const std::string& path);

/// The configuration as config.json echoes it (every key of the schema).
nlohmann::ordered_json IdloopConfigJson(const IdloopConfig& c);

/// How RunIdloop runs.
struct IdloopRunOptions {
  /// The names the log and the identified model go by in the report and in
  /// the model file (the command gives the run directory's files).
  std::string log_name = "excitation_log.csv";
  std::string model_name = "identified_model.yaml";  ///< as log_name
  /// Called with each stage's and each tracking run's text.
  std::function<void(const std::string& text)> progress;
};

/// What the pipeline made and found.
struct IdloopResult {
  ExcitationRun excitation;        ///< the excitation run on the plant
  std::string log;                 ///< its log, the text of excitation_log.csv
  std::string truth_model;         ///< truth.yaml's text
  std::string identified_model;    ///< identified_model.yaml's text (identified from `log`)
  std::string identify_report;     ///< identify.txt's text (mobman identify's report)
  CsvTable trials;                 ///< trials.csv: each tracking run
  nlohmann::ordered_json summary;  ///< summary.json
  nlohmann::ordered_json timing;   ///< resources.json's study part
};

/// The pipeline (docs/identification.md): excitation on the plant,
/// identification from the log exactly as `mobman identify` reads its
/// file, then tracking with the prior, identified and true nominal models.
/// Opens no file and prints nothing (but through options.progress).
IdloopResult RunIdloop(const IdloopConfig& c, const RobotDescription& robot,
                       const IdloopRunOptions& options = {});

/// Writes excitation_log.csv, truth.yaml, identified_model.yaml,
/// identify.txt, trials.csv and summary.json into dir.
void WriteIdloop(const IdloopResult& result, const std::string& dir);

}  // namespace mobman

#endif  // MOBMAN_STUDIES_IDLOOP_H_
