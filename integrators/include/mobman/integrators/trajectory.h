// Sampled trajectories of the plant, reference solutions and global error
// norms for accuracy studies.
#ifndef MOBMAN_INTEGRATORS_TRAJECTORY_H_
#define MOBMAN_INTEGRATORS_TRAJECTORY_H_

#include <Eigen/Core>
#include <string>
#include <vector>

#include "mobman/integrators/integrator.h"
#include "mobman/model/plant.h"

namespace mobman {

/// The plant's state in independent coordinates at sample times.
struct Trajectory {
  std::vector<double> t;
  std::vector<Eigen::VectorXd> q;        ///< Plant::configuration
  std::vector<Eigen::VectorXd> nu;       ///< Plant::speeds
  std::vector<Eigen::VectorXd> current;  ///< Plant::currents
  std::vector<double> constraint_error;  ///< Plant::constraintError
  bool complete = false;                 ///< reached the end time
  double end_time = 0.0;                 ///< time reached (where it failed, if incomplete)
  std::string failure;                   ///< what failed, when not complete
  IntegratorStatistics statistics;
  double wall_s = 0.0;  ///< wall time of the integration only
  /// The integrator located the plant's switching functions' zeros
  /// (SampleTrajectory with locate_events and a method that can).
  bool events_located = false;
  /// Those it located, in time order (indices into
  /// Plant::switchingFunctions()).
  std::vector<LocatedEvent> events;
};

/// How a run's located events agree with a reference's: each reference
/// event matched to the run's nearest event of the same function and
/// direction within the window (each run event matched once).
struct EventAgreement {
  int reference = 0;  ///< the reference's events
  int matched = 0;    ///< of those, with a counterpart in the run
  int extra = 0;      ///< the run's events without a counterpart
  /// The largest |t_run - t_reference| of the matched ones [s] (0 if none).
  double max_time_error = 0.0;
};
EventAgreement CompareEvents(const std::vector<LocatedEvent>& run,
                             const std::vector<LocatedEvent>& reference, double window);

/// The plant's switching functions (Plant::switchingFunctions) as an
/// integrator's EventLocation: restart at each kink, mark smooth zeros.
EventLocation PlantEventLocation(const Plant& plant);

/// Integrates the plant from `initial` to `duration` with the integrator,
/// sampling every `dt` (stop times at the samples). Never throws for a
/// numerical failure: the trajectory up to it is returned, marked incomplete.
/// With locate_events the integrator locates the plant's switching
/// functions' zeros (PlantEventLocation) if it can (Trajectory::
/// events_located says whether it did).
Trajectory SampleTrajectory(const Plant& plant, const SimTK::State& initial,
                            const IntegratorOptions& options, double duration, double dt,
                            bool locate_events = false);

/// Global error of a trajectory against a reference at the common samples:
/// maxima over samples of the infinity norm of the differences per group,
/// and `relative`, the largest of those divided by the largest magnitude
/// of the reference in that group (comparable with a requested rtol).
struct TrajectoryError {
  double q = 0.0;           ///< [m, rad]
  double nu = 0.0;          ///< [m/s, rad/s]
  double current = 0.0;     ///< [A]
  double relative = 0.0;    ///< dimensionless
  double constraint = 0.0;  ///< largest constraint violation of the trajectory
  int samples = 0;          ///< samples compared
};
TrajectoryError CompareTrajectories(const Trajectory& a, const Trajectory& reference);

/// The global error at one sample of a trajectory (TrajectoryErrorHistory).
struct ErrorSample {
  double t = 0.0;           ///< [s]
  double q = 0.0;           ///< infinity norm of the configuration's difference [m, rad]
  double nu = 0.0;          ///< of the speeds' [m/s, rad/s]
  double current = 0.0;     ///< of the currents' [A]
  double constraint = 0.0;  ///< the trajectory's constraint violation
  /// The largest of q, nu and current, each divided by the reference's
  /// largest magnitude in its group over the whole run (as TrajectoryError).
  double relative = 0.0;
};

/// The error along the run: at every common sample (the samples' times
/// agree), the differences of TrajectoryError; their maxima over the
/// samples are CompareTrajectories's.
std::vector<ErrorSample> TrajectoryErrorHistory(const Trajectory& a, const Trajectory& reference);

}  // namespace mobman

#endif  // MOBMAN_INTEGRATORS_TRAJECTORY_H_
