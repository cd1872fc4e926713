// `mobman uub`: see uub.h and docs/uub.md.
#include "uub.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

#include "commands.h"
#include "mobman/control/closed_loop.h"
#include "mobman/control/platform_controller.h"
#include "mobman/control/uub_bounds.h"
#include "mobman/model/input_limits.h"
#include "mobman/model/nominal_model.h"
#include "mobman/model/plant.h"
#include "output.h"
#include "yaml_config.h"

namespace mobman {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// --- one closed-loop run ------------------------------------------------------

enum class RunKind { kPilot, kTrial, kSweep, kNegative };

const char* KindName(RunKind k) {
  switch (k) {
    case RunKind::kPilot:
      return "pilot";
    case RunKind::kTrial:
      return "trial";
    case RunKind::kSweep:
      return "kd_sweep";
    case RunKind::kNegative:
      return "negative_control";
  }
  return "?";
}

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
// tau_d), times `scale`; on the mobile plant also on the two wheels.
class SineDisturbance : public DisturbanceLaw {
 public:
  SineDisturbance(const Draw& d, int n_motors, double scale)
      : d_(d), n_motors_(n_motors), scale_(scale) {}
  void Compute(double t, Eigen::VectorXd* tau) const override {
    tau->setZero(n_motors_);
    const int n = static_cast<int>(d_.dist_amplitude.size());
    for (int i = 0; i < n; ++i)
      (*tau)[i] = scale_ * d_.dist_amplitude[i] *
                  std::sin(2 * M_PI * d_.dist_frequency[i] * t + d_.dist_phase[i]);
    for (int k = 0; k < 2 && n + k < n_motors_; ++k)
      (*tau)[n + k] = scale_ * d_.wheel_amplitude[k] *
                      std::sin(2 * M_PI * d_.wheel_frequency[k] * t + d_.wheel_phase[k]);
  }

 private:
  const Draw& d_;
  int n_motors_;
  double scale_;
};

// Which plant a run simulates: the arm on a fixed base, or the whole robot
// (arm and platform controllers together; its runs give the arm_on_platform
// and the platform rows).
enum class Plantform { kFixedBase, kMobile };

struct RunSpec {
  RunKind kind = RunKind::kTrial;
  Plantform plantform = Plantform::kFixedBase;
  int index = 0;  // trial (or pilot) number
  ArmLaw law = ArmLaw::kMenn;
  double kd = 0.0;
  double initial_error = 0.0;  // ||a(0)|| [rad/s]
  double bound = kInf;         // ultimate bound on ||a|| used for entered_at
  // Deliberate breakage (negative controls); the defaults are the design.
  bool adaptation = true;
  bool robust_sign_as_printed = false;
  double disturbance_scale = 1.0;
  double platform_gain_scale = 1.0;  // multiplies the platform controller's k_v, k_omega
  std::optional<double> payload;     // replaces the drawn payload
  std::string negative_control;      // its name, empty for the design
};

// The tight bound's measurements of one controlled error (docs/control.md,
// Section 4b), from t_w = transient / 2 on: sup ||w||_{M^-1} of the lumped
// disturbance, sup lambda_max(M), the energy norm ||.||_M at t_w and its sup
// after the transient, and the largest skew-symmetry residual of dM/dt - 2 C
// per ||a||^2 [N m s/rad] (the arm; the platform's M is constant).
struct TightMeasure {
  double w_sup = 0.0, lambda_max_sup = 0.0, lambda_min_inf = kInf;
  double nu_tw = kNaN, nu_ultimate = 0.0, skew_residual = 0.0;
  void Add(double t, double t_w, double transient, double nu, double w_m, double lmin,
           double lmax) {
    if (t < t_w) return;
    w_sup = std::max(w_sup, w_m);
    lambda_max_sup = std::max(lambda_max_sup, lmax);
    lambda_min_inf = std::min(lambda_min_inf, lmin);
    if (std::isnan(nu_tw)) nu_tw = nu;
    if (t >= transient) nu_ultimate = std::max(nu_ultimate, nu);
  }
};

struct RunResult {
  bool ok = true;       // the run reached its end
  std::string failure;  // why not (the integrator's or the recorder's message)
  // At the file boundary: "ok" or "failed: <why>".
  std::string status() const { return ok ? "ok" : "failed: " + failure; }
  double payload = 0.0, mismatch = 0.0, disturbance = 0.0;
  double initial_error = 0.0;
  double ultimate_error = kNaN, entered_at = kNaN;
  double settled_at = kNaN;  // first time after which ||a|| <= 2 * ultimate_error
  double weight_norm_max = 0.0, weight_norm_ultimate = 0.0;
  double rms_error = kNaN, peak_error = kNaN, effort_rms = kNaN;
  double eta_ultimate = 0.0, rho2_measured = 0.0, x1_norm_max = 0.0, a_max = 0.0;
  double inertia_condition = 1.0;
  TightMeasure arm_tight;
  // The platform controller (mobile runs): ||e_v|| after the transient, its
  // RMS, the tight bound's measurements with Mv0_bar.
  double ev_ultimate = kNaN, ev_rms = kNaN;
  TightMeasure platform_tight;
  double platform_rate = 0.0;  // alpha_v of the design with this run's Mv0_bar [1/s]
  double wall_s = 0.0, t_end = 0.0;
  long steps = 0, rhs_evals = 0;
  // series (trials flagged for it) and pilot data
  std::vector<std::array<double, 4>> series;  // t, ||a||, ||Z||, ||e||
  std::vector<Eigen::VectorXd> fit_sigma, fit_target;
  Eigen::MatrixXd v0;  // initial V of the pilot's network
};

Eigen::VectorXd Vec(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), v.size());
}

ArmReference MakeReference(const UubConfig& c) {
  ArmReference r;
  r.start = Vec(c.reference_start);
  r.goal = Vec(c.reference_goal);
  r.move_time = c.move_time;
  r.sine_amplitude = Vec(c.sine_amplitude);
  r.sine_frequency = c.sine_frequency;
  return r;
}

VelocityReference MakePlatformReference(const UubConfig& c) {
  VelocityReference r;
  r.times = c.platform_times;
  for (size_t i = 0; i < c.platform_v.size(); ++i)
    r.values.emplace_back(c.platform_v[i], c.platform_omega[i]);
  r.ramp_time = c.platform_ramp_time;
  return r;
}

// The damping the platform design gives e_v in the energy metric of Mv0_bar:
// alpha_v = lambda_min(Mv0^-1/2 K_min Mv0^-1/2), K_min = diag(k_v, k_omega) +
// (K_z z_max + 1) I (eqs. 49, 58 with ||Z_hat|| >= 0).
double PlatformDampingRate(const PlatformControllerOptions& o, const Eigen::Matrix2d& Mv0) {
  const double robust = o.kz * o.z_max + 1.0;
  Eigen::Matrix2d K = Eigen::Vector2d(o.k_v + robust, o.k_omega + robust).asDiagonal();
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix2d> g(K, Mv0, Eigen::EigenvaluesOnly);
  return g.eigenvalues().minCoeff();
}

