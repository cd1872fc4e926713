// SUNDIALS CVODE wrapper; compiled into libmobman_cvode.so with hidden
// visibility (see cvode_core.h).
#include "mobman/integrators/cvode_core.h"

#include <cvode/cvode.h>
#include <cvode/cvode_proj.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace mobman::cvode {

void Settings::Validate(int n) const {
  auto fail = [](const std::string& m) { throw std::invalid_argument("Invalid option: " + m); };
  auto num = [](double v) {
    std::ostringstream os;
    os << v;
    return os.str();
  };
  if (!(rtol > 0.0) || !std::isfinite(rtol))
    fail("tolerance.rtol = " + num(rtol) + ", must be > 0");
  if (static_cast<int>(atol.size()) != n) {
    fail("tolerance.atol has " + std::to_string(atol.size()) + " entries, expected " +
         std::to_string(n));
  }
  for (size_t i = 0; i < atol.size(); ++i) {
    if (!(atol[i] > 0.0) || !std::isfinite(atol[i])) {
      fail("tolerance.atol[" + std::to_string(i) + "] = " + num(atol[i]) + ", must be > 0");
    }
  }
  if (max_order < 1 || max_order > 5)
    fail("max_order = " + std::to_string(max_order) + ", must be 1..5");
  if (max_steps <= 0) fail("max_steps = " + std::to_string(max_steps) + ", must be > 0");
  if (!(max_step >= 0.0)) fail("max_step = " + num(max_step) + ", must be >= 0");
  if (!(initial_step >= 0.0)) fail("initial_step = " + num(initial_step) + ", must be >= 0");
}

struct Solver::Impl {
  Problem problem;
  Settings settings;
  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  N_Vector atol = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  void* mem = nullptr;
  double t = 0.0;
  bool stop_time_set = false;
  std::vector<double> y_out;
  std::string last_error;  // from CVODE's error handler

  ~Impl() {
    if (mem) CVodeFree(&mem);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (atol) N_VDestroy(atol);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }

  static int Rhs(realtype t, N_Vector y, N_Vector ydot, void* data) {
    auto* self = static_cast<Impl*>(data);
    return self->problem.rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
  }
  static int Proj(realtype t, N_Vector ycur, N_Vector corr, realtype eps, N_Vector err,
                  void* data) {
    auto* self = static_cast<Impl*>(data);
    return self->problem.project(t, N_VGetArrayPointer(ycur), N_VGetArrayPointer(corr), eps,
                                 err ? N_VGetArrayPointer(err) : nullptr);
  }
  static int Roots(realtype t, N_Vector y, realtype* g, void* data) {
    auto* self = static_cast<Impl*>(data);
    return self->problem.roots(t, N_VGetArrayPointer(y), g);
  }
  static void ErrHandler(int code, const char* module, const char* function, char* msg,
                         void* data) {
    auto* self = static_cast<Impl*>(data);
    if (code >= 0) return;  // warnings are not errors
    std::ostringstream os;
    os << module << "::" << function << ": " << msg;
    self->last_error = os.str();
  }

  // Throws naming the function when a set-up call fails.
  void Check(int flag, const char* function) const {
    if (flag < 0) {
      char* name = CVodeGetReturnFlagName(flag);
      std::string s = std::string(function) + " failed: " + (name ? name : "?") +
                      (last_error.empty() ? "" : " (" + last_error + ")");
      std::free(name);
      throw std::runtime_error(s);
    }
  }
};

