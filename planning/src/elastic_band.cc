#include "mobman/planning/elastic_band.h"

#include <algorithm>
#include <cmath>

#include "mobman/model/errors.h"
#include "mobman/model/format.h"

namespace mobman {

namespace {

// Gaps are filled while consecutive bubbles overlap by less than this
// fraction of their radii (strict overlap keeps the chain connected under
// the next update's small moves).
constexpr double kOverlap = 0.9;
// A bubble is redundant when its neighbours overlap this much without it.
constexpr double kRedundant = 0.5;

std::string Where(const Pose2& p) {
  return "(" + FormatNumber(p.x, 4) + ", " + FormatNumber(p.y, 4) + ")";
}

}  // namespace

void ElasticBandOptions::validate() const {
  auto fail = [](const std::string& field, double v, const std::string& bound) {
    throw InputError("Invalid option: band." + field + " = " + FormatNumber(v) + ", must be " +
                     bound);
  };
  if (!(contraction_gain > 0 && contraction_gain <= 1)) {
    fail("contraction_gain", contraction_gain, "in (0, 1]");
  }
  if (!(repulsion_gain >= 0) || !std::isfinite(repulsion_gain)) {
    fail("repulsion_gain", repulsion_gain, ">= 0");
  }
  if (!(influence_distance > 0) || !std::isfinite(influence_distance)) {
    fail("influence_distance", influence_distance, "> 0 [m]");
  }
  if (!(max_move > 0) || !std::isfinite(max_move)) fail("max_move", max_move, "> 0 [m]");
  if (!(min_radius > 0) || !std::isfinite(min_radius)) fail("min_radius", min_radius, "> 0 [m]");
  if (!(spacing > 0) || !std::isfinite(spacing)) fail("spacing", spacing, "> 0 [m]");
  if (max_bubbles < 3) fail("max_bubbles", max_bubbles, ">= 3");
  if (!(cusp_tolerance > 0) || !std::isfinite(cusp_tolerance)) {
    fail("cusp_tolerance", cusp_tolerance, "> 0 [m]");
  }
}

ElasticBand::ElasticBand(ElasticBandOptions options, Polygon footprint_B, double turning_radius)
    : options_(std::move(options)),
      footprint_B_(std::move(footprint_B)),
      metric_(turning_radius),
      lever_(FootprintRadius(footprint_B_)),
      scale_(1.0 + lever_ / turning_radius) {
  options_.validate();
}

Clearance ElasticBand::clearanceAt(const Pose2& pose, const BandObstacles& obstacles) const {
  const Polygon fp = Transform(footprint_B_, pose);
  Clearance c = obstacles.scene ? obstacles.scene->staticClearance(fp) : Clearance{};
  Eigen::Vector2d rp, op;
  for (const auto& e : obstacles.echoes_W) {
    const double d = PolygonDiscDistance(fp, e, 0.0, &rp, &op);
    if (d < c.distance) {
      c.distance = d;
      c.robot_point = rp;
      c.obstacle_point = e;
      c.obstacle = "echo";
    }
  }
  return c;
}

Eigen::Vector2d ElasticBand::repulsion(const Pose2& pose, const BandObstacles& obstacles) const {
  // The sum over obstacles within the influence distance, each pushing along
  // its own closest-points direction: opposite walls of a passage cancel
  // instead of throwing the bubble from one to the other.
  const Polygon fp = Transform(footprint_B_, pose);
  const double rho0 = options_.influence_distance;
  Eigen::Vector2d force = Eigen::Vector2d::Zero();
  auto push = [&](double d, const Eigen::Vector2d& rp, const Eigen::Vector2d& op) {
    const Eigen::Vector2d away = rp - op;
    if (d < rho0 && away.norm() > 1e-9) {
      force += options_.repulsion_gain * (rho0 - d) * away.normalized();
    }
  };
  Eigen::Vector2d rp, op;
  if (obstacles.scene) {
    const Scene& sc = *obstacles.scene;
    const auto fb = BoundingBox(fp);
    for (const auto& o : sc.obstacles) {
      // Beyond the influence distance an obstacle does not push (push()).
      if (BoxDistance(fb, BoundingBox(o)) > rho0 + kBoxSlack) continue;
      const double d = o.isDisc() ? PolygonDiscDistance(fp, o.center, o.radius, &rp, &op)
                                  : PolygonDistance(fp, o.polygon, &rp, &op);
      push(d, rp, op);
    }
    // The four walls of the world, each on its own.
    for (int wall = 0; wall < 4; ++wall) {
      double best = std::numeric_limits<double>::infinity();
      for (const auto& v : fp) {
        const double d = wall == 0   ? v.x() - sc.bounds_min.x()
                         : wall == 1 ? sc.bounds_max.x() - v.x()
                         : wall == 2 ? v.y() - sc.bounds_min.y()
                                     : sc.bounds_max.y() - v.y();
        if (d < best) {
          best = d;
          rp = v;
        }
      }
      op = rp;
      if (wall == 0) op.x() = sc.bounds_min.x();
      if (wall == 1) op.x() = sc.bounds_max.x();
      if (wall == 2) op.y() = sc.bounds_min.y();
      if (wall == 3) op.y() = sc.bounds_max.y();
      push(std::max(best, 0.0), rp, op);
    }
  }
  for (const auto& e : obstacles.echoes_W) {
    const double d = PolygonDiscDistance(fp, e, 0.0, &rp, &op);
    push(d, rp, e);
  }
  return force;
}

Bubble ElasticBand::makeBubble(const Pose2& pose, int direction,
                               const BandObstacles& obstacles) const {
  Bubble b;
  b.pose = pose;
  b.direction = direction;
  b.clearance = clearanceAt(pose, obstacles).distance;
  b.radius = b.clearance / scale_;
  return b;
}

bool ElasticBand::reset(const Pose2& from, const Pose2& to, const BandObstacles& obstacles) {
  return reset(std::vector<Pose2>{from, to}, obstacles);
}

bool ElasticBand::reset(const std::vector<Pose2>& through, const BandObstacles& obstacles) {
  bubbles_.clear();
  separated_ = false;
  reason_.clear();
  for (size_t k = 0; k + 1 < through.size(); ++k) {
    const auto piece = metric_.sample(through[k], through[k + 1], options_.spacing);
    for (size_t i = k == 0 ? 0 : 1; i < piece.size(); ++i) {
      bubbles_.push_back(makeBubble(piece[i].pose, piece[i].direction, obstacles));
    }
  }
  if (bubbles_.size() < 2) {
    separated_ = true;
    reason_ = "a band needs two poses";
    return false;
  }
  return repair(obstacles);
}

Bubble ElasticBand::nudge(const Bubble& mid, const Bubble& a, const Bubble& b,
                          const BandObstacles& obstacles) const {
  // Sideways from the chord a-b, both ways, growing offsets: the first that
  // gives a usable bubble still overlapping both neighbours.
  const Eigen::Vector2d chord = b.pose.position() - a.pose.position();
  if (chord.norm() < 1e-9) return mid;
  const Eigen::Vector2d side = Eigen::Vector2d(-chord.y(), chord.x()).normalized();
  for (double offset = 0.02; offset <= 0.2 + 1e-12; offset += 0.02) {
    for (double sign : {1.0, -1.0}) {
      Pose2 q = mid.pose;
      q.x += sign * offset * side.x();
      q.y += sign * offset * side.y();
      const Bubble c = makeBubble(q, mid.direction, obstacles);
      if (c.radius >= options_.min_radius && metric_.distance(a.pose, q) < a.radius + c.radius &&
          metric_.distance(q, b.pose) < b.radius + c.radius) {
        return c;
      }
    }
  }
  return mid;
}

bool ElasticBand::repair(const BandObstacles& obstacles) {
  // Fill gaps: a bubble at the Reeds-Shepp midpoint of every pair that does
  // not overlap; a midpoint bubble too small to help cuts the band.
  for (size_t i = 0; i + 1 < bubbles_.size();) {
    const Bubble& a = bubbles_[i];
    const Bubble& b = bubbles_[i + 1];
    const double d = metric_.distance(a.pose, b.pose);
    if (d < kOverlap * (a.radius + b.radius)) {
      ++i;
      continue;
    }
    // The Reeds-Shepp midpoint: halving an optimal path gives optimal
    // halves, so the subdivision converges wherever the path is free.
    const Pose2 m = metric_.interpolate(a.pose, b.pose, 0.5);
    Bubble mid = makeBubble(m, metric_.sample(a.pose, m, d).back().direction, obstacles);
    if (mid.radius < options_.min_radius) mid = nudge(mid, a, b, obstacles);
    if (mid.radius < options_.min_radius || int(bubbles_.size()) >= options_.max_bubbles ||
        d < 2 * options_.min_radius) {
      separated_ = true;
      reason_ = "gap between bubbles " + std::to_string(i) + " and " + std::to_string(i + 1) +
                " at " + Where(mid.pose) + ": clearance " + FormatNumber(mid.clearance, 3) +
                " m there";
      return false;
    }
    bubbles_.insert(bubbles_.begin() + i + 1, mid);
  }
  // Remove redundant interior bubbles.
  for (size_t i = 1; i + 1 < bubbles_.size();) {
    const Bubble& a = bubbles_[i - 1];
    const Bubble& c = bubbles_[i + 1];
    if (metric_.distance(a.pose, c.pose) < kRedundant * (a.radius + c.radius)) {
      bubbles_.erase(bubbles_.begin() + i);
    } else {
      ++i;
    }
  }
  return true;
}

bool ElasticBand::update(const Pose2& robot, const BandObstacles& obstacles, double f_v) {
  if (bubbles_.empty() || separated_) return false;
  // The band is the path ahead of the robot, anchored at its first bubble
  // (a tracking error never becomes a manoeuvre in the band). Drop the
  // first bubble once the robot is past the second: its projection on the
  // segment between them lies beyond it, or, at a cusp (the sense of travel
  // changes at the second), once the robot is within cusp_tolerance of it.
  while (bubbles_.size() > 2) {
    const Eigen::Vector2d a = bubbles_[0].pose.position(), c = bubbles_[1].pose.position();
    const Eigen::Vector2d ac = c - a;
    const bool cusp = bubbles_[2].direction != bubbles_[1].direction;
    const double along =
        ac.squaredNorm() > 1e-12 ? (robot.position() - a).dot(ac) / ac.squaredNorm() : 1.0;
    const bool past = cusp ? (robot.position() - c).norm() < options_.cusp_tolerance : along >= 1.0;
    if (!past) break;
    bubbles_.erase(bubbles_.begin());
  }
  bubbles_.front() = makeBubble(bubbles_.front().pose, bubbles_.front().direction, obstacles);
  // Deform the interior (Jacobi sweep: every move uses the old neighbours).
  const double kc = options_.contraction_gain * std::clamp(f_v, 0.0, 1.0);
  std::vector<Bubble> next = bubbles_;
  for (size_t i = 1; i + 1 < bubbles_.size(); ++i) {
    // A cusp (the sense of travel changes at or next to i) is a manoeuvre
    // the contraction would fold up: it keeps its poses, only refreshed.
    const bool cusp = bubbles_[i - 1].direction != bubbles_[i].direction ||
                      bubbles_[i].direction != bubbles_[i + 1].direction;
    if (cusp) {
      next[i] = makeBubble(bubbles_[i].pose, bubbles_[i].direction, obstacles);
      continue;
    }
    const Eigen::Vector2d p = bubbles_[i].pose.position();
    const Eigen::Vector2d mid =
        0.5 * (bubbles_[i - 1].pose.position() + bubbles_[i + 1].pose.position());
    Eigen::Vector2d move = kc * (mid - p) + repulsion(bubbles_[i].pose, obstacles);
    if (move.norm() > options_.max_move) move *= options_.max_move / move.norm();
    // Heading along the chord of the neighbours, reversed where the band
    // reverses.
    double theta = bubbles_[i].pose.theta;
    const Eigen::Vector2d chord = bubbles_[i + 1].pose.position() - bubbles_[i - 1].pose.position();
    if (chord.norm() > 1e-6) {
      const double along = std::atan2(chord.y(), chord.x());
      theta = bubbles_[i].direction > 0 ? along : WrapAngle(along + M_PI);
    }
    // The bubble where it is now, seen with the current obstacles.
    const Bubble here = makeBubble(bubbles_[i].pose, bubbles_[i].direction, obstacles);
    next[i] = here;
    // Accept the move, or a fraction of it, that sweeps no footprint point
    // farther than half the bubble's clearance (so the straight sweep from
    // the old pose is free). A lateral move is cheap here but long in the
    // Reeds-Shepp metric: the repair then threads new bubbles as needed.
    // Nor does the first interior bubble's move make a manoeuvre: the
    // Reeds-Shepp path from the band's anchor (which does not move) changes
    // its sense no more often than before (a sideways move close to the
    // anchor, at the same heading, is a cusp the repair would then thread
    // into the band, and the robot would reverse out of a doorway to come
    // back in). The other bubbles move with their neighbours.
    const int cusps = i == 1 ? metric_.cusps(bubbles_[0].pose, bubbles_[1].pose) : 0;
    const double turn = std::clamp(WrapAngle(theta - bubbles_[i].pose.theta), -0.3, 0.3);
    for (double f : {1.0, 0.5, 0.25}) {
      Pose2 q{bubbles_[i].pose.x + f * move.x(), bubbles_[i].pose.y + f * move.y(),
              WrapAngle(bubbles_[i].pose.theta + f * turn)};
      if (f * (move.norm() + lever_ * std::abs(turn)) >= 0.5 * here.clearance) continue;
      if (i == 1 && metric_.cusps(bubbles_[0].pose, q) > cusps) continue;
      const Bubble moved = makeBubble(q, bubbles_[i].direction, obstacles);
      if (moved.clearance > 0.0) {
        next[i] = moved;
        break;
      }
    }
  }
  bubbles_ = std::move(next);
  bubbles_.back() = makeBubble(bubbles_.back().pose, bubbles_.back().direction, obstacles);
  if (bubbles_.back().clearance <= 0.0) {
    separated_ = true;
    reason_ = "the band's end " + Where(bubbles_.back().pose) + " is occupied";
    return false;
  }
  return repair(obstacles);
}

double ElasticBand::length() const {
  double l = 0.0;
  for (size_t i = 0; i + 1 < bubbles_.size(); ++i) {
    l += metric_.distance(bubbles_[i].pose, bubbles_[i + 1].pose);
  }
  return l;
}

double ElasticBand::minClearance() const {
  double c = std::numeric_limits<double>::infinity();
  for (const auto& b : bubbles_) c = std::min(c, b.clearance);
  return c;
}

int ElasticBand::cusps() const {
  int n = 0;
  for (size_t i = 1; i < bubbles_.size(); ++i)
    n += bubbles_[i].direction != bubbles_[i - 1].direction;
  return n;
}

}  // namespace mobman
