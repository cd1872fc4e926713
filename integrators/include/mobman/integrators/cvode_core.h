// SUNDIALS CVODE (BDF, Newton, dense direct solver) behind a small C++
// interface that does not expose SUNDIALS types.
//
// Simbody's libSimTKmath exports an old private copy of SUNDIALS' N_V*
// symbols (ENVIRONMENT pitfall 2). This interface lives in its own shared
// library, libmobman_cvode.so, which links the static SUNDIALS libraries
// with -fvisibility=hidden, --exclude-libs,ALL and -Bsymbolic and exports
// only the symbols below, so CVODE and Simbody's CPodes work in one process.
#ifndef MOBMAN_INTEGRATORS_CVODE_CORE_H_
#define MOBMAN_INTEGRATORS_CVODE_CORE_H_

#include <functional>
#include <memory>
#include <string>
#include <vector>

#define MOBMAN_CVODE_API __attribute__((visibility("default")))

namespace mobman::cvode {

/// An ODE y' = f(t, y) of size n, with an optional projection onto a
/// constraint manifold (CVodeSetProjFn).
struct Problem {
  int n = 0;
  /// ydot = f(t, y). Return 0 on success, > 0 for a recoverable failure
  /// (CVODE retries with a smaller step), < 0 to stop.
  std::function<int(double t, const double* y, double* ydot)> rhs;
  /// Optional: write corr such that y + corr is on the manifold (to within
  /// eps); if err is not null, project it too (in place). Same return codes.
  std::function<int(double t, const double* y, double* corr, double eps, double* err)> project;
  /// Optional event functions g_i(t, y), i < num_roots (CVodeRootInit):
  /// advance() stops where one changes sign. Same return codes as rhs.
  int num_roots = 0;
  std::function<int(double t, const double* y, double* g)> roots;
  /// Optional Jacobian df/dy at (t, y) with fy = f(t, y), written column-major
  /// into J (n x n, J[i + n j] = df_i/dy_j) (CVodeSetJacFn). Without it CVODE
  /// uses its difference-quotient Jacobian. Same return codes as rhs. The
  /// right-hand-side evaluations it spends are counted by the caller.
  std::function<int(double t, const double* y, const double* fy, double* J)> jacobian;
};

/// Options of the solver (meaning, unit, range).
struct Settings {
  double rtol = 1e-6;        ///< relative tolerance, > 0
  std::vector<double> atol;  ///< per-component absolute tolerance, each > 0 (size n)
  int max_order = 5;         ///< BDF order limit, 1..5
  long max_steps = 500000;   ///< internal steps per advance() call, > 0
  double max_step = 0.0;     ///< largest step [s], 0: unlimited
  /// Smallest step [s], >= 0 (0: none). With it a step-size collapse (a
  /// right-hand side that fails beyond some time) ends advance() with a
  /// failure instead of creeping towards that time until max_steps.
  double min_step = 0.0;
  double initial_step = 0.0;          ///< first step [s], 0: CVODE's estimate
  bool projection = false;            ///< use Problem::project (needs it set)
  int max_error_test_failures = 7;    ///< per step
  int max_convergence_failures = 10;  ///< per step
  /// Steps a Newton matrix's Jacobian may serve before it is formed anew
  /// (CVodeSetJacEvalFrequency; CVODE's default 51), > 0.
  long max_jacobian_age = 51;
  /// Newton iterations per step before a convergence failure
  /// (CVodeSetMaxNonlinIters; CVODE's default 3), > 0.
  int max_newton_iterations = 3;
  /// The Newton iteration's convergence coefficient (CVodeSetNonlinConvCoef;
  /// CVODE's default 0.1): the corrector stops when its estimated error is
  /// below this fraction of the local error test's tolerance, > 0.
  double newton_coefficient = 0.1;
  /// The last num_slow components are non-stiff (adaptive-controller
  /// weights): the Newton iteration matrix I - gamma J keeps the rows of the
  /// other components exactly and replaces the slow rows by the identity,
  /// so each linear solve factors only the stiff block. The BDF solution is
  /// unchanged (Newton converges to it); only the iteration's rate depends on
  /// gamma ||df_slow/dy|| being small. 0 <= num_slow < n.
  int num_slow = 0;
  /// Throws mobman::InputError (mobman/model/errors.h) naming the field, value
  /// and bound.
  void Validate(int n) const;
};

/// CVODE's counters (cumulative since construction).
struct Statistics {
  long steps = 0;
  long rhs_evals = 0;           ///< excluding those for the Jacobian
  long rhs_evals_jacobian = 0;  ///< difference-quotient Jacobian evaluations of f
  /// Jacobian columns by differences of the forces and unconstrained
  /// accelerations only (CvodeOptions::Jacobian::kStructured), not in
  /// rhs_evals_jacobian: each costs about a third of an evaluation of f.
  long jacobian_dynamics_evals = 0;
  long jacobian_evals = 0;
  long newton_iterations = 0;
  long newton_failures = 0;  ///< nonlinear convergence failures
  long error_test_failures = 0;
  long projections = 0;
  long projection_failures = 0;
  double last_step = 0.0;
  int last_order = 0;
  long rhs_evals_total() const { return rhs_evals + rhs_evals_jacobian; }
};

/// Outcome of advance(): success or a failure naming the SUNDIALS function,
/// the flag and the time.
struct Status {
  bool ok = true;
  std::string message;  ///< empty on success
  /// advance() stopped at a root of the event functions; roots_found[i] is
  /// +1 or -1 (direction of the sign change of g_i) or 0.
  bool root = false;
  std::vector<int> roots_found;
};

/// CVODE (BDF, Newton, dense direct solver) on a right-hand side given as a function.
class MOBMAN_CVODE_API Solver {
 public:
  /// Sets up CVODE at (t0, y0). Throws mobman::InputError for bad
  /// settings, NumericalError naming the SUNDIALS function if set-up fails.
  Solver(Problem problem, const Settings& settings, double t0, const std::vector<double>& y0);
  ~Solver();
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;

  /// Integrates to tout. With stop_at_tout, CVODE never steps past tout
  /// (CVodeSetStopTime): use it before a discontinuity (a new zero-order-
  /// hold sample). The solution at t() is in y().
  Status advance(double tout, bool stop_at_tout);
  /// Restarts the method at (t, y) after a discontinuity (CVodeReInit).
  Status reinit(double t, const std::vector<double>& y);
  double t() const;
  const std::vector<double>& y() const;
  /// Counters since construction, summed across reinit() (which zeroes
  /// CVODE's own); last_step and last_order are the latest.
  Statistics statistics() const;
  /// The step size CVODE attempts next (0 before the first step).
  double currentStep() const;
  /// Where CVODE's last accepted step began: its internal time less the
  /// last step (the internal time, past t(), after a root return).
  double lastStepStart() const;
  /// CVODE's interpolant at t, within its last step (CVodeGetDky).
  std::vector<double> interpolate(double t) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mobman::cvode

#endif  // MOBMAN_INTEGRATORS_CVODE_CORE_H_