RunResult RunOne(const RunSpec& spec, const UubConfig& c, const RobotDescription& robot,
                 const NominalArmModel& nominal, bool keep_series) {
  const auto start = std::chrono::steady_clock::now();
  RunResult res;
  const int n = nominal.n();
  const bool mobile = spec.plantform == Plantform::kMobile;
  // Pilots draw from stream 1, the mobile plant's runs from 2 and 3.
  const std::uint64_t stream = (spec.kind == RunKind::kPilot ? 1 : 0) + (mobile ? 2 : 0);
  const Draw d = MakeDraw(c, robot, n, stream, spec.index);
  res.payload = spec.payload ? *spec.payload : d.payload;
  res.mismatch = d.max_relative_mismatch;
  res.disturbance = spec.disturbance_scale * d.dist_amplitude.norm();
  const RobotDescription truth = TrueRobot(robot, d);
  PlantOptions po;
  po.fixed_base = !mobile;
  po.payload_mass = res.payload;
  Plant plant(truth, po);
  SineDisturbance disturbance(d, plant.numMotors(), spec.disturbance_scale);
  plant.setDisturbanceLaw(&disturbance);
  ArmControllerOptions co = c.controller;
  co.law = spec.law;
  co.kd = spec.kd;
  co.adaptation = spec.adaptation;
  co.robust_sign_as_printed = spec.robust_sign_as_printed;
  const ArmReference ref = MakeReference(c);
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
  const VelocityReference vref = MakePlatformReference(c);
  Eigen::Matrix2d Mv0 = Eigen::Matrix2d::Identity();
  double platform_rate = 0.0;
  if (mobile) {
    // The controller's nominal: the nominal robot at the initial posture.
    const NominalPlatformModel np = MakeNominalPlatformModel(robot, q0);
    Mv0 = np.Mv_bar;
    platform_rate = PlatformDampingRate(c.platform_controller, Mv0);
    PlatformControllerOptions pco = c.platform_controller;
    pco.k_v *= spec.platform_gain_scale;
    pco.k_omega *= spec.platform_gain_scale;
    platform = std::make_unique<PlatformController>(np, pco, vref, n);
  }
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
  if (spec.law == ArmLaw::kMenn && spec.kind == RunKind::kPilot && !mobile) {
    const Menn& net = *ctrl.menn();
    res.v0 = net.V(x0.data() + (x0.size() - ctrl.numSlow())).eval();
  }
  // True motor constants for the measured ||f2 - f2_hat|| (eq. 20).
  std::vector<Motor> true_motors(plant.motors().begin(), plant.motors().begin() + n);
  const Eigen::VectorXd k1_nominal = nominal.torquePerAmpere();
  // The damping the design gives a ([D4], [D5]): K_D plus the robust term's
  // K_z (||Z_hat||_F + z_max) for the MENN law (with its corrected sign).
  const auto design_damping = [&](double weight_norm) {
    return spec.kd +
           (spec.law == ArmLaw::kMenn ? c.controller.kz * (weight_norm + c.controller.z_max) : 0.0);
  };
  const double t_w = 0.5 * c.transient;
  std::vector<std::pair<double, double>> norm_a;  // (t, ||a||) for settled_at
  double sum_e2 = 0.0, sum_u2 = 0.0, sum_ev2 = 0.0;
  long count = 0;
  double last_violation = -1.0;
  double last_t = 0.0;
  double lambda_min = kInf, lambda_max = 0.0;
  res.initial_error = kNaN;
  res.ultimate_error = 0.0;
  res.peak_error = 0.0;
  if (mobile) res.ev_ultimate = 0.0;
  const auto summary = loop.Run(s, x0, c.duration, [&](const ClosedLoopSample& smp) {
    const ArmOutput& o = smp.arm;
    const double na = o.a.norm(), ne = o.e.norm();
    const double nev = mobile ? smp.platform.e_v.norm() : 0.0;
    for (double v : {na, ne, o.weight_norm, nev}) {
      if (!std::isfinite(v)) {
        res.ok = false;
        res.failure = "measured signal not finite at t = " + FormatNumber(smp.t) + " s";
        return false;
      }
    }
    const Eigen::VectorXd q = smp.q.tail(n), qd = smp.nu.tail(n);
    if (std::isnan(res.initial_error)) res.initial_error = na;
    norm_a.emplace_back(smp.t, na);
    sum_e2 += ne * ne;
    sum_ev2 += nev * nev;
    sum_u2 += smp.voltages.head(n).squaredNorm();
    ++count;
    last_t = smp.t;
    res.a_max = std::max(res.a_max, na);
    res.weight_norm_max = std::max(res.weight_norm_max, o.weight_norm);
    res.x1_norm_max = std::max(res.x1_norm_max, o.x1_norm);
    if (na > spec.bound) last_violation = smp.t;
    if (smp.t >= c.transient) {
      res.ultimate_error = std::max(res.ultimate_error, na);
      res.peak_error = std::max(res.peak_error, ne);
      res.weight_norm_ultimate = std::max(res.weight_norm_ultimate, o.weight_norm);
      res.eta_ultimate = std::max(res.eta_ultimate, o.eta.norm());
      if (mobile) res.ev_ultimate = std::max(res.ev_ultimate, nev);
    }
    // ||f2 - f2_hat|| without the derivative-filter part (docs/uub.md).
    const Eigen::VectorXd f2t =
        CurrentLoopMismatch(true_motors, nominal.motors, smp.currents, o.i_ad_rate, qd);
    res.rho2_measured = std::max(res.rho2_measured, f2t.norm());
    const bool pilot_fit = spec.kind == RunKind::kPilot && !mobile;
    if (!pilot_fit && smp.t < t_w) {
      if (keep_series) res.series.push_back({smp.t, na, o.weight_norm, ne});
      return true;
    }
    const Eigen::VectorXd udot = plant.forwardDynamics(*smp.state);
    const Eigen::VectorXd qdd = udot.tail(n);
    Eigen::VectorXd q_d, qd_d, qdd_d;
    ref.Evaluate(smp.t, &q_d, &qd_d, &qdd_d);
    const Eigen::VectorXd adot = (qdd_d - qdd) + co.lambda * (qd_d - qd);
    const Eigen::MatrixXd M0 = nominal.massMatrix(q);
    const Eigen::VectorXd c0a = nominal.coriolisTimes(q, qd, o.a);
    if (smp.t >= t_w) {
      // [D5] with the design's damping: M_a0 adot = -(k_d(t) I + C_a10) a + w.
      const Eigen::VectorXd w =
          ArmLumpedDisturbance(M0, adot, c0a, design_damping(o.weight_norm), o.a);
      const Eigen::LLT<Eigen::MatrixXd> llt(M0);
      const Eigen::VectorXd ev =
          Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M0, Eigen::EigenvaluesOnly).eigenvalues();
      res.arm_tight.Add(smp.t, t_w, c.transient, std::sqrt(o.a.dot(M0 * o.a)),
                        std::sqrt(std::max(0.0, w.dot(llt.solve(w)))), ev.minCoeff(),
                        ev.maxCoeff());
      // The skew-symmetry of dM_a0/dt - 2 C_a10 the bound rests on, along
      // the plant's velocity: |a^T (dM/dt / 2 - C) a| / ||a||^2, which eats
      // that much of the damping in [D13] (docs/control.md, Section 4b).
      const double a2 = o.a.squaredNorm();
      if (a2 > 1e-18) {
        const double h = 1e-6;
        const Eigen::MatrixXd Mdot =
            (nominal.massMatrix(q + h * qd) - nominal.massMatrix(q - h * qd)) / (2 * h);
        const double skew = std::abs(0.5 * o.a.dot(Mdot * o.a) - o.a.dot(c0a));
        res.arm_tight.skew_residual = std::max(res.arm_tight.skew_residual, skew / a2);
      }
      if (mobile) {
        // Eqs. (49), (50), (58) with the design's damping: Mv0 de_v/dt =
        // -K(t) e_v + w_v, K(t) = diag(k_v, k_omega) + (K_z (||Z_hat|| + z_max) + 1) I.
        const PlatformControllerOptions& pc = c.platform_controller;
        const Eigen::Vector2d e_v = smp.platform.e_v;
        Eigen::Vector2d v_d, vd_dot;
        vref.Evaluate(smp.t, &v_d, &vd_dot);
        const Eigen::Vector2d ev_dot = vd_dot - udot.head<2>();
        const double robust = pc.kz * (smp.platform.weight_norm + pc.z_max) + 1.0;
        const Eigen::Vector2d K(pc.k_v + robust, pc.k_omega + robust);
        const Eigen::Vector2d wv = PlatformLumpedDisturbance(Mv0, ev_dot, K, e_v);
        const Eigen::Vector2d ev2 =
            Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(Mv0).eigenvalues();
        res.platform_tight.Add(smp.t, t_w, c.transient, std::sqrt(e_v.dot(Mv0 * e_v)),
                               std::sqrt(std::max(0.0, wv.dot(Mv0.ldlt().solve(wv)))),
                               ev2.minCoeff(), ev2.maxCoeff());
      }
    }
    if (pilot_fit) {
      // Sample of the function the MENN approximates (eq. 10).
      Eigen::VectorXd tau_dist;
      disturbance.Compute(smp.t, &tau_dist);
      res.fit_target.push_back(
          MennTarget(M0, adot, c0a, k1_nominal, smp.currents, tau_dist, o.f1_nominal));
      res.fit_sigma.push_back(o.sigma);
      const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M0).eigenvalues();
      lambda_min = std::min(lambda_min, ev.minCoeff());
      lambda_max = std::max(lambda_max, ev.maxCoeff());
    }
    if (keep_series) res.series.push_back({smp.t, na, o.weight_norm, ne});
    return true;
  });
  res.platform_rate = platform_rate;
  if (!summary.ok) {
    res.ok = false;
    res.failure = summary.message;
  }
  if (lambda_max > 0) res.inertia_condition = std::sqrt(lambda_max / lambda_min);
  if (count > 0) {
    res.rms_error = std::sqrt(sum_e2 / count);
    res.effort_rms = std::sqrt(sum_u2 / count);
    if (mobile) res.ev_rms = std::sqrt(sum_ev2 / count);
  }
  // Entered the bound after the last sample outside it; never if the last
  // sample is outside or the run stopped early.
  const bool complete = res.ok;
  if (complete) {
    if (last_violation < 0) {
      res.entered_at = 0.0;
    } else if (last_violation < last_t) {
      res.entered_at = last_violation + c.record_interval;
    }
    res.settled_at = 0.0;
    for (const auto& [t, v] : norm_a)
      if (v > 2.0 * res.ultimate_error) res.settled_at = t + c.record_interval;
  } else {
    res.ultimate_error = kNaN;
    res.ev_ultimate = kNaN;
  }
  res.t_end = summary.t_end;
  res.steps = summary.statistics.steps;
  res.rhs_evals = summary.statistics.rhs_evals_total();
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return res;
}

// Runs the specs on `jobs` threads; results in spec order.
std::vector<RunResult> RunAll(const std::vector<RunSpec>& specs, const UubConfig& c,
                              const RobotDescription& robot, const NominalArmModel& nominal,
                              const UubRunOptions& o, const std::string& phase) {
  std::vector<RunResult> results(specs.size());
  std::atomic<size_t> next{0};
  std::mutex io;
  auto worker = [&] {
    for (size_t i; (i = next++) < specs.size();) {
      const RunSpec& sp = specs[i];
      const bool series =
          sp.kind == RunKind::kTrial && sp.law == ArmLaw::kMenn && sp.index < c.series_trials;
      try {
        results[i] = RunOne(sp, c, robot, nominal, series);
      } catch (const std::exception& e) {
        results[i].ok = false;
        results[i].failure = e.what();
      }
      if (o.progress) {
        const RunResult& r = results[i];
        std::ostringstream line;
        line << "  [" << phase << " " << i + 1 << "/" << specs.size() << "] " << KindName(sp.kind)
             << " " << sp.index << " " << ArmLawName(sp.law) << " K_D " << FormatNumber(sp.kd)
             << (sp.plantform == Plantform::kMobile ? " (whole robot)" : "")
             << (sp.negative_control.empty() ? "" : " " + sp.negative_control) << ": ultimate |a| "
             << FormatNumber(r.ultimate_error) << ", rms |e| " << FormatNumber(r.rms_error) << ", "
             << FormatNumber(r.wall_s) << " s" << (r.ok ? "" : "  " + r.status());
        std::lock_guard<std::mutex> lock(io);
        o.progress(line.str());
      }
    }
  };
  std::vector<std::thread> threads;
  for (int k = 0; k < std::max(1, o.jobs); ++k) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
  return results;
}

