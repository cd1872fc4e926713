// Bounds of the UUB theorem of Section 4.1 of the paper (Mbede et al., see
// menn.h): the disturbance bound of the Lemma (eq. 35), the admissible
// initial-error ball (eq. 36), K_D,min (eq. 37) and the ultimate bounds on
// ||a|| and ||Z_tilde||_F. The derivation, with the paper's typos resolved,
// is in docs/control.md; the symbols follow it.
#ifndef MOBMAN_CONTROL_UUB_BOUNDS_H_
#define MOBMAN_CONTROL_UUB_BOUNDS_H_

#include <string>
#include <vector>

namespace mobman {

/// The constants the bounds need. Each is declared or estimated from the
/// plant by the procedure of docs/control.md; estimated lists which.
struct UubConstants {
  double epsilon_n =
      0.0;              ///< eps_N: MENN approximation error on the ball ||x_1|| <= r_x [N m], >= 0
  double tau_dm = 0.0;  ///< tau_dM: bound on the disturbance torque [N m], >= 0
  double z_m = 0.0;     ///< Z_M: bound on the ideal weights ||Z||_F, > 0
  double q_m = 0.0;     ///< q_M: bound on the reference part of ||x_1||, > 0
  double c_x = 0.0;     ///< c_0 + c_2 of eq. (36): ||x_1|| <= q_M + c_x ||a||, > 0
  double r_x = 0.0;     ///< radius of the ball where the approximation holds, > 0
  int hidden = 0;       ///< n_h, > 0 (c_3 = sqrt(n_h))
  /// ||K_1|| eta_M: torque error of the current loop, eta_M = sqrt(eps_2 / K_P) [N m], >= 0.
  double current_loop_torque = 0.0;
  /// sqrt(lambda_max / lambda_min) of M_a0 over the ball (the paper's ball
  /// omits it), >= 1.
  double inertia_condition = 1.0;
  std::vector<std::string> estimated;  ///< names of the constants estimated from the plant
};

struct UubBounds {
  double c0 = 0.0, c1 = 0.0, c2 = 0.0;  ///< C_0, C_1, C_2 of eq. (35)
  double kd_min = 0.0;                  ///< eq. (37) [N m s/rad]
  double initial_ball = 0.0;            ///< eq. (36): ||a(0)|| < (r_x - q_M) / c_x (<= 0: empty)
  double initial_ball_corrected = 0.0;  ///< the same divided by the inertia condition
  double bound_a = 0.0;                 ///< ultimate bound on ||a|| at the given K_D (inf: none)
  double bound_z = 0.0;                 ///< ultimate bound on ||Z_tilde||_F (inf: none)
  bool kd_sufficient = false;           ///< K_D >= K_D,min
  bool kz_sufficient = false;           ///< K_z >= C_2 (eq. 38)
  std::vector<std::string> warnings;    ///< where the theorem does not apply, and why
};

/// Bounds for the gains K_D = kd I, K_z = kz and the e-modification k.
/// Throws InputError naming the constant if one is out of range.
UubBounds ComputeUubBounds(const UubConstants& c, double kd, double kz, double k);

}  // namespace mobman

#endif  // MOBMAN_CONTROL_UUB_BOUNDS_H_
