// `mobman identify` as a function, for the studies that identify in-process
// (the closed-loop identification study).
#ifndef MOBMAN_STUDIES_IDENTIFY_H_
#define MOBMAN_STUDIES_IDENTIFY_H_

#include <Eigen/Core>
#include <functional>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "mobman/identification/base_parameters.h"
#include "mobman/identification/ceres_estimate.h"
#include "mobman/identification/least_squares.h"
#include "mobman/identification/motion_log.h"
#include "mobman/identification/motor_electrics.h"
#include "mobman/model/robot_description.h"

namespace mobman {

/// The options of `mobman identify`.
struct IdentifyOptions {
  /// auto (the candidate that predicts best in blocked cross-validation),
  /// ceres, wls or ols: the estimate written as the model.
  std::string method = "auto";
  std::string loss = "huber";  ///< Ceres' robust loss: huber, cauchy or none
  double loss_scale = 1.345;   ///< in units of each joint's noise
  bool consistent = false;     ///< physically consistent Ceres estimate
  double prior_weight = 1e-6;  ///< consistent mode's pull towards the description
  double cutoff_hz = 20.0;     ///< derivative filter cut-off [Hz]
  double skip_s = -1.0;        ///< left out at each end [s]; < 0: 0.2 s if derived, else 0
  /// Current logs: "nominal" (the actuation file's K_T) or "back-emf"
  /// (K_T = the identified K_e, from u_<joint> columns).
  std::string torque_constant = "nominal";
  /// Friction model per joint (friction_model.h), e.g. "coulomb+offset" or
  /// "coulomb,wrist=sigmoid"; "auto": per joint the one of coulomb,
  /// coulomb+offset and asymmetric that predicts best.
  std::string friction = "auto";
  int folds = 5;  ///< blocks of time of the cross-validation (auto), >= 2
  /// Viscous and Coulomb friction of either sign (default: >= 0, physical).
  bool free_friction_sign = false;
  /// Keep every K-th sample after a zero-phase low-pass of the torques at
  /// the cut-off (parallel filtering and decimation): 0 = auto, K =
  /// floor(rate / (2 cut-off)), the lowest rate that keeps the filtered
  /// band; 1 = every sample.
  int decimate = 0;
  /// Held-out window [t0, t1] of the training log [s] (t0 < t1 to use it).
  double window_t0 = 0.0, window_t1 = -1.0;
  bool hasWindow() const { return window_t1 > window_t0; }
  void Validate() const;  ///< throws InputError naming the option
};

/// One friction parameter of a joint as the model states it (fv, fc, f1..f3,
/// fc_positive, fc_negative, tau0), with its standard deviation.
struct FrictionValue {
  std::string name;      ///< fv, fc, f1, f2, f3, fc_positive, fc_negative or tau0
  double value = 0.0;    ///< [N m s/rad, N m, s/rad or rad/s]
  double std_dev = 0.0;  ///< its standard deviation
};

/// One candidate of the automatic choice: its blocked cross-validation.
struct CandidateScore {
  std::string stage;    ///< "friction" (per joint) or "method" (the estimator)
  std::string name;     ///< the friction model or the estimator
  Eigen::VectorXd rms;  ///< held-out torque RMS per joint [N m]
  bool chosen = false;  ///< taken (for a friction candidate: for some joint)
};

/// The identification's estimates, their validation and what the identified
/// model file and the report say (identify_report.h).
struct IdentifyResult {
  // --- What was identified from what --------------------------------------
  std::string robot_urdf;     ///< the robot description's URDF
  std::string log_path;       ///< the training log (as named; several: joined by ", ")
  std::string validate_path;  ///< the validation log (empty: none, or the window; several: joined)
  std::vector<std::string> log_paths;       ///< every training log
  std::vector<std::string> validate_paths;  ///< every validation log
  /// As given, with auto replaced by the choice (`method`, `friction`).
  IdentifyOptions options;
  bool method_chosen = false;    ///< the method chosen by cross-validation (auto)
  bool friction_chosen = false;  ///< the friction chosen by cross-validation (auto)
  /// The cross-validation's candidates, friction models (with OLS) first,
  /// then the estimators (with the chosen friction); empty without auto.
  std::vector<CandidateScore> candidates;
  Eigen::VectorXd cv_torque_rms;  ///< RMS of the training torques per joint (cross-validation)
  Eigen::VectorXd cv_rms;         ///< the chosen estimate's held-out RMS per joint
  /// The description's own model (its URDF's inertial data and its
  /// actuation file's friction and rotors, nothing fitted) on the training
  /// rows: torque RMS error per joint.
  Eigen::VectorXd description_rms;
  /// The same on the validation set (empty without one).
  Eigen::VectorXd validation_rms_description;
  std::vector<std::string> joints;           ///< the arm's, base to tip
  std::vector<std::string> friction_models;  ///< per joint (FrictionModel's names)
  int num_parameters = 0;                    ///< 13 n standard parameters
  std::vector<std::string> unidentifiable;   ///< standard parameters that enter none
  int log_rows = 0;                          ///< rows of the training log
  int edge_rows = 0;                         ///< left out at each end
  int samples_used = 0;                      ///< training rows after the window and the decimation
  std::string torque_source;                 ///< where the torques came from (columns, currents)
  bool kt_identified = false;                ///< K_T taken as the identified K_e
  // --- The estimates ------------------------------------------------------
  BaseParameters base;
  LinearEstimate ols;           ///< ordinary least squares
  LinearEstimate wls;           ///< weighted least squares
  CeresEstimate unconstrained;  ///< Ceres without the consistency constraints
  CeresEstimate ceres;          ///< the Ceres estimate written (consistent if asked)
  Eigen::VectorXd theta, std_dev, residual_rms;      ///< of the chosen method
  double condition_number = 0.0;                     ///< of the chosen method
  Eigen::VectorXd standard;                          ///< standard parameters written
  std::vector<std::vector<FrictionValue>> friction;  ///< per joint, of the chosen estimate
  std::vector<MotorElectricsEstimate> electrics;     ///< per joint (current logs with voltages)
  // --- Validation -----------------------------------------------------------
  /// Per joint torque prediction RMS of each method ("chosen", "ceres",
  /// "ols", "wls") on the validation set; empty without one.
  std::map<std::string, Eigen::VectorXd> validation;
  Eigen::VectorXd validation_rms;  ///< the chosen method's (empty without validation)
  /// Per joint validation RMS of the unconstrained Ceres fit and of the
  /// consistent one (the latter empty without --consistent).
  Eigen::VectorXd validation_rms_unconstrained, validation_rms_consistent;
  Eigen::VectorXd validation_torque_rms;  ///< RMS of the measured validation torques
  /// Validation torques measured and predicted by the chosen estimate
  /// (rows n, sample-major); empty without validation.
  Eigen::VectorXd validation_measured, validation_predicted;
  int decimation = 1;            ///< the factor used
  double detected_period = 0.0;  ///< of a periodic excitation [s], 0: none
  std::vector<std::string> warnings;
  double seconds_read = 0, seconds_regression = 0, seconds_estimation = 0, seconds_total = 0;
  bool validated() const { return !validation.empty(); }  ///< a validation set was given
};

/// Reads a motion log with the identification's options and least rows.
using LogReader = std::function<MotionLog(const LogOptions& options, int min_rows)>;

/// One log of an identification: its name (in messages and the model) and
/// its reader.
struct LogSource {
  std::string path;  ///< as named
  LogReader read;    ///< reads it
};

/// IdentifyLog of several training logs (each read, filtered and decimated
/// on its own, their regressions stacked; the motor electrics, decimation
/// and period reported are the first's) and several validation logs (their
/// torques predicted together). A held-out window needs one training log.
IdentifyResult IdentifyLogs(const RobotDescription& robot, const std::vector<LogSource>& logs,
                            const std::vector<LogSource>& validation,
                            const IdentifyOptions& options);

/// IdentifyToFile of several training and validation logs (IdentifyLogs).
IdentifyResult IdentifyToFiles(const RobotDescription& robot, const std::vector<std::string>& logs,
                               const std::vector<std::string>& validate,
                               const IdentifyOptions& options, const std::string& out,
                               std::ostream& report);

/// Identifies the arm of `robot` from the log read_log gives (log_path
/// names it in messages and in the model) and predicts the validation
/// log's torques if validate_path is not empty (read_validation reads it).
/// Opens no file itself; identify_report.h writes the model file's text and
/// the report.
IdentifyResult IdentifyLog(const RobotDescription& robot, const std::string& log_path,
                           const LogReader& read_log, const std::string& validate_path,
                           const LogReader& read_validation, const IdentifyOptions& options);

/// Identifies the arm of `robot` from the log (and predicts the validation
/// log's torques if given), writes the identified model file `out`
/// (atomically; it is overwritten) and a report to `report`.
IdentifyResult IdentifyToFile(const RobotDescription& robot, const std::string& log_path,
                              const std::string& validate_path, const IdentifyOptions& options,
                              const std::string& out, std::ostream& report);

}  // namespace mobman

#endif  // MOBMAN_STUDIES_IDENTIFY_H_