// --- bound constants ----------------------------------------------------------

// q_M: the error-free part of ||x_1|| over the reference, with the bias and
// the context units at their bound (each c_i < 1):
// ||x_1|| <= sqrt(1 + n_h + 2 ||q_d||^2 + 2 ||qdot_d||^2 + ||qddot_d||^2) + c_x ||a||.
double ReferenceBound(const UubConfig& c, int hidden) {
  const ArmReference ref = MakeReference(c);
  double q_m = 0.0;
  const int samples = 2000;
  for (int k = 0; k <= samples; ++k) {
    Eigen::VectorXd q, qd, qdd;
    ref.Evaluate(c.duration * k / samples, &q, &qd, &qdd);
    q_m = std::max(q_m, std::sqrt(1.0 + hidden + 2 * q.squaredNorm() + 2 * qd.squaredNorm() +
                                  qdd.squaredNorm()));
  }
  return q_m;
}

struct Estimate {
  UubConstants constants;
  double fit_residual_max = 0.0, fit_rms = 0.0;
  double z_fit = 0.0;
  long fit_samples = 0;
  std::vector<std::string> pilot_failures;
};

Estimate EstimateConstants(const UubConfig& c, const std::vector<RunResult>& pilots,
                           const NominalArmModel& nominal) {
  Estimate est;
  UubConstants& k = est.constants;
  const int nh = c.controller.menn.hidden;
  const int n = nominal.n();
  k.hidden = nh;
  k.tau_dm = c.disturbance * std::sqrt(static_cast<double>(n));
  k.q_m = ReferenceBound(c, nh);
  // ||x_1 - x_1,ref|| <= ||e|| + ||edot|| <= (1 / lambda + 2) ||a|| in the
  // steady state of the filter a = edot + Lambda e (Lewis et al. 1996).
  k.c_x = 1.0 / c.controller.lambda + 2.0;
  const double eta_m = std::sqrt(c.controller.current.eps2 / c.controller.current.kp);
  k.current_loop_torque = nominal.torquePerAmpere().norm() * eta_m;
  // Fit the output weights of the pilots' network by least squares to the
  // sampled g: the best W for the (random) V_0 shows what accuracy the
  // network can reach on the set the pilots visited.
  Eigen::MatrixXd StS = Eigen::MatrixXd::Zero(nh + 1, nh + 1);
  Eigen::MatrixXd StG = Eigen::MatrixXd::Zero(nh + 1, n);
  double a_max = 0.0, kappa = 1.0;
  Eigen::MatrixXd v0;
  for (const RunResult& p : pilots) {
    if (!p.ok) {
      est.pilot_failures.push_back(p.status());
      continue;
    }
    a_max = std::max(a_max, p.a_max);
    kappa = std::max(kappa, p.inertia_condition);
    if (v0.size() == 0) v0 = p.v0;
    for (size_t i = 0; i < p.fit_sigma.size(); ++i) {
      StS += p.fit_sigma[i] * p.fit_sigma[i].transpose();
      StG += p.fit_sigma[i] * p.fit_target[i].transpose();
      ++est.fit_samples;
    }
  }
  if (est.fit_samples == 0) {
    throw InputError(
        "uub: every pilot trial failed (" +
        (est.pilot_failures.empty() ? std::string("no samples") : est.pilot_failures.front()) +
        "); the bound constants cannot be estimated");
  }
  // A ridge of 1e-8 of the mean diagonal keeps the normal equations regular.
  const double ridge = 1e-8 * StS.trace() / (nh + 1);
  const Eigen::MatrixXd W =
      (StS + ridge * Eigen::MatrixXd::Identity(nh + 1, nh + 1)).ldlt().solve(StG);
  double sum2 = 0.0;
  for (const RunResult& p : pilots) {
    for (size_t i = 0; i < p.fit_sigma.size(); ++i) {
      const double r = (p.fit_target[i] - W.transpose() * p.fit_sigma[i]).norm();
      est.fit_residual_max = std::max(est.fit_residual_max, r);
      sum2 += r * r;
    }
  }
  est.fit_rms = std::sqrt(sum2 / est.fit_samples);
  est.z_fit = std::sqrt(W.squaredNorm() + v0.squaredNorm());
  k.inertia_condition = kappa;
  k.estimated.push_back("inertia_condition");
  if (c.epsilon_n) {
    k.epsilon_n = *c.epsilon_n;
  } else {
    k.epsilon_n = c.margin * est.fit_residual_max;
    k.estimated.push_back("epsilon_n");
  }
  if (c.z_m) {
    k.z_m = *c.z_m;
  } else {
    k.z_m = c.margin * est.z_fit;
    k.estimated.push_back("z_m");
  }
  if (c.r_x) {
    k.r_x = *c.r_x;
  } else {
    // The ball the pilots validated: ||x_1|| <= q_M + c_x max ||a||.
    k.r_x = k.q_m + k.c_x * a_max;
    k.estimated.push_back("r_x");
  }
  return est;
}

nlohmann::ordered_json BoundsJson(const UubConstants& k, const UubBounds& b) {
  nlohmann::ordered_json j;
  j["constants"] = {{"epsilon_n", k.epsilon_n},
                    {"tau_dm", k.tau_dm},
                    {"z_m", k.z_m},
                    {"q_m", k.q_m},
                    {"c_x", k.c_x},
                    {"r_x", k.r_x},
                    {"hidden", k.hidden},
                    {"current_loop_torque", k.current_loop_torque},
                    {"inertia_condition", k.inertia_condition},
                    {"estimated", k.estimated}};
  auto num = [](double v) -> nlohmann::ordered_json {
    if (std::isfinite(v)) return v;
    return nullptr;
  };
  j["C0"] = b.c0;
  j["C1"] = b.c1;
  j["C2"] = b.c2;
  j["kd_min"] = num(b.kd_min);
  j["initial_ball"] = b.initial_ball;
  j["initial_ball_corrected"] = b.initial_ball_corrected;
  j["bound_a"] = num(b.bound_a);
  j["bound_z_tilde"] = num(b.bound_z);
  j["kd_sufficient"] = b.kd_sufficient;
  j["kz_sufficient"] = b.kz_sufficient;
  j["warnings"] = b.warnings;
  return j;
}

nlohmann::ordered_json Finite(double v) {
  if (std::isfinite(v)) return v;
  return nullptr;
}

// --- the tight bound (docs/control.md, Section 4b) ------------------------------

const std::vector<std::string>& NegativeControlNames() {
  static const std::vector<std::string> names = {"adaptation_off", "robust_sign_as_printed",
                                                 "kd_hundredth", "disturbance_beyond_bound",
                                                 "platform_gains_hundredth"};
  return names;
}

// The control of the platform controller's bound (the whole robot's runs);
// the others break the fixed-base arm.
bool IsPlatformControl(const std::string& name) { return name == "platform_gains_hundredth"; }

std::string NegativeControlDescription(const std::string& name) {
  if (name == "adaptation_off")
    return "the tuning laws (39)-(40) off (weights stay at W = 0) with the largest payload";
  if (name == "robust_sign_as_printed")
    return "the robust term with the sign printed in eq. (15) (+gamma_1: anti-damping)";
  if (name == "kd_hundredth") return "K_D a hundred times smaller than designed";
  if (name == "disturbance_beyond_bound")
    return "joint disturbances 20 times the assumed amplitude (plant.disturbance), beyond the "
           "disturbance bound W_bar";
  if (name == "platform_gains_hundredth")
    return "the platform controller's K (k_v, k_omega of eq. 49) a hundred times smaller than "
           "designed, judged against the platform's bound";
  return "?";
}

// Breaks the run as the negative control `name` says.
void ApplyNegativeControl(const std::string& name, const UubConfig& c, RunSpec* s) {
  if (name == "adaptation_off") {
    s->adaptation = false;
    s->payload = c.payload_max;
  } else if (name == "robust_sign_as_printed") {
    s->robust_sign_as_printed = true;
  } else if (name == "kd_hundredth") {
    s->kd = c.controller.kd / 100.0;
  } else if (name == "disturbance_beyond_bound") {
    s->disturbance_scale = 20.0;
  } else if (name == "platform_gains_hundredth") {
    s->platform_gain_scale = 0.01;
  } else {
    throw InputError("uub: unknown negative control '" + name + "'");
  }
}

// One subsystem's tight bound, premises and verdict.
struct TightSubsystem {
  std::string name;
  double disturbance_bound = kNaN;  // W_bar = margin * the pilots' sup ||w||_{M^-1}
  int pilots_completed = 0;
  std::vector<double> rate, bound, error, tightness;  // per trial (NaN if incomplete)
  UubTheoremResult result;
  int passed = 0;
  int beyond_disturbance_bound = 0;  // trials whose sup ||w|| exceeded W_bar
  double tightness_median = kNaN, tightness_min = kNaN, tightness_max = kNaN;
};

double Median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

