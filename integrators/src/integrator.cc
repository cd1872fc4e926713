#include "mobman/integrators/integrator.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "mobman/integrators/simbody_cvode.h"
#include "mobman/model/errors.h"
#include "mobman/model/format.h"
#include "mobman/model/interrupt.h"

namespace mobman {
namespace {

// Simbody's exception texts span several lines; a status is one line.
std::string OneLine(const std::string& text, size_t max_chars = 400) {
  std::string out;
  bool space = false;
  for (char c : text) {
    if (c == '\n' || c == '\r' || c == '\t' || c == ' ') {
      space = !out.empty();
      continue;
    }
    if (space) out += ' ';
    space = false;
    out += c;
  }
  if (out.size() > max_chars) out = out.substr(0, max_chars) + " ...";
  return out;
}

[[noreturn]] void Bad(const std::string& m) { throw InputError("Invalid option: " + m); }

// --- CVODE ----------------------------------------------------------------
class CvodeAdapter : public Integrator {
 public:
  CvodeAdapter(const SimTK::System& system, const IntegratorOptions& o)
      : name_(o.method), driver_(system, [&] {
          CvodeOptions c;
          c.rtol = o.rtol;
          c.atol_q = o.atol_q;
          c.atol_u = o.atol_u;
          c.atol_z = o.atol_z;
          c.projection = o.projection;
          c.max_steps = o.max_steps;
          c.max_step = o.max_step;
          c.newton_coefficient = o.newton_coefficient;
          return c;
        }()) {}
  void initialize(const SimTK::State& s) override {
    events_.clear();
    driver_.initialize(s);
  }
  StepResult stepTo(double t, bool stop) override {
    for (;;) {
      const cvode::Status st = driver_.stepTo(t, stop);
      std::vector<int> pending;
      pending.swap(pending_);  // good for the first advance after a restart only
      if (!st.ok || !st.root) return StepResult{st.ok, driver_.state().getTime(), st.message};
      if (const std::string m = OnRoot(st.roots_found, pending); !m.empty()) {
        return StepResult{false, driver_.state().getTime(), m};
      }
      if (driver_.state().getTime() >= t) return StepResult{true, driver_.state().getTime(), ""};
    }
  }
  bool setEventLocation(EventLocation e) override {
    if (e.count < 0 || (e.count > 0 && !e.evaluate) ||
        e.restart.size() != static_cast<size_t>(e.count)) {
      throw InputError(
          "setEventLocation: count must be >= 0 with a function and a restart flag each");
    }
    location_ = std::move(e);
    driver_.setEventFunctions(location_.count, location_.evaluate);
    return true;
  }
  void reinitialize(const SimTK::State& s) override { driver_.reinitialize(s); }
  const SimTK::State& state() const override { return driver_.state(); }
  IntegratorStatistics statistics() const override {
    const cvode::Statistics c = driver_.statistics();
    IntegratorStatistics s;
    s.steps = c.steps;
    s.rhs_evals = c.rhs_evals_total();
    s.jacobian_evals = c.jacobian_evals;
    s.newton_iterations = c.newton_iterations;
    s.newton_failures = c.newton_failures;
    s.error_test_failures = c.error_test_failures;
    s.projections = c.projections;
    s.last_step = c.last_step;
    s.last_order = c.last_order;
    return s;
  }
  const std::string& name() const override { return name_; }

 private:
  // Records the zeros CVODE located at the state reached and, at a kink,
  // integrates the straddling step again to the zero and restarts there
  // (CvodeSimbodyIntegrator::restartAtRoot: order 1, a new Jacobian), so
  // that no step straddles it. A function the restart's state leaves on the
  // old side of its zero (by the re-integration's local error) is crossed
  // again at once: `pending` has those, not counted twice. Returns a
  // failure's message, empty if none.
  std::string OnRoot(const std::vector<int>& found, const std::vector<int>& pending) {
    const SimTK::State& s = driver_.state();
    std::vector<int> restarted(location_.count, 0);
    bool restart = false;
    for (int i = 0; i < location_.count; ++i) {
      if (found[i] == 0 || (location_.applies && !location_.applies(s, i))) continue;
      if (!pending.empty() && pending[i] == found[i]) continue;
      const bool r = location_.restart[i] != 0;
      events_.push_back({s.getTime(), i, found[i], r});
      if (r) restarted[i] = found[i];
      restart = restart || r;
    }
    if (!restart) return "";
    const cvode::Status st = driver_.restartAtRoot();
    if (!st.ok) return st.message;
    std::vector<double> g(location_.count);
    location_.evaluate(driver_.state(), g.data());
    pending_.assign(location_.count, 0);
    for (int i = 0; i < location_.count; ++i)
      if (restarted[i] != 0 && g[i] * restarted[i] < 0) pending_[i] = restarted[i];
    return "";
  }

