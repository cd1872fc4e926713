// Local planners of the platform behind one interface: the paper's fuzzy
// elastic band (Section 3.2, Fig. 3) and, as the baseline practitioners
// use, the dynamic window approach (Fox, Burgard and Thrun, 1997,
// doi:10.1109/100.580977). A local planner drives one leg of the roadmap
// route (from the robot to the next node) and says when it arrived or when
// the leg is blocked; the Navigator decides what to do then.
#ifndef MOBMAN_PLANNING_LOCAL_PLANNER_H_
#define MOBMAN_PLANNING_LOCAL_PLANNER_H_

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mobman/control/fuzzy.h"
#include "mobman/planning/elastic_band.h"
#include "mobman/planning/scene.h"

namespace mobman {

/// Motion limits and tolerances shared by the local planners.
struct PlatformLimits {
  double max_speed = 0.5;           ///< |v| [m/s], > 0
  double min_speed = 0.03;          ///< creeping speed while F_v > 0 [m/s], >= 0
  double max_reverse_speed = 0.25;  ///< |v| backwards [m/s], >= 0
  double max_yaw_rate = 1.0;        ///< |omega| [rad/s], > 0
  double max_accel = 0.5;           ///< |dv/dt| [m/s^2], > 0
  double max_yaw_accel = 2.0;       ///< |domega/dt| [rad/s^2], > 0
  double turning_radius = 0.5;      ///< rho of the Reeds-Shepp paths [m], > 0
  double arrive_tolerance = 0.12;   ///< a node is reached within this distance [m], > 0
  /// Throws InputError naming the field ("platform.max_speed = 0, must be > 0").
  void validate() const;
};

/// One planning cycle's view of the world.
struct LocalInput {
  double t = 0.0;                        ///< [s]
  Pose2 pose;                            ///< the platform (W)
  double v = 0.0, omega = 0.0;           ///< its current velocities [m/s, rad/s]
  const UltrasonicScan* scan = nullptr;  ///< the latest scan (may be older than t)
  double sonar_range = 3.0;              ///< the sensors' maximum range [m]
  double q_s = 0.0;                      ///< the arm's stability position, normalised to [-1, 1]
  double distance_to_go = 0.0;           ///< along the rest of the route [m]
};

/// One planning cycle's command and the planner's normalised signals.
struct LocalOutput {
  enum class Status { kMoving, kArrived, kBlocked };
  Status status = Status::kMoving;
  double v = 0.0, omega = 0.0;  ///< the command [m/s, rad/s]
  /// The fuzzy planner's inputs and outputs, normalised (the DWA reports
  /// f_v = |v| / max_speed and x_g = 0).
  double d_v = 0.0, e_v = 0.0, q_s = 0.0, f_v = 0.0, x_g = 0.0;
  std::string reason;  ///< why blocked
};

/// A local planner of the platform: it drives one leg of the route at a time.
class LocalPlanner {
 public:
  virtual ~LocalPlanner() = default;
  virtual const char* name() const = 0;
  /// Begins a leg from the robot's pose to `target`. `fallback` is the
  /// roadmap's own way there (its nodes at their own headings, certified
  /// free), for a planner that needs another way when the direct one fails.
  /// Returns false if the leg is blocked from the start (reason() says why).
  virtual bool startLeg(const Pose2& robot, const Pose2& target, const BandObstacles& obstacles,
                        const std::vector<Pose2>& fallback = {}) = 0;
  /// One cycle, dt after the previous one [s].
  virtual LocalOutput step(const LocalInput& in, const BandObstacles& obstacles, double dt) = 0;
  virtual const std::string& reason() const = 0;
  const PlatformLimits& limits() const { return limits_; }
  /// The command limited by the accelerations over dt and the speeds.
  LocalOutput limit(LocalOutput out, const LocalInput& in, double dt) const;

