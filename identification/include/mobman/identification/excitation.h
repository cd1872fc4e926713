// Excitation trajectories for identification (issue 5): a finite Fourier
// series per joint (Swevers, Ganseman, Tukel, De Schutter and Van Brussel
// 1997, "Optimal robot excitation and identification",
// doi:10.1109/70.631234),
//   q_i(t) = q_i0 + sum_l a_il / (w_f l) sin(w_f l t) - b_il / (w_f l) cos(w_f l t),
// periodic with period 2 pi / w_f, whose coefficients minimise the condition
// number of the stacked, column-scaled base regressor over one period, within
// the joint ranges and the speed and acceleration limits.
#ifndef MOBMAN_IDENTIFICATION_EXCITATION_H_
#define MOBMAN_IDENTIFICATION_EXCITATION_H_

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "mobman/identification/base_parameters.h"
#include "mobman/model/parametric_model.h"

namespace mobman {

/// A finite Fourier series per joint: the periodic excitation trajectory of the identification.
struct FourierTrajectory {
  double base_frequency = 0.1;  ///< f_f [Hz]; the period is 1 / f_f
  Eigen::VectorXd q0;           ///< offsets [rad] (n)
  Eigen::MatrixXd a, b;         ///< n x harmonics [rad/s]
  int n() const { return static_cast<int>(q0.size()); }
  int harmonics() const { return static_cast<int>(a.cols()); }
  void Evaluate(double t, Eigen::VectorXd* q, Eigen::VectorXd* qd, Eigen::VectorXd* qdd) const;
};

/// Settings of the excitation design: harmonics, frequency, limits, the optimiser.
struct ExcitationOptions {
  int harmonics = 5;            ///< per joint, >= 1
  double base_frequency = 0.1;  ///< [Hz], > 0
  /// Joint ranges the trajectory stays in [rad] (n), lower < upper.
  Eigen::VectorXd lower, upper;
  Eigen::VectorXd speed_limit;         ///< [rad/s] (n), > 0
  Eigen::VectorXd acceleration_limit;  ///< [rad/s^2] (n), > 0
  int samples = 100;                   ///< regressor samples over one period, >= 2
  int evaluations = 1500;              ///< condition-number evaluations of the search, >= 1
  std::uint64_t seed = 1;
  void Validate(int n) const;  ///< throws InputError naming the field
};

/// An optimised excitation trajectory with the condition number it reached.
struct ExcitationDesign {
  FourierTrajectory trajectory;
  double condition_number = 0.0;          ///< of the optimised trajectory
  double initial_condition_number = 0.0;  ///< best of the random starts
  int evaluations = 0;
  /// Largest |q - mid|, |qdot|, |qddot| over a fine grid, each over its
  /// limit (<= 1: inside).
  double range_use = 0.0, speed_use = 0.0, acceleration_use = 0.0;
};

/// Condition number of the column-scaled base regressor stacked over
/// `samples` instants of one period (infinite if rank-deficient).
double ExcitationConditionNumber(const ArmStructure& arm, const BaseParameters& base,
                                 const FourierTrajectory& trajectory, int samples);

/// The search: coefficients are directions, each joint scaled to fill its
/// tightest limit (range, speed or acceleration, on a grid of 40 points per
/// period of the highest harmonic, with a 2 % margin) and centred in its
/// range, so every candidate is feasible; the best of 20 seeded random
/// starts is refined by a (1+1) evolution strategy with the 1/5 success
/// rule (Rechenberg) until `evaluations`. Deterministic for a seed.
ExcitationDesign DesignExcitation(const ArmStructure& arm, const BaseParameters& base,
                                  const ExcitationOptions& options);

}  // namespace mobman

#endif  // MOBMAN_IDENTIFICATION_EXCITATION_H_
