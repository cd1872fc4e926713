#include "mobman/control/closed_loop.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>

namespace mobman {

namespace {

// Clears the plant's voltage law when a run ends, however it ends.
struct LawGuard {
  Plant& plant;
  ~LawGuard() { plant.setVoltageLaw(nullptr); }
};

}  // namespace

void ClosedLoopOptions::Validate() const {
  auto bad = [](const std::string& f, double v, const std::string& b) {
    throw InputError("Invalid option: " + f + " = " + FormatNumber(v) + ", must be " + b);
  };
  if (!(atol_controller > 0)) bad("atol_controller", atol_controller, "> 0");
  if (!(sample_rate >= 0) || !std::isfinite(sample_rate))
    bad("sample_rate", sample_rate, ">= 0 (0: continuous)");
  if (!(acceleration_filter_time_constant > 0))
    bad("acceleration_filter_time_constant", acceleration_filter_time_constant, "> 0");
  if (!(record_interval > 0)) bad("record_interval", record_interval, "> 0");
  if (!(integrator.rtol > 0)) bad("integrator.rtol", integrator.rtol, "> 0");
}

ClosedLoop::ClosedLoop(Plant& plant, const ArmController* arm, const PlatformController* platform,
                       const ClosedLoopOptions& options)
    : plant_(plant), arm_(arm), platform_(platform), options_(options) {
  options_.Validate();
  n_arm_ = plant.numArmJoints();
  if (arm_ && arm_->n() != n_arm_) {
    throw InputError("arm controller has " + std::to_string(arm_->n()) +
                     " joints, the plant's arm has " + std::to_string(n_arm_));
  }
  if (platform_ && plant.fixedBase()) {
    throw InputError("a platform controller needs a mobile plant (fixed_base is set)");
  }
  if (arm_ && arm_->platformInputs() && plant.fixedBase()) {
    throw InputError("the arm controller's x_1 has platform inputs but the base is fixed");
  }
  n_arm_x_ = arm_ ? arm_->stateSize() : 0;
  n_platform_x_ = platform_ ? platform_->stateSize() : 0;
  arm_slow_ = arm_ ? arm_->numSlow() : 0;
  platform_slow_ = platform_ ? platform_->numSlow() : 0;
  xa_.resize(n_arm_x_);
  xa_dot_.resize(n_arm_x_);
  xp_.resize(n_platform_x_);
  xp_dot_.resize(n_platform_x_);
  const bool filters = platform_ || (arm_ && arm_->platformInputs());
  n_filter_ = filters ? plant.numSpeeds() : 0;
  const SimTK::State s = plant.defaultState();
  if (!plant.fixedBase()) E_ = plant.reducedPlatformDynamics(s).E;
  current_index_ = plant.currentIndices(s);
  inductance_.resize(plant.numMotors());
  for (int k = 0; k < plant.numMotors(); ++k) inductance_[k] = plant.motors()[k].inductance;
  x_.assign(size(), 0.0);
}

ClosedLoop::~ClosedLoop() { plant_.setVoltageLaw(nullptr); }

ClosedLoop::Measured ClosedLoop::Measure(const SimTK::State& s, const double* x) const {
  Measured m;
  m.t = s.getTime();
  const Eigen::VectorXd q = plant_.configuration(s);
  m.nu = plant_.speeds(s);
  const Eigen::VectorXd& nu = m.nu;
  const Eigen::VectorXd I = plant_.currents(s);
  const int n = n_arm_;
  Eigen::VectorXd nudot_est;
  if (n_filter_ > 0) {
    // Acceleration estimate: derivative of a first-order filter of nu.
    const int f0 = (n_arm_x_ - arm_slow_) + (n_platform_x_ - platform_slow_);
    const Eigen::Map<const Eigen::VectorXd> xi(x + f0, n_filter_);
    nudot_est = (nu - xi) / options_.acceleration_filter_time_constant;
  }
  m.arm.t = s.getTime();
  m.arm.q = q.tail(n);
  m.arm.qd = nu.tail(n);
  m.arm.current = I.head(n);
  if (options_.artificial_force) m.arm.artificial_force = options_.artificial_force(m.t);
  if (arm_ && arm_->platformInputs()) {
    m.arm.platform.resize(4);
    m.arm.platform << nu[0], nu[1], nudot_est[0], nudot_est[1];
  }
  if (platform_) {
    m.platform.t = s.getTime();
    m.platform.v = nu.head<2>();
    m.platform.qd_arm = nu.tail(n);
    m.platform.qdd_arm = nudot_est.tail(n);
    m.platform.wheel_current = I.segment<2>(n);
    // Power balance tau_v_bar^T v = tau_w^T phidot with tau_v_bar = E tau_w: phidot = E^T v.
    m.platform.wheel_speed = E_.transpose() * m.platform.v;
  }
  return m;
}

ClosedLoop::Prepared ClosedLoop::Prepare(const SimTK::State& s, const double* x) const {
  Prepared p;
  p.m = Measure(s, x);
  if (arm_) arm_->Prepare(p.m.arm, &p.arm);
  return p;
}

void ClosedLoop::Evaluate(const Prepared& p, const double* x, Eigen::VectorXd* voltages,
                          double* xdot, ArmOutput* arm_out, PlatformOutput* platform_out) const {
  voltages->setZero(plant_.numMotors());
  // Layout: [arm fast | platform fast | filters | arm slow | platform slow].
  const int af = n_arm_x_ - arm_slow_, pf = n_platform_x_ - platform_slow_;
  const int slow0 = af + pf + n_filter_;
  if (arm_) {
    std::copy(x, x + af, xa_.begin());
    std::copy(x + slow0, x + slow0 + arm_slow_, xa_.begin() + af);
    arm_->Compute(p.m.arm, p.arm, xa_.data(), arm_out, xdot ? xa_dot_.data() : nullptr);
    voltages->head(n_arm_) = arm_out->voltage;
    if (p.m.t >= options_.arm_voltage_reversed_from) voltages->head(n_arm_) *= -1.0;
    if (xdot) {
      std::copy(xa_dot_.begin(), xa_dot_.begin() + af, xdot);
      std::copy(xa_dot_.begin() + af, xa_dot_.end(), xdot + slow0);
    }
  }
  if (platform_) {
    std::copy(x + af, x + af + pf, xp_.begin());
    std::copy(x + slow0 + arm_slow_, x + slow0 + arm_slow_ + platform_slow_, xp_.begin() + pf);
    platform_->Compute(p.m.platform, xp_.data(), platform_out, xdot ? xp_dot_.data() : nullptr,
                       p.platform_offset.isZero(0.0) ? nullptr : &p.platform_offset);
    voltages->segment<2>(n_arm_) = platform_out->voltage;
    if (xdot) {
      std::copy(xp_dot_.begin(), xp_dot_.begin() + pf, xdot + af);
      std::copy(xp_dot_.begin() + pf, xp_dot_.end(), xdot + slow0 + arm_slow_);
    }
  }
  if (xdot && n_filter_ > 0) {
    const double* xi = x + af + pf;
    double* xid = xdot + af + pf;
    const double tau = options_.acceleration_filter_time_constant;
    for (int i = 0; i < n_filter_; ++i) xid[i] = (p.m.nu[i] - xi[i]) / tau;
  }
}

Eigen::VectorXd ClosedLoop::initialState(const SimTK::State& s, std::uint64_t seed) const {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(size());
  const int af = n_arm_x_ - arm_slow_, pf = n_platform_x_ - platform_slow_;
  const int slow0 = af + pf + n_filter_;
  if (n_filter_ > 0) x.segment(af + pf, n_filter_) = plant_.speeds(s);  // estimates start at 0
  const Measured m = Measure(s, x.data());
  if (arm_) {
    const Eigen::VectorXd xa = arm_->initialState(m.arm, seed);
    x.head(af) = xa.head(af);
    x.segment(slow0, arm_slow_) = xa.tail(arm_slow_);
  }
  if (platform_) {
    const Eigen::VectorXd xp = platform_->initialState(m.platform, seed + 1);
    x.segment(af, pf) = xp.head(pf);
    x.segment(slow0 + arm_slow_, platform_slow_) = xp.tail(platform_slow_);
  }
  return x;
}

Eigen::VectorXd ClosedLoop::restingStart(SimTK::State& s, std::uint64_t seed) const {
  const Eigen::VectorXd x = initialState(s, seed);
  // The controllers' filters of their desired currents lead their parts of
  // the state: the arm's I_ad (n), then the platform's wheel currents (2).
  Eigen::VectorXd current = plant_.currents(s);
  if (arm_) current.head(arm_->n()) = x.head(arm_->n());
  if (platform_) {
    current.segment<2>(plant_.numArmJoints()) = x.segment<2>(n_arm_x_ - arm_slow_);
  }
  plant_.setCurrents(s, current);
  plant_.system().realize(s, SimTK::Stage::Velocity);
  return initialState(s, seed);
}

void ClosedLoop::Compute(const Plant&, const SimTK::State& state, Eigen::VectorXd* voltages) const {
  // Called once per realization after Load(): keep dx/dt for Derivatives().
  ArmOutput a;
  PlatformOutput p;
  cache_xdot_.resize(size());
  Evaluate(Prepare(state, x_.data()), x_.data(), voltages, cache_xdot_.data(), &a, &p);
  cache_valid_ = true;
}

void ClosedLoop::Load(double, const double* x) {
  x_.assign(x, x + size());
  cache_valid_ = false;
}

void ClosedLoop::Derivatives(const SimTK::State& s, double* xdot) {
  if (cache_valid_) {
    std::copy(cache_xdot_.begin(), cache_xdot_.end(), xdot);
    return;
  }
  ArmOutput a;
  PlatformOutput p;
  Eigen::VectorXd u;
  Evaluate(Prepare(s, x_.data()), x_.data(), &u, xdot, &a, &p);
}

bool ClosedLoop::JacobianColumns(const SimTK::State& s, const double* x, int ld, double* columns) {
  // x enters the plant only through the voltages, and a voltage only through
  // dI/dt = (u_sat - r I - N K_e qdot) / L (eq. 4): the plant rows of these
  // columns are zero except the currents', (u_sat(x + dx) - u_sat(x)) / (L dx).
  // The stiff columns (filters) by differences of the controllers; the
  // MENN columns by the chain rule (below); of those, the rows of the MENN
  // states are not formed (zero): the partitioned Newton matrix takes them
  // as the identity's (cvode::Settings::num_slow).
  const int m = size();
  const int nY = ld - m;
  std::fill(columns, columns + static_cast<long>(ld) * m, 0.0);
  std::vector<double> xp(x, x + m), f0(m), f1(m);
  Eigen::VectorXd u0, u1;
  ArmOutput a0, a;
  PlatformOutput p0, p;
  const Prepared base = Prepare(s, x);
  Evaluate(base, x, &u0, f0.data(), &a0, &p0);
  const Eigen::VectorXd s0 = plant_.saturateVoltages(u0);
  const double srur = std::sqrt(std::numeric_limits<double>::epsilon());
  const double scale = options_.atol_controller / options_.integrator.rtol;
  const int af = n_arm_x_ - arm_slow_, pf = n_platform_x_ - platform_slow_;
  const int filter0 = af + pf;
  const int slow0 = filter0 + n_filter_;  // the stiff rows are [0, slow0) of x
  // d(stiff rows)/d(what was perturbed by inc), after an evaluation into u1, f1.
  auto quotient = [&](double inc, int rows, double* col) {
    const Eigen::VectorXd s1 = plant_.saturateVoltages(u1);
    for (int k = 0; k < plant_.numMotors(); ++k) {
      col[current_index_[k]] = (s1[k] - s0[k]) / (inductance_[k] * inc);
    }
    for (int i = 0; i < rows; ++i) col[nY + i] = (f1[i] - f0[i]) / inc;
  };
  for (int j = 0; j < slow0; ++j) {
    const double inc = srur * std::max(std::abs(x[j]), scale);
    xp[j] = x[j] + inc;
    // Only the acceleration filters change what is measured.
    if (j >= filter0) {
      Evaluate(Prepare(s, xp.data()), xp.data(), &u1, f1.data(), &a, &p);
    } else {
      Evaluate(base, xp.data(), &u1, f1.data(), &a, &p);
    }
    xp[j] = x[j];
    quotient(inc, m, columns + static_cast<long>(ld) * j);
  }
  // A MENN state enters the stiff rows only through its controller's
  // command (the arm's tau_d, eq. 29; the platform's tau_v_bar, eq. 49):
  // their columns are (d rows/d command) (d command/d state), the first
  // factor by differences in the command (a few evaluations instead of one
  // per MENN state), the second from the network (CommandJacobian).
  // Of the factor's rows only the currents' and the stiff ones are not zero.
  const int nm = plant_.numMotors();
  std::vector<double> g(ld);
  auto chain = [&](const Eigen::MatrixXd& D, const Eigen::VectorXd& command, int col0,
                   const std::function<void(Prepared*, int, double)>& offset) {
    const int nc = static_cast<int>(command.size());
    Eigen::MatrixXd G(nm + slow0, nc);  // rows: the currents, then x's stiff rows
    for (int k = 0; k < nc; ++k) {
      const double inc = srur * std::max(std::abs(command[k]), 1.0);  // [N m] or [N]
      Prepared pk = base;
      offset(&pk, k, inc);
      Evaluate(pk, x, &u1, f1.data(), &a, &p);
      quotient(inc, slow0, g.data());
      for (int i = 0; i < nm; ++i) G(i, k) = g[current_index_[i]];
      for (int i = 0; i < slow0; ++i) G(nm + i, k) = g[nY + i];
    }
    const Eigen::MatrixXd P = G * D;
    for (int j = 0; j < D.cols(); ++j) {
      double* col = columns + static_cast<long>(ld) * (col0 + j);
      for (int i = 0; i < nm; ++i) col[current_index_[i]] = P(i, j);
      for (int i = 0; i < slow0; ++i) col[nY + i] = P(nm + i, j);
    }
  };
  if (arm_ && arm_slow_ > 0) {
    std::copy(x, x + af, xa_.begin());
    std::copy(x + slow0, x + slow0 + arm_slow_, xa_.begin() + af);
    Eigen::MatrixXd D;
    arm_->CommandJacobian(base.arm, xa_.data(), &D);
    chain(D, a0.tau_d, slow0, [](Prepared* pk, int k, double inc) { pk->arm.tau_known[k] += inc; });
  }
  if (platform_ && platform_slow_ > 0) {
    std::copy(x + af, x + af + pf, xp_.begin());
    std::copy(x + slow0 + arm_slow_, x + slow0 + arm_slow_ + platform_slow_, xp_.begin() + pf);
    Eigen::MatrixXd D;
    platform_->CommandJacobian(base.m.platform, xp_.data(), &D);
    chain(D, p0.tau_v_bar, slow0 + arm_slow_,
          [](Prepared* pk, int k, double inc) { pk->platform_offset[k] += inc; });
  }
  return true;
}

ClosedLoopSummary ClosedLoop::Run(const SimTK::State& s0, const Eigen::VectorXd& x0,
                                  double duration,
                                  const std::function<bool(const ClosedLoopSample&)>& record) {
  ClosedLoopSummary summary;
  if (x0.size() != size()) {
    throw InputError("controller state has " + std::to_string(x0.size()) + " entries, expected " +
                     std::to_string(size()));
  }
  LawGuard guard{plant_};
  const double t0 = s0.getTime();
  const double t_end = t0 + duration;
  const double dt_rec = options_.record_interval;
  std::vector<double> x(x0.data(), x0.data() + x0.size());
  auto emit = [&](const SimTK::State& s, const double* xs) -> bool {
    if (!record) return true;
    plant_.system().realize(s, SimTK::Stage::Velocity);
    ClosedLoopSample smp;
    smp.t = s.getTime();
    smp.q = plant_.configuration(s);
    smp.nu = plant_.speeds(s);
    smp.currents = plant_.currents(s);
    Eigen::VectorXd u;
    Evaluate(Prepare(s, xs), xs, &u, nullptr, &smp.arm, &smp.platform);
    smp.voltages = held_mode_ ? plant_.appliedVoltages(s) : plant_.saturateVoltages(u);
    smp.x = xs;
    smp.state = &s;
    return record(smp);
  };
  // The controllers read the arm's joints, the platform's speeds and the
  // currents, never the platform's position (Measure): the plant's
  // ignorable positions stay ignorable under the closed loop.
  CvodeOptions integrator_options = options_.integrator;
  integrator_options.ignorable_q = plant_.ignorablePositions(s0);
  // The armature and gyrostat rotor models give the accelerations at
  // Stage::Dynamics: a right-hand side then skips Simbody's own solve.
  if (plant_.hasDynamicsAccelerations()) {
    integrator_options.dynamics_accelerations = [this](const SimTK::State& s) {
      return plant_.dynamicsAccelerations(s);
    };
  }
  CvodeSimbodyIntegrator integ(plant_.system(), integrator_options);
  if (options_.sample_rate <= 0.0) {
    plant_.setVoltageLaw(this);
    Load(t0, x.data());
    integ.setAugmentation(this, x);
    integ.initialize(s0);
    if (!emit(integ.state(), integ.augmentedState().data())) {
      summary.stopped_by_recorder = true;
      summary.t_end = t0;
      summary.statistics = integ.statistics();
      return summary;
    }
    for (long k = 1;; ++k) {
      const double t = std::min(t0 + k * dt_rec, t_end);
      const cvode::Status st = integ.stepTo(t, options_.stop_at_records);
      summary.t_end = integ.state().getTime();
      if (!st.ok) {
        summary.ok = false;
        summary.message = st.message;
        break;
      }
      if (!emit(integ.state(), integ.augmentedState().data())) {
        summary.stopped_by_recorder = true;
        break;
      }
      if (t >= t_end) break;
    }
    summary.statistics = integ.statistics();
    return summary;
  }
  // Sampled-data: desired currents at sample_rate, held; current loops continuous.
  plant_.setVoltageLaw(this);
  held_mode_ = true;
  struct HeldGuard {
    bool& flag;
    ~HeldGuard() { flag = false; }
  } held_guard{held_mode_};
  const double dt = 1.0 / options_.sample_rate;
  held_current_ = Eigen::VectorXd::Zero(plant_.numMotors());
  held_rate_ = Eigen::VectorXd::Zero(plant_.numMotors());
  SimTK::State s = s0;
  plant_.system().realize(s, SimTK::Stage::Velocity);
  std::vector<double> xdot(x.size());
  double next_record = t0;
  bool first = true;
  for (long k = 0;; ++k) {
    const double tk = t0 + k * dt;
    if (tk > t_end - 1e-12 * std::max(1.0, t_end)) break;
    Eigen::VectorXd u;
    ArmOutput a;
    PlatformOutput p;
    Load(tk, x.data());
    Evaluate(Prepare(s, x.data()), x.data(), &u, xdot.data(), &a, &p);
    Eigen::VectorXd command = Eigen::VectorXd::Zero(plant_.numMotors());
    if (arm_) command.head(n_arm_) = a.i_ad;
    if (platform_) command.segment<2>(n_arm_) = p.i_d;
    held_rate_ = first ? Eigen::VectorXd::Zero(command.size())
                       : Eigen::VectorXd((command - held_current_) / dt);
    held_current_ = command;
    if (tk >= next_record - 1e-9 * dt) {
      if (!emit(s, x.data())) {
        summary.stopped_by_recorder = true;
        break;
      }
      next_record += dt_rec * std::max(1.0, std::floor((tk - next_record) / dt_rec) + 1.0);
    }
    for (size_t i = 0; i < x.size(); ++i) x[i] += dt * xdot[i];  // forward Euler, as on a robot
    if (first) {
      integ.initialize(s);
      first = false;
    } else {
      const cvode::Status st = integ.reinitialize(s);
      if (!st.ok) {
        summary.ok = false;
        summary.message = st.message;
        break;
      }
    }
    const cvode::Status st = integ.stepTo(std::min(tk + dt, t_end), true);
    s = integ.state();
    summary.t_end = s.getTime();
    if (!st.ok) {
      summary.ok = false;
      summary.message = st.message;
      break;
    }
  }
  if (summary.ok && !summary.stopped_by_recorder) emit(s, x.data());
  if (!first) summary.statistics = integ.statistics();
  return summary;
}

}  // namespace mobman
