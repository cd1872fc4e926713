// `mobman plant-demo`: the plant on its own. (1) The arm falls under
// gravity from a raised pose with its motors short-circuited (zero volts):
// the back-EMF (eq. 4) brakes it. (2) A voltage step on each of the seven
// motors: the stiff current rise (L/r ~ 0.2 ms) and the mechanical response.
#ifndef MOBMAN_STUDIES_PLANT_DEMO_H_
#define MOBMAN_STUDIES_PLANT_DEMO_H_

#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "mobman/model/plant.h"
#include "output.h"

namespace mobman {

/// The demonstration's settings (its command-line options).
struct PlantDemoConfig {
  static constexpr double kMaxDuration = 100.0;  ///< [s]: fall.csv has a row every 1 ms
  double accuracy = 1e-6;                        ///< CPodes' relative accuracy, in (0, 1)
  double fall_duration = 2.0;                    ///< [s], in (0, kMaxDuration]
  double step_duration = 1.0;                    ///< [s], in (0, kMaxDuration]
  double step_arm_volts = 3.0;                   ///< the arm motors' step [V], finite
  double step_wheel_volts = 6.0;                 ///< the wheel motors' step [V], finite
  /// Throws InputError naming the option and what was expected.
  void Validate() const;
};

/// config.json's echo of the settings (with the fixed start poses).
nlohmann::ordered_json PlantDemoConfigJson(const PlantDemoConfig& config);

/// One of the demonstration's two runs.
struct PlantDemoRun {
  CsvTable samples;      ///< fall.csv or step.csv: state, currents, energy, ZMP, constraint error
  int steps = 0;         ///< CPodes' steps
  int realizations = 0;  ///< Simbody's realizations
  double wall_s = 0.0;   ///< [s]
  double min_margin = 1e300;          ///< the least ZMP stability margin [m]
  double max_constraint_error = 0.0;  ///< the largest constraint error
  double initial_energy = 0.0;        ///< [J]
  double final_energy = 0.0;          ///< [J]
};

/// What the demonstration produced, without files.
struct PlantDemoResult {
  PlantDemoRun fall;               ///< the fall against the back-EMF (1 ms samples)
  PlantDemoRun step;               ///< the voltage step (0.1 ms samples)
  nlohmann::ordered_json summary;  ///< summary.json but its plot entry
};

/// What RunPlantDemo reports while it runs.
struct PlantDemoOptions {
  std::function<void(const std::string&)> progress;  ///< one line per run started
};

/// Runs the fall and the step on `plant` (mobile: both start at rest at
/// the origin). Throws InputError for bad settings.
PlantDemoResult RunPlantDemo(const PlantDemoConfig& config, const Plant& plant,
                             const PlantDemoOptions& options = {});

/// Writes fall.csv and step.csv into `dir`. Throws OutputError.
void WritePlantDemo(const PlantDemoResult& result, const std::string& dir);

}  // namespace mobman

#endif  // MOBMAN_STUDIES_PLANT_DEMO_H_
