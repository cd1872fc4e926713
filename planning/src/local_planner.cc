#include "mobman/planning/local_planner.h"

#include <algorithm>
#include <cmath>

#include "mobman/model/data_directory.h"
#include "mobman/model/errors.h"
#include "mobman/model/format.h"
#include "mobman/model/input_limits.h"

namespace mobman {

namespace {

void Fail(const std::string& field, double v, const std::string& bound) {
  throw InputError("Invalid option: " + field + " = " + FormatNumber(v) + ", must be " + bound);
}

void Positive(const std::string& field, double v) {
  if (!(v > 0) || !std::isfinite(v)) Fail(field, v, "> 0");
}

void NonNegative(const std::string& field, double v) {
  if (!(v >= 0) || !std::isfinite(v)) Fail(field, v, ">= 0");
}

// Pure pursuit: the curvature of the arc through the robot, tangent to its
// heading, that passes through the point (valid forwards and backwards).
double PursuitCurvature(const Pose2& robot, const Eigen::Vector2d& point_W) {
  const Eigen::Vector2d p = robot.toBody(point_W);
  const double l2 = p.squaredNorm();
  return l2 > 1e-12 ? 2.0 * p.y() / l2 : 0.0;
}

}  // namespace

std::string DefaultPlatformRules() { return DataDirectory() + "/rules/platform.fll"; }

void PlatformLimits::validate() const {
  Positive("platform.max_speed", max_speed);
  NonNegative("platform.min_speed", min_speed);
  if (min_speed > max_speed) Fail("platform.min_speed", min_speed, "<= platform.max_speed");
  NonNegative("platform.max_reverse_speed", max_reverse_speed);
  Positive("platform.max_yaw_rate", max_yaw_rate);
  Positive("platform.max_accel", max_accel);
  Positive("platform.max_yaw_accel", max_yaw_accel);
  if (!(turning_radius >= limits::kMinTurningRadius &&
        turning_radius <= limits::kMaxTurningRadius)) {
    Fail("platform.turning_radius", turning_radius,
         "in [" + FormatNumber(limits::kMinTurningRadius) + ", " +
             FormatNumber(limits::kMaxTurningRadius) + "] [m] (docs/reliability.md#input-limits)");
  }
  Positive("platform.arrive_tolerance", arrive_tolerance);
}

LocalPlanner::LocalPlanner(PlatformLimits limits) : limits_(std::move(limits)) {
  limits_.validate();
}

bool SafetyGovernorHolds(const Pose2& pose, double v, double omega, double horizon, double margin,
                         const std::function<double(const Pose2&)>& clearance) {
  // An arc that only moves away from what the platform is already too close
  // to (beside a jamb, within the margin) is allowed: it can only gain.
  const double now = clearance(pose);
  Pose2 p = pose;
  const int n = 5;
  const double h = horizon / n;
  for (int k = 0; k < n; ++k) {
    p.x += v * std::cos(p.theta) * h;
    p.y += v * std::sin(p.theta) * h;
    p.theta = WrapAngle(p.theta + omega * h);
    const double c = clearance(p);
    if (c < margin && c <= now) return true;
  }
  return false;
}

LocalOutput LocalPlanner::limit(LocalOutput out, const LocalInput& in, double dt) const {
  out.v = std::clamp(out.v, -limits_.max_reverse_speed, limits_.max_speed);
  out.v = std::clamp(out.v, in.v - limits_.max_accel * dt, in.v + limits_.max_accel * dt);
  out.omega = std::clamp(out.omega, -limits_.max_yaw_rate, limits_.max_yaw_rate);
  out.omega = std::clamp(out.omega, in.omega - limits_.max_yaw_accel * dt,
                         in.omega + limits_.max_yaw_accel * dt);
  return out;
}

double NormalisedDv(const UltrasonicScan* scan, double range, double approach_distance) {
  const int k = scan ? scan->nearest(range) : -1;
  if (k < 0) return std::clamp((range - approach_distance) / range, 0.0, 1.0);
  const double magnitude = std::clamp((scan->range[k] - approach_distance) / range, 0.0, 1.0);
  const double a = scan->angle_B[k];
  // Side sensors: left negative; front and back sensors: back negative.
  const bool side = std::abs(std::sin(a)) > std::abs(std::cos(a));
  const bool negative = side ? std::sin(a) > 0 : std::cos(a) < 0;
  return negative ? -magnitude : magnitude;
}

void FuzzyBandOptions::validate() const {
  NonNegative("band.approach_distance", approach_distance);
  Positive("band.longest_edge", longest_edge);
  Positive("band.lookahead", lookahead);
  Positive("band.safety_horizon", safety_horizon);
  Positive("band.max_off_band", max_off_band);
  Positive("band.stall_time", stall_time);
  Positive("band.spot_turn_tolerance", spot_turn_tolerance);
  NonNegative("band.safety_margin", safety_margin);
  band.validate();
}

FuzzyBandPlanner::FuzzyBandPlanner(FuzzyBandOptions options, PlatformLimits limits,
                                   Polygon footprint_B)
    : LocalPlanner(limits),
      options_((options.validate(), std::move(options))),
      engine_(
          options_.rules_text.empty()
              ? FuzzyEngine::Load(options_.rules.empty() ? DefaultPlatformRules() : options_.rules)
              : FuzzyEngine::Parse(options_.rules_text, options_.rules)),
      band_(options_.band, std::move(footprint_B), limits_.turning_radius) {
  const std::string file = options_.rules.empty() ? DefaultPlatformRules() : options_.rules;
  in_dv_ = engine_.input("d_v");
  in_ev_ = engine_.input("e_v");
  in_qs_ = engine_.input("q_s");
  out_fv_ = engine_.output("F_v");
  out_xg_ = engine_.output("X_G");
  if (in_dv_ < 0 || in_ev_ < 0 || in_qs_ < 0 || out_fv_ < 0 || out_xg_ < 0 ||
      engine_.inputs().size() != 3) {
    throw InputError("rule file '" + file +
                     "': the platform planner needs exactly the inputs d_v, e_v, q_s and the "
                     "outputs F_v, X_G (Section 3.2)");
  }
  const auto& fv = engine_.outputs()[out_fv_];
  if (fv.min < 0 || fv.max > 1) {
    throw InputError("rule file '" + file +
                     "': F_v's range must lie in [0, 1] (a fraction of "
                     "the maximum spring force), got [" +
                     FormatNumber(fv.min) + ", " + FormatNumber(fv.max) + "]");
  }
}

bool FuzzyBandPlanner::startLeg(const Pose2& robot, const Pose2& target,
                                const BandObstacles& obstacles,
                                const std::vector<Pose2>& fallback) {
  target_ = target;
  fallback_ = fallback;
  relaid_ = 0;
  stopped_since_ = -1.0;
  turning_ = false;
  reverse_allowed_ = false;
  spot_turns_ = 0;
  return layBand(robot, 0, obstacles);
}

bool FuzzyBandPlanner::layBand(const Pose2& robot, size_t from, const BandObstacles& obstacles) {
  const bool direct = band_.reset(robot, target_, obstacles);
  if (direct && band_.cusps() == 0) return true;
  if (from >= fallback_.size()) return direct;
  // The direct band does not fit, or it manoeuvres (near a jamb its
  // bubbles are small and the Reeds-Shepp gaps between them fill with
  // cusps): the way through the fallback poses if it fits with fewer.
  const ElasticBand first = band_;
  std::vector<Pose2> through{robot};
  through.insert(through.end(), fallback_.begin() + long(from), fallback_.end());
  if (band_.reset(through, obstacles) && (!direct || band_.cusps() < first.cusps())) return true;
  if (direct) band_ = first;
  return direct;
}

LocalOutput FuzzyBandPlanner::step(const LocalInput& in, const BandObstacles& obstacles,
                                   double dt) {
  LocalOutput out;
  if (!band_.update(in.pose, obstacles, f_v_)) {
    // Before calling the leg blocked, lay a fresh band from where the robot
    // is: a gap that deformation or tracking opened next to the known map is
    // not a cut; a gap that no fresh chain of bubbles avoids is.
    const std::string why = band_.reason();
    if (!relay(in.pose, obstacles)) {
      out.status = LocalOutput::Status::kBlocked;
      out.reason = why + "; no fresh band either: " + band_.reason();
      return limit(out, in, dt);
    }
    ++relaid_;
  }
  const auto& b = band_.bubbles();
  // The robot is between bubbles 0 and 1; the sense of travel is that into
  // bubble 1, up to the first cusp (where the sense changes).
  int direction = b.size() > 1 ? b[1].direction : 1;
  size_t cusp = b.size() - 1;
  for (size_t i = 1; i + 1 < b.size(); ++i) {
    if (b[i + 1].direction != direction) {
      cusp = i;
      break;
    }
  }
  // The last stretch: the leg's end within one lookahead and ahead (within
  // 45 degrees of the heading). A node is reached by position, so the
  // platform drives straight at it; the band's end heading would ask this
  // close for a Reeds-Shepp manoeuvre (forwards and back on the spot).
  const Eigen::Vector2d to_end = target_.position() - in.pose.position();
  const bool last_stretch =
      to_end.norm() < options_.lookahead &&
      std::abs(WrapAngle(std::atan2(to_end.y(), to_end.x()) - in.pose.theta)) < M_PI / 4;
  if (last_stretch) {
    direction = 1;
    cusp = b.size() - 1;
  }
  double x[3];
  x[in_dv_] = NormalisedDv(in.scan, in.sonar_range, options_.approach_distance);
  x[in_ev_] = direction * std::clamp(in.distance_to_go / options_.longest_edge, 0.0, 1.0);
  x[in_qs_] = std::clamp(in.q_s, -1.0, 1.0);
  double y[2];
  engine_.EvaluateFast(x, y);
  f_v_ = std::clamp(y[out_fv_], 0.0, 1.0);
  out.d_v = x[in_dv_];
  out.e_v = x[in_ev_];
  out.q_s = x[in_qs_];
  out.f_v = f_v_;
  out.x_g = y[out_xg_];
  const double to_target = (in.pose.position() - target_.position()).norm();
  if (to_target < limits_.arrive_tolerance) {
    out.status = LocalOutput::Status::kArrived;
    return limit(out, in, dt);
  }
  // The robot drifted off the band: lay a fresh one from where it is.
  const double off_band =
      (in.pose.position() - b[std::min<size_t>(1, b.size() - 1)].pose.position()).norm();
  if (!last_stretch && off_band > options_.max_off_band &&
      band_.reset(in.pose, target_, obstacles)) {
    // The fresh band may be shorter: the cusp found on the old one is
    // clamped to it (the sense of travel is re-read on the next cycle).
    ++relaid_;
    cusp = std::min(cusp, b.size() - 1);
  }
  // A reverse stretch ahead: turn on the spot to face where the band leads
  // (its first bubble at least two lookaheads away), then lay the band
  // afresh from the turned pose. Reverse only if the turn is blocked or the
  // fresh band still starts backwards.
  if (direction > 0) reverse_allowed_ = false;
  if (options_.turn_on_spot && direction < 0 && !reverse_allowed_) {
    if (!turning_) {
      size_t k = b.size() - 1;
      for (size_t i = 1; i < b.size(); ++i) {
        if ((b[i].pose.position() - in.pose.position()).norm() >= 2.0 * options_.lookahead) {
          k = i;
          break;
        }
      }
      const Eigen::Vector2d to = b[k].pose.position() - in.pose.position();
      turn_heading_ = to.norm() > 1e-6 ? std::atan2(to.y(), to.x()) : in.pose.theta;
      turning_ = true;
      ++spot_turns_;
    }
    if (spotTurn(in, obstacles, &out)) return limit(out, in, dt);
    // The turn is over: a fresh band from here, driven as it comes.
    reverse_allowed_ = true;
    if (relay(in.pose, obstacles)) {
      ++relaid_;
      return limit(out, in, dt);  // this cycle: stand; the next follows the fresh band
    }
  }
  // Path tracking: pure pursuit, in the band's sense of travel, of the first
  // bubble at least `lookahead` away (not beyond the cusp), the curvature
  // within the Reeds-Shepp turning radius; slower near a cusp, stopped by
  // the safety governor if the arc held for the safety horizon would bring
  // the footprint within safety_margin of the map or the echoes.
  // Near an obstacle (a doorway's jamb) the aim comes closer, so that the
  // arc cuts no corner of the band: the lookahead at most three times the
  // footprint's clearance, and at least a quarter of it.
  const double lookahead =
      std::clamp(3.0 * b[0].clearance, 0.25 * options_.lookahead, options_.lookahead);
  size_t aim = cusp;
  for (size_t i = 1; i <= cusp; ++i) {
    if ((b[i].pose.position() - in.pose.position()).norm() >= lookahead) {
      aim = i;
      break;
    }
  }
  const double rho = limits_.turning_radius;
  double speed = f_v_ * (direction > 0 ? limits_.max_speed : limits_.max_reverse_speed);
  if (f_v_ > 1e-3) speed = std::max(speed, limits_.min_speed);
  if (cusp + 1 < b.size()) {
    const double to_cusp = (b[cusp].pose.position() - in.pose.position()).norm();
    speed = std::min(speed, std::max(limits_.min_speed, to_cusp));  // 1 m/s per m to the cusp
  }
  const Eigen::Vector2d aim_W = last_stretch ? target_.position() : b[aim].pose.position();
  const double kappa = std::clamp(PursuitCurvature(in.pose, aim_W), -1.0 / rho, 1.0 / rho);
  out.v = direction * speed;
  out.omega = out.v * kappa;
  if (SafetyGovernorHolds(
          in.pose, out.v, out.omega, options_.safety_horizon, options_.safety_margin,
          [&](const Pose2& p) { return band_.clearanceAt(p, obstacles).distance; })) {
    out.v = 0.0;
    out.omega = 0.0;
  }
  // Stopped for long: the way ahead is blocked.
  if (std::abs(out.v) > 1e-3) {
    stopped_since_ = -1.0;
  } else if (stopped_since_ < 0) {
    stopped_since_ = in.t;
  } else if (in.t - stopped_since_ > options_.stall_time) {
    out.status = LocalOutput::Status::kBlocked;
    out.reason =
        "the safety governor held the platform for " + FormatNumber(options_.stall_time) + " s";
  }
  return limit(out, in, dt);
}

bool FuzzyBandPlanner::relay(const Pose2& robot, const BandObstacles& obstacles) {
  if (fallback_.empty()) return band_.reset(robot, target_, obstacles);
  // From the fallback pose nearest the robot, or the next one if the robot
  // is already past it (nearer to the next than it is).
  size_t k = 0;
  for (size_t i = 1; i < fallback_.size(); ++i) {
    if ((fallback_[i].position() - robot.position()).norm() <
        (fallback_[k].position() - robot.position()).norm()) {
      k = i;
    }
  }
  if (k + 1 < fallback_.size() &&
      (fallback_[k + 1].position() - robot.position()).norm() <
          (fallback_[k + 1].position() - fallback_[k].position()).norm()) {
    ++k;
  }
  return layBand(robot, k, obstacles);
}

bool FuzzyBandPlanner::spotTurn(const LocalInput& in, const BandObstacles& obstacles,
                                LocalOutput* out) {
  const double error = WrapAngle(turn_heading_ - in.pose.theta);
  if (std::abs(error) <= options_.spot_turn_tolerance) {
    turning_ = false;
    return false;
  }
  const double omega = std::clamp(2.0 * error, -limits_.max_yaw_rate, limits_.max_yaw_rate);
  // The swept footprint over the next safety horizon must stay clear.
  const int n = 5;
  const double h = options_.safety_horizon / n;
  for (int k = 1; k <= n; ++k) {
    Pose2 p = in.pose;
    const double turn = omega * h * k;
    p.theta = WrapAngle(p.theta + (std::abs(turn) < std::abs(error) ? turn : error));
    if (band_.clearanceAt(p, obstacles).distance < options_.safety_margin) {
      turning_ = false;
      return false;
    }
  }
  out->v = 0.0;
  out->omega = omega;
  stopped_since_ = -1.0;  // turning is moving
  return true;
}

void DwaOptions::validate() const {
  if (speed_samples < 2) Fail("dwa.speed_samples", speed_samples, ">= 2");
  if (yaw_rate_samples < 2) Fail("dwa.yaw_rate_samples", yaw_rate_samples, ">= 2");
  Positive("dwa.horizon", horizon);
  Positive("dwa.sim_step", sim_step);
  NonNegative("dwa.heading_weight", heading_weight);
  NonNegative("dwa.clearance_weight", clearance_weight);
  NonNegative("dwa.speed_weight", speed_weight);
  NonNegative("dwa.progress_weight", progress_weight);
  Positive("dwa.clearance_cap", clearance_cap);
  Positive("dwa.lookahead", lookahead);
  Positive("dwa.stall_time", stall_time);
}

DwaPlanner::DwaPlanner(DwaOptions options, PlatformLimits limits, Polygon footprint_B)
    : LocalPlanner(limits),
      options_((options.validate(), std::move(options))),
      footprint_B_(std::move(footprint_B)),
      metric_(limits_.turning_radius) {}

bool DwaPlanner::startLeg(const Pose2& robot, const Pose2& target, const BandObstacles&,
                          const std::vector<Pose2>&) {
  target_ = target;
  path_ = metric_.sample(robot, target, 0.05);
  progress_ = 0;
  best_distance_ = std::numeric_limits<double>::infinity();
  best_time_ = -1.0;
  stuck_since_ = -1.0;
  reason_.clear();
  return true;
}

LocalOutput DwaPlanner::step(const LocalInput& in, const BandObstacles& obstacles, double dt) {
  LocalOutput out;
  const double to_target = (in.pose.position() - target_.position()).norm();
  if (to_target < limits_.arrive_tolerance) {
    out.status = LocalOutput::Status::kArrived;
    return limit(out, in, dt);
  }
  // Progress along the leg's path: the nearest sample ahead of the last one.
  for (size_t k = progress_; k < path_.size() && k < progress_ + 40; ++k) {
    if ((path_[k].pose.position() - in.pose.position()).norm() <
        (path_[progress_].pose.position() - in.pose.position()).norm()) {
      progress_ = k;
    }
  }
  size_t aim_k = progress_;
  while (aim_k + 1 < path_.size() &&
         (path_[aim_k].pose.position() - in.pose.position()).norm() < options_.lookahead) {
    ++aim_k;
  }
  const Eigen::Vector2d aim = path_[aim_k].pose.position();
  if (best_time_ < 0 || to_target < best_distance_ - 0.05) {
    best_distance_ = to_target;
    best_time_ = in.t;
  } else if (in.t - best_time_ > options_.stall_time) {
    out.status = LocalOutput::Status::kBlocked;
    reason_ = "no progress toward the node for " + FormatNumber(options_.stall_time) + " s";
    out.reason = reason_;
    return limit(out, in, dt);
  }
  // The dynamic window over one control cycle.
  const double cycle = std::max(dt, 1e-3);
  const double v_lo = std::max(-limits_.max_reverse_speed, in.v - limits_.max_accel * cycle);
  const double v_hi = std::min(limits_.max_speed, in.v + limits_.max_accel * cycle);
  const double w_lo = std::max(-limits_.max_yaw_rate, in.omega - limits_.max_yaw_accel * cycle);
  const double w_hi = std::min(limits_.max_yaw_rate, in.omega + limits_.max_yaw_accel * cycle);
  struct Candidate {
    double v, w, heading, clearance, speed, progress;
  };
  std::vector<Candidate> admissible;
  const int steps = std::max(1, int(std::round(options_.horizon / options_.sim_step)));
  for (int i = 0; i < options_.speed_samples; ++i) {
    const double v = v_lo + (v_hi - v_lo) * i / (options_.speed_samples - 1);
    for (int j = 0; j < options_.yaw_rate_samples; ++j) {
      const double w = w_lo + (w_hi - w_lo) * j / (options_.yaw_rate_samples - 1);
      Pose2 p = in.pose;
      double clearance = std::numeric_limits<double>::infinity();
      double travelled = 0.0, at_closest = 0.0;
      for (int k = 0; k < steps; ++k) {
        p.x += v * std::cos(p.theta) * options_.sim_step;
        p.y += v * std::sin(p.theta) * options_.sim_step;
        p.theta = WrapAngle(p.theta + w * options_.sim_step);
        travelled += std::abs(v) * options_.sim_step;
        // Echoes and the static map, as the band sees them.
        const Polygon fp = Transform(footprint_B_, p);
        Clearance c = obstacles.scene ? obstacles.scene->staticClearance(fp) : Clearance{};
        for (const auto& e : obstacles.echoes_W) {
          c.distance = std::min(c.distance, PolygonDiscDistance(fp, e, 0.0));
        }
        if (c.distance < clearance) {
          clearance = c.distance;
          at_closest = travelled;
        }
        if (clearance <= 0.0) break;
      }
      if (clearance <= 0.0) continue;
      // Admissible: the platform can stop before the closest approach.
      const double free_run = clearance + at_closest;
      if (std::abs(v) > std::sqrt(2.0 * limits_.max_accel * free_run)) continue;
      const double bearing = std::atan2(aim.y() - p.y, aim.x() - p.x);
      const double facing = v >= 0 ? p.theta : WrapAngle(p.theta + M_PI);
      const double heading = M_PI - std::abs(WrapAngle(bearing - facing));
      admissible.push_back({v, w, heading, std::min(clearance, options_.clearance_cap),
                            v >= 0 ? v : 0.5 * v, -(aim - Eigen::Vector2d(p.x, p.y)).norm()});
    }
  }
  if (admissible.empty()) {
    // Brake; blocked only if no velocity stays admissible for a second.
    if (stuck_since_ < 0) stuck_since_ = in.t;
    if (in.t - stuck_since_ > 1.0) {
      out.status = LocalOutput::Status::kBlocked;
      reason_ = "no admissible velocity in the dynamic window for 1 s";
      out.reason = reason_;
    }
    return limit(out, in, dt);
  }
  stuck_since_ = -1.0;
  // Each term scaled to [0, 1] over the candidates, then weighted.
  auto range = [&](auto field) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& c : admissible) {
      lo = std::min(lo, field(c));
      hi = std::max(hi, field(c));
    }
    return std::make_pair(lo, hi > lo ? hi - lo : 1.0);
  };
  const auto [h0, hr] = range([](const Candidate& c) { return c.heading; });
  const auto [c0, cr] = range([](const Candidate& c) { return c.clearance; });
  const auto [s0, sr] = range([](const Candidate& c) { return c.speed; });
  const auto [p0, pr] = range([](const Candidate& c) { return c.progress; });
  const Candidate* best = nullptr;
  double best_score = -std::numeric_limits<double>::infinity();
  for (const auto& c : admissible) {
    const double score = options_.heading_weight * (c.heading - h0) / hr +
                         options_.clearance_weight * (c.clearance - c0) / cr +
                         options_.speed_weight * (c.speed - s0) / sr +
                         options_.progress_weight * (c.progress - p0) / pr;
    if (score > best_score) {
      best_score = score;
      best = &c;
    }
  }
  out.v = best->v;
  out.omega = best->w;
  out.f_v = std::abs(out.v) / limits_.max_speed;
  return limit(out, in, dt);
}

}  // namespace mobman
