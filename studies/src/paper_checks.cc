#include "paper_checks.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "mobman/model/input_limits.h"
#include "mobman/planning/local_planner.h"

namespace mobman {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
// |v| above this the platform is driving [m/s] (the planners' creep speeds
// are above it, a platform holding still is below).
constexpr double kDrivingSpeed = 0.02;
// The approach to the doorway, reported beside the cruise speed [s].
constexpr double kApproach = 10.0;
// After the doorway the platform is given this long to reach its cruise
// speed before its steadiness is measured [s].
constexpr double kSettle = 2.0;
// Steady speed: coefficient of variation of v below this (the paper's Fig.
// 14 shows a flat line; 15 % leaves room for the band's steering).
constexpr double kSteadyCv = 0.15;
// Slower in the doorway: its mean speed below this fraction of the cruise
// speed before it (docs/paper-notes.md, "Fig. 14: slower than what").
constexpr double kSlowerFraction = 0.8;
// Joints other than the waist and the shoulder count as still within this
// of their pose while the platform drives [rad] (the tracking error of the
// arm's controller under the platform's accelerations is a few mrad).
constexpr double kStillJoint = 0.02;
// ... and the waist or the shoulder moves through at least this [rad]: a
// motion Fig. 15 shows at a glance (its waist and shoulder sweep tenths of
// a radian); the fuzzy correction X_G alone moves them by millimetres.
constexpr double kMovingJoint = 0.05;
// Stable throughout: the ZMP margin stays above this fraction of its value
// at rest (a margin near zero is a robot about to tip).
constexpr double kStableFraction = 0.5;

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

double Median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  const size_t h = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + h, v.end());
  if (v.size() % 2 == 1) return v[h];
  return 0.5 * (v[h] + *std::max_element(v.begin(), v.begin() + h));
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

// The doorway: the first stretch the platform's footprint overlaps the
// scenario's doorway opening (paper_checks.doorway) before the band was
// first cut; without one, the longest stretch the cooperative planner drove
// in its narrow-passage mode (d_v below cooperative.narrow_dv) before it.
Window DoorwayWindow(const Scenario& sc, const Polygon& footprint,
                     const std::vector<NavigationSample>& samples, double cut) {
  Window door;
  if (sc.doorway.size() == 4) {
    const Polygon opening = {{sc.doorway[0], sc.doorway[1]},
                             {sc.doorway[2], sc.doorway[1]},
                             {sc.doorway[2], sc.doorway[3]},
                             {sc.doorway[0], sc.doorway[3]}};
    for (const NavigationSample& s : samples) {
      if (s.t > cut) break;
      const bool in = PolygonsIntersect(Transform(footprint, s.pose), opening);
      if (in && std::isnan(door.t0)) door.t0 = s.t;
      if (in) door.t1 = s.t;
      if (!in && std::isfinite(door.t0)) break;
    }
    return door;
  }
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
  return door;
}

// The platform's cruise speed before t: the median |v| of the samples from
// the start to t at which it drives (|v| above kDrivingSpeed): what it drove
// at, not what the route's last turn or a cabinet beside it left of it.
double CruiseSpeed(const std::vector<NavigationSample>& samples, double t) {
  std::vector<double> v;
  for (const auto& s : samples) {
    if (s.t >= t) break;
    if (std::abs(s.v) > kDrivingSpeed) v.push_back(std::abs(s.v));
  }
  return v.size() > 1 ? Median(std::move(v)) : kNaN;
}

