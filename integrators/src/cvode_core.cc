// SUNDIALS CVODE wrapper; compiled into libmobman_cvode.so with hidden
// visibility (see cvode_core.h).
#include "mobman/integrators/cvode_core.h"

#include <cvode/cvode.h>
#include <cvode/cvode_proj.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "mobman/model/errors.h"

namespace mobman::cvode {

void Settings::Validate(int n) const {
  auto fail = [](const std::string& m) { throw InputError("Invalid option: " + m); };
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
  if (!(min_step >= 0.0) || (max_step > 0.0 && min_step > max_step))
    fail("min_step = " + num(min_step) + ", must be >= 0 and <= max_step");
  if (!(initial_step >= 0.0)) fail("initial_step = " + num(initial_step) + ", must be >= 0");
  if (max_jacobian_age <= 0)
    fail("max_jacobian_age = " + std::to_string(max_jacobian_age) + ", must be > 0");
  if (max_newton_iterations <= 0)
    fail("max_newton_iterations = " + std::to_string(max_newton_iterations) + ", must be > 0");
  if (!(newton_coefficient > 0.0) || !std::isfinite(newton_coefficient))
    fail("newton_coefficient = " + num(newton_coefficient) + ", must be > 0");
  if (num_slow < 0 || (n > 0 && num_slow >= n))
    fail("num_slow = " + std::to_string(num_slow) +
         ", must be in [0, n) with n = " + std::to_string(n));
}

namespace {

// Newton matrix A = I - gamma J partitioned into a stiff block f (leading)
// and a slow block s (trailing num_slow) (Settings::num_slow): only the f
// rows of A are stored (a custom SUNMatrix, nf x n), the s rows being taken
// as [0, I]; the linear solver then solves x_s = b_s,
// x_f = A_ff^{-1} (b_f - A_fs x_s). Storing only the stiff rows keeps
// CVODE's matrix copies and updates at nf x n instead of n x n.
struct FastRows {
  int n = 0, nf = 0;
  Eigen::MatrixXd a;  // nf x n
};

FastRows* Rows(SUNMatrix A) { return static_cast<FastRows*>(A->content); }

SUNMatrix NewFastRowsMatrix(SUNContext ctx, int n, int nf);

SUNMatrix_ID FastRowsId(SUNMatrix) { return SUNMATRIX_CUSTOM; }
SUNMatrix FastRowsClone(SUNMatrix A) {
  return NewFastRowsMatrix(A->sunctx, Rows(A)->n, Rows(A)->nf);
}
void FastRowsDestroy(SUNMatrix A) {
  if (!A) return;
  delete Rows(A);
  A->content = nullptr;
  SUNMatFreeEmpty(A);
}
int FastRowsZero(SUNMatrix A) {
  Rows(A)->a.setZero();
  return SUNMAT_SUCCESS;
}
int FastRowsCopy(SUNMatrix A, SUNMatrix B) {
  Rows(B)->a = Rows(A)->a;
  return SUNMAT_SUCCESS;
}
int FastRowsScaleAddI(realtype c, SUNMatrix A) {
  FastRows& r = *Rows(A);
  r.a *= c;
  r.a.leftCols(r.nf).diagonal().array() += 1.0;
  return SUNMAT_SUCCESS;
}

SUNMatrix NewFastRowsMatrix(SUNContext ctx, int n, int nf) {
  SUNMatrix A = SUNMatNewEmpty(ctx);
  if (!A) return nullptr;
  A->ops->getid = FastRowsId;
  A->ops->clone = FastRowsClone;
  A->ops->destroy = FastRowsDestroy;
  A->ops->zero = FastRowsZero;
  A->ops->copy = FastRowsCopy;
  A->ops->scaleaddi = FastRowsScaleAddI;
  auto* r = new FastRows;
  r->n = n;
  r->nf = nf;
  r->a = Eigen::MatrixXd::Zero(nf, n);
  A->content = r;
  return A;
}

// Two of the serial N_Vector's operations, faster (set on the solver's
// template vector, whose clones CVODE's own vectors are). CVODE takes a
// weighted RMS norm of its n-vectors several times per step (the Newton
// convergence test, the error test, the projection's correction): the
// serial loop is one chain of dependent additions; four partial sums in a
// fixed order (the same bits wherever the data lies) run about four times
// faster and round differently only in the last bits. The linear sum
// z = a x + b y gives the serial one's bits (element by element, no
// contraction; its a = +-b cases as it does them, a (x +- y)), in loops
// the compiler vectorises.
realtype WrmsNorm(N_Vector x, N_Vector w) {
  const sunindextype n = NV_LENGTH_S(x);
  const realtype* xd = NV_DATA_S(x);
  const realtype* wd = NV_DATA_S(w);
  realtype s[4] = {0.0, 0.0, 0.0, 0.0};
  sunindextype i = 0;
  for (; i + 4 <= n; i += 4) {
    for (int k = 0; k < 4; ++k) {
      const realtype p = xd[i + k] * wd[i + k];
      s[k] += p * p;
    }
  }
  for (; i < n; ++i) {
    const realtype p = xd[i] * wd[i];
    s[0] += p * p;
  }
  return std::sqrt(((s[0] + s[1]) + (s[2] + s[3])) / static_cast<realtype>(n));
}

void LinearSum(realtype a, N_Vector x, realtype b, N_Vector y, N_Vector z) {
  const sunindextype n = NV_LENGTH_S(x);
  const realtype* xd = NV_DATA_S(x);
  const realtype* yd = NV_DATA_S(y);
  realtype* zd = NV_DATA_S(z);
  const bool unit = a == 1.0 || b == 1.0 || a == -1.0 || b == -1.0;
  if (!unit && a == b) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * (xd[i] + yd[i]);
  } else if (!unit && a == -b) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * (xd[i] - yd[i]);
  } else {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
  }
}

