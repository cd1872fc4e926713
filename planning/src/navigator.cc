#include "mobman/planning/navigator.h"

#include <algorithm>
#include <cmath>

#include "mobman/model/errors.h"
#include "mobman/model/format.h"
#include "mobman/model/input_limits.h"

namespace mobman {

void NavigatorOptions::validate() const {
  if (max_replans < 0) {
    throw InputError("Invalid option: navigator.max_replans = " + std::to_string(max_replans) +
                     ", must be >= 0");
  }
  if (!(hold_time > 0) || !std::isfinite(hold_time)) {
    throw InputError("Invalid option: navigator.hold_time = " + FormatNumber(hold_time) +
                     ", must be > 0 [s]");
  }
  if (!(memory_radius > 0) || !std::isfinite(memory_radius)) {
    throw InputError("Invalid option: navigator.memory_radius = " + FormatNumber(memory_radius) +
                     ", must be > 0 [m]");
  }
  if (!(pass_radius > 0) || !std::isfinite(pass_radius)) {
    throw InputError("Invalid option: navigator.pass_radius = " + FormatNumber(pass_radius) +
                     ", must be > 0 [m]");
  }
  if (!(heading_tolerance > 0) || !std::isfinite(heading_tolerance)) {
    throw InputError("Invalid option: navigator.heading_tolerance = " +
                     FormatNumber(heading_tolerance) + ", must be > 0 [rad]");
  }
  if (!(label_snap_radius >= 0) || !std::isfinite(label_snap_radius)) {
    throw InputError("Invalid option: navigator.label_snap_radius = " +
                     FormatNumber(label_snap_radius) + ", must be >= 0 [m]");
  }
  if (max_return_retries < 0) {
    throw InputError("Invalid option: navigator.max_return_retries = " +
                     std::to_string(max_return_retries) + ", must be >= 0");
  }
}

const char* ToString(Navigator::State state) {
  switch (state) {
    case Navigator::State::kIdle:
      return "idle";
    case Navigator::State::kDriving:
      return "driving";
    case Navigator::State::kReturning:
      return "returning";
    case Navigator::State::kHolding:
      return "holding";
    case Navigator::State::kAligning:
      return "aligning";
    case Navigator::State::kArrived:
      return "arrived";
    case Navigator::State::kFailed:
      return "failed";
  }
  return "unknown";
}

Navigator::Navigator(Roadmap* roadmap, const Scene* scene, LocalPlanner* planner,
                     NavigatorOptions options)
    : roadmap_(roadmap),
      scene_(scene),
      planner_(planner),
      options_(std::move(options)),
      memory_(*scene) {
  options_.validate();
}

std::string Navigator::nodeName(int node) const {
  if (node == RoadmapQuery::kStart) return "start";
  if (node == RoadmapQuery::kGoal) return "goal";
  const auto& label = roadmap_->nodes().at(node).label;
  return label.empty() ? std::to_string(node) : label;
}

void Navigator::event(double t, const std::string& kind, int node, const std::string& detail) {
  events_.push_back({t, kind, nodeName(node), detail});
}

RoadmapQuery QueryVia(Roadmap* roadmap, const Scene& scene, const Pose2& start,
                      const std::vector<int>& via, const Pose2& goal) {
  if (via.empty()) return roadmap->query(scene, start, goal);
  RoadmapQuery route;
  Pose2 from = start;
  for (size_t k = 0; k <= via.size(); ++k) {
    const bool last = k == via.size();
    if (!last && (via[k] < 0 || via[k] >= int(roadmap->nodes().size()))) {
      throw InputError("via node " + std::to_string(via[k]) + " is not a node of the roadmap");
    }
    const Pose2 to = last ? goal : roadmap->nodes()[via[k]].pose;
    RoadmapQuery part = roadmap->query(scene, from, to);
    if (!part.solved()) {
      if (!last)
        part.message = "to via node " + roadmap->nodes()[via[k]].label + ": " + part.message;
      return part;
    }
    // A pose on a node stands for that node: the part's goal is the via node
    // (dropped if the part already ends on it), the next part's start too.
    if (!last) {
      const size_t n = part.nodes.size();
      if (n >= 2 && part.nodes[n - 2] == via[k]) {
        part.nodes.pop_back();
        part.waypoints.pop_back();
      } else {
        part.nodes.back() = via[k];
      }
    }
    // The next part starts on the via node: its start, and the via node
    // itself if the part steps onto it first, are already in the route.
    size_t skip = 0;
    if (k > 0) skip = part.nodes.size() > 2 && part.nodes[1] == via[k - 1] ? 2 : 1;
    route.nodes.insert(route.nodes.end(), part.nodes.begin() + skip, part.nodes.end());
    route.waypoints.insert(route.waypoints.end(), part.waypoints.begin() + skip,
                           part.waypoints.end());
    route.length += part.length;
    route.expanded += part.expanded;
    route.status = part.status;
    route.message = part.message;
    from = to;
  }
  route.message = "path through " + std::to_string(route.nodes.size() - 2) +
                  " roadmap nodes (via " + std::to_string(via.size()) + " given), " +
                  FormatNumber(route.length, 4) + " m";
  return route;
}

void Navigator::snapLabels(RoadmapQuery* q) const {
  const auto& nodes = roadmap_->nodes();
  const double clearance = roadmap_->options().clearance;
  for (int li = 0; li < int(nodes.size()); ++li) {
    if (nodes[li].label.empty()) continue;
    if (std::find(q->nodes.begin(), q->nodes.end(), li) != q->nodes.end()) continue;
    const Eigen::Vector2d c = nodes[li].pose.position();
    size_t best_leg = 0;
    double best = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i + 1 < q->waypoints.size(); ++i) {
      for (const PathSample& smp :
           roadmap_->metric().sample(q->waypoints[i], q->waypoints[i + 1], 0.05)) {
        const double d = (smp.pose.position() - c).norm();
        if (d < best) {
          best = d;
          best_leg = i;
        }
      }
    }
    if (!(best <= options_.label_snap_radius)) continue;
    // Both new legs free at the node's own heading (a start or goal end
    // keeps what clearance it has, as the shortcut does).
    auto leg_margin = [&](size_t k) {
      if (q->nodes[k] >= 0) return clearance;
      const Polygon fp = Transform(roadmap_->footprint(), q->waypoints[k]);
      return std::min(clearance, 0.9 * memory_.staticClearance(fp).distance);
    };
    const Pose2& a = q->waypoints[best_leg];
    const Pose2& b = q->waypoints[best_leg + 1];
    const Pose2& l = nodes[li].pose;
    if (!roadmap_->pathFree(memory_, a, l, std::min(clearance, leg_margin(best_leg))) ||
        !roadmap_->pathFree(memory_, l, b, std::min(clearance, leg_margin(best_leg + 1)))) {
      continue;
    }
    q->length += roadmap_->metric().distance(a, l) + roadmap_->metric().distance(l, b) -
                 roadmap_->metric().distance(a, b);
    q->nodes.insert(q->nodes.begin() + best_leg + 1, li);
    q->waypoints.insert(q->waypoints.begin() + best_leg + 1, l);
  }
}