// Fig. 14: slower in the doorway than the platform's cruise speed before it
// (eq. 20's speed rule slows it where the band is narrow), steady after it.
void CheckSpeeds(const Scenario& sc, const Polygon& footprint, const NavigationResult& r,
                 const std::vector<NavigationSample>& samples, double cut, PaperChecksResult* out) {
  const Window door = DoorwayWindow(sc, footprint, samples, cut);
  const Window before{door.t0 - kApproach, door.t0};
  const Window steady{door.t1 + kSettle, std::isfinite(cut) ? cut : r.time};
  const std::vector<double> vd = Speeds(samples, door), vb = Speeds(samples, before),
                            vs = Speeds(samples, steady);
  DoorwayCheck& d = out->slows_in_doorway;
  d.from = door.t0;
  d.to = door.t1;
  d.mean_speed = Mean(vd);
  d.approach_mean_speed = Mean(vb);
  d.after_mean_speed = Mean(vs);
  d.cruise_speed = door.valid() ? CruiseSpeed(samples, door.t0) : kNaN;
  d.pass = door.valid() && std::isfinite(d.cruise_speed) &&
           d.mean_speed < kSlowerFraction * d.cruise_speed;
  if (!door.valid()) {
    d.note = "no narrow passage was driven";
  } else if (door.t0 > 42.0 || door.t1 < 36.0 || door.t0 < 30.0 || door.t1 > 48.0) {
    d.note =
        "differs from the paper: the narrow passage is driven at t = " + FormatNumber(door.t0, 4) +
        "-" + FormatNumber(door.t1, 4) + " s, the paper's doorway at 36-42 s";
  }
  SteadySpeedCheck& c = out->steady_speed_after_doorway;
  c.from = steady.t0;
  c.to = steady.t1;
  c.mean_speed = d.after_mean_speed;
  c.sd_speed = Sd(vs);
  c.cv = c.sd_speed / c.mean_speed;
  c.pass = steady.valid() && steady.t1 - steady.t0 >= 3.0 && c.cv < kSteadyCv;
  if (steady.valid() && (std::abs(steady.t0 - 42.0) > 4.0 || std::abs(steady.t1 - 58.0) > 4.0)) {
    c.note = "differs from the paper: steady from t = " + FormatNumber(steady.t0, 4) + " to " +
             FormatNumber(steady.t1, 4) + " s, the paper's 42-58 s";
  }
}

// Fig. 15: while the platform drives (in the travel or the narrow
// configuration, mode switches included: they are reconfigurations while
// driving), the elbow and the wrist keep their angles and the waist and the
// shoulder move. After the start's settling only.
ArmJointsCheck CheckArmJoints(const Scenario& sc, const NavigationResult& r,
                              const std::vector<NavigationSample>& samples) {
  ArmJointsCheck c;
  const Eigen::VectorXd& travel = r.travel_pose;
  const double settle = sc.closed_loop.arm_min_move_time + 1.0;
  Eigen::VectorXd ws_min, ws_max;
  for (const auto& s : samples) {
    if (s.arm_mode == "task" || std::abs(s.v) < kDrivingSpeed || s.t < settle) continue;
    ++c.driving_samples;
    if (ws_min.size() == 0) ws_min = ws_max = s.q_arm;
    ws_min = ws_min.cwiseMin(s.q_arm);
    ws_max = ws_max.cwiseMax(s.q_arm);
    for (int j = 2; j < s.q_arm.size(); ++j) {
      const double d = std::abs(s.q_arm[j] - travel[j]);
      if (d > c.other_joints_max_motion) {
        c.other_joints_max_motion = d;
        c.worst_other_joint = j;
      }
    }
  }
  if (c.driving_samples > 0) c.waist_shoulder_range = (ws_max - ws_min).head(2).maxCoeff();
  c.pass = c.driving_samples > 0 && c.other_joints_max_motion < kStillJoint &&
           c.waist_shoulder_range >= kMovingJoint;
  return c;
}

// Section 5: the band cut, the return to the node the robot passed last
// (the paper's E: the node past the doorway) and the replanning.
ReturnCheck CheckReturn(const NavigationResult& r, double cut) {
  ReturnCheck c;
  c.band_cut_at = cut;
  c.replans = r.replans;
  std::string last = "start";  // the node the robot passed last before the cut
  for (const auto& e : r.events) {
    if (e.t > cut) break;
    if (e.kind == "node_reached") last = e.node;
  }
  if (std::isfinite(cut)) {
    for (const auto& e : r.events) {
      if (e.t < cut) continue;
      if (e.kind == "return_to_node" && c.returned_to.empty()) {
        c.returned_to = e.node;
        c.return_at = e.t;
      }
      if (e.kind == "replanned" && std::isnan(c.replanned_at)) c.replanned_at = e.t;
    }
  }
  c.pass = std::isfinite(cut) && !c.returned_to.empty() && c.returned_to == last &&
           std::isfinite(c.replanned_at);
  if (std::isfinite(cut) && !c.returned_to.empty() && c.returned_to != last) {
    c.note = "returned to node " + c.returned_to + ", not to " + last + ", the node it passed last";
  } else if (c.pass && c.returned_to != "E") {
    c.note = "returned to node " + c.returned_to +
             ", the node it passed last (the paper's E; this roadmap's route does not pass E)";
  }
  return c;
}

