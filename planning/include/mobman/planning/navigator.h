// The platform's navigation scheme of Section 3 (Fig. 3): the roadmap route
// driven leg by leg by a local planner; when a leg is blocked (the band's
// bubbles separate), the robot returns to the previous roadmap node, the
// blocked edge is invalidated and the roadmap is queried again from there
// (Section 5: "the robot moves back to the node E ... and chooses an optimal
// path to reach its goal"). The kinematic platform that runs it without the
// dynamics is in navigation_supervisor.h.
#ifndef MOBMAN_PLANNING_NAVIGATOR_H_
#define MOBMAN_PLANNING_NAVIGATOR_H_

#include <string>
#include <vector>

#include "mobman/planning/local_planner.h"
#include "mobman/planning/roadmap.h"

namespace mobman {

/// Something that happened, for events.csv.
struct NavigationEvent {
  double t = 0.0;
  std::string kind;    ///< route, node_reached, band_separated, return_to_node,
                       ///< forgot, replanned, goal_reached, no_path, return_blocked
  std::string node;    ///< the roadmap node's label or index ("start", "goal" for those)
  std::string detail;  ///< one line
};

/// Settings of the navigator: replanning, waiting, sensing.
struct NavigatorOptions {
  int max_replans = 10;  ///< give up after this many replannings, >= 0
  /// Wait before retrying a blocked return, and before replanning after a
  /// return that took less than this (the robot was still at the node: what
  /// cut the band may be passing) [s], > 0
  double hold_time = 2.0;
  int max_return_retries = 5;  ///< blocked returns before giving up, >= 0
  /// Drive a shortcut route: each kept node joined to the farthest later one
  /// with a free Reeds-Shepp path, never past a labelled node (random
  /// milestones carry random headings, which would each cost a manoeuvre).
  bool shortcut = true;
  /// Pass through intermediate nodes along the route (heading of the chord
  /// of their neighbours) instead of at their sampled heading; the goal's
  /// heading is kept.
  bool free_headings = true;
  /// A via node (not the goal, not a node to return to) counts as reached
  /// within this distance, or within twice it once the robot is past it
  /// toward the next one [m], > 0.
  double pass_radius = 0.35;
  /// When a band is cut, each unexplained echo of that moment is remembered
  /// as a disc of this radius, just behind the echo as seen from the robot,
  /// for every later query of the run [m], > 0
  /// (the return to the previous node does not clear it).
  double memory_radius = 0.15;
  /// The goal's heading is reached within this [rad], > 0.
  double heading_tolerance = 0.1;
  /// A labelled node (Fig. 11's A-E) that the first route's leg passes
  /// within this distance becomes a node of the route, if both new legs are
  /// free at its own heading: the route the planner chose, through the named
  /// places it goes by [m], >= 0 (0: routes are A*'s nodes only). Replanned
  /// routes are A*'s.
  double label_snap_radius = 0.3;
  void validate() const;
};

/// The navigator: follows the roadmap's route leg by leg with a local planner, replans around
/// sensed obstacles, returns and gives up by its rules.
class Navigator {
 public:
  /// kAligning: at the goal's position, turning on the spot to its heading.
  enum class State { kIdle, kDriving, kReturning, kHolding, kAligning, kArrived, kFailed };
  /// The roadmap is changed (edges invalidated); all three must outlive this.
  Navigator(Roadmap* roadmap, const Scene* scene, LocalPlanner* planner, NavigatorOptions options);

  /// Queries a route (through the roadmap nodes `via`, in order, if given)
  /// and starts its first leg. Returns the query (not solved: the navigator
  /// is in kFailed and an event says why). A replanned route goes straight
  /// for the goal (Section 5: "chooses an optimal path to reach its goal").
  RoadmapQuery start(const Pose2& start, const Pose2& goal, double t,
                     const BandObstacles& obstacles, const std::vector<int>& via = {});
  /// One cycle. `in.distance_to_go` is filled in here.
  LocalOutput step(LocalInput in, const BandObstacles& obstacles, double dt);
  /// The way ahead is blocked by what the navigator's planner cannot see
  /// (a safety stop, an arm that cannot pass): as a band that separates, in
  /// kDriving (the leg invalidated, back to its first node) or kReturning
  /// (the return held and retried); nothing in another state.
  void block(const LocalInput& in, const BandObstacles& obstacles, const std::string& reason);

