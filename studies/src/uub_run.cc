// `mobman uub`: one closed-loop run of the study (its plant drawn at
// random, its controllers, the monitor of control/uub_monitor.h) and the
// runs of a phase on the worker threads. See uub.h and docs/uub.md.
#include <chrono>
#include <cmath>
#include <mutex>
#include <random>
#include <sstream>

#include "mobman/control/closed_loop.h"
#include "mobman/model/plant.h"
#include "parallel.h"
#include "uub_internal.h"

namespace mobman {

namespace {

// Everything random about a trial, drawn in a fixed order from its own
// generator so that results do not depend on --jobs.
struct Draw {
  double payload = 0.0;
  std::vector<double> link_factor;   // mass and inertia of each link
  std::vector<double> motor_factor;  // r, L, K_T = K_e, rotor inertia, fv, fc per motor: 6 each
  Eigen::VectorXd dist_amplitude, dist_frequency, dist_phase;
  Eigen::VectorXd error_direction;  // unit vector of a(0)
  double error_radius_fraction = 0.0;
  double max_relative_mismatch = 0.0;
  // The wheels' disturbance torques (the mobile plant), drawn last.
  Eigen::Vector2d wheel_amplitude = Eigen::Vector2d::Zero(),
                  wheel_frequency = Eigen::Vector2d::Zero(), wheel_phase = Eigen::Vector2d::Zero();
};

Draw MakeDraw(const UubConfig& c, const RobotDescription& robot, int n, std::uint64_t stream,
              int index) {
  std::seed_seq seq{static_cast<std::uint32_t>(c.seed), static_cast<std::uint32_t>(stream),
                    static_cast<std::uint32_t>(index)};
  std::mt19937_64 rng(seq);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto factor = [&](Draw& d) {
    const double f = 1.0 + c.mismatch * (2.0 * unit(rng) - 1.0);
    d.max_relative_mismatch = std::max(d.max_relative_mismatch, std::abs(f - 1.0));
    return f;
  };
  Draw d;
  d.payload = c.payload_min + (c.payload_max - c.payload_min) * unit(rng);
  for (size_t i = 0; i < robot.links.size(); ++i) d.link_factor.push_back(factor(d));
  for (size_t i = 0; i < 6 * robot.motors.size(); ++i) d.motor_factor.push_back(factor(d));
  const auto sine = [&](double amplitude, double* a, double* f, double* phi) {
    *a = amplitude * (0.5 + 0.5 * unit(rng));
    *f = c.disturbance_frequency_min +
         (c.disturbance_frequency_max - c.disturbance_frequency_min) * unit(rng);
    *phi = 2 * M_PI * unit(rng);
  };
  d.dist_amplitude.resize(n);
  d.dist_frequency.resize(n);
  d.dist_phase.resize(n);
  for (int i = 0; i < n; ++i)
    sine(c.disturbance, &d.dist_amplitude[i], &d.dist_frequency[i], &d.dist_phase[i]);
  std::normal_distribution<double> normal;
  d.error_direction.resize(n);
  for (int i = 0; i < n; ++i) d.error_direction[i] = normal(rng);
  d.error_direction.normalize();
  // Uniform in the n-ball: radius fraction u^(1/n).
  d.error_radius_fraction = std::pow(unit(rng), 1.0 / n);
  for (int k = 0; k < 2; ++k)
    sine(c.wheel_disturbance, &d.wheel_amplitude[k], &d.wheel_frequency[k], &d.wheel_phase[k]);
  return d;
}

RobotDescription TrueRobot(const RobotDescription& nominal, const Draw& d) {
  RobotDescription r = nominal;
  for (size_t i = 0; i < r.links.size(); ++i) {
    r.links[i].inertia.mass *= d.link_factor[i];
    r.links[i].inertia.inertia_com *= d.link_factor[i];
  }
  for (size_t k = 0; k < r.motors.size(); ++k) {
    Motor& m = r.motors[k];
    const double* f = &d.motor_factor[6 * k];
    m.resistance *= f[0];
    m.inductance *= f[1];
    m.torque_constant *= f[2];
    m.back_emf_constant *= f[2];  // K_e = K_T in SI units for one motor
    m.rotor_inertia *= f[3];
    m.viscous_friction *= f[4];
    m.coulomb_friction *= f[5];
  }
  return r;
}

// tau_d,i(t) = A_i sin(2 pi f_i t + phi_i) on the arm joints (the Lemma's
// tau_d), times `scale`; on the mobile plant also on the two wheels; plus
// the damping probe on every motor (not scaled: it is the measurement's).
class SineDisturbance : public DisturbanceLaw {
 public:
  SineDisturbance(const Draw& d, int n_motors, double scale, const DampingProbe& probe)
      : d_(d), n_motors_(n_motors), scale_(scale), probe_(probe) {}
  void Compute(double t, Eigen::VectorXd* tau) const override {
    *tau = probe_.Torque(t, n_motors_);
    const int n = static_cast<int>(d_.dist_amplitude.size());
    for (int i = 0; i < n; ++i)
      (*tau)[i] += scale_ * d_.dist_amplitude[i] *
                   std::sin(2 * M_PI * d_.dist_frequency[i] * t + d_.dist_phase[i]);
    for (int k = 0; k < 2 && n + k < n_motors_; ++k)
      (*tau)[n + k] += scale_ * d_.wheel_amplitude[k] *
                       std::sin(2 * M_PI * d_.wheel_frequency[k] * t + d_.wheel_phase[k]);
  }

