// CVODE on a Simbody system's whole state Y = [q, u, z], with Simbody's
// constraint projection as CVODE's projection (CVodeSetProjFn).
#ifndef MOBMAN_INTEGRATORS_SIMBODY_CVODE_H_
#define MOBMAN_INTEGRATORS_SIMBODY_CVODE_H_

#include <Simbody.h>

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "mobman/integrators/cvode_core.h"
#include "mobman/model/errors.h"

namespace mobman {

/// Options of the CVODE driver on a Simbody system.
struct CvodeOptions {
  double rtol = 1e-6;               ///< relative tolerance, > 0
  double atol_q = 1e-8;             ///< absolute tolerance of positions [m or rad], > 0
  double atol_u = 1e-6;             ///< of speeds [m/s or rad/s], > 0
  double atol_z = 1e-6;             ///< of auxiliary states (currents [A]), > 0
  bool projection = true;           ///< project onto the constraint manifold
  int max_order = 5;                ///< BDF order limit, 1..5
  long max_steps = 500000;          ///< internal steps per stepTo(), > 0
  double max_step = 0.0;            ///< [s], 0: unlimited
  double min_step = 0.0;            ///< [s], 0: none (cvode::Settings::min_step)
  long max_jacobian_age = 51;       ///< cvode::Settings::max_jacobian_age, > 0
  int max_newton_iterations = 3;    ///< cvode::Settings::max_newton_iterations, > 0
  double newton_coefficient = 0.1;  ///< cvode::Settings::newton_coefficient, > 0
  /// How the Newton matrix's columns of Y = [q, u, z] are formed
  /// (docs/integrators.md, section "Newton matrix").
  enum class Jacobian {
    /// q columns by differences of the whole right-hand side (none for the
    /// ignorable_q, which are zero); u and z columns by differences of the
    /// forces and the unconstrained accelerations, realized to
    /// Stage::Dynamics only, with the constraint operator G M^-1 G^T
    /// factored once per Jacobian (it depends on q alone). Needs a
    /// SimTK::MultibodySystem, else it is kDifferences.
    kStructured,
    /// Every column by differences of the whole right-hand side.
    kDifferences,
  };
  Jacobian jacobian = Jacobian::kStructured;  ///< the Newton matrix's columns of Y
  /// Indices into q of positions the right-hand side does not depend on
  /// (e.g. Plant::ignorablePositions): their Jacobian columns are zero and
  /// not evaluated (kStructured). Each in [0, nq), no repeats.
  std::vector<int> ignorable_q;
  /// Optional: the system's udot at Stage::Dynamics (e.g.
  /// Plant::dynamicsAccelerations), or null where it cannot give them. With
  /// it a right-hand side realizes the state to Stage::Dynamics only (qdot
  /// is known at Velocity, zdot at Dynamics) and takes udot from here; where
  /// it returns null, to Stage::Acceleration as without it.
  std::function<const SimTK::Vector*(const SimTK::State&)> dynamics_accelerations;
  /// Factors of the absolute tolerances per entry of Y = [q, u, z] (empty:
  /// all 1; else one per entry, each > 0), e.g. Plant::toleranceScales.
  std::vector<double> atol_scale;
  /// Faults injected on purpose, to test how a study degrades
  /// (`docs/reliability.md#fault-injection`). Times [s]; infinity: never.
  struct InjectedFaults {
    /// From this time the plant's right-hand side returns NaN (a model that
    /// breaks): the solver retries smaller steps, then fails.
    double nan_from = std::numeric_limits<double>::infinity();
    /// From this time the right-hand side carries a pseudo-random term of
    /// `noise_amplitude`, new at every evaluation (deterministic): no step
    /// passes the solver's tests and the step size collapses to min_step
    /// (1e12: at any tolerance above 1e-10 no step longer than 1e-20 s could
    /// pass; 1e3 was absorbed by small steps on a fixed-base arm).
    double noise_from = std::numeric_limits<double>::infinity();
    double noise_amplitude = 1e12;
  } faults;
};

/// Continuous states outside the Simbody system (a controller's weights,
/// context units and filters), integrated together with it: the solver's
/// state is [Y; x] with Y = [q, u, z] of Simbody and x of size size().
class StateAugmentation {
 public:
  virtual ~StateAugmentation() = default;
  virtual int size() const = 0;
  /// The trailing numSlow() entries of x are non-stiff (adaptive weights):
  /// the Newton matrix factors only the rest (cvode::Settings::num_slow).
  virtual int numSlow() const { return 0; }
  /// Absolute tolerance of x_i, > 0.
  virtual double absoluteTolerance(int i) const = 0;
  /// Called with the solver's x before every realization of the system at
  /// (t, Y): what the system's elements (a VoltageLaw) read must be x.
  virtual void Load(double t, const double* x) = 0;
  /// Writes xdot (size()) from the state realized to Stage::Dynamics or
  /// beyond (after Load); it must not need the accelerations.
  virtual void Derivatives(const SimTK::State& s, double* xdot) = 0;
  /// Optional: the Jacobian columns d[Ydot; xdot]/dx at the state realized
  /// to Stage::Acceleration (after Load of x), column-major with leading
  /// dimension ld = Y size + size(); return false to have them computed by
  /// differences of the whole right-hand side.
  virtual bool JacobianColumns(const SimTK::State& s, const double* x, int ld, double* columns) {
    (void)s;
    (void)x;
    (void)ld;
    (void)columns;
    return false;
  }
};

/// CVODE (BDF, Newton, dense) integrating a Simbody system. Not copyable.
class CvodeSimbodyIntegrator {
 public:
  /// Throws InputError naming the option for invalid options.
  CvodeSimbodyIntegrator(const SimTK::System& system, const CvodeOptions& options);
  /// As above; a multibody system's Newton matrix can be structured
  /// (CvodeOptions::Jacobian::kStructured), a general System's cannot.
  CvodeSimbodyIntegrator(const SimTK::MultibodySystem& system, const CvodeOptions& options);
  ~CvodeSimbodyIntegrator();
  /// Event functions g_i(state), i < count, evaluated on states realized
  /// to Stage::Velocity; stepTo() stops where one changes sign (CVODE
  /// rootfinding). Call before initialize().
  using EventFunction = std::function<void(const SimTK::State& state, double* g)>;
  void setEventFunctions(int count, EventFunction g);
  /// Integrates x of the augmentation with the system (not owned; call
  /// before initialize()). With it the Jacobian is formed here: columns of
  /// Y by differences of the right-hand side, columns of x from
  /// StateAugmentation::JacobianColumns when it gives them.
  void setAugmentation(StateAugmentation* augmentation, const std::vector<double>& x0);
  /// Starts at the given state (projected onto the constraints first).
  void initialize(const SimTK::State& state);
  /// Advances to t; with stop_at_t the solver never steps past t (use it
  /// when the inputs change at t). The state at the returned time is state().
  cvode::Status stepTo(double t, bool stop_at_t = true);
  /// Restarts from state() after its discrete variables were changed
  /// (zero-order hold of new voltages).
  cvode::Status reinitialize(const SimTK::State& state);
  /// After stepTo() stopped at a root: integrates again from the start of
  /// the step that straddled it (CVODE's interpolant there, an accepted
  /// solution), stopping exactly at the root's time, and restarts there
  /// (CVodeReInit), so that no accepted step straddles it; state() is the
  /// state so reached at the same time.
  cvode::Status restartAtRoot();
  const SimTK::State& state() const { return state_; }
  /// The augmentation's x at state().getTime() (empty without one).
  const std::vector<double>& augmentedState() const { return x_; }
  /// Counters; rhs_evals_jacobian includes those of the Jacobian formed here.
  cvode::Statistics statistics() const;
  /// The Jacobian d[Ydot; xdot]/d[Y; x] at (t, y) as the solver forms it
  /// (column-major, n x n with n = y.size()), for tests and diagnostics;
  /// after initialize(). Throws NumericalError if an evaluation fails.
  std::vector<double> jacobianAt(double t, const std::vector<double>& y);