  State state() const { return state_; }
  const std::vector<NavigationEvent>& events() const { return events_; }
  const RoadmapQuery& route() const { return route_; }
  /// Every route taken, the first and the replanned ones.
  const std::vector<RoadmapQuery>& routes() const { return routes_; }
  int replans() const { return replans_; }
  /// The length of the routes the robot was sent along so far [m]: every
  /// leg completed (Reeds-Shepp, as planned), and for a leg whose band was
  /// cut the straight distance from its first node to where the robot was
  /// and back (the way back to the node it returns to: a differential
  /// drive turns on the spot).
  double routeLength() const { return route_length_; }
  /// Index in route().waypoints of the leg's target.
  size_t target() const { return target_; }
  std::string nodeName(int node) const;

 private:
  void event(double t, const std::string& kind, int node, const std::string& detail);
  // snap: insert the labelled nodes the route passes (the first route only:
  // a replanned route goes straight for the goal).
  void setRoute(RoadmapQuery q, bool snap = false);
  // Inserts the labelled nodes the route passes within label_snap_radius.
  void snapLabels(RoadmapQuery* q) const;
  void invalidateLeg(size_t leg_end);
  bool beginLeg(const Pose2& robot, const BandObstacles& obstacles);
  double distanceToGo(const Pose2& robot) const;
  bool passed(const Pose2& robot) const;
  LocalOutput align(const LocalInput& in, const BandObstacles& obstacles, double dt);
  // A route from the robot's pose to the goal (what was sensed forgotten if
  // it closes every way), driven from here; false if there is none or
  // max_replans is spent. `final`: that ends the run (kFailed, no_path).
  bool replanFrom(const LocalInput& in, const BandObstacles& obstacles, int node, bool final);
  void blocked(const LocalInput& in, const BandObstacles& obstacles, const std::string& reason);
  std::string last_query_message_;   // why the last replanning from here found no route
  std::string return_block_reason_;  // why the return was last stopped on the way
  Roadmap* roadmap_;
  const Scene* scene_;
  LocalPlanner* planner_;
  NavigatorOptions options_;
  Scene memory_;  // the map plus the obstacles that cut bands, for queries
  State state_ = State::kIdle;
  Pose2 goal_;
  RoadmapQuery route_, full_route_;  // the route driven, and the query it came from
  std::vector<size_t> span_;         // route_ waypoint k is full_route_ waypoint span_[k]
  std::vector<RoadmapQuery> routes_;
  size_t target_ = 1;
  int return_node_ = 0;  // roadmap node (or kStart) returned to
  Pose2 return_pose_;
  // The robot's track since the leg began (every 0.25 m), and the way back
  // along it for a return whose direct band does not fit (facing back).
  std::vector<Pose2> leg_track_, return_fallback_;
  double hold_until_ = 0.0;
  double cut_at_ = 0.0;  // when the last band was cut [s]
  int replans_ = 0, return_retries_ = 0;
  double route_length_ = 0.0;
  std::vector<NavigationEvent> events_;
};

const char* ToString(Navigator::State state);

/// The roadmap's route from start through the nodes `via` (in order) to
/// goal: one query per part, joined at the via nodes. Not solved if a part
/// is not (its message says which). Throws InputError for a via index that
/// is not a node.
RoadmapQuery QueryVia(Roadmap* roadmap, const Scene& scene, const Pose2& start,
                      const std::vector<int>& via, const Pose2& goal);

}  // namespace mobman

#endif  // MOBMAN_PLANNING_NAVIGATOR_H_