// The arm's rate is the design's damping over sup lambda_max(M_a0) of the
// trial; the platform's, lambda_min(Mv0^-1/2 K_min Mv0^-1/2) of the run.
TightSubsystem EvaluateTight(const std::string& name, const std::vector<RunResult>& pilots,
                             const std::vector<RunResult>& trials, const UubConfig& c,
                             double arm_damping, bool platform) {
  TightSubsystem t;
  t.name = name;
  const auto measure = [&](const RunResult& r) -> const TightMeasure& {
    return platform ? r.platform_tight : r.arm_tight;
  };
  double w_pilots = 0.0;
  for (const RunResult& p : pilots) {
    if (!p.ok) continue;
    ++t.pilots_completed;
    w_pilots = std::max(w_pilots, measure(p).w_sup);
  }
  if (t.pilots_completed > 0) t.disturbance_bound = c.margin * w_pilots;
  const double elapsed = c.transient - 0.5 * c.transient;
  double rate_min = kInf, lambda_min = kInf, skew_max = 0.0;
  std::vector<UubTrialOutcome> outcomes;
  for (const RunResult& r : trials) {
    const TightMeasure& m = measure(r);
    const bool ok = r.ok && std::isfinite(m.nu_tw);
    double rate = kNaN, bound = kNaN, error = kNaN;
    if (ok) {
      // A skew residual s ||a||^2 takes s from the damping ([D13]).
      rate = platform ? r.platform_rate : (arm_damping - m.skew_residual) / m.lambda_max_sup;
      rate_min = std::min(rate_min, rate);
      lambda_min = std::min(lambda_min, m.lambda_min_inf);
      skew_max = std::max(skew_max, m.skew_residual);
      error = m.nu_ultimate;
      t.beyond_disturbance_bound += m.w_sup > t.disturbance_bound;
      if (std::isfinite(t.disturbance_bound))
        bound = TightUltimateBound(rate, t.disturbance_bound, m.nu_tw, elapsed);
    }
    t.rate.push_back(rate);
    t.bound.push_back(bound);
    t.error.push_back(error);
    t.tightness.push_back(error / bound);
    outcomes.push_back({ok, error, 0.0, std::isfinite(bound) ? bound : kInf});
  }
  std::vector<UubPremise> premises = {
      {"pilots", "pilot runs completed, for the disturbance bound W_bar", 1.0,
       double(t.pilots_completed), true},
      {"damping", "the design's damping rate in the energy metric (> 0) [1/s]", 1e-12, rate_min,
       true},
      {"inertia", "M positive definite along the trials (smallest eigenvalue)", 1e-12, lambda_min,
       true}};
  if (!platform) {
    premises.push_back({"skew_symmetry",
                        "dM_a0/dt - 2 C_a10 skew-symmetric along the trials: the largest "
                        "|a^T (dM/dt / 2 - C) a| / ||a||^2 at most 1 % of the damping "
                        "K_D + K_z z_max [N m s/rad]",
                        0.01 * arm_damping, skew_max, false});
  }
  if (trials.empty()) premises[1].actual = premises[2].actual = kNaN;
  t.result = EvaluateUubTheorem(premises, outcomes, kInf, kInf);
  t.passed = t.result.verdict == UubVerdict::kNotApplicable ? 0 : t.result.inside;
  t.tightness_median = Median(t.tightness);
  for (double v : t.tightness) {
    if (!std::isfinite(v)) continue;
    t.tightness_min = std::isnan(t.tightness_min) ? v : std::min(t.tightness_min, v);
    t.tightness_max = std::isnan(t.tightness_max) ? v : std::max(t.tightness_max, v);
  }
  return t;
}

nlohmann::ordered_json PremisesJson(const std::vector<UubPremise>& ps) {
  nlohmann::ordered_json premises = nlohmann::ordered_json::object();
  for (const UubPremise& p : ps) {
    premises[p.name] = {{"description", p.description},
                        {"required", p.required},
                        {"actual", p.actual},
                        {"relation", p.at_least ? ">=" : "<="},
                        {"holds", p.evaluable() ? nlohmann::ordered_json(p.holds())
                                                : nlohmann::ordered_json("not_evaluable")}};
    if (!std::isfinite(p.required)) premises[p.name]["required"] = nullptr;
    if (!std::isfinite(p.actual)) premises[p.name]["actual"] = nullptr;
  }
  return premises;
}

// --- command ------------------------------------------------------------------

struct UubArgs {
  RobotFiles files;
  std::string config;
  std::string out = "runs/uub";
  bool out_given = false;
  bool force = false;
  bool no_plots = false;
  bool quiet = false;
  int jobs = 1;
  int trials = -1;
};

}  // namespace

std::string UubNominalSource(const UubConfig& c) {
  if (c.nominal_model == "robot") return "robot";
  return c.nominal_model == "identified" ? DataDirectory() + "/models/rv-m1-identified.yaml"
                                         : c.nominal_model;
}

NominalArmModel LoadUubNominalModel(const UubConfig& c, const RobotDescription& robot) {
  const std::string source = UubNominalSource(c);
  return source == "robot" ? MakeNominalArmModel(robot, 0.0) : LoadNominalArmModel(source, robot);
}

void CheckUubConfig(const UubConfig& c, const RobotDescription& robot,
                    const NominalArmModel& nominal) {
  c.Validate();
  // A fixed-base arm has the arm subsystem only.
  for (const std::string& sub : c.subsystems) {
    if (!robot.has_platform && sub != "arm_fixed_base") {
      RequirePlatform(robot, "uub (subsystem " + sub + ")");
    }
  }
  const int n = nominal.n();
  auto sized = [&](const std::vector<double>& v, const char* name, bool optional) {
    if ((optional && v.empty()) || static_cast<int>(v.size()) == n) return;
    throw InputError("uub configuration: reference." + std::string(name) + " has " +
                     std::to_string(v.size()) + " values, the arm of robot '" + robot.name +
                     "' has " + std::to_string(n) + " joints");
  };
  sized(c.reference_start, "start", false);
  sized(c.reference_goal, "goal", false);
  sized(c.sine_amplitude, "sine_amplitude", true);
}

bool UubResult::failed() const {
  return theorem.verdict == UubVerdict::kViolated || theorem.verdict == UubVerdict::kInconclusive ||
         tight_violated;
}

