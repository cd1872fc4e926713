#include "paper_checks.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mobman {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// |v| above this the platform is driving [m/s] (the planners' creep speeds
// are above it, a platform holding still is below).
constexpr double kDrivingSpeed = 0.02;
// The approach to the doorway the speed in it is compared with [s].
constexpr double kApproach = 10.0;
// After the doorway the platform is given this long to reach its cruise
// speed before its steadiness is measured [s].
constexpr double kSettle = 2.0;
// Steady speed: coefficient of variation of v below this (the paper's Fig.
// 14 shows a flat line; 15 % leaves room for the band's steering).
constexpr double kSteadyCv = 0.15;
// Slower in the doorway: its mean speed below this fraction of the speed
// on the approach to it.
constexpr double kSlowerFraction = 0.8;
// Joints other than the waist and the shoulder count as still within this
// of their pose while the platform drives [rad] (the tracking error of the
// arm's controller under the platform's accelerations is a few mrad).
constexpr double kStillJoint = 0.02;

struct Window {
  double t0 = kNaN, t1 = kNaN;
  bool valid() const { return std::isfinite(t0) && std::isfinite(t1) && t1 > t0; }
};

double Mean(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  double s = 0;
  for (double x : v) s += x;
  return s / double(v.size());
}

double Sd(const std::vector<double>& v) {
  if (v.size() < 2) return kNaN;
  const double m = Mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / double(v.size() - 1));
}

std::vector<double> Speeds(const std::vector<NavigationSample>& samples, const Window& w) {
  std::vector<double> v;
  for (const auto& s : samples) {
    if (s.t >= w.t0 && s.t <= w.t1) v.push_back(std::abs(s.v));
  }
  return v;
}

double FirstEvent(const NavigationResult& r, const std::string& kind, double after = -1.0) {
  for (const auto& e : r.events) {
    if (e.kind == kind && e.t > after) return e.t;
  }
  return kNaN;
}

}  // namespace