// Stable throughout, read as: the ZMP margin never fell below half of its
// value at rest in the start configuration (the first sample).
GoalCheck CheckGoal(const NavigationResult& r, const std::vector<NavigationSample>& samples) {
  GoalCheck c;
  c.reached_goal = r.reached_goal;
  c.time_to_goal = r.time_to_goal;
  c.collisions = r.collisions;
  c.arm_collisions = r.arm_collisions;
  c.min_clearance = r.min_clearance;
  c.min_stability_margin = r.min_stability_margin;
  c.rest_stability_margin = samples.empty() ? kNaN : samples.front().zmp_margin;
  c.stability_margin_over_rest = r.min_stability_margin / c.rest_stability_margin;
  c.pass = r.reached_goal && r.collisions == 0 && r.arm_collisions == 0 &&
           c.rest_stability_margin > 0 && c.stability_margin_over_rest >= kStableFraction;
  return c;
}

}  // namespace

PaperChecksResult EvaluatePaperChecks(const Scenario& sc, const Polygon& footprint,
                                      const NavigationResult& r,
                                      const std::vector<NavigationSample>& samples) {
  PaperChecksResult out;
  // Section 5's order: the doorway, the steady corridor, the trolley's cut
  // of the band, the return. With the doorway declared, the cut is the
  // first after the platform passed it (on other samples of the roadmap the
  // band can be cut before it, at a jamb on the approach, and the robot
  // comes back and passes the doorway later; that cut is not the paper's);
  // without, the first.
  double cut = FirstEvent(r, "band_separated");
  if (sc.doorway.size() == 4) {
    const Window door = DoorwayWindow(sc, footprint, samples, kInf);
    if (door.valid()) cut = FirstEvent(r, "band_separated", door.t1);
  }
  CheckSpeeds(sc, footprint, r, samples, cut, &out);
  out.only_waist_and_shoulder_move = CheckArmJoints(sc, r, samples);
  out.returns_to_node_e_and_replans = CheckReturn(r, cut);
  out.goal_without_collision_stable = CheckGoal(r, samples);
  return out;
}

const std::vector<std::string>& PaperChecksResult::Names() {
  static const std::vector<std::string> names = {
      "slows_in_doorway", "steady_speed_after_doorway", "only_waist_and_shoulder_move",
      "returns_to_node_e_and_replans", "goal_without_collision_stable"};
  return names;
}

bool PaperChecksResult::pass(const std::string& name) const {
  if (name == "slows_in_doorway") return slows_in_doorway.pass;
  if (name == "steady_speed_after_doorway") return steady_speed_after_doorway.pass;
  if (name == "only_waist_and_shoulder_move") return only_waist_and_shoulder_move.pass;
  if (name == "returns_to_node_e_and_replans") return returns_to_node_e_and_replans.pass;
  if (name == "goal_without_collision_stable") return goal_without_collision_stable.pass;
  throw InputError("paper check '" + name + "': not one of the paper's checks");
}

int PaperChecksResult::passed() const {
  int n = 0;
  for (const std::string& name : Names()) n += pass(name);
  return n;
}