void Navigator::setRoute(RoadmapQuery q, bool snap) {
  if (snap && q.solved() && options_.label_snap_radius > 0) snapLabels(&q);
  full_route_ = q;
  span_.clear();
  for (size_t k = 0; k < q.nodes.size(); ++k) span_.push_back(k);
  if (!q.solved()) {
    route_ = std::move(q);
    routes_.push_back(route_);
    return;
  }
  const size_t last = q.nodes.size() - 1;
  // The clearance a leg keeps: G's, or less where it starts or ends at a
  // start or goal that has less itself.
  auto margin = [&](size_t i, size_t j) {
    double m = roadmap_->options().clearance;
    for (size_t k : {i, j}) {
      if (q.nodes[k] < 0) {
        const Polygon fp = Transform(roadmap_->footprint(), q.waypoints[k]);
        m = std::min(m, 0.9 * memory_.staticClearance(fp).distance);
      }
    }
    return m;
  };
  auto labelled = [&](size_t k) {
    return q.nodes[k] >= 0 && !roadmap_->nodes()[q.nodes[k]].label.empty();
  };
  // 1. Shortcut: each kept waypoint joined to the farthest later one with a
  //    free path (never past a labelled node).
  std::vector<size_t> kept{0};
  for (size_t i = 0; i < last;) {
    size_t j = i + 1;
    if (options_.shortcut) {
      while (j < last && !labelled(j)) ++j;
      for (; j > i + 1; --j) {
        if (roadmap_->pathFree(memory_, q.waypoints[i], q.waypoints[j], margin(i, j))) break;
      }
    }
    kept.push_back(j);
    i = j;
  }
  // 2. Free headings: a milestone's heading is a random sample; pass through
  //    it forwards along the chord of its neighbours (and approach the goal
  //    forwards: the platform turns on the spot to its heading there,
  //    State::kAligning). A leg whose path is no longer free with the new
  //    headings gets its shortcut undone and its nodes' own headings back,
  //    until every leg is free again (the full route at its own headings is
  //    the roadmap's, certified).
  //    A node whose own heading points against the way the route goes
  //    through it first gets that heading turned round (the platform turns
  //    on the spot; the Reeds-Shepp band would reverse into it or loop
  //    round beside it), then its own heading.
  enum Heading : char { kChord, kOwnForwards, kOwn };
  std::vector<char> level(q.nodes.size(), options_.free_headings ? kChord : kOwn);
  level[0] = kOwn;
  auto heading = [&](size_t pos) {
    const size_t k = kept[pos];
    const double own = q.waypoints[k].theta;
    if (level[k] == kOwn || pos == 0) return own;
    const Eigen::Vector2d a = q.waypoints[kept[pos - 1]].position();
    const Eigen::Vector2d b =
        pos + 1 < kept.size() ? q.waypoints[kept[pos + 1]].position() : q.waypoints[k].position();
    const Eigen::Vector2d chord = b - a;
    if (chord.norm() <= 1e-6) return own;
    const double along = std::atan2(chord.y(), chord.x());
    if (level[k] == kChord) return along;
    return std::cos(own - along) < 0.0 ? WrapAngle(own + M_PI) : own;
  };
  for (int pass = 0; pass < int(3 * q.nodes.size()) + 2; ++pass) {
    std::vector<Pose2> w;
    for (size_t pos = 0; pos < kept.size(); ++pos) {
      Pose2 p = q.waypoints[kept[pos]];
      p.theta = heading(pos);
      w.push_back(p);
    }
    bool changed = false;
    for (size_t pos = 0; pos + 1 < kept.size() && !changed; ++pos) {
      const size_t i = kept[pos], j = kept[pos + 1];
      if (roadmap_->pathFree(memory_, w[pos], w[pos + 1], margin(i, j))) continue;
      if (j > i + 1) {
        std::vector<size_t> between;
        for (size_t k = i + 1; k < j; ++k) between.push_back(k);
        kept.insert(kept.begin() + pos + 1, between.begin(), between.end());
      }
      for (size_t k : {i, j}) level[k] = char(std::min<int>(level[k] + 1, kOwn));
      changed = true;
    }
    if (!changed) {
      span_ = kept;
      RoadmapQuery r = q;
      r.nodes.clear();
      r.waypoints = w;
      for (size_t k : kept) r.nodes.push_back(q.nodes[k]);
      route_ = std::move(r);
      routes_.push_back(route_);
      return;
    }
  }
  route_ = std::move(q);  // not reached: the full route at own headings is free
  routes_.push_back(route_);
}

