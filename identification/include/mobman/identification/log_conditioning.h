// What the identification does to a motion log before it fits (the
// conditioning of docs/identification.md): current logs turned into
// torques, the edges of a filtered log left out, rows selected, the
// sampling step, and the period of a periodic excitation.
#ifndef MOBMAN_IDENTIFICATION_LOG_CONDITIONING_H_
#define MOBMAN_IDENTIFICATION_LOG_CONDITIONING_H_

#include <string>
#include <vector>

#include "mobman/identification/motion_log.h"
#include "mobman/model/robot_description.h"

namespace mobman {

/// The joint torques of a current log, tau_j = N_j K_T,j i_j (motor side),
/// with K_T per joint (log->joints' order) and the gear ratios of `robot`'s
/// motors; sets log->tau.
void TorquesFromCurrents(MotionLog* log, const RobotDescription& robot,
                         const std::vector<double>& torque_constant);

/// The torque constants K_T of the motors of `joints` in `robot` [N m/A].
std::vector<double> NominalTorqueConstants(const RobotDescription& robot,
                                           const std::vector<std::string>& joints);

/// The rows left out at each end of the log: those within skip_s of its
/// start; skip_s < 0: 0.2 s when speeds or accelerations were derived (the
/// zero-phase filters' edge effects), none otherwise.
int EdgeRows(const MotionLog& log, double skip_s);

/// The log's rows `rows` (every signal), in that order.
MotionLog SelectRows(const MotionLog& log, const std::vector<int>& rows);

/// The median sampling step of the log [s] (at least 2 rows).
double MedianStep(const MotionLog& log);

/// The period of a periodic excitation: the smallest lag (>= 1 s, <= half
/// the log) at which every moving joint's angle correlates with itself by
/// more than 0.99, on the log resampled at 50 Hz [s]; 0 if none (or the log
/// is shorter than 2 s).
double DetectPeriod(const MotionLog& log);

}  // namespace mobman

#endif  // MOBMAN_IDENTIFICATION_LOG_CONDITIONING_H_
