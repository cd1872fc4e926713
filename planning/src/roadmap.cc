#include "mobman/planning/roadmap.h"

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <queue>
#include <random>
#include <set>
#include <sstream>

#include "mobman/model/atomic_file.h"
#include "mobman/model/errors.h"
#include "mobman/model/format.h"
#include "mobman/model/input_limits.h"
#include "mobman/model/interrupt.h"

namespace mobman {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

constexpr int kFileVersion = 1;

// Uniform samples of the world's rectangle and heading from a seeded
// generator of our own, so the same seed grows the same roadmap whatever
// OMPL's global seed is. Each draw is a statement of its own: as two
// arguments of one call their order is unspecified, and GCC and clang gave
// different roadmaps for the same seed. y is drawn before x, the order GCC
// chose, so the roadmaps of earlier versions are unchanged.
class SeededSampler : public ob::StateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, unsigned seed) : ob::StateSampler(space), gen_(seed) {}
  void sampleUniform(ob::State* state) override {
    const auto& b = space_->as<ob::SE2StateSpace>()->getBounds();
    auto* s = state->as<ob::SE2StateSpace::StateType>();
    const double y = Uniform(b.low[1], b.high[1]);
    const double x = Uniform(b.low[0], b.high[0]);
    s->setXY(x, y);
    s->setYaw(Uniform(-M_PI, M_PI));
  }
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    const auto* n = near->as<ob::SE2StateSpace::StateType>();
    auto* s = state->as<ob::SE2StateSpace::StateType>();
    const double dy = Uniform(-distance, distance);
    const double dx = Uniform(-distance, distance);
    s->setXY(n->getX() + dx, n->getY() + dy);
    s->setYaw(WrapAngle(n->getYaw() + Uniform(-distance, distance)));
    space_->enforceBounds(state);
  }
  void sampleGaussian(ob::State* state, const ob::State* mean, double sd) override {
    std::normal_distribution<double> g(0.0, sd);
    const auto* m = mean->as<ob::SE2StateSpace::StateType>();
    auto* s = state->as<ob::SE2StateSpace::StateType>();
    const double dy = g(gen_);
    const double dx = g(gen_);
    s->setXY(m->getX() + dx, m->getY() + dy);
    s->setYaw(WrapAngle(m->getYaw() + g(gen_)));
    space_->enforceBounds(state);
  }

 private:
  double Uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(gen_);
  }
  std::mt19937_64 gen_;
};

// The motion check of the learning phase: the same as Roadmap::pathFree.
class FootprintMotionValidator : public ob::MotionValidator {
 public:
  FootprintMotionValidator(const ob::SpaceInformationPtr& si,
                           std::function<bool(const Pose2&, const Pose2&)> free)
      : ob::MotionValidator(si), free_(std::move(free)) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = free_(PoseOf(s1), PoseOf(s2));
    (ok ? valid_ : invalid_)++;
    return ok;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    last_valid.second = 0.0;
    if (last_valid.first) si_->copyState(last_valid.first, s1);
    return checkMotion(s1, s2);
  }
  static Pose2 PoseOf(const ob::State* s) {
    const auto* se2 = s->as<ob::SE2StateSpace::StateType>();
    return {se2->getX(), se2->getY(), se2->getYaw()};
  }

 private:
  std::function<bool(const Pose2&, const Pose2&)> free_;
};

// PRM with its milestone insertion and graph open to the learning phase.
class LabelledPrm : public og::PRM {
 public:
  using og::PRM::PRM;
  Vertex add(ob::State* s) { return addMilestone(s); }
  Pose2 pose(Vertex v) const { return FootprintMotionValidator::PoseOf(stateProperty_[v]); }
};

