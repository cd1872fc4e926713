// `mobman identify` as a function, for the studies that identify in-process
// (the closed-loop identification study).
#ifndef MOBMAN_STUDIES_IDENTIFY_H_
#define MOBMAN_STUDIES_IDENTIFY_H_

#include <Eigen/Core>
#include <ostream>
#include <string>

#include "mobman/identification/base_parameters.h"
#include "mobman/model/robot_description.h"

namespace mobman {

struct IdentifyOptions {
  std::string method = "ceres";  ///< ceres, wls or ols: the estimate written as the model
  std::string loss = "huber";    ///< Ceres' robust loss: huber, cauchy or none
  double loss_scale = 1.345;     ///< in units of each joint's noise
  bool consistent = false;       ///< physically consistent Ceres estimate
  double prior_weight = 1e-6;    ///< consistent mode's pull towards the description
  double cutoff_hz = 20.0;       ///< derivative filter cut-off [Hz]
  double skip_s = -1.0;          ///< left out at each end [s]; < 0: 0.2 s if derived, else 0
  /// Current logs: "nominal" (the actuation file's K_T) or "back-emf"
  /// (K_T = the identified K_e, from u_<joint> columns).
  std::string torque_constant = "nominal";
  void Validate() const;  ///< throws InputError naming the option
};

struct IdentifyResult {
  BaseParameters base;
  Eigen::VectorXd theta, std_dev, residual_rms;  ///< of the chosen method
  Eigen::VectorXd validation_rms;                ///< empty without a validation log
  Eigen::VectorXd standard;                      ///< standard parameters written
  double condition_number = 0.0;
};

/// Identifies the arm of `robot` from the log (and predicts the validation
/// log's torques if given), writes the identified model file `out`
/// (atomically; it is overwritten) and a report to `report`.
IdentifyResult IdentifyToFile(const RobotDescription& robot, const std::string& log_path,
                              const std::string& validate_path, const IdentifyOptions& options,
                              const std::string& out, std::ostream& report);

}  // namespace mobman

#endif  // MOBMAN_STUDIES_IDENTIFY_H_