void Navigator::invalidateLeg(size_t leg_end) {
  // Every step of the full route the (possibly shortcut) leg stood for.
  for (size_t j = span_[leg_end - 1]; j < span_[leg_end]; ++j) {
    const int a = full_route_.nodes[j], b = full_route_.nodes[j + 1];
    if (a >= 0 && b >= 0) {
      roadmap_->invalidate(a, b);
    } else if (a >= 0 && b == RoadmapQuery::kGoal) {
      roadmap_->invalidateLink(a, goal_);
    } else if (a == RoadmapQuery::kStart && b >= 0) {
      roadmap_->invalidateLink(b, full_route_.waypoints[0]);
    }
  }
}

RoadmapQuery Navigator::start(const Pose2& start, const Pose2& goal, double t,
                              const BandObstacles& obstacles, const std::vector<int>& via) {
  goal_ = goal;
  route_length_ = 0.0;
  setRoute(QueryVia(roadmap_, *scene_, start, via, goal), true);
  if (!route_.solved()) {
    state_ = State::kFailed;
    event(t, "no_path", RoadmapQuery::kStart, route_.message);
    return route_;
  }
  std::string text;
  for (int n : route_.nodes) text += (text.empty() ? "" : " ") + nodeName(n);
  event(t, "route", RoadmapQuery::kStart, text);
  target_ = 1;
  state_ = State::kDriving;
  beginLeg(start, obstacles);  // a leg blocked at once is handled by the next step
  return route_;
}