std::string Hex64(uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

int Find(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

// j[key] as an integer of type T: a number with a fraction, or one beyond
// T's range (1e65 as the seed was undefined behaviour in the conversion), is
// refused naming the field.
template <class T>
T IntegerField(const nlohmann::json& j, const char* key, const std::string& where) {
  const nlohmann::json& v = j.at(key);
  bool ok = v.is_number_integer();
  if (ok && v.is_number_unsigned()) {
    ok = v.get<std::uint64_t>() <= std::uint64_t(std::numeric_limits<T>::max());
  } else if (ok) {
    const std::int64_t s = v.get<std::int64_t>();
    ok = s >= std::int64_t(std::numeric_limits<T>::min()) &&
         (s < 0 || std::uint64_t(s) <= std::uint64_t(std::numeric_limits<T>::max()));
  }
  if (!ok) {
    throw InputError(where + ": " + key + " = " + v.dump() + ", expected an integer from " +
                     std::to_string(std::numeric_limits<T>::min()) + " to " +
                     std::to_string(std::numeric_limits<T>::max()));
  }
  return v.get<T>();
}

}  // namespace

std::string PoseProblem(const Pose2& p) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) return "its position is not finite";
  // Beyond any world's extent, OMPL's Reeds-Shepp path between two poses
  // fails its own assertion (found by the fuzzer: a node at y = 1.8e17).
  if (!(std::abs(p.x) <= limits::kMaxWorldExtent && std::abs(p.y) <= limits::kMaxWorldExtent)) {
    return "its position (" + FormatNumber(p.x) + ", " + FormatNumber(p.y) + ") is not within +-" +
           FormatNumber(limits::kMaxWorldExtent) + " m (docs/reliability.md#input-limits)";
  }
  if (!(std::abs(p.theta) <= limits::kMaxHeading)) {
    return "its heading " + FormatNumber(p.theta) + " rad is not within +-" +
           FormatNumber(limits::kMaxHeading) + " rad (docs/reliability.md#input-limits)";
  }
  return "";
}

void RoadmapOptions::validate() const {
  auto fail = [](const std::string& field, double v, const std::string& bound) {
    throw InputError("Invalid option: roadmap." + field + " = " + FormatNumber(v) + ", must be " +
                     bound);
  };
  if (nodes < 2) fail("nodes", nodes, ">= 2");
  if (nodes > 1000000) fail("nodes", nodes, "<= 1000000");
  if (neighbours < 1) fail("neighbours", neighbours, ">= 1");
  if (neighbours > limits::kMaxRoadmapNeighbours) {
    fail("neighbours", neighbours,
         "<= " + std::to_string(limits::kMaxRoadmapNeighbours) +
             " (docs/reliability.md#input-limits)");
  }
  if (!(turning_radius >= limits::kMinTurningRadius &&
        turning_radius <= limits::kMaxTurningRadius)) {
    fail("turning_radius", turning_radius,
         "in [" + FormatNumber(limits::kMinTurningRadius) + ", " +
             FormatNumber(limits::kMaxTurningRadius) + "] [m] (docs/reliability.md#input-limits)");
  }
  if (!(resolution > 0) || !std::isfinite(resolution)) fail("resolution", resolution, "> 0 [m]");
  if (!(clearance >= 0) || !std::isfinite(clearance)) fail("clearance", clearance, ">= 0 [m]");
  if (!(max_learning_time > 0)) fail("max_learning_time", max_learning_time, "> 0 [s]");
}

const char* ToString(RoadmapQuery::Status status) {
  switch (status) {
    case RoadmapQuery::Status::kSolved:
      return "solved";
    case RoadmapQuery::Status::kStartInvalid:
      return "start invalid";
    case RoadmapQuery::Status::kGoalInvalid:
      return "goal invalid";
    case RoadmapQuery::Status::kStartUnconnected:
      return "start not connected";
    case RoadmapQuery::Status::kGoalUnconnected:
      return "goal not connected";
    case RoadmapQuery::Status::kNoPath:
      return "no path";
  }
  return "unknown";
}

Roadmap::Roadmap(RoadmapOptions options, Polygon footprint_B)
    : options_(std::move(options)),
      footprint_B_(std::move(footprint_B)),
      metric_(options_.turning_radius) {}

double Roadmap::checkStep() const {
  return options_.resolution / (1.0 + FootprintRadius(footprint_B_) / options_.turning_radius);
}

bool Roadmap::poseFree(const Scene& scene, const Pose2& p, double margin) const {
  const Polygon fp = Transform(footprint_B_, p);
  return margin > 0 ? scene.staticClearance(fp).distance >= margin : !scene.staticCollision(fp);
}

bool Roadmap::pathFree(const Scene& scene, const Pose2& a, const Pose2& b, double margin) const {
  for (const auto& p : metric_.sample(a, b, checkStep())) {
    if (!poseFree(scene, p.pose, margin)) return false;
  }
  return true;
}