UubResult RunUub(const UubConfig& c, const RobotDescription& robot, const NominalArmModel& nominal,
                 const UubRunOptions& o) {
  CheckUubConfig(c, robot, nominal);
  if (o.jobs < 1) throw InputError("uub: jobs = " + std::to_string(o.jobs) + ", expected >= 1");
  const auto start = std::chrono::steady_clock::now();
  const int n = nominal.n();
  std::vector<ArmLaw> baselines;
  for (const std::string& b : c.baselines) baselines.push_back(ParseArmLaw(b));
  UubResult out;

  // Phase 1: pilot trials, for the constants of the bound.
  std::vector<RunSpec> pilots;
  for (int i = 0; i < c.pilot_trials; ++i) {
    RunSpec s;
    s.kind = RunKind::kPilot;
    s.index = i;
    s.kd = c.controller.kd;
    s.initial_error = c.pilot_initial_error;
    pilots.push_back(s);
  }
  auto t_phase = std::chrono::steady_clock::now();
  const std::vector<RunResult> pilot_results = RunAll(pilots, c, robot, nominal, o, "pilot");
  const double pilot_wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_phase).count();
  const Estimate est = EstimateConstants(c, pilot_results, nominal);
  const UubConstants& K = est.constants;
  const double k_emod = c.controller.menn.e_modification;
  const UubBounds bounds = ComputeUubBounds(K, c.controller.kd, c.controller.kz, k_emod);
  std::vector<std::string> warnings = bounds.warnings;
  if (c.controller.z_max < K.z_m) {
    warnings.push_back("controller z_max = " + FormatNumber(c.controller.z_max) +
                       " is below the estimated Z_M = " + FormatNumber(K.z_m) +
                       ": the robust term of eq. (38) is sized for smaller ideal weights");
  }
  if (c.initial_error_scale > 1.0) {
    warnings.push_back("initial_error.scale = " + FormatNumber(c.initial_error_scale) +
                       " > 1: initial errors outside the admissible ball (eq. 36), where the "
                       "theorem does not apply");
  }
  const double ball = std::max(0.0, bounds.initial_ball);

  // Phase 2: the trials (MENN), then the baselines on the same draws, then the sweep.
  std::vector<RunSpec> trials, base_runs, sweep_runs;
  for (int i = 0; i < c.trials; ++i) {
    const Draw d = MakeDraw(c, robot, n, 0, i);
    RunSpec s;
    s.index = i;
    s.kd = c.controller.kd;
    s.initial_error = c.initial_error_scale * ball * d.error_radius_fraction;
    s.bound = bounds.bound_a;
    trials.push_back(s);
    for (ArmLaw law : baselines) {
      RunSpec b = s;
      b.law = law;
      b.bound = kInf;
      base_runs.push_back(b);
    }
  }
  std::vector<UubBounds> sweep_bounds;
  for (double kd : c.kd_sweep) {
    sweep_bounds.push_back(ComputeUubBounds(K, kd, c.controller.kz, k_emod));
    for (int i = 0; i < std::min(c.kd_sweep_trials, c.trials); ++i) {
      RunSpec s = trials[i];
      s.kind = RunKind::kSweep;
      s.kd = kd;
      s.bound = sweep_bounds.back().bound_a;
      sweep_runs.push_back(s);
    }
  }
  t_phase = std::chrono::steady_clock::now();
  const std::vector<RunResult> trial_results = RunAll(trials, c, robot, nominal, o, "trials");
  const double trial_wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_phase).count();
  t_phase = std::chrono::steady_clock::now();
  const std::vector<RunResult> base_results = RunAll(base_runs, c, robot, nominal, o, "baselines");
  const double base_wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_phase).count();
  t_phase = std::chrono::steady_clock::now();
  const std::vector<RunResult> sweep_results = RunAll(sweep_runs, c, robot, nominal, o, "kd_sweep");
  const double sweep_wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_phase).count();

  // Phase 3: the whole robot (pilots, then trials): the arm on the moving
  // platform and the platform controller, each against its tight bound.
  const bool want_mobile = std::count(c.subsystems.begin(), c.subsystems.end(), "arm_on_platform") +
                               std::count(c.subsystems.begin(), c.subsystems.end(), "platform") >
                           0;
  std::vector<RunSpec> mobile_pilots, mobile_trials;
  if (want_mobile) {
    for (const RunSpec& p : pilots) {
      RunSpec m = p;
      m.plantform = Plantform::kMobile;
      mobile_pilots.push_back(m);
    }
    for (int i = 0; i < c.trials; ++i) {
      const Draw d = MakeDraw(c, robot, n, 2, i);
      RunSpec m;
      m.plantform = Plantform::kMobile;
      m.index = i;
      m.kd = c.controller.kd;
      m.initial_error = c.initial_error_scale * ball * d.error_radius_fraction;
      m.bound = bounds.bound_a;
      mobile_trials.push_back(m);
    }
  }
  t_phase = std::chrono::steady_clock::now();
  const std::vector<RunResult> mobile_pilot_results =
      RunAll(mobile_pilots, c, robot, nominal, o, "whole-robot pilots");
  const std::vector<RunResult> mobile_results =
      RunAll(mobile_trials, c, robot, nominal, o, "whole-robot trials");
  const double mobile_wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_phase).count();

  // Phase 4: the negative controls, on the first trials' plants.
  std::vector<RunSpec> negative_runs;
  for (const std::string& name : c.negative_controls) {
    for (int i = 0; i < std::min(c.negative_control_trials, c.trials); ++i) {
      RunSpec s = IsPlatformControl(name) ? mobile_trials[i] : trials[i];
      s.kind = RunKind::kNegative;
      s.negative_control = name;
      s.bound = kInf;
      ApplyNegativeControl(name, c, &s);
      negative_runs.push_back(s);
    }
  }
  t_phase = std::chrono::steady_clock::now();
  const std::vector<RunResult> negative_results =
      RunAll(negative_runs, c, robot, nominal, o, "negative controls");
  const double negative_wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_phase).count();

  // --- the tight bound of every subsystem (docs/control.md, Section 4b) ---
  const double arm_damping = c.controller.kd + c.controller.kz * c.controller.z_max;
  const TightSubsystem arm_fixed =
      EvaluateTight("arm_fixed_base", pilot_results, trial_results, c, arm_damping, false);
  std::vector<TightSubsystem> subsystems = {arm_fixed};
  if (want_mobile) {
    for (const char* name : {"arm_on_platform", "platform"}) {
      if (std::count(c.subsystems.begin(), c.subsystems.end(), name) == 0) continue;
      subsystems.push_back(EvaluateTight(name, mobile_pilot_results, mobile_results, c, arm_damping,
                                         std::string(name) == "platform"));
    }
  }
  // A negative control is judged against the design's bound: the disturbance
  // bound of the design's pilots and the design's damping.
  std::vector<TightSubsystem> negatives;
  for (size_t k = 0; k < c.negative_controls.size(); ++k) {
    const int per = std::min(c.negative_control_trials, c.trials);
    const std::vector<RunResult> rs(negative_results.begin() + k * per,
                                    negative_results.begin() + (k + 1) * per);
    const bool platform = IsPlatformControl(c.negative_controls[k]);
    negatives.push_back(EvaluateTight(c.negative_controls[k],
                                      platform ? mobile_pilot_results : pilot_results, rs, c,
                                      arm_damping, platform));
  }

  // --- the theorem's verdict from its premises ---
  const double weight_bound = K.z_m + bounds.bound_z;  // ||Z_hat|| <= Z_M + ||Z_tilde||
  // The premises measured on the trials: rho_2 >= ||f2_tilde|| (eq. 41),
  // ||x_1|| <= r_x (the approximation ball), ||a(0)|| in the ball (eq. 36).
  double rho2_max = 0.0, x1_max = 0.0, initial_max = 0.0;
  int rho2_exceeded = 0, x1_outside = 0;
  std::vector<UubTrialOutcome> outcomes;
  for (const RunResult& r : trial_results) {
    outcomes.push_back({r.ok, r.ultimate_error, r.weight_norm_ultimate});
    initial_max = std::max(initial_max, r.initial_error);
    if (!r.ok) continue;
    rho2_max = std::max(rho2_max, r.rho2_measured);
    x1_max = std::max(x1_max, r.x1_norm_max);
    rho2_exceeded += r.rho2_measured > c.controller.current.rho2;
    x1_outside += r.x1_norm_max > K.r_x;
  }
  const UubTheoremResult theorem_result = EvaluateUubTheorem(
      {{"kd", "K_D >= K_D,min (eq. 37)", bounds.kd_min, c.controller.kd, true},
       {"kz", "K_z >= C_2 (eq. 38)", bounds.c2, c.controller.kz, true},
       {"z_max", "z_max >= Z_M, the ideal weights' bound (eq. 38)", K.z_m, c.controller.z_max,
        true},
       {"rho2", "rho_2 >= the measured ||f2 - f2_hat|| (eq. 41)", rho2_max,
        c.controller.current.rho2, true},
       {"x1_ball", "||x_1|| <= r_x, where the MENN approximates (measured maximum)", K.r_x, x1_max,
        false},
       {"initial_ball", "||a(0)|| inside the admissible ball (eq. 36, largest trial)", ball,
        initial_max, false}},
      outcomes, bounds.bound_a, weight_bound);
  const bool applicable = theorem_result.verdict != UubVerdict::kNotApplicable;
  const auto inside = [&](const RunResult& r, double bound_a) {
    return InsideUubBounds({r.ok, r.ultimate_error, r.weight_norm_ultimate}, bound_a, weight_bound);
  };

  // --- outputs ---
  CsvTable& csv = out.trials;
  csv.columns = {
      "trial",          "subsystem",    "controller",    "status",          "payload",
      "mismatch",       "disturbance",  "initial_error", "in_ball",         "bound",
      "ultimate_error", "entered_at",   "settled_at",    "weight_norm_max", "weight_bound",
      "rms_error",      "peak_error",   "effort_rms",    "eta_ultimate",    "rho2_measured",
      "x1_norm_max",    "inside_bound", "pass",          "tight_error",     "tight_bound",
      "tight_pass",     "w_sup",        "w_bound",       "steps",           "rhs_evals"};
  nlohmann::ordered_json per_trial = nlohmann::ordered_json::array();
  int n_pass = 0, n_fail = 0, n_numerical = 0;
  std::vector<std::string> trial_warnings;
  // theorem: the row is the fixed-base MENN's (the paper's bound applies);
  // tight: that subsystem's tight bound of this trial (nullptr: none).
  auto write_row = [&](const RunSpec& s, const RunResult& r, const std::string& subsystem,
                       bool theorem, const TightSubsystem* tight, size_t k) {
    const bool in_ball = r.initial_error < ball;
    const bool platform_row = subsystem == "platform";
    const std::string status = r.ok ? "ok" : "failed";
    const TightMeasure& m = platform_row ? r.platform_tight : r.arm_tight;
    const double tight_pass = tight && tight->result.verdict != UubVerdict::kNotApplicable && r.ok
                                  ? (tight->error[k] <= tight->bound[k] ? 1.0 : 0.0)
                                  : kNaN;
    csv.rowText({std::to_string(s.index), subsystem,
                 platform_row ? std::string("platform_menn") : ArmLawName(s.law), status},
                {r.payload, r.mismatch, r.disturbance, platform_row ? kNaN : r.initial_error,
                 platform_row ? kNaN : (in_ball ? 1.0 : 0.0), theorem ? bounds.bound_a : kNaN,
                 platform_row ? r.ev_ultimate : r.ultimate_error, theorem ? r.entered_at : kNaN,
                 platform_row ? kNaN : r.settled_at, platform_row ? kNaN : r.weight_norm_max,
                 theorem ? weight_bound : kNaN, platform_row ? r.ev_rms : r.rms_error,
                 platform_row ? kNaN : r.peak_error, platform_row ? kNaN : r.effort_rms,
                 platform_row ? kNaN : r.eta_ultimate, platform_row ? kNaN : r.rho2_measured,
                 platform_row ? kNaN : r.x1_norm_max,
                 theorem ? (inside(r, bounds.bound_a) ? 1.0 : 0.0) : kNaN,
                 // Passed only against a bound whose premises hold.
                 theorem && applicable ? (inside(r, bounds.bound_a) ? 1.0 : 0.0) : kNaN,
                 tight ? tight->error[k] : kNaN, tight ? tight->bound[k] : kNaN, tight_pass,
                 tight ? m.w_sup : kNaN, tight ? tight->disturbance_bound : kNaN,
                 static_cast<double>(r.steps), static_cast<double>(r.rhs_evals)});
  };
  for (size_t i = 0; i < trials.size(); ++i) {
    const RunResult& r = trial_results[i];
    write_row(trials[i], r, "arm_fixed_base", true, &arm_fixed, i);
    const bool ok = inside(r, bounds.bound_a);
    if (applicable) (ok ? n_pass : n_fail)++;
    if (!r.ok) ++n_numerical;
    if (r.ok && !(r.initial_error < ball)) {
      trial_warnings.push_back("trial " + std::to_string(i) + ": initial error " +
                               FormatNumber(r.initial_error) + " outside the admissible ball " +
                               FormatNumber(ball) + " (eq. 36): the theorem does not apply");
    }
    per_trial.push_back({{"trial", i},
                         {"status", r.status()},
                         {"bound", Finite(bounds.bound_a)},
                         {"ultimate_error", Finite(r.ultimate_error)},
                         {"entered_at", Finite(r.entered_at)},
                         {"settled_at", Finite(r.settled_at)},
                         {"weight_norm_max", r.weight_norm_max},
                         {"initial_error", Finite(r.initial_error)},
                         {"inside_bound", ok},
                         {"pass", applicable ? nlohmann::ordered_json(ok) : nullptr},
                         {"tight_error", Finite(arm_fixed.error[i])},
                         {"tight_bound", Finite(arm_fixed.bound[i])}});
  }
  for (size_t i = 0; i < base_runs.size(); ++i)
    write_row(base_runs[i], base_results[i], "arm_fixed_base", false, nullptr, 0);
  for (const TightSubsystem& t : subsystems) {
    if (t.name == "arm_fixed_base") continue;
    for (size_t i = 0; i < mobile_trials.size(); ++i) {
      write_row(mobile_trials[i], mobile_results[i], t.name, false, &t, i);
      if (!mobile_results[i].ok) ++n_numerical;
    }
  }

  // The negative controls, one row per run.
  CsvTable& negative_csv = out.negative_controls_table;
  negative_csv.columns = {"negative_control", "trial",       "status",     "payload", "kd",
                          "tight_error",      "tight_bound", "tight_pass", "w_sup",   "w_bound",
                          "ultimate_error",   "rms_error"};
  nlohmann::ordered_json negative_json = nlohmann::ordered_json::array();
  int negatives_detected = 0;
  for (size_t k = 0; k < negatives.size(); ++k) {
    const TightSubsystem& t = negatives[k];
    const int per = std::min(c.negative_control_trials, c.trials);
    for (int i = 0; i < per; ++i) {
      const RunSpec& sp = negative_runs[k * per + i];
      const RunResult& r = negative_results[k * per + i];
      negative_csv.rowText(
          {t.name, std::to_string(sp.index), r.ok ? "ok" : "failed"},
          {r.payload, sp.kd, t.error[i], t.bound[i],
           r.ok ? (t.error[i] <= t.bound[i] ? 1.0 : 0.0) : kNaN,
           IsPlatformControl(t.name) ? r.platform_tight.w_sup : r.arm_tight.w_sup,
           t.disturbance_bound, IsPlatformControl(t.name) ? r.ev_ultimate : r.ultimate_error,
           IsPlatformControl(t.name) ? r.ev_rms : r.rms_error});
    }
    const bool detected = t.result.verdict == UubVerdict::kViolated;
    negatives_detected += detected;
    nlohmann::ordered_json entry = {{"name", t.name},
                                    {"description", NegativeControlDescription(t.name)},
                                    {"verdict", ToString(t.result.verdict)},
                                    {"trials", t.result.trials},
                                    {"trials_violating", t.result.outside},
                                    {"trials_incomplete", t.result.incomplete},
                                    {"error_over_bound_median", Finite(t.tightness_median)},
                                    {"error_over_bound_max", Finite(t.tightness_max)},
                                    {"detected", detected}};
    if (!t.result.failed_premises.empty()) entry["failed_premises"] = t.result.failed_premises;
    negative_json.push_back(entry);
    if (!detected) {
      warnings.push_back("negative control '" + t.name + "' (" +
                         NegativeControlDescription(t.name) + ") was not found violated (verdict " +
                         ToString(t.result.verdict) + ", largest error / bound " +
                         FormatNumber(t.tightness_max, 3) +
                         "): the verification cannot tell this broken loop from the design");
    }
  }

  // Series of ||a(t)|| for the plots.
  CsvTable& series = out.series;
  series.columns = {"trial", "t", "norm_a", "weight_norm", "norm_e"};
  for (size_t i = 0; i < trials.size(); ++i)
    for (const auto& row : trial_results[i].series)
      series.row({static_cast<double>(i), row[0], row[1], row[2], row[3]});

  // K_D sweep.
  CsvTable& sweep = out.kd_sweep;
  sweep.columns = {"kd",   "bound", "ultimate_error_max", "ultimate_error_mean", "rms_error_mean",
                   "runs", "failed"};
  nlohmann::ordered_json sweep_json = nlohmann::ordered_json::array();
  const int per_kd = std::min(c.kd_sweep_trials, c.trials);
  for (size_t g = 0; g < c.kd_sweep.size(); ++g) {
    double mx = 0.0, sum = 0.0, rms = 0.0;
    int ok = 0, failed = 0;
    for (int i = 0; i < per_kd; ++i) {
      const RunResult& r = sweep_results[g * per_kd + i];
      if (!r.ok) {
        ++failed;
        continue;
      }
      mx = std::max(mx, r.ultimate_error);
      sum += r.ultimate_error;
      rms += r.rms_error;
      ++ok;
    }
    const double mean = ok ? sum / ok : kNaN;
    sweep.row({c.kd_sweep[g], sweep_bounds[g].bound_a, ok ? mx : kNaN, mean, ok ? rms / ok : kNaN,
               static_cast<double>(ok + failed), static_cast<double>(failed)});
    sweep_json.push_back({{"kd", c.kd_sweep[g]},
                          {"bound", Finite(sweep_bounds[g].bound_a)},
                          {"ultimate_error_max", Finite(ok ? mx : kNaN)},
                          {"ultimate_error_mean", Finite(mean)},
                          {"failed", failed}});
  }

  // Controllers side by side, on the same trials.
  auto stats = [&](const std::vector<const RunResult*>& rs) {
    double rms = 0, peak = 0, effort = 0, worst_rms = 0;
    int ok = 0;
    for (const RunResult* r : rs) {
      if (!r->ok) continue;
      rms += r->rms_error;
      peak += r->peak_error;
      effort += r->effort_rms;
      worst_rms = std::max(worst_rms, r->rms_error);
      ++ok;
    }
    return nlohmann::ordered_json{{"runs", rs.size()},
                                  {"completed", ok},
                                  {"tracking_rms_mean", Finite(ok ? rms / ok : kNaN)},
                                  {"tracking_rms_worst", Finite(ok ? worst_rms : kNaN)},
                                  {"peak_error_ultimate_mean", Finite(ok ? peak / ok : kNaN)},
                                  {"effort_rms_mean", Finite(ok ? effort / ok : kNaN)}};
  };
  nlohmann::ordered_json controllers;
  {
    std::vector<const RunResult*> rs;
    for (const RunResult& r : trial_results) rs.push_back(&r);
    controllers["menn"] = stats(rs);
  }
  for (size_t b = 0; b < baselines.size(); ++b) {
    std::vector<const RunResult*> rs;
    for (size_t i = b; i < base_results.size(); i += baselines.size())
      rs.push_back(&base_results[i]);
    controllers[ArmLawName(baselines[b])] = stats(rs);
  }
  // Worst-case comparison the issue asks for: the trials with the largest
  // payload (>= 1 kg) under the full mismatch.
  nlohmann::ordered_json comparison;
  for (size_t b = 0; b < baselines.size(); ++b) {
    double menn = 0, base = 0;
    int count = 0;
    for (size_t i = 0; i < trials.size(); ++i) {
      const RunResult& m = trial_results[i];
      const RunResult& r = base_results[i * baselines.size() + b];
      if (!m.ok || !r.ok || m.payload < 1.0) continue;
      menn += m.rms_error;
      base += r.rms_error;
      ++count;
    }
    comparison[ArmLawName(baselines[b])] = {
        {"trials_with_payload_at_least_1kg", count},
        {"menn_rms_over_baseline_rms", Finite(count ? menn / base : kNaN)}};
  }

  if (rho2_exceeded > 0) {
    warnings.push_back("measured ||f2 - f2_hat|| reaches " + FormatNumber(rho2_max) +
                       " V > rho_2 = " + FormatNumber(c.controller.current.rho2) +
                       " V (eq. 41) in " + std::to_string(rho2_exceeded) + " trial(s)");
  }
  if (x1_outside > 0) {
    warnings.push_back("||x_1|| reaches " + FormatNumber(x1_max) +
                       " > r_x = " + FormatNumber(K.r_x) + " in " + std::to_string(x1_outside) +
                       " trial(s): outside the approximation ball");
  }
  nlohmann::ordered_json assumptions = {
      {"rho2",
       {{"value", c.controller.current.rho2},
        {"measured_max", rho2_max},
        {"trials_exceeding", rho2_exceeded}}},
      {"r_x", {{"value", K.r_x}, {"x1_norm_max", x1_max}, {"trials_outside", x1_outside}}}};
  nlohmann::ordered_json subsystems_json = nlohmann::ordered_json::object();
  bool tight_violated = false;
  for (const TightSubsystem& t : subsystems) {
    tight_violated |=
        t.result.verdict == UubVerdict::kViolated || t.result.verdict == UubVerdict::kInconclusive;
    subsystems_json[t.name] = {
        {"trials", t.result.trials},
        {"tight_passed", t.result.verdict == UubVerdict::kNotApplicable
                             ? nlohmann::ordered_json(nullptr)
                             : nlohmann::ordered_json(t.passed)},
        {"tight_violated", t.result.outside},
        {"trials_incomplete", t.result.incomplete},
        {"tightness_median", Finite(t.tightness_median)},
        {"tightness_min", Finite(t.tightness_min)},
        {"tightness_max", Finite(t.tightness_max)},
        {"verdict", ToString(t.result.verdict)},
        {"failed_premises", t.result.failed_premises},
        {"disturbance_bound", Finite(t.disturbance_bound)},
        {"trials_beyond_disturbance_bound", t.beyond_disturbance_bound},
        {"pilots_completed", t.pilots_completed},
        {"premises", PremisesJson(t.result.premises)},
        {"bound",
         "sup_{t >= transient} ||x||_M <= nu(t_w) exp(-rate (transient - t_w)) + "
         "disturbance_bound / rate, t_w = transient / 2 (docs/control.md, [D13])"}};
  }
  for (const TightSubsystem& t : subsystems) {
    if (t.result.verdict == UubVerdict::kNotApplicable) {
      std::string why;
      for (const std::string& f : t.result.failed_premises) why += (why.empty() ? "" : "; ") + f;
      warnings.push_back(t.name + ": the tight bound does not apply (" + why + ")");
    }
    if (t.beyond_disturbance_bound == 0) continue;
    // The estimate W_bar is what these trials test.
    warnings.push_back(t.name +
                       ": the lumped disturbance ||w||_{M^-1} exceeded its bound W_bar = " +
                       FormatNumber(t.disturbance_bound, 4) + " (estimated on the pilots) in " +
                       std::to_string(t.beyond_disturbance_bound) + " of " +
                       std::to_string(t.result.trials) + " trials");
  }
  nlohmann::ordered_json& bounds_file = out.bounds_json;
  bounds_file = BoundsJson(K, bounds);
  bounds_file["weight_norm_bound"] = Finite(weight_bound);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  nlohmann::ordered_json& summary = out.summary;
  summary["study"] = "uub";
  summary["complete"] = true;
  summary["trials"] = c.trials;
  const nlohmann::ordered_json premises = PremisesJson(theorem_result.premises);
  summary["theorem"] = {{"verdict", ToString(theorem_result.verdict)},
                        {"failed_premises", theorem_result.failed_premises},
                        {"trials_inside_bound", theorem_result.inside},
                        {"trials_outside_bound", theorem_result.outside},
                        {"trials_incomplete", theorem_result.incomplete},
                        {"premises", premises}};
  // Counted only when the theorem applies: against a bound whose premises
  // fail, a trial inside it proves nothing.
  summary["passed"] = applicable ? nlohmann::ordered_json(n_pass) : nullptr;
  summary["failed"] = applicable ? nlohmann::ordered_json(n_fail) : nullptr;
  summary["numerical_failures"] = n_numerical;
  double worst = 0.0;
  for (const RunResult& r : trial_results)
    if (r.ok) worst = std::max(worst, r.ultimate_error);
  // How far inside the bound the worst trial stayed (1: on it).
  summary["worst_ultimate_error_over_bound"] = Finite(worst / bounds.bound_a);
  summary["bounds"] = bounds_file;
  summary["bounds"]["estimation"] = {
      {"pilot_trials", c.pilot_trials},           {"fit_samples", est.fit_samples},
      {"fit_residual_max", est.fit_residual_max}, {"fit_residual_rms", est.fit_rms},
      {"ideal_weight_norm_fit", est.z_fit},       {"margin", c.margin},
      {"pilot_failures", est.pilot_failures}};
  summary["assumption_checks"] = assumptions;
  summary["warnings"] = warnings;
  summary["trial_warnings"] = trial_warnings;
  summary["subsystems"] = subsystems_json;
  summary["negative_controls"] = negative_json;
  summary["negative_controls_detected"] = negatives_detected;
  summary["per_trial"] = per_trial;
  summary["controllers"] = controllers;
  summary["menn_vs_baselines_heavy_payload"] = comparison;
  summary["kd_sweep"] = sweep_json;
  nlohmann::ordered_json trial_walls = nlohmann::ordered_json::array();
  for (const RunResult& r : trial_results) trial_walls.push_back(r.wall_s);
  out.timing = {{"phases_wall_s",
                 {{"total", wall},
                  {"pilots", pilot_wall},
                  {"trials", trial_wall},
                  {"baselines", base_wall},
                  {"kd_sweep", sweep_wall},
                  {"whole_robot", mobile_wall},
                  {"negative_controls", negative_wall}}},
                {"trial_wall_s", trial_walls}};
  out.theorem = theorem_result;
  out.bounds = bounds;
  out.admissible_ball = ball;
  out.weight_bound = weight_bound;
  out.tight_violated = tight_violated;
  out.warnings = warnings;
  out.trial_warnings = trial_warnings;
  for (const TightSubsystem& t : subsystems)
    out.subsystems.push_back({t.name, t.result, t.tightness_median});
  out.negative_controls_detected = negatives_detected;
  out.negative_controls_run = int(negatives.size());
  out.trials_wall_s = trial_wall;
  out.wall_s = wall;
  return out;
}

