// Armature constants from logged voltage, current and speed, eq. (4) of the
// paper (Mbede et al.): u = r I + L dI/dt + N K_e qdot, linear in (r, L, K_e).
#ifndef MOBMAN_IDENTIFICATION_MOTOR_ELECTRICS_H_
#define MOBMAN_IDENTIFICATION_MOTOR_ELECTRICS_H_

#include <Eigen/Core>
#include <string>
#include <vector>

#include "mobman/identification/motion_log.h"

namespace mobman {

/// One motor's electrical constants of eq. (4) as estimated from a log.
struct MotorElectricsEstimate {
  std::string joint;
  double resistance = 0.0, inductance = 0.0,
         back_emf_constant = 0.0;  ///< r [Ohm], L [H], K_e [V s/rad]
  double resistance_sd = 0.0, inductance_sd = 0.0, back_emf_constant_sd = 0.0;
  double residual_rms = 0.0;  ///< [V]
};

/// Least squares of eq. (4) for every joint of a log with currents
/// (i_<joint>), voltages (u_<joint>) and speeds; dI/dt by the log's
/// filtered derivative. gear_ratio: N per joint (motor speed / joint
/// speed). `skip` samples at each end are left out (filter end effects).
/// Throws InputError naming the log if a column is missing or the
/// excitation cannot separate r, L and K_e.
std::vector<MotorElectricsEstimate> EstimateMotorElectrics(const MotionLog& log,
                                                           const std::vector<double>& gear_ratio,
                                                           const LogOptions& options = {},
                                                           int skip = 0);

}  // namespace mobman

#endif  // MOBMAN_IDENTIFICATION_MOTOR_ELECTRICS_H_