std::string Roadmap::Fingerprint(const Scene& scene) {
  std::ostringstream os;
  os.precision(17);
  os << scene.bounds_min.transpose() << ' ' << scene.bounds_max.transpose();
  // A polygon's centre and radius are unused (and left uninitialised by an
  // aggregate's `{}`, which made the fingerprint differ from run to run):
  // they enter as zeros, what the scenario reader gives them, so the
  // fingerprints of saved roadmaps are unchanged.
  for (const auto& o : scene.obstacles) {
    const Eigen::Vector2d center = o.isDisc() ? o.center : Eigen::Vector2d::Zero();
    os << '|' << center.transpose() << ' ' << (o.isDisc() ? o.radius : 0.0);
    for (const auto& v : o.polygon) os << ' ' << v.transpose();
  }
  uint64_t h = 1469598103934665603ull;  // FNV-1a 64
  for (unsigned char c : os.str()) h = (h ^ c) * 1099511628211ull;
  return Hex64(h);
}

void Roadmap::buildIndex() {
  adjacency_.assign(nodes_.size(), {});
  for (size_t e = 0; e < edges_.size(); ++e) {
    adjacency_[edges_[e].a].emplace_back(edges_[e].b, int(e));
    adjacency_[edges_[e].b].emplace_back(edges_[e].a, int(e));
  }
}

Roadmap Roadmap::Learn(const Scene& scene, const Polygon& footprint_B,
                       const RoadmapOptions& options,
                       const std::vector<std::pair<std::string, Pose2>>& labelled,
                       LearnSummary* summary) {
  options.validate();
  ValidateScene(scene, "scene");
  if (footprint_B.size() < 3) throw InputError("roadmap: the footprint needs at least 3 vertices");
  if (int(labelled.size()) > options.nodes) {
    throw InputError("Invalid option: roadmap.nodes = " + std::to_string(options.nodes) +
                     ", must be >= the " + std::to_string(labelled.size()) + " labelled nodes");
  }
  Roadmap map(options, footprint_B);
  map.fingerprint_ = Fingerprint(scene);
  std::set<std::string> seen;
  for (const auto& [label, pose] : labelled) {
    if (label.empty() || !seen.insert(label).second) {
      throw InputError("roadmap: labelled node '" + label + "' is " +
                       (label.empty() ? "unnamed" : "given twice"));
    }
    if (const std::string problem = PoseProblem(pose); !problem.empty()) {
      throw InputError("roadmap: labelled node '" + label + "': " + problem);
    }
    // The route's tables mark the query's ends and unlabelled nodes so.
    if (label == "-" || label == "start" || label == "goal") {
      throw InputError("roadmap: a labelled node cannot be named '" + label +
                       "' (nodes.csv marks the start, the goal and unlabelled nodes so)");
    }
    if (!std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.theta) ||
        !map.poseFree(scene, pose, options.clearance)) {
      throw InputError("roadmap: labelled node '" + label + "' at (" + FormatNumber(pose.x) + ", " +
                       FormatNumber(pose.y) + ", " + FormatNumber(pose.theta) +
                       ") is outside the world, in collision or closer than roadmap.clearance = " +
                       FormatNumber(options.clearance) + " m to an obstacle");
    }
  }

  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  auto space = std::make_shared<ob::ReedsSheppStateSpace>(options.turning_radius);
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, scene.bounds_min.x());
  bounds.setLow(1, scene.bounds_min.y());
  bounds.setHigh(0, scene.bounds_max.x());
  bounds.setHigh(1, scene.bounds_max.y());
  space->setBounds(bounds);
  unsigned sampler_seed = options.seed;
  space->setStateSamplerAllocator([&sampler_seed](const ob::StateSpace* s) {
    return std::make_shared<SeededSampler>(s, sampler_seed++);
  });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([&](const ob::State* s) {
    return map.poseFree(scene, FootprintMotionValidator::PoseOf(s), options.clearance);
  });
  si->setMotionValidator(
      std::make_shared<FootprintMotionValidator>(si, [&](const Pose2& a, const Pose2& b) {
        return map.pathFree(scene, a, b, options.clearance);
      }));
  si->setup();
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));

  LabelledPrm prm(si);
  prm.setProblemDefinition(pdef);
  prm.setMaxNearestNeighbors(options.neighbours);
  prm.setup();
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& [label, pose] : labelled) {
    ob::State* s = si->allocState();
    auto* se2 = s->as<ob::SE2StateSpace::StateType>();
    se2->setXY(pose.x, pose.y);
    se2->setYaw(pose.theta);
    prm.add(s);  // the planner owns the state now
  }
  const size_t target = size_t(options.nodes);
  const auto deadline = t0 + std::chrono::duration<double>(options.max_learning_time);
  // An interruption (mobman/model/interrupt.h) ends the learning, and is
  // raised once OMPL has returned (an exception would cross OMPL's frames).
  bool interrupted = false;
  prm.growRoadmap(ob::PlannerTerminationCondition([&] {
    try {
      CheckInterrupt();
    } catch (...) {
      interrupted = true;
    }
    return interrupted || prm.milestoneCount() >= target ||
           std::chrono::steady_clock::now() > deadline;
  }));
  if (interrupted) CheckInterrupt();  // throws again: the request stays set
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const auto& g = prm.getRoadmap();
  const size_t n = boost::num_vertices(g);
  map.nodes_.resize(n);
  for (size_t v = 0; v < n; ++v) {
    map.nodes_[v].pose = prm.pose(v);
    if (v < labelled.size()) map.nodes_[v].label = labelled[v].first;
  }
  for (auto [it, end] = boost::edges(g); it != end; ++it) {
    RoadmapEdge e;
    e.a = int(std::min(boost::source(*it, g), boost::target(*it, g)));
    e.b = int(std::max(boost::source(*it, g), boost::target(*it, g)));
    e.length = map.metric_.distance(map.nodes_[e.a].pose, map.nodes_[e.b].pose);
    map.edges_.push_back(e);
  }
  std::sort(map.edges_.begin(), map.edges_.end(), [](const RoadmapEdge& x, const RoadmapEdge& y) {
    return std::tie(x.a, x.b) < std::tie(y.a, y.b);
  });
  map.buildIndex();
  if (summary) {
    std::vector<int> parent(n);
    std::iota(parent.begin(), parent.end(), 0);
    for (const auto& e : map.edges_) parent[Find(parent, e.a)] = Find(parent, e.b);
    std::set<int> roots;
    for (size_t v = 0; v < n; ++v) roots.insert(Find(parent, int(v)));
    summary->nodes = int(n);
    summary->edges = int(map.edges_.size());
    summary->components = int(roots.size());
    summary->seconds = seconds;
    summary->complete = n >= target;
    summary->message =
        summary->complete
            ? "grew " + std::to_string(n) + " nodes"
            : "stopped at " + std::to_string(n) + " of " + std::to_string(target) +
                  " nodes after max_learning_time = " + FormatNumber(options.max_learning_time) +
                  " s";
  }
  return map;
}

