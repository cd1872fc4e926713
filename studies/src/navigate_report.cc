// `mobman navigate`'s files from its result (navigate_report.h).
#include "navigate_report.h"

#include <filesystem>
#include <set>

#include "envelope_json.h"
#include "output.h"

namespace mobman {

namespace {

using Json = nlohmann::ordered_json;

Json VectorJson(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

Json DoorwayJson(const DoorwayCheck& d) {
  Json c = {{"doorway_from", d.from},
            {"doorway_to", d.to},
            {"doorway_mean_speed", d.mean_speed},
            {"approach_mean_speed", d.approach_mean_speed},
            {"cruise_speed", d.cruise_speed},
            {"after_mean_speed", d.after_mean_speed},
            {"paper", "slows down in the doorway, t = 36-42 s (Fig. 14)"}};
  c["pass"] = d.pass;
  c["criterion"] =
      "doorway mean speed < 0.8 x the cruise speed before it (the median |v| while driving, "
      "|v| > 0.02 m/s, from the start to the doorway)";
  if (!d.note.empty()) c["note"] = d.note;
  return c;
}

Json SteadyJson(const SteadySpeedCheck& s) {
  Json c = {
      {"from", s.from},         {"to", s.to}, {"mean_speed", s.mean_speed},
      {"sd_speed", s.sd_speed}, {"cv", s.cv}, {"paper", "constant speed, t = 42-58 s (Fig. 14)"}};
  c["pass"] = s.pass;
  c["criterion"] =
      "over at least 3 s from 2 s after the doorway to the band's cut, sd / mean < 0.15";
  if (!s.note.empty()) c["note"] = s.note;
  return c;
}

Json ArmJointsJson(const ArmJointsCheck& a) {
  Json c = {{"driving_samples", a.driving_samples},
            {"waist_shoulder_range", a.waist_shoulder_range},
            {"other_joints_max_motion", a.other_joints_max_motion},
            {"paper", "only the waist and the shoulder move while the platform drives (Fig. 15)"}};
  c["worst_other_joint"] = a.worst_other_joint;
  c["pass"] = a.pass;
  c["criterion"] =
      "while driving: elbow and wrist within 0.02 rad of the travel pose, and the waist or the "
      "shoulder moving through at least 0.05 rad";
  return c;
}

Json ReturnJson(const ReturnCheck& r) {
  Json c = {{"band_cut_at", r.band_cut_at},
            {"returned_to", r.returned_to},
            {"return_at", r.return_at},
            {"replanned_at", r.replanned_at},
            {"replans", r.replans},
            {"paper", "meets the moving obstacle, returns to node E, replans"}};
  c["pass"] = r.pass;
  c["criterion"] = "the band cut, a return to the node passed last, a replanning";
  if (!r.note.empty()) c["note"] = r.note;
  return c;
}

Json GoalJson(const GoalCheck& g) {
  Json c = {{"reached_goal", g.reached_goal},
            {"time_to_goal", g.time_to_goal},
            {"collisions", g.collisions},
            {"arm_collisions", g.arm_collisions},
            {"min_clearance", g.min_clearance},
            {"min_stability_margin", g.min_stability_margin},
            {"rest_stability_margin", g.rest_stability_margin},
            {"stability_margin_over_rest", g.stability_margin_over_rest},
            {"paper", "reaches the goal without collision, stable throughout (Figs. 16-19)"}};
  c["pass"] = g.pass;
  c["criterion"] =
      "reached, no collision of the platform or the arm, ZMP margin at least 0.5 x its value at "
      "rest throughout";
  return c;
}

}  // namespace

Json PaperChecksJson(const PaperChecksResult& r) {
  Json checks = Json::object();
  checks["slows_in_doorway"] = DoorwayJson(r.slows_in_doorway);
  checks["steady_speed_after_doorway"] = SteadyJson(r.steady_speed_after_doorway);
  checks["only_waist_and_shoulder_move"] = ArmJointsJson(r.only_waist_and_shoulder_move);
  checks["returns_to_node_e_and_replans"] = ReturnJson(r.returns_to_node_e_and_replans);
  checks["goal_without_collision_stable"] = GoalJson(r.goal_without_collision_stable);
  return checks;
}

Json NegativeControlJson(const NavigateNegativeControl& c) {
  const Json check = PaperChecksJson(c.checks)[c.variant.check];
  Json entry = {{"variant", c.variant.variant}, {"description", c.variant.description}};
  entry["pass"] = check["pass"];
  entry["status"] = ToString(c.run.status);
  entry["time_simulated"] = c.run.time;
  for (const auto& [key, value] : check.items()) {
    if (key != "pass" && key != "paper") entry[key] = value;
  }
  return entry;
}

Json NavigateSummaryJson(const NavigateResult& r) {
  Json summary = NavigationSummaryJson(r.run);
  summary["paper_checks"] = PaperChecksJson(r.checks);
  if (r.negative_controls_run) {
    Json controls = Json::object();
    int detected = 0;
    for (const NavigateNegativeControl& c : r.negative_controls) {
      detected += c.detected;
      controls[c.variant.check] = NegativeControlJson(c);
    }
    summary["negative_controls"] = controls;
    summary["negative_controls_detected"] = detected;
  }
  summary["success"] = r.failures().empty();  // exit status 0
  summary["failures"] = r.failures();
  summary["roadmap"] = {
      {"source", r.roadmap_source}, {"nodes", r.roadmap_nodes}, {"edges", r.roadmap_edges}};
  if (r.learn) {
    summary["roadmap"]["complete"] = r.learn->complete;  // false: stopped by max_learning_time
    summary["roadmap"]["message"] = r.learn->message;
  }
  return summary;
}

void WriteNavigate(const NavigateResult& r, const PreparedNavigation& prepared, const Roadmap& map,
                   const std::string& dir, const std::string& plots) {
  WriteEvents(dir + "/events.csv", r.run.events);
  WriteJson(dir + "/scene.json",
            SceneJson(prepared.scenario, prepared.footprint, map, r.run.routes, r.run.time));
  if (!r.negative_controls.empty()) std::filesystem::create_directories(dir + "/negative_controls");
  for (const NavigateNegativeControl& c : r.negative_controls) {
    if (c.variant.rules_text.empty()) continue;
    AtomicFile f(dir + "/negative_controls/" + c.variant.variant + ".fll");
    f.stream() << c.variant.rules_text;
    f.commit();
  }
  Json summary = NavigateSummaryJson(r);
  summary["plots"] = plots;
  WriteJson(dir + "/summary.json", summary);
}

void WriteEvents(const std::string& path, const std::vector<NavigationEvent>& events) {
  AtomicFile f(path);
  f.stream() << "t,kind,node,detail\n";
  f.stream().precision(17);
  // RFC 4180: a node's label may hold commas or quotes; the detail is
  // always quoted (its quotes doubled).
  for (const auto& e : events) {
    f.stream() << e.t << ',' << CsvField(e.kind) << ',' << CsvField(e.node) << ','
               << CsvQuoted(e.detail) << '\n';
  }
  f.commit();
}

nlohmann::ordered_json SceneJson(const Scenario& s, const Polygon& footprint, const Roadmap& map,
                                 const std::vector<RoadmapQuery>& routes, double t_end) {
  using J = nlohmann::ordered_json;
  J scene = ScenarioJson(s)["world"];
  for (size_t i = 0; i < s.scene.moving.size(); ++i) {
    J poses = J::array();
    const int samples = int(std::floor(t_end / 0.5)) + 1;
    for (int k = 0; k < samples; ++k) {
      const Pose2 p = s.scene.moving[i].poseAt(0.5 * k);
      poses.push_back({0.5 * k, p.x, p.y, p.theta});
    }
    scene["moving"][i]["poses"] = poses;
  }
  J fp = J::array();
  for (const auto& v : footprint) fp.push_back({v.x(), v.y()});
  scene["robot_footprint"] = fp;
  std::set<int> used;
  std::set<std::pair<int, int>> edges;
  for (const auto& q : routes) {
    for (size_t k = 0; k < q.nodes.size(); ++k) {
      if (q.nodes[k] >= 0) used.insert(q.nodes[k]);
      if (k + 1 < q.nodes.size() && q.nodes[k] >= 0 && q.nodes[k + 1] >= 0) {
        edges.insert(std::minmax(q.nodes[k], q.nodes[k + 1]));
      }
    }
  }
  J nodes = J::array();
  for (size_t i = 0; i < map.nodes().size(); ++i) {
    const RoadmapNode& n = map.nodes()[i];
    if (n.label.empty() && !used.count(int(i))) continue;
    nodes.push_back(
        {{"index", i}, {"label", n.label}, {"pose", {n.pose.x, n.pose.y, n.pose.theta}}});
  }
  scene["roadmap_nodes"] = nodes;
  J used_edges = J::array();
  for (const auto& [a, b] : edges) {
    const int e = map.edge(a, b);
    used_edges.push_back({{"a", a}, {"b", b}, {"blocked", e >= 0 && map.edges()[e].blocked}});
  }
  scene["edges_used"] = used_edges;
  return scene;
}

// The certified envelope's monitor: where the run left it and by how much.
Json EnvelopeMonitorJson(const NavigationResult::EnvelopeMonitor& m) {
  Json excesses = Json::array();
  for (const EnvelopeExcess& x : m.excesses)
    excesses.push_back({{"quantity", x.quantity}, {"value_max", x.value}, {"limit", x.limit}});
  return {{"certified", m.certified.empty() ? Json(nullptr) : Json(m.certified)},
          {"status", m.status},
          {"reason", m.reason},
          {"left_certified_envelope", m.departures > 0},
          {"first_left_at", std::isnan(m.first_left_at) ? Json(nullptr) : Json(m.first_left_at)},
          {"departures", m.departures},
          {"records_outside", m.records_outside},
          {"excesses", excesses}};
}

nlohmann::ordered_json NavigationSummaryJson(const NavigationResult& r) {
  const cvode::Statistics& st = r.statistics;
  return {
      {"status", ToString(r.status)},
      {"message", r.message},
      {"navigator_state", ToString(r.final_state)},
      {"reached_goal", r.reached_goal},
      {"collisions", r.collisions},
      {"min_clearance", r.min_clearance},
      {"min_stability_margin", r.min_stability_margin},
      {"time_to_goal", r.time_to_goal},
      {"time_simulated", r.time},
      {"path_length", r.path_length},
      {"route_length", r.route_length},
      {"mean_driving_speed", r.mean_driving_speed},
      {"reverse_distance", r.reverse_distance},
      {"replans", r.replans},
      {"integrator",
       {{"steps", st.steps},
        {"rhs_evals", st.rhs_evals},
        {"rhs_evals_jacobian", st.rhs_evals_jacobian},
        {"jacobian_dynamics_evals", st.jacobian_dynamics_evals},
        {"jacobian_evals", st.jacobian_evals},
        {"newton_iterations", st.newton_iterations},
        {"newton_failures", st.newton_failures},
        {"error_test_failures", st.error_test_failures},
        {"projections", st.projections},
        {"last_step", st.last_step},
        {"last_order", st.last_order}}},
      {"planner_cycles", r.planner_cycles},
      {"nominal_model", r.nominal_model},
      {"rotor_model", r.rotor_model},
      {"arm_tracking_rms", r.arm_tracking_rms},
      {"platform_tracking_rms", r.platform_tracking_rms},
      {"arm",
       {{"min_clearance", r.arm_min_clearance},
        {"collisions", r.arm_collisions},
        {"control_point_min_clearance", r.arm_control_point_clearance},
        {"artificial_force_max", r.artificial_force_max},
        {"artificial_force_joint_max", VectorJson(r.artificial_force_joint_max)},
        {"artificial_force_bound", VectorJson(r.artificial_force_bound)},
        {"planned_force_max", r.planned_force_max},
        {"force_limited_ticks", r.force_limited_ticks}}},
      {"envelope", EnvelopeJson(r.envelope)},
      {"envelope_monitor", EnvelopeMonitorJson(r.envelope_monitor)},
      {"stability_model", r.stability.model},
      {"stability_models_vs_plant",
       {{"samples", r.stability.samples},
        {"lumped",
         {{"max_abs_error", r.stability.lumped_max_abs}, {"rms_error", r.stability.lumped_rms}}},
        {"multibody",
         {{"max_abs_error", r.stability.multibody_max_abs},
          {"rms_error", r.stability.multibody_rms}}}}},
      {"goal_task",
       r.goal_task.asked
           ? nlohmann::ordered_json{{"done", r.goal_task.done},
                                    {"time", r.goal_task.time},
                                    {"final_error", r.goal_task.final_error},
                                    {"min_stability_margin", r.goal_task.min_stability_margin},
                                    {"tool_point_error", r.goal_task.tool_point_error}}
           : nlohmann::ordered_json(nullptr)}};
}

}  // namespace mobman
