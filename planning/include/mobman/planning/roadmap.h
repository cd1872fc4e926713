// The global planner of Section 3: a probabilistic roadmap on SE(2) in the
// Reeds-Shepp metric. The learning phase grows OMPL's PRM (Kavraki et al.,
// 1996, doi:10.1109/70.508439) with the platform's footprint as the
// collision model and Reeds-Shepp paths of the minimum turning radius as
// the local planner; the graph G is then kept here, saved to and loaded
// from a file. The query phase connects start and goal to G and searches it
// with A* (the Reeds-Shepp distance to the goal is a consistent heuristic),
// never by re-running the planner. Nodes may carry labels (the A-E of the
// paper's Fig. 11); edges found blocked are invalidated and later queries
// avoid them.
#ifndef MOBMAN_PLANNING_ROADMAP_H_
#define MOBMAN_PLANNING_ROADMAP_H_

#include <string>
#include <utility>
#include <vector>

#include "mobman/planning/geometry.h"
#include "mobman/planning/reeds_shepp.h"
#include "mobman/planning/scene.h"

namespace mobman {

/// Settings of the probabilistic roadmap.
struct RoadmapOptions {
  int nodes = 1000;             ///< milestones of G, labelled ones included, >= 2
  int neighbours = 10;          ///< k of PRM's k-nearest connection strategy, >= 1
  double turning_radius = 0.5;  ///< rho of the Reeds-Shepp paths [m], > 0
  /// Spacing of the collision checks along a path, as the largest
  /// displacement of any footprint point between two checks [m], > 0.
  double resolution = 0.02;
  /// Least clearance of the footprint along G's nodes and edges [m], >= 0
  /// (start and goal connections need only be collision-free): a margin that
  /// leaves the elastic band room to deform.
  double clearance = 0.1;
  unsigned seed = 1;               ///< sampling seed: the same seed grows the same G
  double max_learning_time = 120;  ///< give up growing after this [s], > 0
  /// Throws InputError naming the field: "roadmap.nodes = 1, must be >= 2".
  void validate() const;
};

/// A milestone of the roadmap.
struct RoadmapNode {
  Pose2 pose;
  std::string label;  ///< empty for an unnamed milestone
};

/// An edge of the roadmap: a collision-free Reeds-Shepp path between two milestones.
struct RoadmapEdge {
  int a = 0, b = 0;      ///< node indices, a < b
  double length = 0.0;   ///< Reeds-Shepp length [m]
  bool blocked = false;  ///< invalidated: queries do not use it
};

/// What a query found. An unreachable goal is a status, not an exception.
struct RoadmapQuery {
  enum class Status {
    kSolved,
    kStartInvalid,      ///< start outside the world or in collision
    kGoalInvalid,       ///< goal outside the world or in collision
    kStartUnconnected,  ///< no collision-free Reeds-Shepp path from start to G
    kGoalUnconnected,   ///< none from G to the goal
    kNoPath,            ///< start and goal connect to G, but not to each other
  };
  Status status = Status::kNoPath;
  std::string message;           ///< one line, for the user
  std::vector<int> nodes;        ///< path through G: kStart, roadmap indices..., kGoal
  std::vector<Pose2> waypoints;  ///< the poses of `nodes`
  double length = 0.0;           ///< Reeds-Shepp length along the waypoints [m]
  int expanded = 0;              ///< A* expansions
  static constexpr int kStart = -1, kGoal = -2;
  bool solved() const { return status == Status::kSolved; }
};

/// What the learning phase built and how long it took.
struct LearnSummary {
  int nodes = 0, edges = 0, components = 0;
  double seconds = 0.0;
  bool complete = false;  ///< false if max_learning_time ran out first
  std::string message;
};

/// Empty if the Reeds-Shepp metric can measure the pose (|x|, |y| <=
/// limits::kMaxWorldExtent, |theta| <= limits::kMaxHeading), else what is wrong with it ("heading
/// 1e+10 rad is beyond +-1000 rad"), for a message naming the pose.
std::string PoseProblem(const Pose2& p);

/// The probabilistic roadmap G in the Reeds-Shepp metric (OMPL's PRM): learnt once in the known
/// map, queried for routes.
class Roadmap {
 public:
  /// The learning phase. `footprint_B` is the platform's outline in its frame;
  /// `labelled` are named configurations added first, as milestones (each
  /// must be collision-free). Throws InputError for invalid options, a
  /// labelled pose in collision, or a duplicate label.
  static Roadmap Learn(const Scene& scene, const Polygon& footprint_B,
                       const RoadmapOptions& options,
                       const std::vector<std::pair<std::string, Pose2>>& labelled,
                       LearnSummary* summary = nullptr);