int Roadmap::find(const std::string& label) const {
  for (size_t i = 0; i < nodes_.size(); ++i) {
    if (nodes_[i].label == label) return int(i);
  }
  return -1;
}

int Roadmap::edge(int a, int b) const {
  if (a < 0 || b < 0 || a >= int(nodes_.size()) || b >= int(nodes_.size())) return -1;
  for (const auto& [nb, e] : adjacency_[a]) {
    if (nb == b) return e;
  }
  return -1;
}

bool Roadmap::invalidate(int a, int b) {
  const int e = edge(a, b);
  if (e < 0) return false;
  edges_[e].blocked = true;
  return true;
}

void Roadmap::invalidateLink(int node, const Pose2& pose) {
  blocked_links_.emplace_back(node, pose);
}

void Roadmap::restoreAll() {
  for (auto& e : edges_) e.blocked = false;
  blocked_links_.clear();
}

RoadmapQuery Roadmap::query(const Scene& scene, const Pose2& start, const Pose2& goal) {
  RoadmapQuery q;
  auto invalid = [&](const Pose2& p) {
    return !PoseProblem(p).empty() || scene.staticCollision(Transform(footprint_B_, p));
  };
  auto where = [](const Pose2& p) {
    return "(" + FormatNumber(p.x) + ", " + FormatNumber(p.y) + ", " + FormatNumber(p.theta) + ")";
  };
  if (invalid(start)) {
    q.status = RoadmapQuery::Status::kStartInvalid;
    const std::string problem = PoseProblem(start);
    q.message = "start " + where(start) +
                (problem.empty() ? " is outside the world or in collision" : ": " + problem);
    return q;
  }
  if (invalid(goal)) {
    q.status = RoadmapQuery::Status::kGoalInvalid;
    const std::string problem = PoseProblem(goal);
    q.message = "goal " + where(goal) +
                (problem.empty() ? " is outside the world or in collision" : ": " + problem);
    return q;
  }
  const int n = int(nodes_.size());
  // Connections of a pose to G: nearest in the Reeds-Shepp metric first,
  // the Euclidean distance (a lower bound) choosing whom to measure.
  auto connect = [&](const Pose2& p) {
    std::vector<std::pair<double, int>> by_euclid(n);
    for (int i = 0; i < n; ++i) {
      by_euclid[i] = {(nodes_[i].pose.position() - p.position()).squaredNorm(), i};
    }
    std::sort(by_euclid.begin(), by_euclid.end());
    // A pose on a node stands for that node: its blocked edges stay blocked.
    const int at = n > 0 && by_euclid[0].first < 1e-6 ? by_euclid[0].second : -1;
    const int k = options_.neighbours;
    // Connections keep G's clearance, or what the pose itself has if less
    // (a start next to a wall may leave it, not come closer).
    const double margin = std::min(
        options_.clearance, 0.9 * scene.staticClearance(Transform(footprint_B_, p)).distance);
    std::vector<std::pair<double, int>> out;
    for (int start_at = 0; start_at < n && int(out.size()) < k; start_at += 3 * k) {
      std::vector<std::pair<double, int>> batch;
      for (int i = start_at; i < std::min(n, start_at + 3 * k); ++i) {
        batch.emplace_back(metric_.distance(p, nodes_[by_euclid[i].second].pose),
                           by_euclid[i].second);
      }
      std::sort(batch.begin(), batch.end());
      for (const auto& c : batch) {
        if (int(out.size()) >= k) break;
        const bool link_blocked =
            std::any_of(blocked_links_.begin(), blocked_links_.end(), [&](const auto& l) {
              return l.first == c.second && (l.second.position() - p.position()).norm() < 1e-3;
            });
        const int e = at >= 0 ? edge(at, c.second) : -1;
        if (!link_blocked && !(e >= 0 && edges_[e].blocked) &&
            pathFree(scene, p, nodes_[c.second].pose, margin)) {
          out.push_back(c);
        }
      }
      if (!out.empty()) break;  // the nearest batch that connects
    }
    return out;
  };
  const auto from_start = connect(start);
  if (from_start.empty()) {
    q.status = RoadmapQuery::Status::kStartUnconnected;
    q.message =
        "no collision-free Reeds-Shepp path joins the start " + where(start) + " to the roadmap";
    return q;
  }
  const auto to_goal = connect(goal);
  if (to_goal.empty()) {
    q.status = RoadmapQuery::Status::kGoalUnconnected;
    q.message =
        "no collision-free Reeds-Shepp path joins the goal " + where(goal) + " to the roadmap";
    return q;
  }
  const bool recheck = loaded_ || Fingerprint(scene) != fingerprint_;
  for (;;) {
    q.nodes.clear();
    q.waypoints.clear();
    if (!search(scene, start, goal, from_start, to_goal, &q)) {
      q.status = RoadmapQuery::Status::kNoPath;
      q.message = "the start and the goal connect to the roadmap, but no unblocked path joins them";
      return q;
    }
    bool clean = true;
    for (size_t k = 1; recheck && k + 2 < q.nodes.size(); ++k) {
      const int e = edge(q.nodes[k], q.nodes[k + 1]);
      if (!pathFree(scene, nodes_[edges_[e].a].pose, nodes_[edges_[e].b].pose,
                    options_.clearance)) {
        edges_[e].blocked = true;
        clean = false;
      }
    }
    if (clean) break;
  }
  q.status = RoadmapQuery::Status::kSolved;
  q.message = "path through " + std::to_string(q.nodes.size() - 2) + " roadmap nodes, " +
              FormatNumber(q.length, 4) + " m";
  return q;
}