 protected:
  explicit LocalPlanner(PlatformLimits limits);
  PlatformLimits limits_;
};

/// The normalised d_v of Section 3.2 from a scan: (d_min - d_a) / range,
/// clipped to [0, 1], negative when the nearest echo is to the left (for the
/// side sensors) or behind (for the front and back ones), positive to the
/// right or in front; +(range - d_a) / range when nothing is seen.
double NormalisedDv(const UltrasonicScan* scan, double range, double approach_distance);

/// The band tracker's safety governor: true (hold the platform) if the
/// command (v, omega) held for `horizon` [s] (five Euler steps) brings the
/// footprint within `margin` [m] of an obstacle at a pose no farther from it
/// than the platform is now. An arc that only moves away from what the
/// platform is already too close to is allowed. `clearance` gives the
/// footprint's clearance at a pose [m].
bool SafetyGovernorHolds(const Pose2& pose, double v, double omega, double horizon, double margin,
                         const std::function<double(const Pose2&)>& clearance);

/// Settings of the fuzzy elastic-band planner (Section 3.2).
struct FuzzyBandOptions {
  std::string rules;  ///< FLL rule file (default: studies/rules/platform.fll)
  /// Non-empty: the rule base's FLL text itself, used instead of reading
  /// `rules`, which then only names it in messages (a study's variant of the
  /// rules, built in memory). Not a scenario key.
  std::string rules_text;
  double approach_distance = 0.3;  ///< d_a: the given minimum approach distance [m], >= 0
  double longest_edge = 3.0;       ///< chi: e_v is normalised by it [m], > 0
  double lookahead = 0.4;          ///< pure-pursuit distance along the band [m], > 0
  double safety_horizon = 0.5;     ///< the command's arc is checked this far ahead [s], > 0
  double safety_margin = 0.03;     ///< least clearance along that arc [m], >= 0
  /// A robot farther than this from the band's next bubble gets a fresh band [m], > 0
  double max_off_band = 0.3;
  /// Held by the safety governor this long: the leg is blocked [s], > 0
  double stall_time = 5.0;
  /// A differential drive turns on the spot: where the band would have the
  /// platform reverse, it turns to face the way it is going (if its swept
  /// footprint stays safety_margin clear) and the band is laid afresh from
  /// there; it reverses only where that turn is blocked or the fresh band
  /// still starts backwards (a cusp the band cannot avoid). false: the
  /// band's cusps are driven as Reeds-Shepp manoeuvres.
  bool turn_on_spot = true;
  /// The spot turn ends within this of the heading it aims at [rad], > 0.
  double spot_turn_tolerance = 0.15;
  ElasticBandOptions band;
  void validate() const;
};

/// The paper's planner: the fuzzy rule base (d_v, e_v, q_s) -> (F_v, X_G)
/// and the elastic band; the platform follows the band by pure pursuit at
/// F_v times its maximum speed.
class FuzzyBandPlanner : public LocalPlanner {
 public:
  /// Loads the rule file (InputError naming it, its line and the term) and
  /// checks it has inputs d_v, e_v, q_s and outputs F_v, X_G.
  FuzzyBandPlanner(FuzzyBandOptions options, PlatformLimits limits, Polygon footprint_B);
  const char* name() const override { return "fuzzy-band"; }
  bool startLeg(const Pose2& robot, const Pose2& target, const BandObstacles& obstacles,
                const std::vector<Pose2>& fallback = {}) override;
  LocalOutput step(const LocalInput& in, const BandObstacles& obstacles, double dt) override;
  const std::string& reason() const override { return band_.reason(); }
  const ElasticBand& band() const { return band_; }
  /// Bands laid afresh on this leg after a gap the update could not fill.
  int relaid() const { return relaid_; }
  const FuzzyEngine& engine() const { return engine_; }
  /// Spot turns made on this leg instead of reversing.
  int spotTurns() const { return spot_turns_; }

 private:
  /// The turn on the spot toward turn_heading_; false once it is over (done
  /// or blocked: *out untouched then).
  bool spotTurn(const LocalInput& in, const BandObstacles& obstacles, LocalOutput* out);
  // A fresh band from the robot: straight to the target, else through the
  // fallback poses from the one the robot is at or before.
  bool relay(const Pose2& robot, const BandObstacles& obstacles);
  // The band from the robot to the target: the direct one, or the one
  // through fallback_[from...] if the direct one does not fit or has more
  // cusps than it.
  bool layBand(const Pose2& robot, size_t from, const BandObstacles& obstacles);
  FuzzyBandOptions options_;
  FuzzyEngine engine_;
  ElasticBand band_;
  Pose2 target_;
  std::vector<Pose2> fallback_;
  int in_dv_, in_ev_, in_qs_, out_fv_, out_xg_;
  double f_v_ = 0.0;
  int relaid_ = 0;
  double stopped_since_ = -1.0;
  bool turning_ = false;          // a spot turn is under way
  bool reverse_allowed_ = false;  // the spot turn did not help: this reverse stretch is driven
  double turn_heading_ = 0.0;
  int spot_turns_ = 0;
};

/// Settings of the dynamic-window baseline planner.
struct DwaOptions {
  int speed_samples = 11;         ///< v samples in the window, >= 2
  int yaw_rate_samples = 21;      ///< omega samples, >= 2
  double horizon = 1.5;           ///< forward simulation [s], > 0
  double sim_step = 0.1;          ///< its step [s], > 0
  double heading_weight = 0.8;    ///< alpha of the objective, >= 0
  double clearance_weight = 0.3;  ///< beta, >= 0
  double speed_weight = 0.2;      ///< gamma, >= 0
  /// Weight of the closeness of the arc's end to the aim point, >= 0 (the
  /// path-following term of common implementations; 0 gives Fox et al.'s).
  double progress_weight = 1.0;
  double clearance_cap = 1.0;  ///< clearances above this count as this [m], > 0
  double lookahead = 0.6;      ///< target point along the leg's path [m], > 0
  double stall_time = 6.0;     ///< no progress for this long: blocked [s], > 0
  void validate() const;
};

/// The dynamic window approach on the same sensing: velocities reachable in
/// one cycle, forward-simulated arcs, admissible if the platform can stop
/// before the nearest obstacle on the arc, scored by heading to a point
/// along the leg's Reeds-Shepp path, clearance, speed and progress to that
/// point, each scaled to [0, 1] over the window's candidates.
class DwaPlanner : public LocalPlanner {
 public:
  DwaPlanner(DwaOptions options, PlatformLimits limits, Polygon footprint_B);
  const char* name() const override { return "dwa"; }
  bool startLeg(const Pose2& robot, const Pose2& target, const BandObstacles& obstacles,
                const std::vector<Pose2>& fallback = {}) override;
  LocalOutput step(const LocalInput& in, const BandObstacles& obstacles, double dt) override;
  const std::string& reason() const override { return reason_; }

 private:
  DwaOptions options_;
  Polygon footprint_B_;
  ReedsShepp metric_;
  std::vector<PathSample> path_;
  Pose2 target_;
  size_t progress_ = 0;
  double best_distance_ = 0.0, best_time_ = 0.0, stuck_since_ = -1.0;
  std::string reason_;
};

/// The default platform rule file shipped with mobman.
std::string DefaultPlatformRules();

}  // namespace mobman

#endif  // MOBMAN_PLANNING_LOCAL_PLANNER_H_