bool Navigator::beginLeg(const Pose2& robot, const BandObstacles& obstacles) {
  leg_track_.assign(1, robot);
  // The roadmap's own way: the full route's nodes this leg stands for, at
  // their sampled headings, ending at the target's node.
  std::vector<Pose2> fallback;
  for (size_t j = span_[target_ - 1] + 1; j <= span_[target_]; ++j) {
    fallback.push_back(full_route_.waypoints[j]);
  }
  if (!fallback.empty() && route_.nodes[target_] == RoadmapQuery::kGoal) fallback.back() = goal_;
  Pose2 target = route_.waypoints[target_];
  if (options_.free_headings && route_.nodes[target_] == RoadmapQuery::kGoal) {
    // The last leg heads straight for the goal (the platform turns to the
    // goal's heading on the spot, State::kAligning): no manoeuvre before it.
    const Eigen::Vector2d to = target.position() - robot.position();
    if (to.norm() > 1e-6) target.theta = std::atan2(to.y(), to.x());
  }
  route_.waypoints[target_] = target;
  return planner_->startLeg(robot, target, obstacles, fallback);
}

LocalOutput Navigator::align(const LocalInput& in, const BandObstacles& obstacles, double dt) {
  LocalOutput out;
  const double error = WrapAngle(goal_.theta - in.pose.theta);
  auto finish = [&](const std::string& detail) {
    state_ = State::kArrived;
    event(in.t, "goal_reached", RoadmapQuery::kGoal, route_.message + detail);
    return planner_->limit(out, in, dt);
  };
  if (std::abs(error) <= options_.heading_tolerance) return finish("");
  out.omega =
      std::clamp(2.0 * error, -planner_->limits().max_yaw_rate, planner_->limits().max_yaw_rate);
  // The turn must sweep the footprint clear of the map and the echoes.
  const Polygon& fp = roadmap_->footprint();
  for (int k = 1; k <= 4; ++k) {
    Pose2 p = in.pose;
    p.theta = WrapAngle(p.theta + out.omega * dt * k);
    const Polygon placed = Transform(fp, p);
    bool hit = scene_->staticCollision(placed);
    for (const auto& e : obstacles.echoes_W) hit = hit || PointInPolygon(placed, e);
    if (hit) {
      out.omega = 0.0;
      return finish("; the turn to the goal's heading is blocked, " + FormatNumber(error, 3) +
                    " rad left");
    }
  }
  return planner_->limit(out, in, dt);
}

bool Navigator::passed(const Pose2& robot) const {
  const Eigen::Vector2d node = route_.waypoints[target_].position();
  const Eigen::Vector2d next = route_.waypoints[target_ + 1].position();
  const Eigen::Vector2d r = robot.position() - node;
  return r.norm() < options_.pass_radius ||
         (r.norm() < 2.0 * options_.pass_radius && r.dot(next - node) > 0.0);
}

double Navigator::distanceToGo(const Pose2& robot) const {
  if (state_ == State::kReturning) return roadmap_->metric().distance(robot, return_pose_);
  double d = roadmap_->metric().distance(robot, route_.waypoints[target_]);
  for (size_t k = target_; k + 1 < route_.waypoints.size(); ++k) {
    d += roadmap_->metric().distance(route_.waypoints[k], route_.waypoints[k + 1]);
  }
  return d;
}