struct PartitionedContent {
  int n = 0, nf = 0;
  Eigen::MatrixXd A_fs;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  Eigen::VectorXd rhs;
};

PartitionedContent* Content(SUNLinearSolver S) {
  return static_cast<PartitionedContent*>(S->content);
}

SUNLinearSolver_Type PartitionedType(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID PartitionedId(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
int PartitionedInitialize(SUNLinearSolver) { return SUNLS_SUCCESS; }

int PartitionedSetup(SUNLinearSolver S, SUNMatrix A) {
  PartitionedContent& c = *Content(S);
  const Eigen::MatrixXd& a = Rows(A)->a;
  c.lu.compute(a.leftCols(c.nf));
  c.A_fs = a.rightCols(c.n - c.nf);
  // A singular stiff block: recoverable, CVODE retries with a smaller step.
  const double d = c.lu.matrixLU().diagonal().cwiseAbs().minCoeff();
  return d > 0.0 && std::isfinite(d) ? SUNLS_SUCCESS : SUNLS_LUFACT_FAIL;
}

int PartitionedSolve(SUNLinearSolver S, SUNMatrix, N_Vector x, N_Vector b, realtype) {
  PartitionedContent& c = *Content(S);
  const int ns = c.n - c.nf;
  const Eigen::Map<const Eigen::VectorXd> bv(N_VGetArrayPointer(b), c.n);
  Eigen::Map<Eigen::VectorXd> xv(N_VGetArrayPointer(x), c.n);
  c.rhs = bv.head(c.nf) - c.A_fs * bv.tail(ns);
  xv.tail(ns) = bv.tail(ns);
  xv.head(c.nf) = c.lu.solve(c.rhs);
  return SUNLS_SUCCESS;
}

int PartitionedFree(SUNLinearSolver S) {
  if (!S) return SUNLS_SUCCESS;
  delete Content(S);
  S->content = nullptr;
  SUNLinSolFreeEmpty(S);
  return SUNLS_SUCCESS;
}

SUNLinearSolver NewPartitionedSolver(SUNContext ctx, int n, int num_slow) {
  SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
  if (!S) return nullptr;
  S->ops->gettype = PartitionedType;
  S->ops->getid = PartitionedId;
  S->ops->initialize = PartitionedInitialize;
  S->ops->setup = PartitionedSetup;
  S->ops->solve = PartitionedSolve;
  S->ops->free = PartitionedFree;
  auto* c = new PartitionedContent;
  c->n = n;
  c->nf = n - num_slow;
  S->content = c;
  return S;
}

}  // namespace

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
  std::string last_error;            // from CVODE's error handler
  Statistics before_reinit;          // the counters' sums up to the last reinit
  Eigen::MatrixXd jacobian_scratch;  // full Jacobian when only its stiff rows are kept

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
  static int Jac(realtype t, N_Vector y, N_Vector fy, SUNMatrix J, void* data, N_Vector, N_Vector,
                 N_Vector) {
    auto* self = static_cast<Impl*>(data);
    if (self->settings.num_slow == 0) {
      // SUNDenseMatrix stores its columns contiguously: column-major n x n.
      return self->problem.jacobian(t, N_VGetArrayPointer(y), N_VGetArrayPointer(fy), SM_DATA_D(J));
    }
    const int n = self->problem.n;
    self->jacobian_scratch.resize(n, n);
    const int flag = self->problem.jacobian(t, N_VGetArrayPointer(y), N_VGetArrayPointer(fy),
                                            self->jacobian_scratch.data());
    FastRows& r = *Rows(J);
    r.a = self->jacobian_scratch.topRows(r.nf);
    return flag;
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
      throw NumericalError(s);
    }
  }
};