void WriteUub(const UubResult& r, const std::string& dir, bool plots) {
  WriteCsv(dir + "/trials.csv", r.trials);
  WriteCsv(dir + "/negative_controls.csv", r.negative_controls_table);
  WriteCsv(dir + "/series.csv", r.series);
  WriteCsv(dir + "/kd_sweep.csv", r.kd_sweep);
  WriteJson(dir + "/bounds.json", r.bounds_json);
  nlohmann::ordered_json summary = r.summary;
  summary["plots"] = plots ? RunPlotScript("plot_uub.py", dir) : "skipped (--no-plots)";
  WriteJson(dir + "/summary.json", summary);
}

namespace {

// The command: the files in, RunUub, the files out, the report.
void RunUubCommand(const UubArgs& a) {
  UubConfig c = a.config.empty() ? UubConfig{} : LoadUubConfig(a.config);
  if (a.trials >= 0) c.trials = a.trials;
  c.Validate();
  if (a.jobs < 1) throw InputError("--jobs = " + std::to_string(a.jobs) + ", expected >= 1");
  const RobotDescription robot = LoadRobotDescription(a.files.urdfPath(), a.files.actuationPath());
  const NominalArmModel nominal = LoadUubNominalModel(c, robot);
  CheckUubConfig(c, robot, nominal);
  const ResourceMeter meter;
  const std::string dir = PrepareRunDirectory(a.out, a.out_given, a.force);

  nlohmann::ordered_json config = {{"study", "uub"},
                                   {"robot_urdf", robot.urdf_path},
                                   {"actuation", robot.actuation_path},
                                   {"config_file", a.config.empty() ? "(defaults)" : a.config}};
  config.update(UubConfigJson(c));
  config["nominal_model"] = UubNominalSource(c);
  WriteJson(dir + "/config.json", WithProvenance(config));
  if (!a.quiet) {
    std::cout << "mobman uub: " << c.trials << " trials of " << FormatNumber(c.duration)
              << " s (MENN"
              << (c.baselines.empty() ? ""
                                      : " and " + std::to_string(c.baselines.size()) + " baselines")
              << "), " << c.pilot_trials << " pilot trials, K_D sweep of " << c.kd_sweep.size()
              << " gains, on " << a.jobs << " thread(s) -> " << dir << std::endl;
  }
  UubRunOptions options;
  options.jobs = a.jobs;
  if (!a.quiet) options.progress = [](const std::string& line) { std::cout << line << std::endl; };
  const UubResult r = RunUub(c, robot, nominal, options);
  for (const std::string& w : r.warnings) std::cerr << "mobman uub: warning: " << w << "\n";
  if (!r.trial_warnings.empty()) {
    std::cerr << "mobman uub: warning: " << r.trial_warnings.size()
              << " trial(s) start outside the admissible ball (see summary.json)\n";
  }
  WriteUub(r, dir, !a.no_plots);
  nlohmann::ordered_json timings = {{"jobs", a.jobs}};  // how it ran, not what it computed
  timings.update(r.timing);
  WriteResources(dir, meter, timings);
  if (r.failed()) CommandStatus() = 1;
  if (!a.quiet) {
    const UubTheoremResult& theorem = r.theorem;
    std::cout << "mobman uub: theorem " << ToString(theorem.verdict);
    if (theorem.verdict == UubVerdict::kNotApplicable) {
      std::cout << " (failed premises: ";
      for (size_t i = 0; i < theorem.failed_premises.size(); ++i)
        std::cout << (i ? "; " : "") << theorem.failed_premises[i];
      std::cout << ")";
    }
    std::cout << "; " << theorem.inside << "/" << c.trials << " trials entered and stayed in "
              << "the bound ||a|| <= " << FormatNumber(r.bounds.bound_a)
              << " (K_D,min = " << FormatNumber(r.bounds.kd_min) << ", admissible ||a(0)|| < "
              << FormatNumber(r.admissible_ball) << "); trials " << FormatNumber(r.trials_wall_s)
              << " s wall, total " << FormatNumber(r.wall_s) << " s, peak memory "
              << FormatNumber(PeakRssMib(), 3) << " MiB" << std::endl;
    for (const UubResult::Subsystem& t : r.subsystems) {
      std::cout << "mobman uub: " << t.name << ": tight bound " << ToString(t.result.verdict)
                << ", " << t.result.inside << "/" << t.result.trials
                << " trials inside, median error / bound " << FormatNumber(t.tightness_median, 3)
                << std::endl;
    }
    std::cout << "mobman uub: negative controls found violated: " << r.negative_controls_detected
              << "/" << r.negative_controls_run << std::endl;
    std::cout << dir << std::endl;
  }
}

}  // namespace