bool Roadmap::search(const Scene& scene, const Pose2& start, const Pose2& goal,
                     const std::vector<std::pair<double, int>>& from_start,
                     const std::vector<std::pair<double, int>>& to_goal, RoadmapQuery* q) const {
  // A* on G plus start (index n) and goal (n + 1).
  const int n = int(nodes_.size());
  const int s_idx = n, g_idx = n + 1;
  std::vector<double> cost(n + 2, std::numeric_limits<double>::infinity());
  std::vector<double> h(n + 2, -1.0);
  std::vector<int> parent(n + 2, -1);
  std::vector<char> closed(n + 2, 0);
  std::vector<double> goal_link(n, -1.0);
  for (const auto& [d, i] : to_goal) goal_link[i] = d;
  auto heuristic = [&](int i) {
    if (h[i] < 0)
      h[i] = i == g_idx ? 0.0 : metric_.distance(i == s_idx ? start : nodes_[i].pose, goal);
    return h[i];
  };
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  cost[s_idx] = 0.0;
  open.emplace(heuristic(s_idx), s_idx);
  auto relax = [&](int from, int to, double w) {
    if (cost[from] + w < cost[to]) {
      cost[to] = cost[from] + w;
      parent[to] = from;
      open.emplace(cost[to] + heuristic(to), to);
    }
  };
  while (!open.empty()) {
    const int u = open.top().second;
    open.pop();
    if (closed[u]) continue;
    closed[u] = 1;
    ++q->expanded;
    if (u == g_idx) break;
    if (u == s_idx) {
      for (const auto& [d, i] : from_start) relax(u, i, d);
      if (pathFree(scene, start, goal)) relax(u, g_idx, metric_.distance(start, goal));
      continue;
    }
    for (const auto& [nb, e] : adjacency_[u]) {
      if (!edges_[e].blocked) relax(u, nb, edges_[e].length);
    }
    if (goal_link[u] >= 0) relax(u, g_idx, goal_link[u]);
  }
  if (!closed[g_idx]) return false;
  for (int v = g_idx; v >= 0; v = parent[v]) {
    q->nodes.push_back(v == s_idx ? RoadmapQuery::kStart : v == g_idx ? RoadmapQuery::kGoal : v);
    q->waypoints.push_back(v == s_idx ? start : v == g_idx ? goal : nodes_[v].pose);
  }
  std::reverse(q->nodes.begin(), q->nodes.end());
  std::reverse(q->waypoints.begin(), q->waypoints.end());
  q->length = cost[g_idx];
  return true;
}

