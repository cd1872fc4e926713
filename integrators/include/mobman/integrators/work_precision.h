// What an accuracy study measures of a system and of an integrator's sweep:
// the stiffness of the linearised system (the eigenvalues of its Jacobian)
// and the cost of reaching a given global error.
#ifndef MOBMAN_INTEGRATORS_WORK_PRECISION_H_
#define MOBMAN_INTEGRATORS_WORK_PRECISION_H_

#include <Simbody.h>

#include <complex>
#include <limits>
#include <string>
#include <vector>

namespace mobman {

/// The linearised system's eigenvalues at a state and the decay rates they
/// span.
struct LinearisedStiffness {
  double time = 0.0;  ///< of the state [s]
  /// The largest and the smallest decay rate -Re(lambda) of the decaying
  /// modes (Re < -1e-3 1/s; slower ones are the conserved directions:
  /// positions along the constraint manifold, free rotor angles) [1/s].
  double fastest_decay_rate = 0.0;
  /// The smallest decay rate of the decaying modes [1/s] (inf: none).
  double slowest_decay_rate = std::numeric_limits<double>::infinity();
  /// fastest / slowest decay rate.
  double stiffness_ratio() const { return fastest_decay_rate / slowest_decay_rate; }
  std::vector<std::complex<double>> eigenvalues;  ///< every one, Eigen's order
};

/// The Jacobian of the system's whole right-hand side dY/dt (realized to
/// Acceleration) by central differences (step cbrt(eps) max(1, |y_j|)) at
/// state s, and its eigenvalues.
LinearisedStiffness Stiffness(const SimTK::System& system, SimTK::State s);

/// One run of an integrator's sweep: its global error and its cost.
struct WorkPrecisionPoint {
  bool complete = false;   ///< the run reached its end
  double error = 0.0;      ///< relative global error (TrajectoryError::relative)
  double rhs_evals = 0.0;  ///< right-hand sides evaluated
  double wall_s = 0.0;     ///< wall time of the run [s]
};

/// The cost at a relative error: RHS evaluations and wall time, interpolated
/// in log-log between the two completed runs (positive error) that bracket
/// `target` in the sweep; NaN for both if none do.
std::pair<double, double> CostAtError(const std::vector<WorkPrecisionPoint>& sweep, double target);

/// Tolerance proportionality of an adaptive integrator's sweep
/// (docs/accuracy.md, "Tolerance proportionality"): taken from the loosest
/// tolerance to the tightest, every run completes, its error is strictly
/// smaller than the looser run's, and at most `constant` times its
/// tolerance. `holds` or `violated` at the first tolerance where one fails;
/// `not_applicable` for fewer than two runs.
struct ProportionalityVerdict {
  std::string verdict = "not_applicable";  ///< holds, violated or not_applicable
  /// The tolerance where it breaks (NaN: it does not).
  double breaks_at = std::numeric_limits<double>::quiet_NaN();
  std::string reason;  ///< why it breaks there (empty when it holds)
  /// The largest error / tolerance over the completed runs.
  double worst_ratio = std::numeric_limits<double>::quiet_NaN();
};
/// Whether reference-free error estimates come within a factor `within` of
/// the true errors on every run: "holds", "violated" or "not_applicable"
/// (no pair with a finite estimate and a positive finite truth), and the
/// worst factor max(estimate / truth, truth / estimate) over the pairs.
std::pair<std::string, double> JudgeErrorEstimates(const std::vector<double>& truth,
                                                   const std::vector<double>& estimate,
                                                   double within);

/// The verdict on the runs at `tolerances` (the same order as `sweep`).
ProportionalityVerdict EvaluateProportionality(const std::vector<WorkPrecisionPoint>& sweep,
                                               const std::vector<double>& tolerances,
                                               double constant);

}  // namespace mobman

#endif  // MOBMAN_INTEGRATORS_WORK_PRECISION_H_
