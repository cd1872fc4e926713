#include "scenario.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "mobman/control/arm_controller.h"
#include "mobman/model/input_limits.h"
#include "yaml_config.h"

namespace mobman {

namespace {

std::string Line(const YAML::Node& n) { return "line " + std::to_string(n.Mark().line + 1); }

std::vector<double> Numbers(const YamlConfig& f, const YAML::Node& n, const std::string& where,
                            size_t min_size, size_t max_size, const std::string& path) {
  std::vector<double> v;
  if (n.IsSequence()) {
    try {
      v = n.as<std::vector<double>>();
    } catch (const YAML::Exception&) {
      v.clear();
    }
  }
  if (v.size() < min_size || v.size() > max_size) {
    throw InputError("scenario '" + path + "', " + Line(n) + ": " + where + " must be a list of " +
                     (min_size == max_size
                          ? std::to_string(min_size)
                          : std::to_string(min_size) + " to " + std::to_string(max_size)) +
                     " numbers");
  }
  (void)f;
  return v;
}

Pose2 PoseOf(const YamlConfig& f, const YAML::Node& n, const std::string& where,
             const std::string& path) {
  const auto v = Numbers(f, n, where + " (x, y, theta)", 3, 3, path);
  return {v[0], v[1], v[2]};
}

Polygon PolygonOf(const YamlConfig& f, const YAML::Node& n, const std::string& where,
                  const std::string& path) {
  if (!n.IsSequence()) {
    throw InputError("scenario '" + path + "', " + Line(n) + ": " + where +
                     " must be a list of [x, y] vertices");
  }
  Polygon p;
  for (const auto& v : n) {
    const auto xy = Numbers(f, v, where + " vertex", 2, 2, path);
    p.emplace_back(xy[0], xy[1]);
  }
  return p;
}

}  // namespace

std::string DefaultScenarioPath() { return DataDirectory() + "/scenarios/doorway.yaml"; }

std::string DefaultNavigationScenarioPath() { return DataDirectory() + "/scenarios/section5.yaml"; }

Polygon PlatformFootprint(const RobotDescription& robot, double margin) {
  const Link& base = robot.link(robot.platform.root_link);
  if (!base.has_box) {
    throw InputError("robot '" + robot.urdf_path + "': link '" + base.name +
                     "' has no box collision geometry, which gives the platform's footprint");
  }
  const Eigen::Vector3d c = base.box_pose.translation();
  return RectangleFootprint(base.box_size.x(), base.box_size.y(), {c.x(), c.y()}, margin);
}

std::vector<int> ViaNodes(const Scenario& s, const Roadmap& map) {
  std::vector<int> via;
  for (const std::string& label : s.via) {
    const int k = map.find(label);
    if (k < 0) {
      throw InputError("scenario '" + s.source + "': query.via names '" + label +
                       "', which the roadmap has no node for");
    }
    via.push_back(k);
  }
  return via;
}

void CheckQuery(const Scenario& s, const Polygon& footprint) {
  // The labelled nodes as the roadmap's learning checks them, before it.
  for (const auto& [name, p] : s.labels) {
    const Polygon fp = Transform(footprint, p);
    if (s.scene.staticCollision(fp) || s.scene.staticClearance(fp).distance < s.roadmap.clearance) {
      throw InputError("scenario '" + s.source + "': roadmap.labels." + name + " (" +
                       FormatNumber(p.x) + ", " + FormatNumber(p.y) + ", " + FormatNumber(p.theta) +
                       ") is outside the world, in collision or closer than roadmap.clearance = " +
                       FormatNumber(s.roadmap.clearance) + " m to an obstacle");
    }
  }
  for (const auto& [what, p] : {std::pair<const char*, Pose2>{"query.start", s.start},
                                std::pair<const char*, Pose2>{"query.goal", s.goal}}) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.theta) ||
        s.scene.staticCollision(Transform(footprint, p))) {
      throw InputError("scenario '" + s.source + "': " + what + " (" + FormatNumber(p.x) + ", " +
                       FormatNumber(p.y) + ", " + FormatNumber(p.theta) +
                       ") puts the platform outside the world or into an obstacle");
    }
  }
}