Solver::Solver(Problem problem, const Settings& settings, double t0, const std::vector<double>& y0)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  settings.Validate(problem.n);
  if (static_cast<int>(y0.size()) != problem.n) {
    throw std::invalid_argument("initial state has " + std::to_string(y0.size()) +
                                " entries, expected " + std::to_string(problem.n));
  }
  if (!problem.rhs) throw std::invalid_argument("Problem::rhs is not set");
  if (settings.projection && !problem.project) {
    throw std::invalid_argument("Invalid option: projection = true needs Problem::project");
  }
  m.problem = std::move(problem);
  m.settings = settings;
  m.t = t0;
  const int n = m.problem.n;
  if (SUNContext_Create(nullptr, &m.ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
  m.y = N_VNew_Serial(n, m.ctx);
  m.atol = N_VNew_Serial(n, m.ctx);
  if (!m.y || !m.atol) throw std::runtime_error("N_VNew_Serial failed");
  for (int i = 0; i < n; ++i) {
    N_VGetArrayPointer(m.y)[i] = y0[i];
    N_VGetArrayPointer(m.atol)[i] = settings.atol[i];
  }
  m.mem = CVodeCreate(CV_BDF, m.ctx);
  if (!m.mem) throw std::runtime_error("CVodeCreate failed");
  m.Check(CVodeSetErrHandlerFn(m.mem, &Impl::ErrHandler, &m), "CVodeSetErrHandlerFn");
  m.Check(CVodeInit(m.mem, &Impl::Rhs, t0, m.y), "CVodeInit");
  m.Check(CVodeSetUserData(m.mem, &m), "CVodeSetUserData");
  m.Check(CVodeSVtolerances(m.mem, settings.rtol, m.atol), "CVodeSVtolerances");
  m.A = SUNDenseMatrix(n, n, m.ctx);
  if (!m.A) throw std::runtime_error("SUNDenseMatrix failed");
  m.LS = SUNLinSol_Dense(m.y, m.A, m.ctx);
  if (!m.LS) throw std::runtime_error("SUNLinSol_Dense failed");
  m.Check(CVodeSetLinearSolver(m.mem, m.LS, m.A), "CVodeSetLinearSolver");
  m.Check(CVodeSetMaxOrd(m.mem, settings.max_order), "CVodeSetMaxOrd");
  m.Check(CVodeSetMaxNumSteps(m.mem, settings.max_steps), "CVodeSetMaxNumSteps");
  m.Check(CVodeSetMaxErrTestFails(m.mem, settings.max_error_test_failures),
          "CVodeSetMaxErrTestFails");
  m.Check(CVodeSetMaxConvFails(m.mem, settings.max_convergence_failures), "CVodeSetMaxConvFails");
  if (settings.max_step > 0) m.Check(CVodeSetMaxStep(m.mem, settings.max_step), "CVodeSetMaxStep");
  if (settings.initial_step > 0)
    m.Check(CVodeSetInitStep(m.mem, settings.initial_step), "CVodeSetInitStep");
  if (settings.projection) m.Check(CVodeSetProjFn(m.mem, &Impl::Proj), "CVodeSetProjFn");
  if (m.problem.num_roots > 0) {
    if (!m.problem.roots) {
      throw std::invalid_argument("Problem::num_roots > 0 needs Problem::roots");
    }
    m.Check(CVodeRootInit(m.mem, m.problem.num_roots, &Impl::Roots), "CVodeRootInit");
  }
  m.y_out = y0;
}

Solver::~Solver() = default;

Status Solver::advance(double tout, bool stop_at_tout) {
  Impl& m = *impl_;
  Status st;
  if (!(tout > m.t)) {
    st.ok = tout == m.t;
    if (!st.ok)
      st.message =
          "advance: tout = " + std::to_string(tout) + " is before t = " + std::to_string(m.t);
    return st;
  }
  int flag = 0;
  if (stop_at_tout) {
    flag = CVodeSetStopTime(m.mem, tout);
    m.stop_time_set = true;
  } else if (m.stop_time_set) {
    flag = CVodeSetStopTime(m.mem, 1e300);  // no stop time
    m.stop_time_set = false;
  }
  if (flag < 0) {
    st.ok = false;
    st.message = "CVodeSetStopTime failed at t = " + std::to_string(m.t);
    return st;
  }
  m.last_error.clear();
  realtype tret = m.t;
  flag = CVode(m.mem, tout, m.y, &tret, CV_NORMAL);
  m.t = tret;
  const double* yp = N_VGetArrayPointer(m.y);
  m.y_out.assign(yp, yp + m.problem.n);
  if (flag == CV_ROOT_RETURN) {
    st.root = true;
    st.roots_found.assign(m.problem.num_roots, 0);
    CVodeGetRootInfo(m.mem, st.roots_found.data());
  }
  if (flag < 0) {
    char* name = CVodeGetReturnFlagName(flag);
    std::ostringstream os;
    os << "CVode failed at t = " << tret << ": " << (name ? name : "?");
    if (!m.last_error.empty()) os << " (" << m.last_error << ")";
    std::free(name);
    st.ok = false;
    st.message = os.str();
  }
  return st;
}

Status Solver::reinit(double t, const std::vector<double>& y) {
  Impl& m = *impl_;
  Status st;
  for (int i = 0; i < m.problem.n; ++i) N_VGetArrayPointer(m.y)[i] = y[i];
  const int flag = CVodeReInit(m.mem, t, m.y);
  if (flag < 0) {
    st.ok = false;
    st.message = "CVodeReInit failed at t = " + std::to_string(t);
    return st;
  }
  m.t = t;
  m.y_out = y;
  return st;
}

double Solver::t() const { return impl_->t; }
const std::vector<double>& Solver::y() const { return impl_->y_out; }

Statistics Solver::statistics() const {
  const Impl& m = *impl_;
  Statistics s;
  CVodeGetNumSteps(m.mem, &s.steps);
  CVodeGetNumRhsEvals(m.mem, &s.rhs_evals);
  CVodeGetNumLinRhsEvals(m.mem, &s.rhs_evals_jacobian);
  CVodeGetNumJacEvals(m.mem, &s.jacobian_evals);
  CVodeGetNumNonlinSolvIters(m.mem, &s.newton_iterations);
  CVodeGetNumNonlinSolvConvFails(m.mem, &s.newton_failures);
  CVodeGetNumErrTestFails(m.mem, &s.error_test_failures);
  if (m.settings.projection) {
    CVodeGetNumProjEvals(m.mem, &s.projections);
    CVodeGetNumProjFails(m.mem, &s.projection_failures);
  }
  realtype h = 0;
  CVodeGetLastStep(m.mem, &h);
  s.last_step = h;
  CVodeGetLastOrder(m.mem, &s.last_order);
  return s;
}

}  // namespace mobman::cvode