  std::string name_;
  CvodeSimbodyIntegrator driver_;
  EventLocation location_;
  std::vector<int> pending_;  // per function: a restart's duplicate to skip (its direction)
};

// --- Simbody's own integrators -------------------------------------------
class SimbodyAdapter : public Integrator {
 public:
  SimbodyAdapter(const SimTK::System& system, const IntegratorOptions& o)
      : name_(o.method), max_steps_(o.max_steps) {
    if (o.method == "rk-merson") {
      integ_ = std::make_unique<SimTK::RungeKuttaMersonIntegrator>(system);
    } else if (o.method == "cpodes") {
      integ_ = std::make_unique<SimTK::CPodesIntegrator>(system, SimTK::CPodes::BDF);
    } else {
      integ_ = std::make_unique<SimTK::SemiExplicitEuler2Integrator>(system);
    }
    integ_->setAccuracy(o.rtol);
    integ_->setConstraintTolerance(o.rtol);
    integ_->setInternalStepLimit(static_cast<int>(std::min<long>(o.max_steps, 1 << 30)));
    if (o.max_step > 0) integ_->setMaximumStepSize(o.max_step);
    integ_->setProjectEveryStep(o.projection);
  }
  void initialize(const SimTK::State& s) override { integ_->initialize(s); }
  StepResult stepTo(double t, bool stop) override {
    CheckInterrupt();
    StepResult r;
    try {
      // The first call only starts the continuous interval; step until t.
      while (integ_->getTime() < t) {
        const auto st = integ_->stepTo(t, stop ? t : SimTK::Infinity);
        if (st == SimTK::Integrator::ReachedStepLimit) {
          r.ok = false;
          r.message = name_ + ": the step limit (max_steps = " + std::to_string(max_steps_) +
                      " per stepTo) was reached at t = " + FormatNumber(integ_->getTime());
          break;
        }
        if (st == SimTK::Integrator::EndOfSimulation) {
          r.ok = false;
          r.message = name_ + ": stopped at t = " + FormatNumber(integ_->getTime()) + " (" +
                      integ_->getTerminationReasonString(integ_->getTerminationReason()) + ")";
          break;
        }
      }
    } catch (const std::exception& e) {
      r.ok = false;
      r.message = name_ + " (Simbody) failed at t = " + FormatNumber(integ_->getTime()) + ": " +
                  OneLine(e.what());
    }
    r.time = integ_->getTime();
    return r;
  }
  void reinitialize(const SimTK::State& s) override {
    // Simbody's way to continue after the caller changed the state (new
    // held voltages, positions): restart the method from the modified
    // advanced state. Calling initialize() again instead leaks memory inside
    // Simbody's CPodesIntegrator (seen with LeakSanitizer).
    integ_->updAdvancedState() = s;
    integ_->reinitialize(SimTK::Stage::Position, false);
  }
  const SimTK::State& state() const override { return integ_->getState(); }
  IntegratorStatistics statistics() const override {
    IntegratorStatistics s;
    s.steps = integ_->getNumStepsTaken();
    s.rhs_evals = integ_->getNumRealizations();
    s.error_test_failures = integ_->getNumErrorTestFailures();
    s.newton_failures = integ_->getNumConvergenceTestFailures();
    s.newton_iterations = integ_->getNumIterations();
    s.projections = integ_->getNumProjections();
    s.last_step = integ_->getPreviousStepSizeTaken();
    return s;
  }
  const std::string& name() const override { return name_; }

 private:
  std::string name_;
  long max_steps_;
  std::unique_ptr<SimTK::Integrator> integ_;
};

// --- Fixed-step explicit Euler and RK4 on the whole state Y ----------------
class FixedStep : public Integrator {
 public:
  FixedStep(const SimTK::System& system, const IntegratorOptions& o)
      : system_(system),
        name_(o.method),
        h_(o.step),
        rk4_(o.method == "rk4"),
        projection_(o.projection),
        max_steps_(o.max_steps) {}
  void initialize(const SimTK::State& s) override {
    state_ = s;
    system_.realize(state_, SimTK::Stage::Time);
    constrained_ = state_.getNQErr() + state_.getNUErr() > 0;
    if (projection_) project();
    system_.realize(state_, SimTK::Stage::Velocity);
    work_ = state_;
  }
  StepResult stepTo(double t, bool /*stop: never steps past t*/) override {
    CheckInterrupt();
    StepResult r;
    try {
      // max_steps bounds the steps of one call, as for the adaptive methods:
      // a tiny step on a long interval ends with a message, not after hours.
      long taken = 0;
      while (state_.getTime() < t) {
        if (taken++ >= max_steps_) {
          r.ok = false;
          r.message = name_ + ": the step limit (max_steps = " + std::to_string(max_steps_) +
                      " per stepTo) was reached at t = " + FormatNumber(state_.getTime()) +
                      " with step " + FormatNumber(h_) + " s";
          break;
        }
        const double t0 = state_.getTime();
        // Land exactly on t; steps within 1e-9 h of t count as reaching it.
        const double h = (t - t0 < h_ * (1 + 1e-9)) ? t - t0 : h_;
        step(t0, h);
        ++stats_.steps;
        if (!isFinite()) {
          r.ok = false;
          r.message = name_ +
                      ": the state became non-finite at t = " + FormatNumber(state_.getTime()) +
                      " (step " + FormatNumber(h_) + " s is beyond the method's stability limit?)";
          break;
        }
        if (projection_) project();
      }
      system_.realize(state_, SimTK::Stage::Velocity);
    } catch (const std::exception& e) {
      r.ok = false;
      // Typically the projection of a diverging state: the step is beyond
      // the method's stability limit.
      r.message = name_ + " failed at t = " + FormatNumber(state_.getTime()) + " with step " +
                  FormatNumber(h_) + " s: " + OneLine(e.what());
    }
    stats_.last_step = h_;
    r.time = state_.getTime();
    return r;
  }
  void reinitialize(const SimTK::State& s) override {
    state_ = s;
    system_.realize(state_, SimTK::Stage::Velocity);
    work_ = state_;
  }
  const SimTK::State& state() const override { return state_; }
  IntegratorStatistics statistics() const override { return stats_; }
  const std::string& name() const override { return name_; }

