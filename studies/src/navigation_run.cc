// The closed-loop navigation run (navigation.h, docs/navigation.md): the
// plant and its controllers (Section 4), the references they follow, and
// the navigation supervisor of planning/ (sensing, the planners of
// Section 3, the goal task) at the planner rate, in one CVODE integration.
#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>

#include "envelope_json.h"
#include "mobman/control/closed_loop.h"
#include "mobman/control/reference_shaper.h"
#include "mobman/model/data_directory.h"
#include "mobman/model/plant.h"
#include "mobman/planning/arm_clearance.h"
#include "mobman/planning/multibody_stability.h"
#include "mobman/planning/navigation_supervisor.h"
#include "navigation.h"
#include "vectors.h"

namespace mobman {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Plant MakePlant(const ClosedLoopScenario& cl, const RobotDescription& robot) {
  PlantOptions po;
  po.payload_mass = cl.payload;
  return Plant(robot, po);
}

std::unique_ptr<LocalPlanner> MakeLocalPlanner(const Scenario& sc, const Polygon& footprint) {
  if (sc.planner == "dwa") return std::make_unique<DwaPlanner>(sc.dwa, sc.platform, footprint);
  return std::make_unique<FuzzyBandPlanner>(sc.band, sc.platform, footprint);
}

NavigationSupervisorOptions SupervisorOptions(const Scenario& sc) {
  const ClosedLoopScenario& cl = sc.closed_loop;
  NavigationSupervisorOptions o;
  o.dt = sc.run.dt;
  o.sonar = sc.sonar;
  o.sensor_timeout = cl.sensor_timeout;
  o.sonar_garbage_at = sc.faults.sonar_garbage_at;
  if (!cl.task_pose.empty()) o.task_pose = ToVector(cl.task_pose);
  o.task_tolerance = cl.task_tolerance;
  o.task_timeout = cl.task_timeout;
  o.task_point = cl.task_point;
  // The platform comes to rest within the velocity reference's ramp; 0.1 s
  // more for its controller's tracking (the speed error settles within it).
  o.stop_time = cl.velocity_ramp + 0.1;
  return o;
}

// The closed loop's integrator settings and injected faults
// (docs/reliability.md#fault-injection).
ClosedLoopOptions LoopOptions(const Scenario& sc) {
  const ClosedLoopScenario& cl = sc.closed_loop;
  ClosedLoopOptions lo;
  lo.integrator.rtol = cl.rtol;
  lo.integrator.atol_q = 1e-6;
  lo.integrator.atol_u = 1e-5;
  lo.integrator.atol_z = 1e-4;
  lo.atol_controller = 1e-4;
  lo.sample_rate = cl.sample_rate;
  lo.record_interval = cl.record_interval;
  lo.stop_at_records = true;
  lo.integrator.max_order = cl.max_order;
  lo.integrator.max_steps = cl.max_steps;
  lo.integrator.max_jacobian_age = cl.max_jacobian_age;
  lo.integrator.max_newton_iterations = cl.max_newton_iterations;
  lo.integrator.jacobian = cl.jacobian == "differences" ? CvodeOptions::Jacobian::kDifferences
                                                        : CvodeOptions::Jacobian::kStructured;
  lo.integrator.faults.nan_from = sc.faults.plant_nan_at;
  lo.integrator.faults.noise_from = sc.faults.step_collapse_at;
  lo.arm_voltage_reversed_from = sc.faults.arm_voltage_reversed_at;
  return lo;
}

// Why the controllers are taken to have diverged at this sample, or "".
std::string Divergence(const ClosedLoopScenario& cl, const ClosedLoopSample& smp, int n) {
  const double e_arm = (smp.arm.q_d - smp.q.tail(n)).norm();
  const double e_v = std::abs(smp.platform.v_d[0] - smp.nu[0]);
  const double e_w = std::abs(smp.platform.v_d[1] - smp.nu[1]);
  auto beyond = [](const char* what, double e, const char* key, double limit, const char* unit) {
    return std::string(what) + " = " + FormatNumber(e, 3) + " " + unit + " exceeds closed_loop." +
           key + " = " + FormatNumber(limit) + " " + unit;
  };
  if (!(e_arm <= cl.divergence_arm_error)) {
    return beyond("the arm's tracking error |q_d - q|", e_arm, "divergence_arm_error",
                  cl.divergence_arm_error, "rad");
  }
  if (!(e_v <= cl.divergence_speed_error)) {
    return beyond("the platform's speed error |v_d - v|", e_v, "divergence_speed_error",
                  cl.divergence_speed_error, "m/s");
  }
  if (!(e_w <= cl.divergence_turn_error)) {
    return beyond("the platform's turn-rate error |omega_d - omega|", e_w, "divergence_turn_error",
                  cl.divergence_turn_error, "rad/s");
  }
  return "";
}

// Both stability models against the plant's ZMP margin (the referee), each
// given the measured state and the plant's actual accelerations.
struct StabilityErrors {
  double sum_lumped2 = 0.0, sum_multibody2 = 0.0, max_lumped = 0.0, max_multibody = 0.0;
  long samples = 0;
};

// One navigation run in closed loop; Run() once.
class ClosedLoopNavigation {
 public:
  ClosedLoopNavigation(const Scenario& sc, const RobotDescription& robot, Roadmap* map,
                       const NavigationCallbacks& cb);
  NavigationResult Run();

