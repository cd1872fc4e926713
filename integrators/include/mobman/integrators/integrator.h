// One interface over the integrators a study can pick by name:
//   "cvode"                 SUNDIALS CVODE, BDF + Newton + dense (mobman's driver)
//   "rk-merson"             Simbody RungeKuttaMersonIntegrator (explicit, adaptive)
//   "cpodes"                Simbody CPodesIntegrator (BDF, adaptive)
//   "semi-explicit-euler2"  Simbody SemiExplicitEuler2Integrator (adaptive)
//   "euler"                 fixed-step explicit Euler (what a MuJoCo-style user runs)
//   "rk4"                   fixed-step classical Runge-Kutta
// Adaptive methods take rtol (and CVODE the per-group atol); fixed-step
// methods take `step`. Every method projects onto Simbody's constraint
// manifold (after each step for the fixed-step ones) unless projection is off.
#ifndef MOBMAN_INTEGRATORS_INTEGRATOR_H_
#define MOBMAN_INTEGRATORS_INTEGRATOR_H_

#include <Simbody.h>

#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "mobman/model/errors.h"

namespace mobman {

/// Which integrator and how: method, tolerances, steps, projection.
struct IntegratorOptions {
  std::string method = "cvode";  ///< one of IntegratorNames()
  double rtol = 1e-6;            ///< relative tolerance (adaptive methods), 0 < rtol < 1
  double atol_q = 1e-8;          ///< CVODE: absolute tolerance of positions [m, rad], > 0
  double atol_u = 1e-6;          ///< CVODE: of speeds [m/s, rad/s], > 0
  double atol_z = 1e-6;          ///< CVODE: of currents [A], > 0
  double step = 0.0;             ///< fixed-step methods: step size [s], > 0
  bool projection = true;        ///< keep the state on the constraint manifold
  long max_steps = 1000000;      ///< internal steps per stepTo(), > 0
  double max_step = 0.0;         ///< adaptive methods: largest step [s], 0: none
  /// CVODE: the Newton iteration's convergence coefficient, > 0: the
  /// corrector stops when its estimated error is below this fraction of the
  /// local error test's tolerance (CVODE's default 0.1; the accuracy study
  /// runs 0.001: docs/accuracy.md, "Where it comes from").
  double newton_coefficient = 0.1;
  /// Throws InputError naming the field, its value and the bound
  /// ("Invalid option: integrator.rtol = -1, must be > 0"). `duration` is the
  /// length of the run, which a fixed step must not exceed.
  void Validate(double duration = std::numeric_limits<double>::infinity()) const;
  bool fixedStep() const { return method == "euler" || method == "rk4"; }
};

/// The names accepted by IntegratorOptions::method.
const std::vector<std::string>& IntegratorNames();

/// Counters, cumulative since initialize(); fields a method does not have
/// stay zero.
struct IntegratorStatistics {
  long steps = 0;
  long rhs_evals = 0;  ///< realizations to Acceleration, including those for Jacobians
  long jacobian_evals = 0;
  long newton_iterations = 0;
  long newton_failures = 0;
  long error_test_failures = 0;
  long projections = 0;
  double last_step = 0.0;
  int last_order = 0;
};

/// Switching functions for an integrator to locate (Integrator::
/// setEventLocation): it finds their zeros along the run, and at a zero of
/// one marked `restart` stops there and restarts, so that no step straddles
/// it.
struct EventLocation {
  int count = 0;  ///< number of functions
  /// Writes g_0 ... g_{count-1} at a state realized to Stage::Velocity.
  std::function<void(const SimTK::State& s, double* g)> evaluate;
  /// Whether a zero of g_i at the state is an event (empty: every zero is).
  std::function<bool(const SimTK::State& s, int i)> applies;
  /// Per function: restart at its zero (the right-hand side has a kink
  /// there); 0: the zero is marked only (smooth physics stays smooth).
  std::vector<char> restart;
};

/// A located zero of a switching function.
struct LocatedEvent {
  double t = 0.0;          ///< where the integrator located it [s]
  int index = -1;          ///< the function's (EventLocation order)
  int direction = 0;       ///< +1: g rose through zero, -1: it fell
  bool restarted = false;  ///< the integrator restarted there
};

/// Result of stepTo(): ok, or what failed and at what time.
struct StepResult {
  bool ok = true;
  double time = 0.0;    ///< time reached
  std::string message;  ///< names the failing function and the time when !ok
};

/// One interface over the integrators a study can pick by name (MakeIntegrator).
class Integrator {
 public:
  virtual ~Integrator() = default;
  /// Starts at the state (which the integrator copies).
  virtual void initialize(const SimTK::State& state) = 0;
  /// Advances to t. With stop_at_t the method never evaluates the
  /// right-hand side past t (needed when inputs change at t).
  virtual StepResult stepTo(double t, bool stop_at_t = true) = 0;
  /// Restarts from a modified state (e.g. new held voltages) at its time.
  virtual void reinitialize(const SimTK::State& state) = 0;
  /// The state at the last time reached, realized to Stage::Velocity.
  virtual const SimTK::State& state() const = 0;
  virtual IntegratorStatistics statistics() const = 0;
  virtual const std::string& name() const = 0;
  /// Asks the integrator to locate the functions' zeros from the next
  /// initialize() on (call before it). Returns false, and locates nothing,
  /// for a method that cannot (only "cvode" can: CVodeRootInit). Throws
  /// InputError for an inconsistent EventLocation.
  virtual bool setEventLocation(EventLocation /*location*/) { return false; }
  /// The events located so far, in time order.
  const std::vector<LocatedEvent>& events() const { return events_; }

 protected:
  std::vector<LocatedEvent> events_;  ///< filled by stepTo()
};

/// Creates the integrator named by options.method for the system (which
/// must outlive it). Throws InputError for invalid options or an
/// unknown name (listing the known ones).
std::unique_ptr<Integrator> MakeIntegrator(const SimTK::System& system,
                                           const IntegratorOptions& options);

}  // namespace mobman

#endif  // MOBMAN_INTEGRATORS_INTEGRATOR_H_
