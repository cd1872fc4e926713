// CVODE on a Simbody system's whole state Y = [q, u, z], with Simbody's
// constraint projection as CVODE's projection (CVodeSetProjFn).
#ifndef MOBMAN_INTEGRATORS_SIMBODY_CVODE_H_
#define MOBMAN_INTEGRATORS_SIMBODY_CVODE_H_

#include <Simbody.h>

#include <functional>
#include <memory>
#include <string>

#include "mobman/integrators/cvode_core.h"

namespace mobman {

/// Options of the CVODE driver on a Simbody system.
struct CvodeOptions {
  double rtol = 1e-6;       ///< relative tolerance, > 0
  double atol_q = 1e-8;     ///< absolute tolerance of positions [m or rad], > 0
  double atol_u = 1e-6;     ///< of speeds [m/s or rad/s], > 0
  double atol_z = 1e-6;     ///< of auxiliary states (currents [A]), > 0
  bool projection = true;   ///< project onto the constraint manifold
  int max_order = 5;        ///< BDF order limit, 1..5
  long max_steps = 500000;  ///< internal steps per stepTo(), > 0
  double max_step = 0.0;    ///< [s], 0: unlimited
};

/// CVODE (BDF, Newton, dense) integrating a Simbody system. Not copyable.
class CvodeSimbodyIntegrator {
 public:
  /// Throws std::invalid_argument naming the option for invalid options.
  CvodeSimbodyIntegrator(const SimTK::System& system, const CvodeOptions& options);
  ~CvodeSimbodyIntegrator();
  /// Event functions g_i(state), i < count, evaluated on states realized
  /// to Stage::Velocity; stepTo() stops where one changes sign (CVODE
  /// rootfinding). Call before initialize().
  using EventFunction = std::function<void(const SimTK::State& state, double* g)>;
  void setEventFunctions(int count, EventFunction g);
  /// Starts at the given state (projected onto the constraints first).
  void initialize(const SimTK::State& state);
  /// Advances to t; with stop_at_t the solver never steps past t (use it
  /// when the inputs change at t). The state at the returned time is state().
  cvode::Status stepTo(double t, bool stop_at_t = true);
  /// Restarts from state() after its discrete variables were changed
  /// (zero-order hold of new voltages).
  cvode::Status reinitialize(const SimTK::State& state);
  const SimTK::State& state() const { return state_; }
  cvode::Statistics statistics() const;

 private:
  void Load(double t, const double* y);  // callbacks' (t, y) into work_
  int Rhs(double t, const double* y, double* ydot);
  int Project(double t, const double* y, double* corr, double eps, double* err);
  int Events(double t, const double* y, double* g);
  const SimTK::System& system_;
  CvodeOptions options_;
  SimTK::State work_;   // evaluation state of the callbacks
  SimTK::State state_;  // the solution at the last returned time
  std::unique_ptr<cvode::Solver> solver_;
  int num_events_ = 0;
  EventFunction events_;
};

}  // namespace mobman

#endif  // MOBMAN_INTEGRATORS_SIMBODY_CVODE_H_