  /// Writes G (options, footprint, a fingerprint of the static scene, nodes,
  /// edges and their blocked flags) as JSON, to a temporary name renamed when
  /// complete. Throws OutputError naming the file if it cannot be written.
  void save(const std::string& path) const;
  /// Reads a file written by save(). Throws InputError naming the file and
  /// the field for a malformed file, and if the file was learned for a
  /// different static scene than `scene` (its fingerprint differs), a pose
  /// the metric cannot measure (PoseProblem) or an edge whose length is not
  /// the Reeds-Shepp distance of its nodes. A loaded G's edges are not
  /// trusted to be free: query() checks every edge of a route it returns.
  static Roadmap Load(const std::string& path, const Scene& scene);

  const std::vector<RoadmapNode>& nodes() const { return nodes_; }
  const std::vector<RoadmapEdge>& edges() const { return edges_; }
  const RoadmapOptions& options() const { return options_; }
  const Polygon& footprint() const { return footprint_B_; }
  const ReedsShepp& metric() const { return metric_; }
  /// Index of the node with this label, or -1.
  int find(const std::string& label) const;
  /// Index of the edge between nodes a and b, or -1.
  int edge(int a, int b) const;
  /// Marks the edge between a and b blocked. Returns false if there is none.
  bool invalidate(int a, int b);
  /// Forbids queries to join `pose` (a start or a goal, matched by position
  /// within 1 mm) to `node`: a connection that is not an edge of G found
  /// blocked. Kept in memory only (not saved).
  void invalidateLink(int node, const Pose2& pose);
  /// Clears every blocked flag and blocked link.
  void restoreAll();

  /// The query phase: connects start and goal to up to options().neighbours
  /// nodes each (nearest first in the Reeds-Shepp metric, over collision-free
  /// paths against the static scene), tries the direct path, and searches G
  /// with A* over unblocked edges. When `scene` is not the world G was
  /// learned in (its static fingerprint differs: obstacles added since), the
  /// edges of each path found are re-checked against it; an edge found
  /// blocked is invalidated and the search repeated (the lazy evaluation of
  /// Bohlin and Kavraki, 2000, doi:10.1109/ROBOT.2000.844107).
  RoadmapQuery query(const Scene& scene, const Pose2& start, const Pose2& goal);

  /// True if the footprint at p is at least `margin` from the static scene
  /// and its bounds (margin 0: merely collision-free).
  bool poseFree(const Scene& scene, const Pose2& p, double margin = 0.0) const;
  /// True if poseFree holds at every pose of the Reeds-Shepp path from a to b
  /// (at options().resolution).
  bool pathFree(const Scene& scene, const Pose2& a, const Pose2& b, double margin = 0.0) const;
  /// The waypoints joined by Reeds-Shepp paths, shortcut greedily (each
  /// waypoint joined to the farthest later one with a free path), then
  /// sampled every `step` m.
  std::vector<PathSample> smooth(const Scene& scene, const std::vector<Pose2>& waypoints,
                                 double step) const;
  /// Step along a path between collision checks [m] (resolution over the
  /// footprint's lever arm: a rotation by ds / rho moves an outline point by
  /// at most ds (1 + R / rho)).
  double checkStep() const;
  /// Fingerprint of the static part of a scene (bounds and obstacles).
  static std::string Fingerprint(const Scene& scene);

 private:
  Roadmap(RoadmapOptions options, Polygon footprint_B);
  void buildIndex();
  // A* from start over G to goal; false if the goal is not reached.
  bool search(const Scene& scene, const Pose2& start, const Pose2& goal,
              const std::vector<std::pair<double, int>>& from_start,
              const std::vector<std::pair<double, int>>& to_goal, RoadmapQuery* q) const;
  RoadmapOptions options_;
  Polygon footprint_B_;
  ReedsShepp metric_;
  std::string fingerprint_;
  bool loaded_ = false;  ///< read from a file: the edges of a route are checked
  std::vector<RoadmapNode> nodes_;
  std::vector<RoadmapEdge> edges_;
  std::vector<std::vector<std::pair<int, int>>> adjacency_;  ///< node -> (neighbour, edge)
  std::vector<std::pair<int, Pose2>> blocked_links_;
};

/// "solved", "start invalid", ... for messages and summaries.
const char* ToString(RoadmapQuery::Status status);

}  // namespace mobman

#endif  // MOBMAN_PLANNING_ROADMAP_H_