std::string ConstantSpeedRules(const std::string& fll) {
  std::istringstream in(fll);
  std::ostringstream out;
  bool in_fv = false, found = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("OutputVariable:", 0) == 0 || line.rfind("InputVariable:", 0) == 0 ||
        line.rfind("RuleBlock:", 0) == 0) {
      in_fv = line.find("F_v") != std::string::npos && line.rfind("OutputVariable:", 0) == 0;
      found = found || in_fv;
    }
    const std::string key = "  term: ";
    if (in_fv && line.rfind(key, 0) == 0 && line.find(" Constant ") != std::string::npos) {
      const std::string name = line.substr(key.size(), line.find(' ', key.size()) - key.size());
      if (name != "Z") line = key + name + " Constant 0.500";
    }
    out << line << "\n";
  }
  if (!found) throw InputError("platform rules: no OutputVariable F_v to make constant");
  return out.str();
}

std::vector<PaperCheckVariant> PaperCheckVariants(const Scenario& base) {
  std::vector<PaperCheckVariant> v;
  {
    PaperCheckVariant c{"slows_in_doorway", "constant_speed",
                        "the fuzzy speed rule replaced by a constant speed (every F_v term 0.5 of "
                        "the maximum, the steering rules kept): nothing slows the platform in the "
                        "doorway but the safety check",
                        base, ""};
    // The doorway before the band's cut (33.9 s in the default run).
    c.scenario.run.t_max = std::min(base.run.t_max, 60.0);
    c.rules_text = ConstantSpeedRules(ReadInputFile(
        base.band.rules.empty() ? DefaultPlatformRules() : base.band.rules, "platform rules"));
    v.push_back(c);
  }
  {
    PaperCheckVariant c{"steady_speed_after_doorway", "sonar_dropout",
                        "the sonar returns garbage from t = 30 s (faults.sonar_garbage_at): the "
                        "platform stops in the corridor after the doorway",
                        base, ""};
    // Inside the default run's steady stretch (27.5-33.9 s: from 2 s after
    // the doorway to the band's cut).
    c.scenario.faults.sonar_garbage_at = 30.0;
    v.push_back(c);
  }
  {
    PaperCheckVariant c{"only_waist_and_shoulder_move", "elbow_folds_in_narrow_passages",
                        "the narrow-passage configuration folds the elbow to 1.6 rad (and the "
                        "shoulder upright), as this planner did before 2026-12-18",
                        base, ""};
    Eigen::VectorXd narrow = base.cooperative.travel_pose;
    if (narrow.size() == 0) narrow = (Eigen::VectorXd(5) << 0.0, 0.2, 1.2, 0.0, 0.0).finished();
    if (narrow.size() >= 3) narrow.head(3) << 0.0, 0.0, 1.6;
    c.scenario.cooperative.narrow_pose = narrow;
    c.scenario.run.t_max = std::min(base.run.t_max, 50.0);  // past the doorway
    v.push_back(c);
  }
  {
    PaperCheckVariant c{"returns_to_node_e_and_replans", "no_moving_obstacle",
                        "no moving obstacle: nothing cuts the band, so there is no return", base,
                        ""};
    c.scenario.scene.moving.clear();
    // Past the time the trolley cut the band in the default run (33.9 s).
    c.scenario.run.t_max = std::min(base.run.t_max, 70.0);
    v.push_back(c);
  }
  {
    PaperCheckVariant c{"goal_without_collision_stable", "heavy_payload_far_out",
                        "a 12 kg payload (ten times Table 1's 1.2 kg) held out to the side (waist "
                        "1.57 rad, shoulder 1.2 rad, elbow 0.3 rad) in every configuration, the "
                        "arm's divergence limit lifted so that the run goes on while the arm "
                        "sags under it: the ZMP moves toward the support polygon's side",
                        base, ""};
    c.scenario.closed_loop.payload = 12.0;
    c.scenario.closed_loop.divergence_arm_error = 100.0;
    Eigen::VectorXd out = base.cooperative.travel_pose;
    if (out.size() == 0) out = Eigen::VectorXd::Zero(5);
    if (out.size() >= 3) out.head(3) << 1.57, 1.2, 0.3;
    c.scenario.cooperative.travel_pose = out;
    c.scenario.cooperative.narrow_pose = out;
    c.scenario.run.t_max = std::min(base.run.t_max, 30.0);  // the arm sags within seconds
    v.push_back(c);
  }
  return v;
}

}  // namespace mobman