void ClosedLoopScenario::validate(const std::string& source) const {
  auto fail = [&](const std::string& field, double value, const std::string& expected) {
    throw InputError("scenario '" + source + "': closed_loop." + field + " = " +
                     FormatNumber(value) + ", must be " + expected);
  };
  ParseArmLaw(arm_law);
  if (!(sample_rate >= 0) || !(sample_rate <= limits::kMaxSampleRate))
    fail("sample_rate", sample_rate,
         ">= 0 and <= " + FormatNumber(limits::kMaxSampleRate) + " [Hz]");
  if (!(rtol > 0 && rtol < 1)) fail("rtol", rtol, "in (0, 1)");
  if (max_order < 1 || max_order > 5) fail("max_order", max_order, "1 to 5");
  if (!(nominal_mass_scale > 0) || !(nominal_mass_scale <= 100))
    fail("nominal_mass_scale", nominal_mass_scale, "> 0 and <= 100");
  if (nominal_model.empty())
    throw InputError("scenario '" + source +
                     "': closed_loop.nominal_model is empty; expected identified, robot or a file");
  if (max_steps < 1) fail("max_steps", double(max_steps), ">= 1");
  if (max_jacobian_age < 1) fail("max_jacobian_age", double(max_jacobian_age), ">= 1");
  if (max_newton_iterations < 1 || max_newton_iterations > 100)
    fail("max_newton_iterations", max_newton_iterations, "1 to 100");
  if (!(velocity_ramp > 0) || !std::isfinite(velocity_ramp)) {
    fail("velocity_ramp", velocity_ramp, "> 0 [s]");
  }
  if (!(record_interval > 0) || !std::isfinite(record_interval)) {
    fail("record_interval", record_interval, "> 0 [s]");
  }
  if (!(arm_max_speed > 0) || !std::isfinite(arm_max_speed)) {
    fail("arm_max_speed", arm_max_speed, "> 0 [rad/s]");
  }
  if (!(arm_min_move_time > 0) || !std::isfinite(arm_min_move_time)) {
    fail("arm_min_move_time", arm_min_move_time, "> 0 [s]");
  }
  if (!std::isfinite(payload)) fail("payload", payload, "finite [kg]");
  for (double v : task_pose) {
    if (!std::isfinite(v)) fail("task_pose", v, "finite [rad]");
  }
  for (double v : task_point) {
    if (!std::isfinite(v)) fail("task_point", v, "finite [m]");
  }
  if (!task_point.empty() && task_point.size() != 3) {
    throw InputError("scenario '" + source + "': closed_loop.task_point has " +
                     std::to_string(task_point.size()) + " values, expected 3 (x, y, z) [m]");
  }
  if (!task_point.empty() && task_pose.empty()) {
    throw InputError("scenario '" + source +
                     "': closed_loop.task_point needs closed_loop.task_pose (the arm's "
                     "configuration that reaches it)");
  }
  if (seed < 0) fail("seed", seed, ">= 0");
  for (const auto& [name, v] :
       {std::pair<const char*, double>{"divergence_arm_error", divergence_arm_error},
        {"divergence_speed_error", divergence_speed_error},
        {"divergence_turn_error", divergence_turn_error},
        {"sensor_timeout", sensor_timeout},
        {"task_tolerance", task_tolerance},
        {"task_timeout", task_timeout}}) {
    if (!(v > 0) || !std::isfinite(v)) fail(name, v, "> 0 and finite");
  }
}

bool InjectedFaults::any() const {
  return std::isfinite(plant_nan_at) || std::isfinite(step_collapse_at) ||
         std::isfinite(arm_voltage_reversed_at) || std::isfinite(sonar_garbage_at);
}

void InjectedFaults::validate(const std::string& source) const {
  for (const auto& [name, v] : {std::pair<const char*, double>{"plant_nan_at", plant_nan_at},
                                {"step_collapse_at", step_collapse_at},
                                {"arm_voltage_reversed_at", arm_voltage_reversed_at},
                                {"sonar_garbage_at", sonar_garbage_at}}) {
    if (!(v >= 0)) {
      throw InputError("scenario '" + source + "': faults." + name + " = " + FormatNumber(v) +
                       ", must be >= 0 [s] (or .inf: never)");
    }
  }
}

void Scenario::validate() const {
  ValidateScene(scene, "scenario '" + source + "'");
  closed_loop.validate(source);
  faults.validate(source);
  roadmap.validate();
  try {
    arm_planner.validate();
  } catch (const InputError& e) {
    // The options say arm.<field>; in a scenario they are arm_planner.<field>.
    std::string m = e.what();
    const size_t at = m.find("arm.");
    if (at != std::string::npos) m.replace(at, 4, "arm_planner.");
    throw InputError("scenario '" + source + "': " + m);
  }
  sonar.validate();
  platform.validate();
  band.validate();
  dwa.validate();
  navigator.validate();
  run.validate();
  if (!(footprint_margin >= 0) || !std::isfinite(footprint_margin)) {
    throw InputError("scenario '" + source + "': robot.footprint_margin = " +
                     FormatNumber(footprint_margin) + ", must be >= 0 [m]");
  }
  if (planner != "fuzzy-band" && planner != "dwa") {
    throw InputError("scenario '" + source + "': run.planner = '" + planner +
                     "', expected fuzzy-band or dwa");
  }
  if (std::abs(platform.turning_radius - roadmap.turning_radius) > 1e-12) {
    throw InputError("scenario '" + source + "': platform.turning_radius (" +
                     FormatNumber(platform.turning_radius) + ") and roadmap.turning_radius (" +
                     FormatNumber(roadmap.turning_radius) +
                     ") must agree: the band and the roadmap share the Reeds-Shepp metric");
  }
}

static Scenario LoadScenarioFile(const YamlConfig& f, const std::string& path);