Solver::Solver(Problem problem, const Settings& settings, double t0, const std::vector<double>& y0)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  settings.Validate(problem.n);
  if (static_cast<int>(y0.size()) != problem.n) {
    throw InputError("initial state has " + std::to_string(y0.size()) + " entries, expected " +
                     std::to_string(problem.n));
  }
  if (!problem.rhs) throw InputError("Problem::rhs is not set");
  if (settings.projection && !problem.project) {
    throw InputError("Invalid option: projection = true needs Problem::project");
  }
  m.problem = std::move(problem);
  m.settings = settings;
  m.t = t0;
  const int n = m.problem.n;
  if (SUNContext_Create(nullptr, &m.ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
  m.y = N_VNew_Serial(n, m.ctx);
  m.atol = N_VNew_Serial(n, m.ctx);
  if (!m.y || !m.atol) throw std::runtime_error("N_VNew_Serial failed");
  m.y->ops->nvwrmsnorm = WrmsNorm;
  m.y->ops->nvlinearsum = LinearSum;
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
  if (settings.num_slow > 0 && !m.problem.jacobian) {
    throw InputError("Invalid option: num_slow > 0 needs Problem::jacobian");
  }
  m.A = settings.num_slow > 0 ? NewFastRowsMatrix(m.ctx, n, n - settings.num_slow)
                              : SUNDenseMatrix(n, n, m.ctx);
  if (!m.A) throw std::runtime_error("creating the Newton matrix failed");
  m.LS = settings.num_slow > 0 ? NewPartitionedSolver(m.ctx, n, settings.num_slow)
                               : SUNLinSol_Dense(m.y, m.A, m.ctx);
  if (!m.LS) throw std::runtime_error("creating the linear solver failed");
  m.Check(CVodeSetLinearSolver(m.mem, m.LS, m.A), "CVodeSetLinearSolver");
  if (m.problem.jacobian) m.Check(CVodeSetJacFn(m.mem, &Impl::Jac), "CVodeSetJacFn");
  m.Check(CVodeSetMaxOrd(m.mem, settings.max_order), "CVodeSetMaxOrd");
  m.Check(CVodeSetMaxNumSteps(m.mem, settings.max_steps), "CVodeSetMaxNumSteps");
  m.Check(CVodeSetMaxErrTestFails(m.mem, settings.max_error_test_failures),
          "CVodeSetMaxErrTestFails");
  m.Check(CVodeSetMaxConvFails(m.mem, settings.max_convergence_failures), "CVodeSetMaxConvFails");
  m.Check(CVodeSetJacEvalFrequency(m.mem, settings.max_jacobian_age), "CVodeSetJacEvalFrequency");
  m.Check(CVodeSetMaxNonlinIters(m.mem, settings.max_newton_iterations), "CVodeSetMaxNonlinIters");
  m.Check(CVodeSetNonlinConvCoef(m.mem, settings.newton_coefficient), "CVodeSetNonlinConvCoef");
  if (settings.max_step > 0) m.Check(CVodeSetMaxStep(m.mem, settings.max_step), "CVodeSetMaxStep");
  if (settings.min_step > 0) m.Check(CVodeSetMinStep(m.mem, settings.min_step), "CVodeSetMinStep");
  if (settings.initial_step > 0)
    m.Check(CVodeSetInitStep(m.mem, settings.initial_step), "CVodeSetInitStep");
  if (settings.projection) m.Check(CVodeSetProjFn(m.mem, &Impl::Proj), "CVodeSetProjFn");
  if (m.problem.num_roots > 0) {
    if (!m.problem.roots) {
      throw InputError("Problem::num_roots > 0 needs Problem::roots");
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
  // CVodeReInit zeroes CVODE's counters (and the linear solver's at the
  // next step): statistics() keeps the sums since the first init.
  m.before_reinit = statistics();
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

double Solver::currentStep() const {
  realtype h = 0;
  if (CVodeGetCurrentStep(impl_->mem, &h) < 0) return 0.0;
  return h;
}
const std::vector<double>& Solver::y() const { return impl_->y_out; }

double Solver::lastStepStart() const {
  realtype tn = 0, hu = 0;
  CVodeGetCurrentTime(impl_->mem, &tn);
  CVodeGetLastStep(impl_->mem, &hu);
  return tn - hu;
}

std::vector<double> Solver::interpolate(double t) const {
  Impl& m = *impl_;
  N_Vector v = N_VClone(m.y);
  const int flag = CVodeGetDky(m.mem, t, 0, v);
  const double* p = N_VGetArrayPointer(v);
  std::vector<double> out(p, p + m.problem.n);
  N_VDestroy(v);
  if (flag < 0) throw NumericalError("CVodeGetDky failed at t = " + std::to_string(t));
  return out;
}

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
  const Statistics& b = m.before_reinit;
  s.steps += b.steps;
  s.rhs_evals += b.rhs_evals;
  s.rhs_evals_jacobian += b.rhs_evals_jacobian;
  s.jacobian_evals += b.jacobian_evals;
  s.newton_iterations += b.newton_iterations;
  s.newton_failures += b.newton_failures;
  s.error_test_failures += b.error_test_failures;
  s.projections += b.projections;
  s.projection_failures += b.projection_failures;
  return s;
}

}  // namespace mobman::cvode