bool Navigator::replanFrom(const LocalInput& in, const BandObstacles& obstacles, int node,
                           bool final) {
  if (final) ++replans_;  // counted whether it succeeds or not
  if (replans_ + (final ? 0 : 1) > options_.max_replans) {
    if (!final) return false;
    state_ = State::kFailed;
    event(in.t, "no_path", node,
          "gave up after max_replans = " + std::to_string(options_.max_replans));
    return false;
  }
  // From where the robot stands (within pass_radius of the node, at
  // whatever heading): the new band starts there.
  RoadmapQuery q = roadmap_->query(memory_, in.pose, goal_);
  if (q.status == RoadmapQuery::Status::kGoalInvalid) {
    // The goal is free in the map (the first query found it so): what
    // covers it now is a remembered echo of something that moved on.
    // Those discs are forgotten, the rest kept.
    const Polygon fp = Transform(roadmap_->footprint(), goal_);
    const size_t known = scene_->obstacles.size();
    auto& obs = memory_.obstacles;
    obs.erase(std::remove_if(obs.begin() + long(known), obs.end(),
                             [&](const StaticObstacle& o) {
                               return PolygonDiscDistance(fp, o.center, o.radius) <= 0.0;
                             }),
              obs.end());
    q = roadmap_->query(memory_, in.pose, goal_);
  }
  const size_t known = scene_->obstacles.size();
  if (final && !q.solved() && memory_.obstacles.size() > known) {
    // What the robot learnt while driving closes every way to the goal
    // (a remembered echo of a moving obstacle stays where it was seen):
    // it is all forgotten, the echoes and the legs found blocked, and
    // the robot goes to look again (at most max_replans times). Not from
    // a hold with the way back blocked: what blocks it is there now, and
    // forgetting it would send the robot into it again.
    memory_.obstacles.resize(known);
    roadmap_->restoreAll();
    event(in.t, "forgot", node, "no way to the goal past what was sensed: " + q.message);
    q = roadmap_->query(memory_, in.pose, goal_);
  }
  if (!q.solved()) {
    last_query_message_ = q.message;
    if (final) {
      setRoute(q);
      state_ = State::kFailed;
      event(in.t, "no_path", node, q.message);
    }
    return false;
  }
  if (!final) ++replans_;
  setRoute(q);
  std::string via;
  for (int n : route_.nodes) via += (via.empty() ? "" : " ") + nodeName(n);
  event(in.t, "replanned", node, final ? via : via + " (from where the robot stands)");
  state_ = State::kDriving;
  target_ = 1;
  beginLeg(in.pose, obstacles);
  return true;
}

void Navigator::blocked(const LocalInput& in, const BandObstacles& obstacles,
                        const std::string& reason) {
  if (state_ == State::kReturning) {
    event(in.t, "return_blocked", return_node_, reason);
    state_ = State::kHolding;
    hold_until_ = in.t + options_.hold_time;
    return;
  }
  const int a = route_.nodes[target_ - 1], b = route_.nodes[target_];
  event(in.t, "band_separated", b, "leg " + nodeName(a) + " -> " + nodeName(b) + ": " + reason);
  invalidateLeg(target_);
  // Remember what cut the band, for the replanning: the roadmap's lazy
  // re-check then blocks every edge through it, not just this leg.
  for (const auto& e : obstacles.echoes_W) {
    StaticObstacle seen;
    seen.name = "sensed at t = " + FormatNumber(in.t, 4);
    // The disc lies behind the echo, seen from the robot: the surface that
    // answered is its near side.
    const Eigen::Vector2d away = e - in.pose.position();
    seen.center =
        away.norm() > 1e-9 ? Eigen::Vector2d(e + options_.memory_radius * away.normalized()) : e;
    seen.radius = options_.memory_radius;
    memory_.obstacles.push_back(seen);
  }
  return_node_ = a;
  cut_at_ = in.t;
  // Back to the leg's first node, to arrive facing it: the band's
  // Reeds-Shepp path turns the platform round rather than reversing it
  // the whole way back.
  return_pose_ = route_.waypoints[target_ - 1];
  const Eigen::Vector2d back = return_pose_.position() - in.pose.position();
  route_length_ += 2.0 * back.norm();  // there and back
  if (back.norm() > 1e-6) return_pose_.theta = std::atan2(back.y(), back.x());
  event(in.t, "return_to_node", a, "");
  return_retries_ = 0;
  // The way back along the track the robot drove on this leg (free when
  // it drove it), facing back, for a return whose direct band does not fit
  // (a doorway's jambs).
  return_fallback_.clear();
  for (auto it = leg_track_.rbegin(); it != leg_track_.rend(); ++it) {
    if ((it->position() - in.pose.position()).norm() < 0.25) continue;
    if ((it->position() - return_pose_.position()).norm() < 0.3) continue;
    Pose2 back_pose = *it;
    back_pose.theta = WrapAngle(back_pose.theta + M_PI);
    return_fallback_.push_back(back_pose);
  }
  return_fallback_.push_back(return_pose_);
  if (planner_->startLeg(in.pose, return_pose_, obstacles, return_fallback_)) {
    state_ = State::kReturning;
  } else {
    event(in.t, "return_blocked", a, planner_->reason());
    state_ = State::kHolding;
    hold_until_ = in.t + options_.hold_time;
  }
}