 private:
  SimTK::Vector f(double t, const SimTK::Vector& y) {
    // work_ has the structure of state_ (copied once, at initialize): only
    // time and Y change here, and discrete variables are constant.
    work_.updTime() = t;
    work_.updY() = y;
    system_.realize(work_, SimTK::Stage::Acceleration);
    ++stats_.rhs_evals;
    return work_.getYDot();
  }
  void step(double t, double h) {
    const SimTK::Vector y = state_.getY();
    SimTK::Vector next;
    if (!rk4_) {
      next = y + h * f(t, y);
    } else {
      const SimTK::Vector k1 = f(t, y);
      const SimTK::Vector k2 = f(t + h / 2, y + (h / 2) * k1);
      const SimTK::Vector k3 = f(t + h / 2, y + (h / 2) * k2);
      const SimTK::Vector k4 = f(t + h, y + h * k3);
      next = y + (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    state_.updTime() = t + h;
    state_.updY() = next;
  }
  void project() {
    if (!constrained_) return;
    system_.realize(state_, SimTK::Stage::Time);
    system_.project(state_, 1e-10);
    ++stats_.projections;
  }
  bool isFinite() const {
    const SimTK::Vector& y = state_.getY();
    for (int i = 0; i < y.size(); ++i)
      if (!std::isfinite(y[i])) return false;
    return true;
  }
  const SimTK::System& system_;
  std::string name_;
  double h_;
  bool rk4_;
  bool projection_;
  long max_steps_;
  bool constrained_ = false;
  SimTK::State state_;
  SimTK::State work_;
  IntegratorStatistics stats_;
};

}  // namespace

const std::vector<std::string>& IntegratorNames() {
  static const std::vector<std::string> names = {
      "cvode", "rk-merson", "cpodes", "semi-explicit-euler2", "euler", "rk4"};
  return names;
}

void IntegratorOptions::Validate(double duration) const {
  bool known = false;
  std::string list;
  for (const std::string& n : IntegratorNames()) {
    known |= n == method;
    list += (list.empty() ? "" : ", ") + n;
  }
  if (!known) Bad("integrator.method = '" + method + "' is unknown; expected one of " + list);
  if (fixedStep()) {
    if (!(step > 0.0) || !std::isfinite(step)) {
      Bad("integrator.step = " + FormatNumber(step) + ", must be > 0 s for method '" + method +
          "'");
    }
    if (step > duration) {
      Bad("integrator.step = " + FormatNumber(step) + " s is longer than the run (" +
          FormatNumber(duration) + " s)");
    }
  } else if (!(rtol > 0.0) || !(rtol < 1.0)) {
    Bad("integrator.rtol = " + FormatNumber(rtol) + ", must be > 0 and < 1");
  }
  for (auto [name, v] :
       {std::pair<const char*, double>{"atol_q", atol_q}, {"atol_u", atol_u}, {"atol_z", atol_z}}) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      Bad(std::string("integrator.") + name + " = " + FormatNumber(v) + ", must be > 0");
    }
  }
  if (max_steps <= 0) Bad("integrator.max_steps = " + std::to_string(max_steps) + ", must be > 0");
  if (!(max_step >= 0.0)) Bad("integrator.max_step = " + FormatNumber(max_step) + ", must be >= 0");
  if (!(newton_coefficient > 0.0) || !std::isfinite(newton_coefficient)) {
    Bad("integrator.newton_coefficient = " + FormatNumber(newton_coefficient) + ", must be > 0");
  }
}

std::unique_ptr<Integrator> MakeIntegrator(const SimTK::System& system,
                                           const IntegratorOptions& options) {
  options.Validate();
  if (options.method == "cvode") return std::make_unique<CvodeAdapter>(system, options);
  if (options.fixedStep()) return std::make_unique<FixedStep>(system, options);
  return std::make_unique<SimbodyAdapter>(system, options);
}

}  // namespace mobman