std::vector<PathSample> Roadmap::smooth(const Scene& scene, const std::vector<Pose2>& waypoints,
                                        double step) const {
  std::vector<PathSample> out;
  if (waypoints.empty()) return out;
  size_t i = 0;
  double s0 = 0.0;
  out.push_back({waypoints[0], 0.0, 1});
  while (i + 1 < waypoints.size()) {
    size_t j = waypoints.size() - 1;
    while (j > i + 1 && !pathFree(scene, waypoints[i], waypoints[j], options_.clearance)) --j;
    auto piece = metric_.sample(waypoints[i], waypoints[j], step);
    // The junction sample leaves in the new piece's sense of travel.
    if (piece.size() > 1) out.back().direction = piece[1].direction;
    for (size_t k = 1; k < piece.size(); ++k) {
      piece[k].s += s0;
      out.push_back(piece[k]);
    }
    s0 = out.back().s;
    i = j;
  }
  return out;
}

void Roadmap::save(const std::string& path) const {
  nlohmann::json j;
  j["format"] = "mobman roadmap";
  j["version"] = kFileVersion;
  j["scene_fingerprint"] = fingerprint_;
  j["options"] = {{"nodes", options_.nodes},
                  {"neighbours", options_.neighbours},
                  {"turning_radius", options_.turning_radius},
                  {"resolution", options_.resolution},
                  {"clearance", options_.clearance},
                  {"seed", options_.seed},
                  {"max_learning_time", options_.max_learning_time}};
  j["footprint"] = nlohmann::json::array();
  for (const auto& p : footprint_B_) j["footprint"].push_back({p.x(), p.y()});
  j["nodes"] = nlohmann::json::array();
  for (const auto& nd : nodes_) {
    j["nodes"].push_back({{"pose", {nd.pose.x, nd.pose.y, nd.pose.theta}}, {"label", nd.label}});
  }
  j["edges"] = nlohmann::json::array();
  for (const auto& e : edges_) j["edges"].push_back({e.a, e.b, e.length, e.blocked});
  AtomicFile file(path);
  file.stream() << j.dump(1) << '\n';
  file.commit();
}