Scenario LoadScenario(const std::string& path) {
  const YamlConfig f("scenario", path);
  try {
    return LoadScenarioFile(f, path);
  } catch (const YAML::Exception& e) {
    // A value of the wrong kind where a name or a map was expected.
    throw InputError("scenario '" + path + "', line " + std::to_string(e.mark.line + 1) + ": " +
                     e.msg);
  }
}

static Scenario LoadScenarioFile(const YamlConfig& f, const std::string& path) {
  Scenario s;
  s.source = path;
  const YAML::Node& r = f.root();
  f.CheckKeys(r, "",
              {"world", "robot", "roadmap", "query", "sonar", "platform", "band", "dwa",
               "navigator", "run", "cooperative", "arm_planner", "closed_loop", "faults"});
  const YAML::Node w = r["world"];
  if (!w) throw InputError("scenario '" + path + "': the 'world' section is missing");
  f.CheckKeys(w, "world", {"bounds", "obstacles", "moving", "arm_obstacles"});
  if (w["bounds"]) {
    const auto b = Numbers(f, w["bounds"], "world.bounds (x_min, y_min, x_max, y_max)", 4, 4, path);
    s.scene.bounds_min = {b[0], b[1]};
    s.scene.bounds_max = {b[2], b[3]};
  }
  if (w["obstacles"]) {
    for (const auto& o : w["obstacles"]) {
      f.CheckKeys(o, "world.obstacles", {"name", "polygon", "disc"});
      StaticObstacle so;
      so.name = o["name"] ? o["name"].as<std::string>() : "obstacle " + Line(o);
      if (o["polygon"] && o["disc"]) {
        throw InputError("scenario '" + path + "', " + Line(o) + ": obstacle '" + so.name +
                         "' has both a polygon and a disc: give one");
      }
      if (o["polygon"]) {
        so.polygon = PolygonOf(f, o["polygon"], "world.obstacles." + so.name + ".polygon", path);
      } else if (o["disc"]) {
        f.CheckKeys(o["disc"], "world.obstacles." + so.name + ".disc", {"center", "radius"});
        const auto c = Numbers(f, o["disc"]["center"], "disc.center", 2, 2, path);
        so.center = {c[0], c[1]};
        f.Read(o["disc"], "radius", &so.radius, "world.obstacles." + so.name + ".disc");
      } else {
        throw InputError("scenario '" + path + "', " + Line(o) + ": obstacle '" + so.name +
                         "' needs a polygon or a disc");
      }
      s.scene.obstacles.push_back(so);
    }
  }
  if (w["moving"]) {
    for (const auto& o : w["moving"]) {
      f.CheckKeys(o, "world.moving", {"name", "footprint", "radius", "waypoints", "velocity"});
      MovingObstacle m;
      m.name = o["name"] ? o["name"].as<std::string>() : "moving " + Line(o);
      const std::string where = "world.moving." + m.name;
      if (o["footprint"]) m.footprint_B = PolygonOf(f, o["footprint"], where + ".footprint", path);
      f.Read(o, "radius", &m.radius, where);
      if (!o["waypoints"] || !o["waypoints"].IsSequence()) {
        throw InputError("scenario '" + path + "', " + Line(o) + ": " + where +
                         ".waypoints must be a list of [t, x, y] or [t, x, y, theta]");
      }
      for (const auto& wp : o["waypoints"]) {
        const auto v = Numbers(f, wp, where + ".waypoints entry (t, x, y[, theta])", 3, 4, path);
        m.times.push_back(v[0]);
        m.poses.push_back({v[1], v[2], v.size() > 3 ? v[3] : 0.0});
      }
      if (o["velocity"]) {
        const auto v = Numbers(f, o["velocity"], where + ".velocity", 2, 2, path);
        m.velocity = {v[0], v[1]};
      }
      s.scene.moving.push_back(m);
    }
  }
  if (w["arm_obstacles"]) {
    for (const auto& o : w["arm_obstacles"]) {
      f.CheckKeys(o, "world.arm_obstacles", {"name", "box", "cylinder"});
      ArmObstacle a;
      a.name = o["name"] ? o["name"].as<std::string>() : "arm obstacle " + Line(o);
      const std::string where = "world.arm_obstacles." + a.name;
      if (o["box"]) {
        f.CheckKeys(o["box"], where + ".box", {"center", "size", "yaw"});
        a.kind = ArmObstacle::Kind::kBox;
        const auto c = Numbers(f, o["box"]["center"], where + ".box.center", 3, 3, path);
        const auto z = Numbers(f, o["box"]["size"], where + ".box.size", 3, 3, path);
        a.center = {c[0], c[1], c[2]};
        a.size = {z[0], z[1], z[2]};
        f.Read(o["box"], "yaw", &a.yaw, where + ".box");
      } else if (o["cylinder"]) {
        f.CheckKeys(o["cylinder"], where + ".cylinder", {"center", "radius", "z"});
        a.kind = ArmObstacle::Kind::kCylinder;
        const auto c = Numbers(f, o["cylinder"]["center"], where + ".cylinder.center", 2, 2, path);
        const auto z =
            Numbers(f, o["cylinder"]["z"], where + ".cylinder.z (z_min, z_max)", 2, 2, path);
        a.center = {c[0], c[1], 0.0};
        a.z_min = z[0];
        a.z_max = z[1];
        f.Read(o["cylinder"], "radius", &a.radius, where + ".cylinder");
      } else {
        throw InputError("scenario '" + path + "', " + Line(o) + ": " + where +
                         " needs a box or a cylinder");
      }
      s.scene.arm_obstacles.push_back(a);
    }
  }
  if (const YAML::Node n = r["robot"]) {
    f.CheckKeys(n, "robot", {"footprint_margin"});
    f.Read(n, "footprint_margin", &s.footprint_margin, "robot");
  }
  if (const YAML::Node n = r["roadmap"]) {
    f.CheckKeys(n, "roadmap",
                {"nodes", "neighbours", "turning_radius", "resolution", "clearance", "seed",
                 "max_learning_time", "labels"});
    f.Read(n, "nodes", &s.roadmap.nodes, "roadmap");
    f.Read(n, "neighbours", &s.roadmap.neighbours, "roadmap");
    f.Read(n, "turning_radius", &s.roadmap.turning_radius, "roadmap");
    f.Read(n, "resolution", &s.roadmap.resolution, "roadmap");
    f.Read(n, "clearance", &s.roadmap.clearance, "roadmap");
    f.Read(n, "seed", &s.roadmap.seed, "roadmap");
    f.Read(n, "max_learning_time", &s.roadmap.max_learning_time, "roadmap");
    if (n["labels"]) {
      if (!n["labels"].IsMap()) {
        throw InputError("scenario '" + path + "', " + Line(n["labels"]) +
                         ": roadmap.labels must map names to [x, y, theta]");
      }
      for (const auto& kv : n["labels"]) {
        const std::string label = kv.first.as<std::string>();
        s.labels.emplace_back(label, PoseOf(f, kv.second, "roadmap.labels." + label, path));
      }
    }
  }
  s.platform.turning_radius = s.roadmap.turning_radius;
  if (const YAML::Node n = r["query"]) {
    f.CheckKeys(n, "query", {"start", "goal", "via"});
    if (const YAML::Node v = n["via"]) {
      if (!v.IsSequence()) {
        throw InputError("scenario '" + path + "', " + Line(v) +
                         ": query.via must be a list of labels of roadmap.labels");
      }
      for (const auto& label : v) {
        const std::string name = label.as<std::string>();
        const bool known = std::any_of(s.labels.begin(), s.labels.end(),
                                       [&](const auto& l) { return l.first == name; });
        if (!known) {
          throw InputError("scenario '" + path + "', " + Line(label) + ": query.via names '" +
                           name + "', which is not one of roadmap.labels");
        }
        s.via.push_back(name);
      }
    }
    if (n["start"]) s.start = PoseOf(f, n["start"], "query.start", path);
    if (n["goal"]) s.goal = PoseOf(f, n["goal"], "query.goal", path);
  }
  if (!r["query"] || !r["query"]["start"] || !r["query"]["goal"]) {
    throw InputError("scenario '" + path + "': query.start and query.goal are required");
  }
  if (const YAML::Node n = r["sonar"]) {
    f.CheckKeys(n, "sonar",
                {"count", "mount_angles", "mount_radius", "beam_width", "rays_per_beam",
                 "max_range", "noise_sd", "rate", "seed"});
    f.Read(n, "count", &s.sonar.count, "sonar");
    if (n["mount_angles"]) {
      s.sonar.mount_angles = Numbers(f, n["mount_angles"], "sonar.mount_angles", 1, 1024, path);
    }
    f.Read(n, "mount_radius", &s.sonar.mount_radius, "sonar");
    f.Read(n, "beam_width", &s.sonar.beam_width, "sonar");
    f.Read(n, "rays_per_beam", &s.sonar.rays_per_beam, "sonar");
    f.Read(n, "max_range", &s.sonar.max_range, "sonar");
    f.Read(n, "noise_sd", &s.sonar.noise_sd, "sonar");
    f.Read(n, "rate", &s.sonar.rate, "sonar");
    f.Read(n, "seed", &s.sonar.seed, "sonar");
  }
  if (const YAML::Node n = r["platform"]) {
    f.CheckKeys(n, "platform",
                {"max_speed", "min_speed", "max_reverse_speed", "max_yaw_rate", "max_accel",
                 "max_yaw_accel", "arrive_tolerance"});
    f.Read(n, "max_speed", &s.platform.max_speed, "platform");
    f.Read(n, "min_speed", &s.platform.min_speed, "platform");
    f.Read(n, "max_reverse_speed", &s.platform.max_reverse_speed, "platform");
    f.Read(n, "max_yaw_rate", &s.platform.max_yaw_rate, "platform");
    f.Read(n, "max_accel", &s.platform.max_accel, "platform");
    f.Read(n, "max_yaw_accel", &s.platform.max_yaw_accel, "platform");
    f.Read(n, "arrive_tolerance", &s.platform.arrive_tolerance, "platform");
  }
  if (const YAML::Node n = r["band"]) {
    f.CheckKeys(n, "band",
                {"rules", "approach_distance", "longest_edge", "lookahead", "safety_horizon",
                 "safety_margin", "max_off_band", "stall_time", "contraction_gain",
                 "repulsion_gain", "influence_distance", "max_move", "min_radius", "spacing",
                 "max_bubbles", "cusp_tolerance", "turn_on_spot", "spot_turn_tolerance"});
    f.Read(n, "rules", &s.band.rules, "band");
    f.Read(n, "approach_distance", &s.band.approach_distance, "band");
    f.Read(n, "longest_edge", &s.band.longest_edge, "band");
    f.Read(n, "lookahead", &s.band.lookahead, "band");
    f.Read(n, "safety_horizon", &s.band.safety_horizon, "band");
    f.Read(n, "safety_margin", &s.band.safety_margin, "band");
    f.Read(n, "max_off_band", &s.band.max_off_band, "band");
    f.Read(n, "stall_time", &s.band.stall_time, "band");
    f.Read(n, "turn_on_spot", &s.band.turn_on_spot, "band");
    f.Read(n, "spot_turn_tolerance", &s.band.spot_turn_tolerance, "band");
    f.Read(n, "contraction_gain", &s.band.band.contraction_gain, "band");
    f.Read(n, "repulsion_gain", &s.band.band.repulsion_gain, "band");
    f.Read(n, "influence_distance", &s.band.band.influence_distance, "band");
    f.Read(n, "max_move", &s.band.band.max_move, "band");
    f.Read(n, "min_radius", &s.band.band.min_radius, "band");
    f.Read(n, "spacing", &s.band.band.spacing, "band");
    f.Read(n, "max_bubbles", &s.band.band.max_bubbles, "band");
    f.Read(n, "cusp_tolerance", &s.band.band.cusp_tolerance, "band");
  }
  if (const YAML::Node n = r["dwa"]) {
    f.CheckKeys(n, "dwa",
                {"speed_samples", "yaw_rate_samples", "horizon", "sim_step", "heading_weight",
                 "clearance_weight", "speed_weight", "progress_weight", "clearance_cap",
                 "lookahead", "stall_time"});
    f.Read(n, "speed_samples", &s.dwa.speed_samples, "dwa");
    f.Read(n, "yaw_rate_samples", &s.dwa.yaw_rate_samples, "dwa");
    f.Read(n, "horizon", &s.dwa.horizon, "dwa");
    f.Read(n, "sim_step", &s.dwa.sim_step, "dwa");
    f.Read(n, "heading_weight", &s.dwa.heading_weight, "dwa");
    f.Read(n, "clearance_weight", &s.dwa.clearance_weight, "dwa");
    f.Read(n, "speed_weight", &s.dwa.speed_weight, "dwa");
    f.Read(n, "progress_weight", &s.dwa.progress_weight, "dwa");
    f.Read(n, "clearance_cap", &s.dwa.clearance_cap, "dwa");
    f.Read(n, "lookahead", &s.dwa.lookahead, "dwa");
    f.Read(n, "stall_time", &s.dwa.stall_time, "dwa");
  }
  if (const YAML::Node n = r["navigator"]) {
    f.CheckKeys(n, "navigator",
                {"max_replans", "hold_time", "max_return_retries", "shortcut", "free_headings",
                 "pass_radius", "memory_radius", "heading_tolerance", "label_snap_radius"});
    f.Read(n, "max_replans", &s.navigator.max_replans, "navigator");
    f.Read(n, "hold_time", &s.navigator.hold_time, "navigator");
    f.Read(n, "max_return_retries", &s.navigator.max_return_retries, "navigator");
    f.Read(n, "shortcut", &s.navigator.shortcut, "navigator");
    f.Read(n, "free_headings", &s.navigator.free_headings, "navigator");
    f.Read(n, "pass_radius", &s.navigator.pass_radius, "navigator");
    f.Read(n, "memory_radius", &s.navigator.memory_radius, "navigator");
    f.Read(n, "heading_tolerance", &s.navigator.heading_tolerance, "navigator");
    f.Read(n, "label_snap_radius", &s.navigator.label_snap_radius, "navigator");
  }
  if (const YAML::Node n = r["run"]) {
    f.CheckKeys(n, "run", {"dt", "t_max", "planner"});
    f.Read(n, "dt", &s.run.dt, "run");
    f.Read(n, "t_max", &s.run.t_max, "run");
    f.Read(n, "planner", &s.planner, "run");
  }
  if (const YAML::Node n = r["cooperative"]) {
    f.CheckKeys(n, "cooperative",
                {"travel_pose", "narrow_pose", "waist_correction", "shoulder_correction",
                 "narrow_dv", "min_margin", "stability_model"});
    auto pose = [&](const char* key, Eigen::VectorXd* out) {
      if (!n[key]) return;
      const auto v = Numbers(f, n[key], std::string("cooperative.") + key, 1, 32, path);
      *out = Eigen::Map<const Eigen::VectorXd>(v.data(), Eigen::Index(v.size()));
    };
    pose("travel_pose", &s.cooperative.travel_pose);
    pose("narrow_pose", &s.cooperative.narrow_pose);
    f.Read(n, "waist_correction", &s.cooperative.waist_correction, "cooperative");
    f.Read(n, "shoulder_correction", &s.cooperative.shoulder_correction, "cooperative");
    f.Read(n, "narrow_dv", &s.cooperative.narrow_dv, "cooperative");
    f.Read(n, "min_margin", &s.cooperative.min_margin, "cooperative");
    f.Read(n, "stability_model", &s.cooperative.stability_model, "cooperative");
  }
  if (const YAML::Node n = r["arm_planner"]) {
    f.CheckKeys(n, "arm_planner",
                {"enabled", "rules", "d_min", "attraction_gain", "goal_radius", "repulsion_gain",
                 "influence", "max_force"});
    f.Read(n, "enabled", &s.arm_planner_enabled, "arm_planner");
    f.Read(n, "rules", &s.arm_planner.rules, "arm_planner");
    f.Read(n, "d_min", &s.arm_planner.d_min, "arm_planner");
    f.Read(n, "attraction_gain", &s.arm_planner.attraction_gain, "arm_planner");
    f.Read(n, "goal_radius", &s.arm_planner.goal_radius, "arm_planner");
    f.Read(n, "repulsion_gain", &s.arm_planner.repulsion_gain, "arm_planner");
    f.Read(n, "influence", &s.arm_planner.influence, "arm_planner");
    f.Read(n, "max_force", &s.arm_planner.max_force, "arm_planner");
  }
  if (const YAML::Node n = r["closed_loop"]) {
    f.CheckKeys(n, "closed_loop",
                {"arm_law",
                 "sample_rate",
                 "rtol",
                 "max_order",
                 "velocity_ramp",
                 "max_steps",
                 "max_jacobian_age",
                 "max_newton_iterations",
                 "record_interval",
                 "arm_max_speed",
                 "arm_min_move_time",
                 "payload",
                 "task_pose",
                 "task_point",
                 "seed",
                 "divergence_arm_error",
                 "divergence_speed_error",
                 "divergence_turn_error",
                 "sensor_timeout",
                 "nominal_model",
                 "nominal_mass_scale",
                 "task_tolerance",
                 "task_timeout"});
    f.Read(n, "nominal_model", &s.closed_loop.nominal_model, "closed_loop");
    f.Read(n, "nominal_mass_scale", &s.closed_loop.nominal_mass_scale, "closed_loop");
    std::string& nm = s.closed_loop.nominal_model;
    if (nm != "identified" && nm != "robot" && !nm.empty() && nm[0] != '/') {
      const std::string base = std::filesystem::path(path).parent_path().string();
      nm = (base.empty() ? std::string(".") : base) + "/" + nm;
    }
    f.Read(n, "max_order", &s.closed_loop.max_order, "closed_loop");
    f.Read(n, "velocity_ramp", &s.closed_loop.velocity_ramp, "closed_loop");
    f.Read(n, "max_steps", &s.closed_loop.max_steps, "closed_loop");
    f.Read(n, "max_jacobian_age", &s.closed_loop.max_jacobian_age, "closed_loop");
    f.Read(n, "max_newton_iterations", &s.closed_loop.max_newton_iterations, "closed_loop");
    f.Read(n, "arm_law", &s.closed_loop.arm_law, "closed_loop");
    f.Read(n, "sample_rate", &s.closed_loop.sample_rate, "closed_loop");
    f.Read(n, "rtol", &s.closed_loop.rtol, "closed_loop");
    f.Read(n, "record_interval", &s.closed_loop.record_interval, "closed_loop");
    f.Read(n, "arm_max_speed", &s.closed_loop.arm_max_speed, "closed_loop");
    f.Read(n, "arm_min_move_time", &s.closed_loop.arm_min_move_time, "closed_loop");
    f.Read(n, "payload", &s.closed_loop.payload, "closed_loop");
    if (n["task_point"]) {
      s.closed_loop.task_point = Numbers(f, n["task_point"], "closed_loop.task_point", 3, 3, path);
    }
    if (n["task_pose"]) {
      s.closed_loop.task_pose = Numbers(f, n["task_pose"], "closed_loop.task_pose", 1, 32, path);
    }
    f.Read(n, "seed", &s.closed_loop.seed, "closed_loop");
    f.Read(n, "divergence_arm_error", &s.closed_loop.divergence_arm_error, "closed_loop");
    f.Read(n, "divergence_speed_error", &s.closed_loop.divergence_speed_error, "closed_loop");
    f.Read(n, "divergence_turn_error", &s.closed_loop.divergence_turn_error, "closed_loop");
    f.Read(n, "sensor_timeout", &s.closed_loop.sensor_timeout, "closed_loop");
    f.Read(n, "task_tolerance", &s.closed_loop.task_tolerance, "closed_loop");
    f.Read(n, "task_timeout", &s.closed_loop.task_timeout, "closed_loop");
  }
  if (const YAML::Node n = r["faults"]) {
    f.CheckKeys(
        n, "faults",
        {"plant_nan_at", "step_collapse_at", "arm_voltage_reversed_at", "sonar_garbage_at"});
    f.Read(n, "plant_nan_at", &s.faults.plant_nan_at, "faults");
    f.Read(n, "step_collapse_at", &s.faults.step_collapse_at, "faults");
    f.Read(n, "arm_voltage_reversed_at", &s.faults.arm_voltage_reversed_at, "faults");
    f.Read(n, "sonar_garbage_at", &s.faults.sonar_garbage_at, "faults");
  }
  s.run.sonar = s.sonar;
  s.validate();
  return s;
}