nlohmann::ordered_json PaperChecks(const Scenario& sc, const NavigationResult& r,
                                   const std::vector<NavigationSample>& samples) {
  using J = nlohmann::ordered_json;
  J checks = J::object();
  // The doorway: the longest stretch the cooperative planner drove in its
  // narrow-passage mode (d_v below cooperative.narrow_dv) before the band
  // was first cut (the return and the other route come after).
  const double cut = FirstEvent(r, "band_separated");
  Window door;
  {
    double from = kNaN;
    for (size_t k = 0; k <= samples.size(); ++k) {
      const bool narrow =
          k < samples.size() && samples[k].arm_mode == "narrow" && !(samples[k].t > cut);
      if (narrow && std::isnan(from)) from = samples[k].t;
      if (!narrow && std::isfinite(from)) {
        const double to = samples[k - 1].t;
        if (!door.valid() || to - from > door.t1 - door.t0) door = {from, to};
        from = kNaN;
      }
    }
  }
  const Window before{door.t0 - kApproach, door.t0};
  const Window steady{door.t1 + kSettle, std::isfinite(cut) ? cut : r.time};
  const std::vector<double> vd = Speeds(samples, door), vb = Speeds(samples, before),
                            vs = Speeds(samples, steady);
  const double door_mean = Mean(vd), before_mean = Mean(vb), steady_mean = Mean(vs),
               steady_sd = Sd(vs);
  {
    J c = {{"doorway_from", door.t0},
           {"doorway_to", door.t1},
           {"doorway_mean_speed", door_mean},
           {"approach_mean_speed", before_mean},
           {"after_mean_speed", steady_mean},
           {"paper", "slows down in the doorway, t = 36-42 s (Fig. 14)"}};
    c["pass"] = door.valid() && vb.size() > 1 && door_mean < kSlowerFraction * before_mean;
    c["criterion"] = "doorway mean speed < 0.8 x the mean speed over the 10 s before it";
    if (!door.valid()) {
      c["note"] = "no narrow passage was driven";
    } else if (door.t0 > 42.0 || door.t1 < 36.0 || door.t0 < 30.0 || door.t1 > 48.0) {
      c["note"] = "differs from the paper: the narrow passage is driven at t = " +
                  FormatNumber(door.t0, 4) + "-" + FormatNumber(door.t1, 4) +
                  " s, the paper's doorway at 36-42 s";
    }
    checks["slows_in_doorway"] = c;
  }
  {
    const double cv = steady_sd / steady_mean;
    J c = {{"from", steady.t0},
           {"to", steady.t1},
           {"mean_speed", steady_mean},
           {"sd_speed", steady_sd},
           {"cv", cv},
           {"paper", "constant speed, t = 42-58 s (Fig. 14)"}};
    c["pass"] = steady.valid() && steady.t1 - steady.t0 >= 3.0 && cv < kSteadyCv;
    c["criterion"] =
        "over at least 3 s from 2 s after the doorway to the band's cut, sd / mean < 0.15";
    if (steady.valid() && (std::abs(steady.t0 - 42.0) > 4.0 || std::abs(steady.t1 - 58.0) > 4.0)) {
      c["note"] = "differs from the paper: steady from t = " + FormatNumber(steady.t0, 4) + " to " +
                  FormatNumber(steady.t1, 4) + " s, the paper's 42-58 s";
    }
    checks["steady_speed_after_doorway"] = c;
  }
  {
    // While driving in the travel pose, away from mode switches (the arm's
    // reference moves between poses take up to arm_min_move_time or the
    // speed-limited time; 1 s more for the tracking to settle).
    double max_other = 0.0, max_ws = 0.0;
    int other_joint = -1;
    long n_driving = 0;
    std::vector<double> switches;
    for (size_t k = 1; k < samples.size(); ++k) {
      if (samples[k].arm_mode != samples[k - 1].arm_mode) switches.push_back(samples[k].t);
    }
    const Eigen::VectorXd& travel = r.travel_pose;
    const double move = r.narrow_pose.size() == travel.size()
                            ? (r.narrow_pose - travel).lpNorm<Eigen::Infinity>()
                            : 0.0;
    const double settle =
        std::max(sc.closed_loop.arm_min_move_time, 1.875 * move / sc.closed_loop.arm_max_speed) +
        1.0;
    for (const auto& s : samples) {
      if (s.arm_mode != "travel" || std::abs(s.v) < kDrivingSpeed) continue;
      bool near_switch = s.t < settle;
      for (double t : switches) near_switch = near_switch || (s.t >= t && s.t < t + settle);
      if (near_switch) continue;
      ++n_driving;
      for (int j = 0; j < s.q_arm.size(); ++j) {
        const double d = std::abs(s.q_arm[j] - travel[j]);
        if (j < 2) {
          max_ws = std::max(max_ws, d);
        } else if (d > max_other) {
          max_other = d;
          other_joint = j;
        }
      }
    }
    J c = {{"driving_samples", n_driving},
           {"waist_shoulder_max_motion", max_ws},
           {"other_joints_max_motion", max_other},
           {"paper", "only the waist and the shoulder move while the platform drives (Fig. 15)"}};
    c["worst_other_joint"] = other_joint;
    c["pass"] = n_driving > 0 && max_other < kStillJoint;
    c["criterion"] = "elbow and wrist within 0.02 rad of the travel pose while driving";
    if (n_driving > 0 && max_ws < 0.01) {
      c["note"] =
          "differs from the paper: the fuzzy correction moved the waist and the shoulder "
          "by only " +
          FormatNumber(max_ws, 3) + " rad; the paper's Fig. 15 shows them moving visibly";
    }
    checks["only_waist_and_shoulder_move"] = c;
  }
  {
    std::string node;
    double t_return = kNaN, t_replan = kNaN;
    if (std::isfinite(cut)) {
      for (const auto& e : r.events) {
        if (e.t < cut) continue;
        if (e.kind == "return_to_node" && node.empty()) {
          node = e.node;
          t_return = e.t;
        }
        if (e.kind == "replanned" && std::isnan(t_replan)) t_replan = e.t;
      }
    }
    J c = {{"band_cut_at", cut},
           {"returned_to", node},
           {"return_at", t_return},
           {"replanned_at", t_replan},
           {"replans", r.replans},
           {"paper", "meets the moving obstacle, returns to node E, replans"}};
    c["pass"] = std::isfinite(cut) && node == "E" && std::isfinite(t_replan);
    if (std::isfinite(cut) && node != "E" && !node.empty()) {
      c["note"] = "returned to node " + node + ", not E";
    }
    checks["returns_to_node_e_and_replans"] = c;
  }
  {
    J c = {{"reached_goal", r.reached_goal},
           {"time_to_goal", r.time_to_goal},
           {"collisions", r.collisions},
           {"min_clearance", r.min_clearance},
           {"min_stability_margin", r.min_stability_margin},
           {"paper", "reaches the goal without collision, stable throughout (Figs. 16-19)"}};
    c["pass"] = r.reached_goal && r.collisions == 0 && r.min_stability_margin > 0;
    checks["goal_without_collision_stable"] = c;
  }
  return checks;
}

}  // namespace mobman