 private:
  void MakeMultibodyModel();
  bool OnSample(const ClosedLoopSample& smp);
  void Tick(const ClosedLoopSample& smp, const Pose2& p);
  NavigationSample Sample(const ClosedLoopSample& smp, const Pose2& p, bool plan_now);
  void Accumulate(const ClosedLoopSample& smp, const NavigationSample& ns, const Pose2& p);
  void Touched(double t, const NavigationSample& ns);
  EnvelopeSample EnvelopeAt(double t) const;
  void LoadCertifiedEnvelope();
  void MonitorEnvelope(double t, const Pose2& p, const EnvelopeSample& e);
  void CompareStability(const ClosedLoopSample& smp, double truth);
  void Finish(const ClosedLoopSummary& sum);

  const Scenario& sc_;
  const ClosedLoopScenario& cl_;
  const RobotDescription& robot_;
  Roadmap* map_;
  NavigationCallbacks cb_;
  Plant plant_;
  const int n_;
  StabilityModel stability_;
  std::unique_ptr<LocalPlanner> local_;
  std::unique_ptr<ArmReactivePlanner> arm_planner_;
  SupervisedArm arm_;
  ArmGeometry arm_geometry_;
  NavigationSupervisor sup_;
  const Eigen::VectorXd travel_;
  ArmReferenceShaper arm_ref_;
  VelocityReferenceShaper vel_ref_;
  QuinticShaper f_art_;
  Eigen::VectorXd f_art_previous_;  // F_art's target of the previous planner period
  std::string nominal_source_;
  const NominalArmModel nominal_arm_;
  std::unique_ptr<ArmController> arm_controller_;
  std::unique_ptr<MultibodyStabilityModel> multibody_;
  std::unique_ptr<PlatformController> platform_controller_;
  std::unique_ptr<ClosedLoop> loop_;
  SimTK::State s_;
  const long records_per_cycle_;
  long record_ = 0;
  bool diverged_ = false;
  bool touched_ = false;
  NavigationResult res_;
  FootprintMetrics footprint_;
  Pose2 last_pose_;
  double sum_arm2_ = 0.0, sum_platform2_ = 0.0, driving_time_ = 0.0, driving_length_ = 0.0;
  long tracked_ = 0;
  StabilityErrors stability_errors_;
  std::optional<CertifiedEnvelope> certified_;
  bool outside_envelope_ = false;
  std::vector<NavigationEvent> envelope_events_;
};

ClosedLoopNavigation::ClosedLoopNavigation(const Scenario& sc, const RobotDescription& robot,
                                           Roadmap* map, const NavigationCallbacks& cb)
    : sc_(sc),
      cl_(sc.closed_loop),
      robot_(robot),
      map_(map),
      cb_(cb),
      plant_(MakePlant(sc.closed_loop, robot)),
      n_(plant_.numArmJoints()),
      stability_(robot),
      local_(MakeLocalPlanner(sc, map->footprint())),
      arm_planner_(sc.arm_planner_enabled ? std::make_unique<ArmReactivePlanner>(sc.arm_planner)
                                          : nullptr),
      arm_{BuildArmStructure(robot), Eigen::Vector3d::Zero(), stability_.armBase(),
           arm_planner_.get(), ArtificialForceLimits{}},
      arm_geometry_{arm_.structure,
                    stability_.armBase(),
                    ArmToolPoint(robot, arm_.structure),
                    sc.cooperative.arm_link_radius,
                    ArmSolidsFromDescription(robot, arm_.structure),
                    sc.closed_loop.payload > 0 || robot.payload.mass > 0
                        ? sc.cooperative.arm_link_radius
                        : 0.0},
      sup_(map, sc.scene, local_.get(), sc.navigator, SupervisorOptions(sc), &arm_, &stability_,
           sc.cooperative),
      travel_(sup_.cooperative()->options().travel_pose),
      arm_ref_(travel_, sc.closed_loop.arm_max_speed, sc.closed_loop.arm_min_move_time),
      vel_ref_(sc.closed_loop.velocity_ramp),
      f_art_(Eigen::VectorXd::Zero(n_)),
      f_art_previous_(Eigen::VectorXd::Zero(n_)),
      nominal_arm_(NavigationNominalArm(sc.closed_loop, robot, &nominal_source_)),
      records_per_cycle_(std::lround(sc.run.dt / sc.closed_loop.record_interval)) {
  arm_.tool_B = ArmToolPoint(robot, arm_.structure);
  // F_art's bound and rate from the motors as the controllers know them.
  if (arm_planner_)
    arm_.force_limits = ArtificialForceLimitsOf(sc.arm_planner, nominal_arm_.motors);
  ArmReference ar;
  ar.start = ar.goal = travel_;
  ar.trajectory = [this](double t, Eigen::VectorXd* q, Eigen::VectorXd* qd, Eigen::VectorXd* qdd) {
    arm_ref_.Evaluate(t, q, qd, qdd);
  };
  ArmControllerOptions ao;
  ao.law = ParseArmLaw(cl_.arm_law);
  arm_controller_ = std::make_unique<ArmController>(nominal_arm_, ao, ar, true);
  MakeMultibodyModel();
  LoadCertifiedEnvelope();
  s_ = plant_.defaultState();
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(plant_.numCoordinates());
  q0.head<3>() << sc.start.x, sc.start.y, sc.start.theta;
  q0.tail(n_) = travel_;
  plant_.setConfiguration(s_, q0);
  plant_.system().realize(s_, SimTK::Stage::Velocity);
  VelocityReference vr;
  vr.trajectory = [this](double t, Eigen::Vector2d* v, Eigen::Vector2d* vdot) {
    vel_ref_.Evaluate(t, v, vdot);
  };
  // The nominal platform of the stated values at the start, not the plant's.
  platform_controller_ = std::make_unique<PlatformController>(
      MakeNominalPlatformModel(NominalRobot(cl_, robot), q0), PlatformControllerOptions{}, vr, n_);
  ClosedLoopOptions lo = LoopOptions(sc);
  // Section 3.1: the arm controller takes the arm planner's F_art (eq. 15)
  // as a known torque, reached smoothly over the planner period (the loop is
  // not restarted: it stays C2).
  if (arm_planner_) {
    lo.artificial_force = [this](double t) {
      Eigen::VectorXd f, fd, fdd;
      f_art_.Evaluate(t, &f, &fd, &fdd);
      return f;
    };
  }
  lo.integrator.atol_scale = plant_.toleranceScales(s_);
  loop_ =
      std::make_unique<ClosedLoop>(plant_, arm_controller_.get(), platform_controller_.get(), lo);
}

// Section 3.3: the planner's multibody stability model is the robot as the
// controllers know it: the nominal platform and the nominal or identified
// arm (docs/planning.md#stability-models).
void ClosedLoopNavigation::MakeMultibodyModel() {
  const CooperativeOptions& co = sc_.cooperative;
  try {
    multibody_ = std::make_unique<MultibodyStabilityModel>(WithStandardParameters(
        NominalRobot(cl_, robot_), nominal_arm_.arm, nominal_arm_.parameters));
  } catch (const InputError& e) {
    if (co.stability_model == "multibody") {
      throw InputError("scenario '" + sc_.source +
                       "': cooperative.stability_model = multibody: the controllers' model (" +
                       nominal_source_ + ") cannot be built as a multibody system: " + e.what() +
                       "; use cooperative.stability_model: lumped");
    }
  }
  if (co.stability_model == "multibody")
    sup_.cooperative()->setMarginFunction(multibody_->marginFunction());
}

void ClosedLoopNavigation::CompareStability(const ClosedLoopSample& smp, double truth) {
  const Eigen::VectorXd nudot = plant_.forwardDynamics(*smp.state);
  StabilityQuery query;
  query.q_arm = smp.q.tail(n_);
  query.qd_arm = smp.nu.tail(n_);
  query.qdd_arm = nudot.tail(n_);
  query.v = smp.nu[0];
  query.omega = smp.nu[1];
  query.vdot = nudot[0];
  query.omegadot = nudot[1];
  StabilityErrors& e = stability_errors_;
  const double el = stability_.evaluate(query).margin - truth;
  e.sum_lumped2 += el * el;
  e.max_lumped = std::max(e.max_lumped, std::abs(el));
  if (multibody_) {
    const double em = multibody_->evaluate(query).margin - truth;
    e.sum_multibody2 += em * em;
    e.max_multibody = std::max(e.max_multibody, std::abs(em));
  }
  ++e.samples;
}

// Every run.dt: the supervisor senses and plans (Section 3), and the
// controllers' references are retargeted from that instant on (they stay
// C2, so the solver is not restarted: docs/navigation.md).
void ClosedLoopNavigation::Tick(const ClosedLoopSample& smp, const Pose2& p) {
  SupervisorInput in;
  in.t = smp.t;
  in.pose = p;
  in.v = smp.nu[0];
  in.omega = smp.nu[1];
  in.q_arm = smp.q.tail(n_);
  in.qd_arm = smp.nu.tail(n_);
  in.q_arm_d = smp.arm.q_d;
  Eigen::VectorXd q_c, qd_c;  // the arm's commanded accelerations
  arm_ref_.Evaluate(smp.t, &q_c, &qd_c, &in.qdd_arm_d);
  const SupervisorCommand cmd = sup_.tick(in);
  f_art_previous_ = f_art_.target();
  if (cmd.f_art) f_art_.Retarget(smp.t, cmd.artificial_force, sc_.run.dt);
  if (cmd.platform) vel_ref_.Retarget(smp.t, cmd.platform_velocity);
  if (cmd.arm) arm_ref_.Retarget(smp.t, cmd.arm_target);
  if (cb_.progress) cb_.progress(smp.t);
}

NavigationSample ClosedLoopNavigation::Sample(const ClosedLoopSample& smp, const Pose2& p,
                                              bool plan_now) {
  NavigationSample ns;
  ns.t = smp.t;
  ns.pose = p;
  ns.v = smp.nu[0];
  ns.omega = smp.nu[1];
  ns.v_d = smp.platform.v_d[0];
  ns.omega_d = smp.platform.v_d[1];
  ns.q_arm = smp.q.tail(n_);
  ns.q_arm_d = smp.arm.q_d;
  ns.currents = smp.currents;
  ns.voltages = smp.voltages;
  ns.zmp_margin = plant_.zmp(*smp.state).stability_margin;
  if (plan_now) CompareStability(smp, ns.zmp_margin);
  ns.clearance = footprint_.record(sc_.scene, map_->footprint(), p, smp.t);
  ns.arm_clearance = ArmClearance(sc_.scene, arm_geometry_, ns.q_arm, p);
  ns.weight_arm = smp.arm.weight_norm;
  ns.weight_platform = smp.platform.weight_norm;
  ns.fuzzy = sup_.lastStep().platform;
  ns.arm_mode = sup_.lastStep().arm_mode;
  return ns;
}

// A touch ends the run: the platform's footprint or an arm link in contact
// with an obstacle (the truth, moving obstacles where they are).
void ClosedLoopNavigation::Touched(double t, const NavigationSample& ns) {
  const bool platform = sc_.scene.collision(Transform(map_->footprint(), ns.pose), t);
  if ((!platform && !(ns.arm_clearance < 0)) || sup_.finished()) return;
  touched_ = true;
  res_.message =
      "at t = " + FormatNumber(t) + " s: " +
      (platform ? "the platform touches " +
                      sc_.scene.clearance(Transform(map_->footprint(), ns.pose), t).obstacle
                : std::string("an arm link is inside an arm obstacle"));
  sup_.stop(t, "collision", res_.message);
}

void ClosedLoopNavigation::Accumulate(const ClosedLoopSample& smp, const NavigationSample& ns,
                                      const Pose2& p) {
  res_.min_stability_margin = std::min(res_.min_stability_margin, ns.zmp_margin);
  res_.arm_min_clearance = std::min(res_.arm_min_clearance, ns.arm_clearance);
  if (ns.arm_clearance < 0) ++res_.arm_collisions;
  if (sup_.inTask()) {
    res_.goal_task.min_stability_margin =
        std::isnan(res_.goal_task.min_stability_margin)
            ? ns.zmp_margin
            : std::min(res_.goal_task.min_stability_margin, ns.zmp_margin);
  }
  const double stride = std::hypot(p.x - last_pose_.x, p.y - last_pose_.y);
  res_.path_length += stride;
  if (!sup_.reachedGoal() && std::abs(ns.v) >= 0.01) {
    driving_time_ += cl_.record_interval;
    driving_length_ += stride;
  }
  if (ns.v < -0.01) res_.reverse_distance += stride;
  last_pose_ = p;
  res_.time = smp.t;
  sum_arm2_ += (ns.q_arm_d - ns.q_arm).squaredNorm();
  sum_platform2_ += (smp.platform.v_d - smp.nu.head<2>()).squaredNorm();
  ++tracked_;
  const EnvelopeSample e = EnvelopeAt(smp.t);
  res_.envelope.Observe(e);
  MonitorEnvelope(smp.t, p, e);
}

// closed_loop.certified_envelope: read it (a bad file is bad input) and
// check that it is of this robot and arm.
void ClosedLoopNavigation::LoadCertifiedEnvelope() {
  const std::string& name = cl_.certified_envelope;
  if (name == "none") return;
  NavigationResult::EnvelopeMonitor& m = res_.envelope_monitor;
  m.certified = name == "shipped" ? DataDirectory() + "/models/certified-envelope.json" : name;
  CertifiedEnvelope c = [&] {
    try {
      return ReadCertifiedEnvelope(m.certified);
    } catch (const InputError& e) {
      throw InputError("scenario '" + sc_.source +
                       "': closed_loop.certified_envelope: " + e.what());
    }
  }();
  const long joints = c.envelope.all.arm_speed.size();
  if (c.robot != robot_.name || joints != n_) {
    m.status = "not_applicable";
    m.reason = "certified for robot '" + c.robot + "' (" + std::to_string(joints) +
               " arm joints), this run's is '" + robot_.name + "' (" + std::to_string(n_) + ")";
    return;
  }
  m.status = "checked";
  certified_ = std::move(c);
}

// Every record: the references against the certified envelope; leaving it
// is an event, each quantity's largest excess is kept.
void ClosedLoopNavigation::MonitorEnvelope(double t, const Pose2& p, const EnvelopeSample& e) {
  if (!certified_) return;
  const std::vector<EnvelopeExcess> out = certified_->envelope.Excesses(e);
  NavigationResult::EnvelopeMonitor& m = res_.envelope_monitor;
  for (const EnvelopeExcess& x : out) {
    auto it = std::find_if(m.excesses.begin(), m.excesses.end(),
                           [&](const EnvelopeExcess& k) { return k.quantity == x.quantity; });
    if (it == m.excesses.end()) {
      m.excesses.push_back(x);
    } else if (x.value > it->value) {
      *it = x;
    }
  }
  if (!out.empty()) ++m.records_outside;
  if (!out.empty() && !outside_envelope_) {
    ++m.departures;
    if (std::isnan(m.first_left_at)) m.first_left_at = t;
    std::string detail = "at (" + FormatNumber(p.x, 3) + ", " + FormatNumber(p.y, 3) + "):";
    for (size_t k = 0; k < out.size() && k < 4; ++k) {
      detail += std::string(k ? "," : "") + " " + out[k].quantity + " " +
                FormatNumber(out[k].value, 4) + " > " + FormatNumber(out[k].limit, 4);
    }
    if (out.size() > 4) detail += " and " + std::to_string(out.size() - 4) + " more";
    envelope_events_.push_back({t, "left_certified_envelope", "", detail});
  }
  outside_envelope_ = !out.empty();
}

// The controllers' references and F_art at t (the shapers' own values).
EnvelopeSample ClosedLoopNavigation::EnvelopeAt(double t) const {
  Eigen::Vector2d v, vdot;
  vel_ref_.Evaluate(t, &v, &vdot);
  EnvelopeSample e = EnvelopeSample::OfPlatform(v, vdot);
  Eigen::VectorXd q, fdd;
  arm_ref_.Evaluate(t, &q, &e.arm_speed, &e.arm_acceleration);
  if (arm_planner_) {
    f_art_.Evaluate(t, &e.force, &q, &fdd);
    e.force_rate = (f_art_.target() - f_art_previous_) / sc_.run.dt;
  }
  return e;
}

// The recorder, every record_interval: a state that is not finite ends the
// run, diverged controllers stop it, and every run.dt the supervisor ticks.
bool ClosedLoopNavigation::OnSample(const ClosedLoopSample& smp) {
  const Pose2 p{smp.q[0], smp.q[1], WrapAngle(smp.q[2])};
  for (int i = 0; i < smp.q.size(); ++i) {
    if (!std::isfinite(smp.q[i])) {
      res_.status = NavigationResult::Status::kIntegratorFailed;
      res_.message = "at t = " + FormatNumber(smp.t) + " s: the plant's state is not finite";
      return false;
    }
  }
  const bool plan_now = record_++ % records_per_cycle_ == 0;
  const std::string diverged = Divergence(cl_, smp, n_);
  if (!diverged.empty() && !sup_.finished()) {
    diverged_ = true;
    res_.message = "at t = " + FormatNumber(smp.t) + " s: " + diverged;
    sup_.stop(smp.t, "controller_diverged", diverged);
  }
  if (plan_now && !sup_.finished()) Tick(smp, p);
  const NavigationSample ns = Sample(smp, p, plan_now);
  Accumulate(smp, ns, p);
  if (cb_.sample) cb_.sample(ns);
  Touched(smp.t, ns);
  return !sup_.finished();
}

NavigationResult ClosedLoopNavigation::Run() {
  if (cb_.columns) cb_.columns(TrajectoryColumns(plant_.armJointNames(), plant_.motorNames()));
  // Start at rest holding the travel pose: the currents at the controllers'
  // first desired currents.
  const Eigen::VectorXd x = loop_->restingStart(s_, static_cast<std::uint64_t>(cl_.seed));
  res_.nominal_model = nominal_source_;
  res_.rotor_model = RotorModelName(robot_.rotor_model);
  res_.travel_pose = sup_.cooperative()->options().travel_pose;
  res_.narrow_pose = sup_.cooperative()->options().narrow_pose;
  res_.min_stability_margin = kInf;
  res_.arm_min_clearance = kInf;
  res_.goal_task.asked = !cl_.task_pose.empty();
  res_.stability.model = sc_.cooperative.stability_model;
  last_pose_ = sc_.start;
  sup_.start(sc_.start, sc_.goal, ViaNodes(sc_, *map_));
  const ClosedLoopSummary sum = loop_->Run(
      s_, x, sc_.run.t_max, [this](const ClosedLoopSample& smp) { return OnSample(smp); });
  Finish(sum);
  return res_;
}

void ClosedLoopNavigation::Finish(const ClosedLoopSummary& sum) {
  NavigationResult& r = res_;
  using Status = NavigationResult::Status;
  if (r.status != Status::kIntegratorFailed) {
    const SupervisorOutcome o = sup_.outcome();
    r.status = touched_                                ? Status::kCollision
               : diverged_                             ? Status::kControllerDiverged
               : o == SupervisorOutcome::kFailed       ? Status::kFailed
               : o == SupervisorOutcome::kSensorFailed ? Status::kSensorFailed
               : sup_.reachedGoal()                    ? Status::kArrived
                                                       : Status::kTimeout;
    if (r.status == Status::kTimeout) {
      r.message = "run.t_max = " + FormatNumber(sc_.run.t_max) + " s reached before the goal";
    } else if (!diverged_ && !touched_) {
      r.message = sup_.message();
    }
  }
  r.statistics = sum.statistics;
  const StabilityErrors& e = stability_errors_;
  r.stability.samples = e.samples;
  if (e.samples > 0) {
    const double k = static_cast<double>(e.samples);
    r.stability.lumped_max_abs = e.max_lumped;
    r.stability.lumped_rms = std::sqrt(e.sum_lumped2 / k);
    if (multibody_) {
      r.stability.multibody_max_abs = e.max_multibody;
      r.stability.multibody_rms = std::sqrt(e.sum_multibody2 / k);
    }
  }
  if (tracked_ > 0) {
    r.arm_tracking_rms = std::sqrt(sum_arm2_ / tracked_);
    r.platform_tracking_rms = std::sqrt(sum_platform2_ / tracked_);
  }
  if (!sum.ok) {
    r.status = Status::kIntegratorFailed;
    r.message = "at t = " + FormatNumber(sum.t_end) + " s: " + sum.message;
  }
  const Navigator& nav = sup_.navigator();
  r.final_state = nav.state();
  r.reached_goal = sup_.reachedGoal();
  r.time_to_goal = sup_.reachedGoal() ? sup_.timeToGoal() : NAN;
  const SupervisedTask& task = sup_.task();
  r.goal_task.done = task.done;
  r.goal_task.time = task.time;
  r.goal_task.final_error = task.final_error;
  r.goal_task.tool_point_error = task.tool_point_error;
  r.collisions = footprint_.collisions;
  r.min_clearance = std::isfinite(footprint_.min_clearance) ? footprint_.min_clearance : NAN;
  if (!std::isfinite(r.arm_min_clearance)) r.arm_min_clearance = NAN;
  r.arm_control_point_clearance =
      std::isfinite(sup_.armMinClearance()) ? sup_.armMinClearance() : NAN;
  r.artificial_force_max = sup_.artificialForceMax();
  r.planned_force_max = sup_.plannedForceMax();
  r.artificial_force_joint_max = sup_.artificialForceJointMax();
  r.artificial_force_bound = arm_.force_limits.bound;
  r.force_limited_ticks = sup_.forceLimitedTicks();
  r.planner_cycles = sup_.plannerCycles();
  r.planner_wall_s = sup_.plannerWallSeconds();
  r.events = sup_.events();
  r.events.insert(r.events.end(), envelope_events_.begin(), envelope_events_.end());
  std::stable_sort(r.events.begin(), r.events.end(),
                   [](const NavigationEvent& a, const NavigationEvent& b) { return a.t < b.t; });
  r.routes = nav.routes();
  r.replans = nav.replans();
  r.route_length = nav.routeLength();
  r.mean_driving_speed = driving_time_ > 0 ? driving_length_ / driving_time_ : 0.0;
  if (!std::isfinite(r.min_stability_margin)) r.min_stability_margin = NAN;
}

}  // namespace

NavigationResult RunNavigation(const Scenario& sc, const RobotDescription& robot, Roadmap* map,
                               const NavigationCallbacks& cb) {
  CheckNavigationScenario(sc, robot);
  ClosedLoopNavigation run(sc, robot, map, cb);
  return run.Run();
}

}  // namespace mobman