 private:
  const Draw& d_;
  int n_motors_;
  double scale_;
  DampingProbe probe_;
};

DampingProbe ProbeOf(const UubConfig& c) {
  DampingProbe p;
  p.amplitude = c.probe;
  p.frequency = c.probe_frequency;
  return p;
}

// The closed loop's integrator and sampling of the configuration.
ClosedLoopOptions LoopOptions(const UubConfig& c) {
  ClosedLoopOptions lo;
  lo.integrator.rtol = c.rtol;
  lo.integrator.atol_q = c.atol_q;
  lo.integrator.atol_u = c.atol_u;
  lo.integrator.atol_z = c.atol_z;
  lo.integrator.max_jacobian_age = c.max_jacobian_age;
  lo.integrator.max_newton_iterations = c.max_newton_iterations;
  lo.atol_controller = c.atol_controller;
  lo.sample_rate = c.sample_rate;
  lo.record_interval = c.record_interval;
  lo.acceleration_filter_time_constant = c.acceleration_filter_time_constant;
  return lo;
}

// The monitor's settings of a run.
UubMonitorOptions MonitorOptions(const UubRunSpec& spec, const UubConfig& c, bool keep_series,
                                 const Eigen::Matrix2d& Mv0) {
  const bool mobile = spec.plant == UubPlant::kMobile;
  UubMonitorOptions mo;
  mo.transient = c.transient;
  mo.record_interval = c.record_interval;
  mo.bound = spec.bound;
  mo.mobile = mobile;
  mo.pilot_fit = spec.kind == UubRunKind::kPilot && !mobile;
  mo.keep_series = keep_series;
  mo.lambda = c.controller.lambda;
  mo.kd = std::isnan(spec.design_kd) ? spec.kd : spec.design_kd;
  mo.probe = ProbeOf(c);
  mo.menn = spec.law == ArmLaw::kMenn;
  mo.kz = c.controller.kz;
  mo.z_max = c.controller.z_max;
  mo.platform = c.platform_controller;
  mo.platform_mass = Mv0;
  return mo;
}

// The arm controller of a run: the configuration's, with the run's law,
// K_D and deliberate breakage.
ArmControllerOptions ArmOptions(const UubRunSpec& spec, const UubConfig& c) {
  ArmControllerOptions co = c.controller;
  co.law = spec.law;
  co.kd = spec.kd;
  co.adaptation = spec.adaptation;
  co.robust_sign_as_printed = spec.robust_sign_as_printed;
  return co;
}

// The seed of a run's drawn references: its own stream (4 + the plant's),
// so that drawing them leaves the plant's draws as they were.
std::uint64_t ReferenceSeed(const UubConfig& c, std::uint64_t stream, int index) {
  std::seed_seq seq{static_cast<std::uint32_t>(c.seed), static_cast<std::uint32_t>(4 + stream),
                    static_cast<std::uint32_t>(index)};
  std::uint32_t words[2];
  seq.generate(words, words + 2);
  return (std::uint64_t(words[0]) << 32) | words[1];
}

// The whole robot's references of a run: a recorded run's (envelope.from_runs:
// the trials, and the pilots without a scenario), drawn within the
// scenario's limits (the pilots at its corners), or none (the
// configuration's fixed ones).
std::unique_ptr<OperatingReference> WholeRobotReference(const UubRunSpec& spec, const UubConfig& c,
                                                        const UubEnvelopeSource& e,
                                                        std::uint64_t stream, UubRun* run) {
  const bool pilot = spec.kind == UubRunKind::kPilot;
  const std::uint64_t seed = ReferenceSeed(c, stream, spec.index);
  if (!e.runs.empty() && (!pilot || !e.enabled)) {
    const UubReplay r = UubReplayOf(e, c, spec.index, seed);
    const RecordedRun& rec = e.runs[r.run];
    run->replay_path = rec.path;
    run->replay_offset = r.offset;
    // The platform rises from rest to the recording over the configuration's ramp.
    return std::make_unique<RecordedReference>(rec.t, rec.platform, rec.arm, r.offset,
                                               c.platform_ramp_time);
  }
  if (!e.enabled) return nullptr;
  // The pilots' corners from t_w on, where their disturbance is measured,
  // each pilot's cycle from another move.
  EnvelopeExtremes corners;
  corners.enabled = pilot;
  corners.start = 0.5 * c.transient;
  corners.first = spec.index;
  auto drawn =
      std::make_unique<EnvelopeReference>(e.limits, c.duration, seed, e.arm_start, corners);
  run->segments = drawn->segments();
  return drawn;
}

ArmReference DrawnArmReference(const OperatingReference& r) {
  ArmReference a;
  a.trajectory = [&r](double t, Eigen::VectorXd* q, Eigen::VectorXd* qd, Eigen::VectorXd* qdd) {
    r.Arm(t, q, qd, qdd);
  };
  Eigen::VectorXd qd, qdd;
  r.Arm(0.0, &a.start, &qd, &qdd);
  a.goal = a.start;
  return a;
}

VelocityReference DrawnPlatformReference(const OperatingReference& r) {
  VelocityReference v;
  v.trajectory = [&r](double t, Eigen::Vector2d* vd, Eigen::Vector2d* vdot) {
    r.Platform(t, vd, vdot);
  };
  return v;
}

// The configuration's fixed references at t as an envelope sample.
EnvelopeSample FixedSample(const ArmReference& ref, const VelocityReference& vref, double t) {
  Eigen::Vector2d v, vdot;
  vref.Evaluate(t, &v, &vdot);
  EnvelopeSample e = EnvelopeSample::OfPlatform(v, vdot);
  Eigen::VectorXd q;
  ref.Evaluate(t, &q, &e.arm_speed, &e.arm_acceleration);
  return e;
}

}  // namespace

UubRun RunUubOne(const UubRunSpec& spec, const UubConfig& c, const RobotDescription& robot,
                 const NominalArmModel& nominal, const UubEnvelopeSource& envelope,
                 bool keep_series) {
  const auto start = std::chrono::steady_clock::now();
  UubRun run;
  run.spec = spec;
  const int n = nominal.n();
  const bool mobile = spec.plant == UubPlant::kMobile;
  // Pilots draw from stream 1, the mobile plant's runs from 2 and 3.
  const std::uint64_t stream = (spec.kind == UubRunKind::kPilot ? 1 : 0) + (mobile ? 2 : 0);
  const Draw d = MakeDraw(c, robot, n, stream, spec.index);
  run.payload = spec.payload ? *spec.payload : d.payload;
  run.mismatch = d.max_relative_mismatch;
  run.disturbance = spec.disturbance_scale * d.dist_amplitude.norm();
  PlantOptions po;
  po.fixed_base = !mobile;
  po.payload_mass = run.payload;
  Plant plant(TrueRobot(robot, d), po);
  SineDisturbance disturbance(d, plant.numMotors(), spec.disturbance_scale, ProbeOf(c));
  plant.setDisturbanceLaw(&disturbance);
  const ArmControllerOptions co = ArmOptions(spec, c);
  // The whole robot's references: replayed, drawn within the envelope, or
  // the configuration's.
  const std::unique_ptr<OperatingReference> drawn =
      mobile ? WholeRobotReference(spec, c, envelope, stream, &run) : nullptr;
  const ArmReference ref = drawn ? DrawnArmReference(*drawn) : UubArmReference(c);
  const ArmController ctrl(nominal, co, ref, mobile);
  // Initial state: at rest with q(0) = q_d(0) - e(0), a(0) = Lambda e(0).
  Eigen::VectorXd qd0, qdd0, qref0;
  ref.Evaluate(0.0, &qref0, &qd0, &qdd0);
  const Eigen::VectorXd e0 = d.error_direction * (spec.initial_error / co.lambda);
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(plant.numCoordinates());
  Eigen::VectorXd nu0 = Eigen::VectorXd::Zero(plant.numSpeeds());
  q0.tail(n) = qref0 - e0;
  nu0.tail(n) = qd0;
  std::unique_ptr<PlatformController> platform;
  const VelocityReference vref = drawn ? DrawnPlatformReference(*drawn) : UubPlatformReference(c);
  Eigen::Matrix2d Mv0 = Eigen::Matrix2d::Identity();
  if (mobile) {
    // The controller's nominal: the nominal robot at the initial posture.
    const NominalPlatformModel np = MakeNominalPlatformModel(robot, q0);
    Mv0 = np.Mv_bar;
    PlatformControllerOptions pco = c.platform_controller;
    pco.k_v *= spec.platform_gain_scale;
    pco.k_omega *= spec.platform_gain_scale;
    platform = std::make_unique<PlatformController>(np, pco, vref, n);
  }
  ClosedLoopOptions lo = LoopOptions(c);
  Eigen::VectorXd f0, f0dot;
  if (drawn) drawn->Force(0.0, &f0, &f0dot);
  if (f0.size() == n) {
    lo.artificial_force = [&drawn](double t) {
      Eigen::VectorXd f, fdot;
      drawn->Force(t, &f, &fdot);
      return f;
    };
  }
  SimTK::State s = plant.defaultState();
  plant.setConfiguration(s, q0);
  plant.setSpeeds(s, nu0);
  plant.system().realize(s, SimTK::Stage::Velocity);
  if (mobile) {
    // As in navigate (docs/navigation.md): the wheels' and rotors' tolerances
    // scaled by how much faster they turn, and an A-stable BDF order.
    lo.integrator.atol_scale = plant.toleranceScales(s);
    lo.integrator.max_order = c.whole_robot_max_order;
  }
  ClosedLoop loop(plant, &ctrl, platform.get(), lo);
  // The robot holds its start under control before the trial: the currents
  // start at their desired values.
  const Eigen::VectorXd x0 = loop.restingStart(s, static_cast<std::uint64_t>(c.seed));
  if (spec.law == ArmLaw::kMenn && spec.kind == UubRunKind::kPilot && !mobile)
    run.initial_v = ctrl.menn()->V(x0.data() + (x0.size() - ctrl.numSlow())).eval();
  // The true motor constants, for the measured ||f2 - f2_hat|| (eq. 20).
  UubMonitor monitor(plant, nominal, ref, &vref,
                     std::vector<Motor>(plant.motors().begin(), plant.motors().begin() + n),
                     &disturbance, MonitorOptions(spec, c, keep_series, Mv0));
  const auto summary = loop.Run(s, x0, c.duration, [&](const ClosedLoopSample& smp) {
    if (mobile) run.envelope.Observe(drawn ? drawn->Sample(smp.t) : FixedSample(ref, vref, smp.t));
    return monitor.Record(smp);
  });
  run.measures = monitor.Finish(summary.ok, summary.message);
  run.t_end = summary.t_end;
  run.steps = summary.statistics.steps;
  run.rhs_evals = summary.statistics.rhs_evals_total();
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return run;
}

double UubErrorRadiusFraction(const UubConfig& c, const RobotDescription& robot, int n,
                              UubPlant plant, int index) {
  return MakeDraw(c, robot, n, plant == UubPlant::kMobile ? 2 : 0, index).error_radius_fraction;
}

namespace {

// One run; a run that fails numerically is a failed run.
UubRun RunGuarded(const UubRunSpec& sp, const UubConfig& c, const RobotDescription& robot,
                  const NominalArmModel& nominal, const UubEnvelopeSource& envelope) {
  const bool series =
      sp.kind == UubRunKind::kTrial && sp.law == ArmLaw::kMenn && sp.index < c.series_trials;
  UubRun run;
  try {
    return RunUubOne(sp, c, robot, nominal, envelope, series);
  } catch (const NumericalError& e) {
    // A computation of this run that could not go on is its result.
    run.measures.failure = e.what();
  } catch (const SimTK::Exception::Base& e) {
    // Simbody refuses a state it cannot compute with (a singular mass
    // matrix, a constraint it cannot satisfy): the run failed.
    run.measures.failure = e.getMessageText();
  }
  run.spec = sp;
  run.measures.ok = false;
  return run;
}

std::string ProgressLine(const std::string& phase, size_t i, size_t count, const UubRun& r) {
  const UubRunSpec& sp = r.spec;
  std::ostringstream line;
  line << "  [" << phase << " " << i + 1 << "/" << count << "] " << ToString(sp.kind) << " "
       << sp.index << " " << ArmLawName(sp.law) << " K_D " << FormatNumber(sp.kd)
       << (sp.plant == UubPlant::kMobile ? " (whole robot)" : "")
       << (sp.negative_control.empty() ? "" : " " + sp.negative_control) << ": ultimate |a| "
       << FormatNumber(r.measures.ultimate_error) << ", rms |e| "
       << FormatNumber(r.measures.rms_error) << ", " << FormatNumber(r.wall_s) << " s"
       << (r.ok() ? "" : "  " + r.status());
  return line.str();
}

}  // namespace

std::vector<UubRun> RunUubPhase(const std::vector<UubRunSpec>& specs, const UubConfig& c,
                                const RobotDescription& robot, const NominalArmModel& nominal,
                                const UubEnvelopeSource& envelope, const UubRunOptions& o,
                                const std::string& phase) {
  std::vector<UubRun> runs(specs.size());
  std::mutex io;
  ParallelFor(specs.size(), o.jobs, [&](size_t i) {
    runs[i] = RunGuarded(specs[i], c, robot, nominal, envelope);
    if (!o.progress) return;
    const std::string line = ProgressLine(phase, i, specs.size(), runs[i]);
    std::lock_guard<std::mutex> lock(io);
    o.progress(line);
  });
  return runs;
}

std::string UubRun::status() const { return measures.ok ? "ok" : "failed: " + measures.failure; }

const char* ToString(UubRunKind k) {
  switch (k) {
    case UubRunKind::kPilot:
      return "pilot";
    case UubRunKind::kTrial:
      return "trial";
    case UubRunKind::kSweep:
      return "kd_sweep";
    case UubRunKind::kNegative:
      return "negative_control";
    case UubRunKind::kPower:
      return "damping_power";
  }
  return "?";
}

}  // namespace mobman