Roadmap Roadmap::Load(const std::string& path, const Scene& scene) {
  const std::string where = "roadmap file '" + path + "'";
  const std::string text = ReadInputFile(path, "roadmap file", limits::kMaxRoadmapBytes);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(where + ": not valid JSON (" + e.what() + ")");
  }
  try {
    if (!j.is_object() || j.value("format", "") != "mobman roadmap") {
      throw InputError(where + ": not a mobman roadmap (\"format\" must be \"mobman roadmap\")");
    }
    if (j.at("version") != nlohmann::json(kFileVersion)) {  // compared as numbers: no conversion
      throw InputError(where + ": version " + j.at("version").dump() + ", expected " +
                       std::to_string(kFileVersion));
    }
    RoadmapOptions o;
    const auto& jo = j.at("options");
    o.nodes = IntegerField<int>(jo, "nodes", where + ": options");
    o.neighbours = IntegerField<int>(jo, "neighbours", where + ": options");
    o.turning_radius = jo.at("turning_radius").get<double>();
    o.resolution = jo.at("resolution").get<double>();
    o.clearance = jo.at("clearance").get<double>();
    o.seed = IntegerField<unsigned>(jo, "seed", where + ": options");
    o.max_learning_time = jo.at("max_learning_time").get<double>();
    try {
      o.validate();
    } catch (const InputError& e) {
      throw InputError(where + ": " + e.what());
    }
    Polygon footprint;
    for (const auto& p : j.at("footprint")) {
      footprint.emplace_back(p.at(0).get<double>(), p.at(1).get<double>());
    }
    if (footprint.size() < 3) throw InputError(where + ": footprint needs at least 3 vertices");
    Roadmap map(o, footprint);
    map.fingerprint_ = j.at("scene_fingerprint").get<std::string>();
    if (map.fingerprint_ != Fingerprint(scene)) {
      throw InputError(where + ": learned for a different world (scene fingerprint " +
                       map.fingerprint_ + ", this scenario's is " + Fingerprint(scene) +
                       "); rebuild the roadmap");
    }
    if (j.at("nodes").size() > std::size_t(limits::kMaxRoadmapNodes)) {
      throw InputError(
          where + ": " + std::to_string(j.at("nodes").size()) + " nodes, more than the limit of " +
          std::to_string(limits::kMaxRoadmapNodes) + " (docs/reliability.md#input-limits)");
    }
    for (const auto& nd : j.at("nodes")) {
      RoadmapNode node;
      const auto& p = nd.at("pose");
      node.pose = {p.at(0).get<double>(), p.at(1).get<double>(), p.at(2).get<double>()};
      node.label = nd.at("label").get<std::string>();
      if (const std::string problem = PoseProblem(node.pose); !problem.empty()) {
        throw InputError(where + ": node " + std::to_string(map.nodes_.size()) + ": " + problem);
      }
      map.nodes_.push_back(node);
    }
    const int n = int(map.nodes_.size());
    for (const auto& je : j.at("edges")) {
      RoadmapEdge e;
      if (!je.is_array() || je.size() != 4 || !je.at(0).is_number_integer() ||
          !je.at(1).is_number_integer() || std::abs(je.at(0).get<double>()) > 2e9 ||
          std::abs(je.at(1).get<double>()) > 2e9) {
        throw InputError(where + ": edge " + je.dump().substr(0, 80) +
                         " must be [a, b, length, blocked] with node indices a and b");
      }
      e.a = je.at(0).get<int>();
      e.b = je.at(1).get<int>();
      e.length = je.at(2).get<double>();
      e.blocked = je.at(3).get<bool>();
      if (e.a < 0 || e.b >= n || e.a >= e.b || !(e.length >= 0)) {
        throw InputError(where + ": edge " + je.dump() + " must join nodes 0 <= a < b < " +
                         std::to_string(n) + " with a length >= 0");
      }
      // save() writes the length to 17 digits: the metric gives it back to
      // rounding, a length that differs was not measured on these nodes.
      const double d = map.metric_.distance(map.nodes_[e.a].pose, map.nodes_[e.b].pose);
      if (!(std::abs(e.length - d) <= 1e-9 * (1.0 + d))) {
        throw InputError(where + ": edge " + je.dump() + " has length " + FormatNumber(e.length) +
                         ", the Reeds-Shepp distance of its nodes is " + FormatNumber(d));
      }
      map.edges_.push_back(e);
    }
    map.buildIndex();
    map.loaded_ = true;
    return map;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(where + ": missing or malformed field (" + e.what() + ")");
  }
}

}  // namespace mobman