nlohmann::ordered_json ScenarioJson(const Scenario& s) {
  using J = nlohmann::ordered_json;
  auto pose = [](const Pose2& p) { return J::array({p.x, p.y, p.theta}); };
  auto never = [](double t) { return std::isfinite(t) ? J(t) : J(nullptr); };
  auto vec = [](const Eigen::VectorXd& v) {
    return std::vector<double>(v.data(), v.data() + v.size());
  };
  auto poly = [](const Polygon& p) {
    J a = J::array();
    for (const auto& v : p) a.push_back({v.x(), v.y()});
    return a;
  };
  J world = {{"bounds",
              {s.scene.bounds_min.x(), s.scene.bounds_min.y(), s.scene.bounds_max.x(),
               s.scene.bounds_max.y()}}};
  world["obstacles"] = J::array();
  for (const auto& o : s.scene.obstacles) {
    world["obstacles"].push_back(
        o.isDisc() ? J{{"name", o.name},
                       {"disc", {{"center", {o.center.x(), o.center.y()}}, {"radius", o.radius}}}}
                   : J{{"name", o.name}, {"polygon", poly(o.polygon)}});
  }
  world["moving"] = J::array();
  for (const auto& m : s.scene.moving) {
    J wps = J::array();
    for (size_t k = 0; k < m.poses.size(); ++k) {
      wps.push_back({m.times[k], m.poses[k].x, m.poses[k].y, m.poses[k].theta});
    }
    world["moving"].push_back({{"name", m.name},
                               {"footprint", poly(m.footprint_B)},
                               {"radius", m.radius},
                               {"waypoints", wps},
                               {"velocity", {m.velocity.x(), m.velocity.y()}}});
  }
  world["arm_obstacles"] = J::array();
  for (const auto& a : s.scene.arm_obstacles) {
    world["arm_obstacles"].push_back(
        a.kind == ArmObstacle::Kind::kBox
            ? J{{"name", a.name},
                {"box",
                 {{"center", {a.center.x(), a.center.y(), a.center.z()}},
                  {"size", {a.size.x(), a.size.y(), a.size.z()}},
                  {"yaw", a.yaw}}}}
            : J{{"name", a.name},
                {"cylinder",
                 {{"center", {a.center.x(), a.center.y()}},
                  {"radius", a.radius},
                  {"z", {a.z_min, a.z_max}}}}});
  }
  J labels = J::object();
  for (const auto& [name, p] : s.labels) labels[name] = pose(p);
  const auto& b = s.band.band;
  return {{"source", s.source},
          {"world", world},
          {"robot", {{"footprint_margin", s.footprint_margin}}},
          {"roadmap",
           {{"nodes", s.roadmap.nodes},
            {"neighbours", s.roadmap.neighbours},
            {"turning_radius", s.roadmap.turning_radius},
            {"resolution", s.roadmap.resolution},
            {"clearance", s.roadmap.clearance},
            {"seed", s.roadmap.seed},
            {"max_learning_time", s.roadmap.max_learning_time},
            {"labels", labels}}},
          {"query", {{"start", pose(s.start)}, {"goal", pose(s.goal)}, {"via", s.via}}},
          {"sonar",
           {{"count", s.sonar.count},
            {"mount_angles", s.sonar.mount_angles},
            {"mount_radius", s.sonar.mount_radius},
            {"beam_width", s.sonar.beam_width},
            {"rays_per_beam", s.sonar.rays_per_beam},
            {"max_range", s.sonar.max_range},
            {"noise_sd", s.sonar.noise_sd},
            {"rate", s.sonar.rate},
            {"seed", s.sonar.seed}}},
          {"platform",
           {{"max_speed", s.platform.max_speed},
            {"min_speed", s.platform.min_speed},
            {"max_reverse_speed", s.platform.max_reverse_speed},
            {"max_yaw_rate", s.platform.max_yaw_rate},
            {"max_accel", s.platform.max_accel},
            {"max_yaw_accel", s.platform.max_yaw_accel},
            {"arrive_tolerance", s.platform.arrive_tolerance}}},
          {"band",
           {{"rules", s.band.rules.empty() ? DefaultPlatformRules() : s.band.rules},
            {"approach_distance", s.band.approach_distance},
            {"longest_edge", s.band.longest_edge},
            {"lookahead", s.band.lookahead},
            {"safety_horizon", s.band.safety_horizon},
            {"safety_margin", s.band.safety_margin},
            {"max_off_band", s.band.max_off_band},
            {"stall_time", s.band.stall_time},
            {"turn_on_spot", s.band.turn_on_spot},
            {"spot_turn_tolerance", s.band.spot_turn_tolerance},
            {"contraction_gain", b.contraction_gain},
            {"repulsion_gain", b.repulsion_gain},
            {"influence_distance", b.influence_distance},
            {"max_move", b.max_move},
            {"min_radius", b.min_radius},
            {"spacing", b.spacing},
            {"max_bubbles", b.max_bubbles},
            {"cusp_tolerance", b.cusp_tolerance}}},
          {"dwa",
           {{"speed_samples", s.dwa.speed_samples},
            {"yaw_rate_samples", s.dwa.yaw_rate_samples},
            {"horizon", s.dwa.horizon},
            {"sim_step", s.dwa.sim_step},
            {"heading_weight", s.dwa.heading_weight},
            {"clearance_weight", s.dwa.clearance_weight},
            {"speed_weight", s.dwa.speed_weight},
            {"progress_weight", s.dwa.progress_weight},
            {"clearance_cap", s.dwa.clearance_cap},
            {"lookahead", s.dwa.lookahead},
            {"stall_time", s.dwa.stall_time}}},
          {"navigator",
           {{"max_replans", s.navigator.max_replans},
            {"hold_time", s.navigator.hold_time},
            {"max_return_retries", s.navigator.max_return_retries},
            {"shortcut", s.navigator.shortcut},
            {"free_headings", s.navigator.free_headings},
            {"pass_radius", s.navigator.pass_radius},
            {"label_snap_radius", s.navigator.label_snap_radius},
            {"memory_radius", s.navigator.memory_radius},
            {"heading_tolerance", s.navigator.heading_tolerance}}},
          {"run", {{"dt", s.run.dt}, {"t_max", s.run.t_max}, {"planner", s.planner}}},
          {"arm_planner",
           {{"enabled", s.arm_planner_enabled},
            {"rules", s.arm_planner.rules},
            {"d_min", s.arm_planner.d_min},
            {"attraction_gain", s.arm_planner.attraction_gain},
            {"goal_radius", s.arm_planner.goal_radius},
            {"repulsion_gain", s.arm_planner.repulsion_gain},
            {"influence", s.arm_planner.influence},
            {"max_force", s.arm_planner.max_force}}},
          {"cooperative",
           {{"travel_pose", vec(s.cooperative.travel_pose)},
            {"narrow_pose", vec(s.cooperative.narrow_pose)},
            {"waist_correction", s.cooperative.waist_correction},
            {"shoulder_correction", s.cooperative.shoulder_correction},
            {"narrow_dv", s.cooperative.narrow_dv},
            {"min_margin", s.cooperative.min_margin},
            {"stability_model", s.cooperative.stability_model}}},
          {"closed_loop",
           {{"arm_law", s.closed_loop.arm_law},
            {"sample_rate", s.closed_loop.sample_rate},
            {"rtol", s.closed_loop.rtol},
            {"max_order", s.closed_loop.max_order},
            {"velocity_ramp", s.closed_loop.velocity_ramp},
            {"max_steps", s.closed_loop.max_steps},
            {"max_jacobian_age", s.closed_loop.max_jacobian_age},
            {"max_newton_iterations", s.closed_loop.max_newton_iterations},
            {"record_interval", s.closed_loop.record_interval},
            {"arm_max_speed", s.closed_loop.arm_max_speed},
            {"arm_min_move_time", s.closed_loop.arm_min_move_time},
            {"payload", s.closed_loop.payload},
            {"nominal_model", s.closed_loop.nominal_model},
            {"nominal_mass_scale", s.closed_loop.nominal_mass_scale},
            {"task_pose", s.closed_loop.task_pose},
            {"task_point", s.closed_loop.task_point},
            {"seed", s.closed_loop.seed},
            {"divergence_arm_error", s.closed_loop.divergence_arm_error},
            {"divergence_speed_error", s.closed_loop.divergence_speed_error},
            {"divergence_turn_error", s.closed_loop.divergence_turn_error},
            {"sensor_timeout", s.closed_loop.sensor_timeout},
            {"task_tolerance", s.closed_loop.task_tolerance},
            {"task_timeout", s.closed_loop.task_timeout}}},
          // Infinity (never) is written as null: JSON has no infinity.
          {"faults",
           {{"plant_nan_at", never(s.faults.plant_nan_at)},
            {"step_collapse_at", never(s.faults.step_collapse_at)},
            {"arm_voltage_reversed_at", never(s.faults.arm_voltage_reversed_at)},
            {"sonar_garbage_at", never(s.faults.sonar_garbage_at)}}}};
}

}  // namespace mobman