UubConfig::UubConfig() = default;

void UubConfig::Validate() const {
  auto bad = [](const std::string& m) { throw InputError("Invalid option: uub." + m); };
  auto positive = [&](double v, const std::string& name) {
    if (!(v > 0) || !std::isfinite(v)) bad(name + " = " + FormatNumber(v) + ", must be > 0");
  };
  if (trials < 1 || trials > limits::kMaxTrials)
    bad("trials = " + std::to_string(trials) +
        ", must be >= 1 and <= " + std::to_string(limits::kMaxTrials));
  positive(duration, "duration");
  if (!(duration <= limits::kMaxSimulatedSeconds))
    bad("duration = " + FormatNumber(duration) +
        ", must be <= " + FormatNumber(limits::kMaxSimulatedSeconds) + " [s]");
  if (!(transient >= 0) || !(transient < duration))
    bad("transient = " + FormatNumber(transient) + ", must be >= 0 and < duration (" +
        FormatNumber(duration) + ")");
  positive(record_interval, "record_interval");
  if (!(duration / record_interval <= double(limits::kMaxRecordedSamples)))
    bad("duration / record_interval = " + FormatNumber(duration / record_interval) +
        " recorded instants per trial, more than the limit of " +
        std::to_string(limits::kMaxRecordedSamples) + " (docs/reliability.md#input-limits)");
  if (series_trials < 0 || series_trials > limits::kMaxTrials)
    bad("series_trials = " + std::to_string(series_trials) +
        ", must be >= 0 and <= " + std::to_string(limits::kMaxTrials));
  if (pilot_trials > limits::kMaxTrials)
    bad("bounds.pilot_trials must be <= " + std::to_string(limits::kMaxTrials));
  if (!(payload_min >= 0) || !(payload_max >= payload_min))
    bad("plant.payload_min/payload_max = " + FormatNumber(payload_min) + "/" +
        FormatNumber(payload_max) + ", need 0 <= min <= max");
  if (!(mismatch >= 0) || !(mismatch < 1))
    bad("plant.mismatch = " + FormatNumber(mismatch) + ", must be in [0, 1)");
  if (!(disturbance >= 0))
    bad("plant.disturbance = " + FormatNumber(disturbance) + ", must be >= 0");
  if (!(disturbance_frequency_min > 0) || !(disturbance_frequency_max >= disturbance_frequency_min))
    bad("plant.disturbance_frequency must be [min, max] with 0 < min <= max");
  if (!(initial_error_scale >= 0)) bad("initial_error.scale must be >= 0");
  positive(pilot_initial_error, "initial_error.pilot");
  positive(move_time, "reference.move_time");
  for (const auto* v : {&reference_start, &reference_goal, &sine_amplitude})
    for (double x : *v)
      if (!std::isfinite(x)) bad("reference: a start, goal or sine_amplitude value is not finite");
  if (!(sine_frequency >= 0)) bad("reference.sine_frequency must be >= 0");
  controller.Validate();
  MennOptions sized = controller.menn;  // sizes are the controller's
  sized.inputs = sized.outputs = 1;
  sized.Validate("controller.menn");
  if (!(controller.lambda > 0))
    bad("controller.lambda = " + FormatNumber(controller.lambda) +
        ", must be > 0 for the bounds (c_x = 1 / lambda + 2)");
  if (!(sample_rate >= 0) || !(sample_rate <= limits::kMaxSampleRate))
    bad("controller.sample_rate = " + FormatNumber(sample_rate) +
        ", must be >= 0 and <= " + FormatNumber(limits::kMaxSampleRate) + " [Hz]");
  for (double v : {rtol, atol_q, atol_u, atol_z, atol_controller})
    positive(v, "integrator tolerances");
  if (whole_robot_max_order < 1 || whole_robot_max_order > 5)
    bad("integrator.whole_robot_max_order = " + std::to_string(whole_robot_max_order) +
        ", must be 1..5");
  if (max_jacobian_age < 1)
    bad("integrator.max_jacobian_age = " + std::to_string(max_jacobian_age) + ", must be >= 1");
  if (max_newton_iterations < 1 || max_newton_iterations > 100)
    bad("integrator.max_newton_iterations = " + std::to_string(max_newton_iterations) +
        ", must be 1..100");
  if (pilot_trials < 1) bad("bounds.pilot_trials must be >= 1");
  if (!(margin >= 1)) bad("bounds.margin = " + FormatNumber(margin) + ", must be >= 1");
  if (epsilon_n && !(*epsilon_n >= 0)) bad("bounds.epsilon_n must be >= 0");
  if (z_m && !(*z_m > 0)) bad("bounds.z_m must be > 0");
  if (r_x && !(*r_x > 0)) bad("bounds.r_x must be > 0");
  for (double kd : kd_sweep) positive(kd, "kd_sweep.values");
  if (kd_sweep_trials < 0 || kd_sweep_trials > limits::kMaxTrials)
    bad("kd_sweep.trials must be >= 0 and <= " + std::to_string(limits::kMaxTrials));
  if (long(kd_sweep.size()) > 1000) bad("kd_sweep.values: more than 1000 values");
  for (const std::string& b : baselines) {
    if (ParseArmLaw(b) == ArmLaw::kMenn) bad("baselines: 'menn' is the method under test");
  }
  if (nominal_model.empty()) bad("nominal_model is empty; expected robot, identified or a file");
  const std::vector<std::string> known = {"arm_fixed_base", "arm_on_platform", "platform"};
  for (const std::string& name : subsystems) {
    if (std::find(known.begin(), known.end(), name) == known.end())
      bad("subsystems: '" + name + "' is not one of arm_fixed_base, arm_on_platform, platform");
    if (std::count(subsystems.begin(), subsystems.end(), name) > 1)
      bad("subsystems: '" + name + "' is listed twice");
  }
  if (std::find(subsystems.begin(), subsystems.end(), "arm_fixed_base") == subsystems.end())
    bad("subsystems must include arm_fixed_base: the theorem's verdict, the baselines and the "
        "negative controls are evaluated on it");
  if (platform_times.empty() || platform_times.size() != platform_v.size() ||
      platform_times.size() != platform_omega.size())
    bad("platform.reference: times, v and omega must be non-empty lists of equal length");
  MakePlatformReference(*this).Validate("Invalid option: uub.platform.reference.");
  positive(acceleration_filter_time_constant, "platform.acceleration_filter_time_constant");
  if (!(wheel_disturbance >= 0) || !std::isfinite(wheel_disturbance))
    bad("platform.disturbance = " + FormatNumber(wheel_disturbance) + ", must be >= 0");
  platform_controller.Validate();
  for (const std::string& name : negative_controls) {
    const auto& names = NegativeControlNames();
    if (std::find(names.begin(), names.end(), name) == names.end())
      bad("negative_controls.names: '" + name +
          "' is not one of adaptation_off, robust_sign_as_printed, kd_hundredth, "
          "disturbance_beyond_bound, platform_gains_hundredth");
    if (std::count(negative_controls.begin(), negative_controls.end(), name) > 1)
      bad("negative_controls.names: '" + name + "' is listed twice");
    if (IsPlatformControl(name) &&
        std::find(subsystems.begin(), subsystems.end(), "platform") == subsystems.end())
      bad("negative_controls.names: '" + name +
          "' breaks the platform controller, which needs 'platform' in subsystems");
  }
  if (negative_control_trials < 1 || negative_control_trials > limits::kMaxTrials)
    bad("negative_controls.trials = " + std::to_string(negative_control_trials) +
        ", must be >= 1 and <= " + std::to_string(limits::kMaxTrials));
}

