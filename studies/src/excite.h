// `mobman excite`: designs an excitation trajectory (finite Fourier series
// per joint minimising the condition number of the base regressor), runs it
// on the high-fidelity plant (fixed base, motor electrics, current loop,
// encoder quantisation, current-sensor noise) and writes a motion log whose
// truth is known (docs/identification.md).
#ifndef MOBMAN_STUDIES_EXCITE_H_
#define MOBMAN_STUDIES_EXCITE_H_

#include <nlohmann/json.hpp>
#include <string>

#include "mobman/control/arm_controller.h"
#include "mobman/identification/excitation.h"
#include "mobman/identification/motion_log.h"
#include "mobman/model/robot_description.h"
#include "output.h"

namespace mobman {

/// The configuration of `mobman excite`.
struct ExciteConfig {
  // excitation:
  int harmonics = 5;                ///< per joint
  double base_frequency = 0.1;      ///< [Hz]
  double range_margin = 0.15;       ///< kept from each joint limit [rad], >= 0
  double speed_fraction = 0.6;      ///< of the URDF velocity limits, in (0, 1]
  double acceleration_limit = 3.0;  ///< [rad/s^2], > 0
  int samples = 100;                ///< regressor samples per period for the condition number
  int evaluations = 1500;           ///< condition-number evaluations of the search
  long seed = 1;                    ///< the search's random starts and mutations
  // run:
  double duration = 20.0;  ///< [s], > ramp_time
  double ramp_time = 3.0;  ///< fade-in of the oscillation from rest [s], > 0
  double rate = 1000.0;    ///< log rate [Hz], > 0
  double payload = 0.5;    ///< at the hand [kg], >= 0 (the truth; the controller's prior has none)
  std::string controller = "computed_torque";  ///< pd_gravity, computed_torque or menn
  double rtol = 1e-5;                          ///< CVODE's relative tolerance
  // sensors:
  double encoder_counts = 4096;  ///< per motor revolution, >= 1 (0: no quantisation)
  double current_noise = 0.01;   ///< standard deviation [A], >= 0
  long sensor_seed = 2;          ///< the sensor noise
  void Validate() const;         ///< throws InputError naming the key
};

/// The schema of ExciteConfig (yaml_config.h): sections excitation, run and
/// sensors, each field under its key, in the file's order; the reader, the
/// unknown-key check, the JSON echo and the defaults test all use it.
template <class Visitor, class Config>
void VisitExciteConfig(Visitor& v, Config& c) {
  v.section("excitation", [&] {
    v.field("harmonics", c.harmonics);
    v.field("base_frequency", c.base_frequency);
    v.field("range_margin", c.range_margin);
    v.field("speed_fraction", c.speed_fraction);
    v.field("acceleration_limit", c.acceleration_limit);
    v.field("samples", c.samples);
    v.field("evaluations", c.evaluations);
    v.field("seed", c.seed);
  });
  v.section("run", [&] {
    v.field("duration", c.duration);
    v.field("ramp_time", c.ramp_time);
    v.field("rate", c.rate);
    v.field("payload", c.payload);
    v.field("controller", c.controller);
    v.field("rtol", c.rtol);
  });
  v.section("sensors", [&] {
    v.field("encoder_counts", c.encoder_counts);
    v.field("current_noise", c.current_noise);
    v.field("seed", c.sensor_seed);
  });
}

/// Reads a configuration (sections excitation, run, sensors); unknown keys
/// and values of the wrong type are errors naming the file and the line.
ExciteConfig LoadExciteConfig(const std::string& path);

/// The configuration `mobman excite` runs: the file's (empty path: the
/// defaults), then --seed (seed >= 0: the design's seed, the sensors' seed + 1)
/// and --duration (unless -1) applied, validated. Throws InputError.
ExciteConfig ResolveExciteConfig(const std::string& path, long seed, double duration);

/// An excitation experiment: the design and the measured log.
struct ExcitationRun {
  ExcitationDesign design;
  MotionLog log;                   ///< measured: t, q (quantised), i (noisy), u
  Eigen::VectorXd true_pi;         ///< standard parameters of the simulated arm
  Eigen::VectorXd noise_floor;     ///< torque noise per joint, N K_T sigma_i [N m]
  nlohmann::ordered_json summary;  ///< run facts (tracking, saturation, integrator)
  double simulation_wall_s = 0.0;  ///< the plant run's wall time (for resources.json)
  bool ok = true;
  std::string message;
};

/// Designs the trajectory and runs it; integrator failures are in `ok` and
/// `message` (the log holds what was measured up to then).
ExcitationRun RunExcitation(const ExciteConfig& c, const RobotDescription& robot);

/// The log as the table of docs/log-format.md (t, q_, i_, u_ columns).
CsvTable CurrentLogTable(const MotionLog& log);
/// Writes the log in the format of docs/log-format.md (atomically).
void WriteCurrentLog(const MotionLog& log, const std::string& path);

/// The truth as an identified-model file's text (LoadNominalArmModel reads it).
std::string TruthModelText(const ExcitationRun& run, const RobotDescription& robot);
/// Writes TruthModelText to path (atomically).
void WriteTruthModel(const ExcitationRun& run, const RobotDescription& robot,
                     const std::string& path);

nlohmann::ordered_json ExciteConfigJson(const ExciteConfig& c);

}  // namespace mobman

#endif  // MOBMAN_STUDIES_EXCITE_H_