void Navigator::block(const LocalInput& in, const BandObstacles& obstacles,
                      const std::string& reason) {
  if (state_ == State::kReturning) {
    ++return_retries_;
    return_block_reason_ = reason;
  }
  if (state_ == State::kDriving || state_ == State::kReturning) blocked(in, obstacles, reason);
}

LocalOutput Navigator::step(LocalInput in, const BandObstacles& obstacles, double dt) {
  LocalOutput stop;
  if (state_ == State::kIdle || state_ == State::kArrived || state_ == State::kFailed) {
    return planner_->limit(stop, in, dt);
  }
  if (state_ == State::kHolding) {
    if (in.t < hold_until_) return planner_->limit(stop, in, dt);
    // A return stopped max_return_retries times on the way (by the
    // supervisor: the governor, the arm) is not tried again.
    const bool tried_out = return_retries_ > options_.max_return_retries;
    if (!tried_out && planner_->startLeg(in.pose, return_pose_, obstacles, return_fallback_)) {
      state_ = State::kReturning;
    } else {
      // The way back is blocked: the way on from where the robot stands (its
      // pose connected to the roadmap, the blocked edges left out).
      const std::string back = tried_out ? return_block_reason_ : planner_->reason();
      if (replanFrom(in, obstacles, return_node_, false)) return planner_->limit(stop, in, dt);
      if (++return_retries_ > options_.max_return_retries) {
        state_ = State::kFailed;
        event(in.t, "no_path", return_node_,
              "the way back stayed blocked (" + back + ") and the roadmap has no way on from (" +
                  FormatNumber(in.pose.x, 4) + ", " + FormatNumber(in.pose.y, 4) +
                  "): " + last_query_message_);
        return planner_->limit(stop, in, dt);
      }
      hold_until_ = in.t + options_.hold_time;
      return planner_->limit(stop, in, dt);
    }
  }
  if (state_ == State::kAligning) return align(in, obstacles, dt);
  in.distance_to_go = distanceToGo(in.pose);
  if (state_ == State::kDriving &&
      (in.pose.position() - leg_track_.back().position()).norm() >= 0.25) {
    leg_track_.push_back(in.pose);
  }
  LocalOutput out;
  if (state_ == State::kDriving && target_ + 1 < route_.waypoints.size() && passed(in.pose)) {
    out.status = LocalOutput::Status::kArrived;  // a via node: passing it is reaching it
  } else if (state_ == State::kReturning &&
             (in.pose.position() - return_pose_.position()).norm() < options_.pass_radius) {
    out.status = LocalOutput::Status::kArrived;  // back within the radius it was passed at
  } else {
    out = planner_->step(in, obstacles, dt);
  }
  if (out.status == LocalOutput::Status::kArrived) {
    if (state_ == State::kReturning) {
      // Back at once (the cut came at the node): replan only hold_time after
      // the cut, or a passing obstacle cuts every new band at once.
      if (in.t < cut_at_ + options_.hold_time) return planner_->limit(stop, in, dt);
      event(in.t, "node_reached", return_node_, "returned");
      replanFrom(in, obstacles, return_node_, true);
      return state_ == State::kFailed ? planner_->limit(stop, in, dt) : out;
    }
    route_length_ +=
        roadmap_->metric().distance(route_.waypoints[target_ - 1], route_.waypoints[target_]);
    const int node = route_.nodes[target_];
    if (node == RoadmapQuery::kGoal) {
      state_ = State::kAligning;
      return align(in, obstacles, dt);
    }
    event(in.t, "node_reached", node, "");
    ++target_;
    beginLeg(in.pose, obstacles);
    return out;
  }
  if (out.status == LocalOutput::Status::kBlocked) blocked(in, obstacles, out.reason);
  return out;
}

}  // namespace mobman
