// Motion logs for identification: CSV files of joint positions, speeds,
// accelerations and torques or armature currents (docs/log-format.md).
#ifndef MOBMAN_IDENTIFICATION_MOTION_LOG_H_
#define MOBMAN_IDENTIFICATION_MOTION_LOG_H_

#include <Eigen/Core>
#include <istream>
#include <string>
#include <vector>

namespace mobman {

/// How signals missing from a log are derived (docs/log-format.md).
struct LogOptions {
  /// Cut-off of the zero-phase low-pass filter applied before each
  /// numerical differentiation [Hz], > 0 and below half the sampling rate.
  double derivative_cutoff_hz = 20.0;
  /// Order of the Butterworth filter, applied forwards and backwards (the
  /// magnitude response is squared, the phase cancels); even, 2..8.
  int filter_order = 4;
  /// Throws InputError naming the field.
  void Validate() const;
};

/// Which effort the log carries for every joint.
enum class EffortKind { kTorque, kCurrent };

/// A log read and checked: samples in rows, joints in columns (the order
/// of the joint names given to ReadMotionLog, i.e. the URDF's).
struct MotionLog {
  std::string path;
  std::vector<std::string> joints;
  Eigen::VectorXd t;           ///< [s], strictly increasing
  Eigen::MatrixXd q, dq, ddq;  ///< [rad], [rad/s], [rad/s^2]
  EffortKind effort = EffortKind::kTorque;
  Eigen::MatrixXd tau;       ///< joint torques [N m] (kTorque)
  Eigen::MatrixXd current;   ///< armature currents [A] (kCurrent)
  Eigen::MatrixXd voltage;   ///< armature voltages [V] (empty unless u_<joint> columns)
  bool dq_derived = false;   ///< speeds came from differentiating q
  bool ddq_derived = false;  ///< accelerations came from differentiating dq
  int rows() const { return static_cast<int>(t.size()); }
};

/// Reads path (CSV, one header row, comma-separated, SI units): column t,
/// and per joint q_<joint>, dq_<joint> (optional), ddq_<joint> (optional),
/// and either tau_<joint> or i_<joint> for every joint, optionally
/// u_<joint>. Irregular sampling is accepted. Missing speeds and
/// accelerations are derived with the options. Throws InputError naming the
/// file, the line or the column and the problem: a missing or unknown
/// column (a joint not in `joints`), a duplicate column, a row with the
/// wrong number of fields, a value that is not a finite number, time not
/// strictly increasing, fewer than min_rows rows.
MotionLog ReadMotionLog(const std::string& path, const std::vector<std::string>& joints,
                        const LogOptions& options = {}, int min_rows = 2);
/// The same from a stream of the file's text; `path` names it in messages
/// (and in MotionLog::path).
MotionLog ReadMotionLog(std::istream& in, const std::string& path,
                        const std::vector<std::string>& joints, const LogOptions& options = {},
                        int min_rows = 2);

/// Zero-phase low-pass filter and derivative of x(t) sampled at strictly
/// increasing, possibly irregular times: resampled to the median step,
/// filtered forwards and backwards (Butterworth), differentiated by central
/// differences, interpolated back to t. Sizes of t and x equal, >= 5.
Eigen::VectorXd FilteredDerivative(const Eigen::VectorXd& t, const Eigen::VectorXd& x,
                                   const LogOptions& options);

/// The same filter without the derivative: x low-passed with zero phase.
Eigen::VectorXd ZeroPhaseLowPass(const Eigen::VectorXd& t, const Eigen::VectorXd& x,
                                 const LogOptions& options);

}  // namespace mobman

#endif  // MOBMAN_IDENTIFICATION_MOTION_LOG_H_