 private:
  void Load(double t, const double* y);  // callbacks' (t, y) into work_
  int Rhs(double t, const double* y, double* ydot);
  int Project(double t, const double* y, double* corr, double eps, double* err);
  int Events(double t, const double* y, double* g);
  int Jacobian(double t, const double* y, const double* fy, double* J);
  // The difference quotients' increments at (y, f(y)) into jac_inc_.
  void SetIncrements(const double* y, const double* fy, int n);
  // kStructured's u and z columns, at the q of (t, y); kSingularConstraints
  // when G M^-1 G^T is singular there (the caller takes differences).
  static constexpr int kSingularConstraints = 2;
  int SpeedAndAuxColumns(double t, const double* y, double* J);
  void InjectFaults(double t, int n, double* ydot);  // options_.faults
  const SimTK::System& system_;
  CvodeOptions options_;
  SimTK::State work_;   // evaluation state of the callbacks
  SimTK::State state_;  // the solution at the last returned time
  std::unique_ptr<cvode::Solver> solver_;
  int num_events_ = 0;
  std::uint64_t noise_calls_ = 0;
  EventFunction events_;
  StateAugmentation* augmentation_ = nullptr;
  std::vector<double> x_;  // augmented state at state_'s time
  std::vector<double> atol_, jac_y_, jac_f_, jac_inc_;
  long jacobian_rhs_evals_ = 0;
  long jacobian_dynamics_evals_ = 0;                   // kStructured's u and z columns
  std::vector<char> ignorable_;                        // per q
  const SimTK::MultibodySystem* multibody_ = nullptr;  // the system, if it is one
  const SimTK::MultibodySystem* mbs_ = nullptr;        // kStructured, else null
};

}  // namespace mobman

#endif  // MOBMAN_INTEGRATORS_SIMBODY_CVODE_H_