static UubConfig LoadUubConfigUnguarded(const std::string& path);

UubConfig LoadUubConfig(const std::string& path) {
  return YamlConfig::Guarded("uub configuration '" + path + "'",
                             [&] { return LoadUubConfigUnguarded(path); });
}

static UubConfig LoadUubConfigUnguarded(const std::string& path) {
  const YamlConfig file("uub configuration", path);
  UubConfig c;
  SchemaReader(file, file.root(), "").run([&](SchemaReader& r) { VisitUubConfig(r, c); });
  // A nominal model file is relative to the configuration's directory.
  if (c.nominal_model != "robot" && c.nominal_model != "identified" && !c.nominal_model.empty() &&
      c.nominal_model[0] != '/') {
    const std::string base = std::filesystem::path(path).parent_path().string();
    c.nominal_model = (base.empty() ? std::string(".") : base) + "/" + c.nominal_model;
  }
  return c;
}

nlohmann::ordered_json UubConfigJson(const UubConfig& c) {
  SchemaJson j;
  VisitUubConfig(j, c);
  return j.json();
}

void RegisterUub(CLI::App& app) {
  auto a = std::make_shared<UubArgs>();
  CLI::App* cmd = app.add_subcommand(
      "uub",
      "Monte Carlo verification of the UUB claims of the robust MENN controllers on the "
      "high-fidelity plant: the paper's theorem from its premises, a tight bound for the arm on "
      "a fixed base, the arm on the moving platform and the platform, negative controls, "
      "baselines and a K_D sweep.");
  a->files.add(*cmd);
  cmd->add_option("--config", a->config,
                  "study configuration (YAML; default: the values of studies/configs/uub.yaml)");
  cmd->add_option("--out", a->out,
                  "run directory (default: runs/uub, or the next free runs/uub-N)");
  cmd->add_option("--trials", a->trials, "number of trials (overrides the configuration)")
      ->check(Count(1, limits::kMaxTrials));
  cmd->add_flag("--force", a->force, "write into an existing non-empty --out directory");
  cmd->add_flag("--no-plots", a->no_plots, "skip the figures");
  cmd->add_flag("--quiet", a->quiet, "no progress lines");
  cmd->add_option("--jobs", a->jobs, "runs in parallel (threads), default 1")
      ->check(Count(1, limits::kMaxJobs));
  cmd->callback([a, cmd] {
    UubArgs args = *a;
    args.out_given = cmd->count("--out") > 0;
    RunUubCommand(args);
  });
}

}  // namespace mobman
