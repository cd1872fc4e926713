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

Pose2 PoseOf(const YamlConfig& f, const YAML::Node& n, const std::string& where) {
  const auto v = f.Numbers(n, where + " (x, y, theta)", 3, 3);
  const Pose2 p{v[0], v[1], v[2]};
  if (const std::string problem = PoseProblem(p); !problem.empty()) {
    throw InputError(f.prefix() + ", " + Line(n) + ": " + where + ": " + problem);
  }
  return p;
}

Polygon PolygonOf(const YamlConfig& f, const YAML::Node& n, const std::string& where,
                  const std::string& path) {
  if (!n.IsSequence()) {
    throw InputError("scenario '" + path + "', " + Line(n) + ": " + where +
                     " must be a list of [x, y] vertices");
  }
  Polygon p;
  for (const auto& v : n) {
    const auto xy = f.Numbers(v, where + " vertex", 2, 2);
    p.emplace_back(xy[0], xy[1]);
  }
  return p;
}

// w[key] if it is a list (or absent: an empty node); a scalar, a mapping or
// an empty value is refused (iterating one reads nothing: a world without its
// walls).
YAML::Node ListOf(const YAML::Node& w, const char* key, const std::string& path,
                  const std::string& what) {
  const YAML::Node n = w[key];
  if (n && !n.IsSequence()) {
    throw InputError("scenario '" + path + "', " + Line(n) + ": world." + key +
                     " must be a list of " + what + " (an empty list [] for none)");
  }
  // Counted before each entry is read (ValidateScene checks the same limits).
  const long limit = std::string(key) == "obstacles" ? limits::kMaxStaticObstacles
                     : std::string(key) == "moving"  ? limits::kMaxMovingObstacles
                                                     : limits::kMaxArmObstacles;
  if (n && long(n.size()) > limit) {
    throw InputError("scenario '" + path + "', " + Line(n) + ": world." + key + " has " +
                     std::to_string(n.size()) + " entries, more than the limit of " +
                     std::to_string(limit) + " (docs/reliability.md#input-limits)");
  }
  return n;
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
  if (certified_envelope.empty())
    throw InputError(
        "scenario '" + source +
        "': closed_loop.certified_envelope is empty; expected shipped, none or a file");
  if (nominal_model.empty())
    throw InputError("scenario '" + source +
                     "': closed_loop.nominal_model is empty; expected identified, robot or a file");
  if (max_steps < 1) fail("max_steps", double(max_steps), ">= 1");
  if (max_jacobian_age < 1) fail("max_jacobian_age", double(max_jacobian_age), ">= 1");
  if (max_newton_iterations < 1 || max_newton_iterations > 100)
    fail("max_newton_iterations", max_newton_iterations, "1 to 100");
  if (jacobian != "structured" && jacobian != "differences") {
    throw InputError("scenario '" + source + "': closed_loop.jacobian = '" + jacobian +
                     "'; expected structured or differences");
  }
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
  if (!doorway.empty() && !(doorway[0] < doorway[2] && doorway[1] < doorway[3])) {
    throw InputError("scenario '" + source + "': paper_checks.doorway = [" +
                     FormatNumber(doorway[0]) + ", " + FormatNumber(doorway[1]) + ", " +
                     FormatNumber(doorway[2]) + ", " + FormatNumber(doorway[3]) +
                     "] must be [x_min, y_min, x_max, y_max] with x_min < x_max, y_min < y_max");
  }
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
  const Scenario s = ReadScenario(path);
  s.validate();
  return s;
}

Scenario LoadScenarioFrom(const YamlConfig& file) {
  const Scenario s = ReadScenarioFrom(file);
  s.validate();
  return s;
}

Scenario ReadScenario(const std::string& path) {
  return ReadScenarioFrom(YamlConfig("scenario", path));
}

Scenario ReadScenarioFrom(const YamlConfig& f) {
  try {
    return LoadScenarioFile(f, f.path());
  } catch (const YAML::Exception& e) {
    // A value of the wrong kind where a name or a map was expected.
    throw InputError(f.prefix() + ", line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

namespace {

// world.obstacles: polygons and discs.
void ReadStaticObstacles(const YamlConfig& f, const YAML::Node& w, const std::string& path,
                         Scenario* s) {
  if (const YAML::Node list =
          ListOf(w, "obstacles", path, "obstacles ({name, polygon} or {name, disc})")) {
    for (const auto& o : list) {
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
        const auto c = f.Numbers(o["disc"]["center"], "disc.center", 2, 2);
        so.center = {c[0], c[1]};
        f.Read(o["disc"], "radius", &so.radius, "world.obstacles." + so.name + ".disc");
      } else {
        throw InputError("scenario '" + path + "', " + Line(o) + ": obstacle '" + so.name +
                         "' needs a polygon or a disc");
      }
      s->scene.obstacles.push_back(so);
    }
  }
}

// world.moving: footprints or discs along timed waypoints.
void ReadMovingObstacles(const YamlConfig& f, const YAML::Node& w, const std::string& path,
                         Scenario* s) {
  if (const YAML::Node list =
          ListOf(w, "moving", path, "moving obstacles ({name, footprint or radius, waypoints})")) {
    for (const auto& o : list) {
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
        const auto v = f.Numbers(wp, where + ".waypoints entry (t, x, y[, theta])", 3, 4);
        m.times.push_back(v[0]);
        m.poses.push_back({v[1], v[2], v.size() > 3 ? v[3] : 0.0});
      }
      if (o["velocity"]) {
        const auto v = f.Numbers(o["velocity"], where + ".velocity", 2, 2);
        m.velocity = {v[0], v[1]};
      }
      s->scene.moving.push_back(m);
    }
  }
}

// world.arm_obstacles: boxes and cylinders the arm must keep out of.
void ReadArmObstacles(const YamlConfig& f, const YAML::Node& w, const std::string& path,
                      Scenario* s) {
  if (const YAML::Node list =
          ListOf(w, "arm_obstacles", path, "arm obstacles ({name, box} or {name, cylinder})")) {
    for (const auto& o : list) {
      f.CheckKeys(o, "world.arm_obstacles", {"name", "box", "cylinder"});
      ArmObstacle a;
      a.name = o["name"] ? o["name"].as<std::string>() : "arm obstacle " + Line(o);
      const std::string where = "world.arm_obstacles." + a.name;
      if (o["box"]) {
        f.CheckKeys(o["box"], where + ".box", {"center", "size", "yaw"});
        a.kind = ArmObstacle::Kind::kBox;
        const auto c = f.Numbers(o["box"]["center"], where + ".box.center", 3, 3);
        const auto z = f.Numbers(o["box"]["size"], where + ".box.size", 3, 3);
        a.center = {c[0], c[1], c[2]};
        a.size = {z[0], z[1], z[2]};
        f.Read(o["box"], "yaw", &a.yaw, where + ".box");
      } else if (o["cylinder"]) {
        f.CheckKeys(o["cylinder"], where + ".cylinder", {"center", "radius", "z"});
        a.kind = ArmObstacle::Kind::kCylinder;
        const auto c = f.Numbers(o["cylinder"]["center"], where + ".cylinder.center", 2, 2);
        const auto z = f.Numbers(o["cylinder"]["z"], where + ".cylinder.z (z_min, z_max)", 2, 2);
        a.center = {c[0], c[1], 0.0};
        a.z_min = z[0];
        a.z_max = z[1];
        f.Read(o["cylinder"], "radius", &a.radius, where + ".cylinder");
      } else {
        throw InputError("scenario '" + path + "', " + Line(o) + ": " + where +
                         " needs a box or a cylinder");
      }
      s->scene.arm_obstacles.push_back(a);
    }
  }
}

// roadmap.labels and query: the named nodes and the start, goal and via.
void ReadLabelsAndQuery(const YamlConfig& f, const YAML::Node& r, const std::string& path,
                        Scenario* s) {
  if (const YAML::Node n = r["roadmap"]) {
    if (n["labels"]) {
      if (!n["labels"].IsMap()) {
        throw InputError("scenario '" + path + "', " + Line(n["labels"]) +
                         ": roadmap.labels must map names to [x, y, theta]");
      }
      for (const auto& kv : n["labels"]) {
        const std::string label = kv.first.as<std::string>();
        if (label == "-" || label == "start" || label == "goal") {
          throw InputError("scenario '" + path + "', " + Line(kv.first) +
                           ": roadmap.labels cannot name a node '" + label +
                           "' (nodes.csv marks the start, the goal and unlabelled nodes so)");
        }
        s->labels.emplace_back(label, PoseOf(f, kv.second, "roadmap.labels." + label));
      }
    }
  }
  if (const YAML::Node n = r["query"]) {
    f.CheckKeys(n, "query", {"start", "goal", "via"});
    if (const YAML::Node v = n["via"]) {
      if (!v.IsSequence()) {
        throw InputError("scenario '" + path + "', " + Line(v) +
                         ": query.via must be a list of labels of roadmap.labels");
      }
      for (const auto& label : v) {
        const std::string name = label.as<std::string>();
        const bool known = std::any_of(s->labels.begin(), s->labels.end(),
                                       [&](const auto& l) { return l.first == name; });
        if (!known) {
          throw InputError("scenario '" + path + "', " + Line(label) + ": query.via names '" +
                           name + "', which is not one of roadmap.labels");
        }
        s->via.push_back(name);
      }
    }
    if (n["start"]) s->start = PoseOf(f, n["start"], "query.start");
    if (n["goal"]) s->goal = PoseOf(f, n["goal"], "query.goal");
  }
  if (!r["query"] || !r["query"]["start"] || !r["query"]["goal"]) {
    throw InputError("scenario '" + path + "': query.start and query.goal are required");
  }
  if (!r["query"] || !r["query"]["start"] || !r["query"]["goal"]) {
    throw InputError("scenario '" + path + "': query.start and query.goal are required");
  }
}

}  // namespace

static Scenario LoadScenarioFile(const YamlConfig& f, const std::string& path) {
  Scenario s;
  s.source = path;
  const YAML::Node& r = f.root();
  // The options sections through the schema (with the unknown-key check of
  // every section); then the data: world, roadmap.labels, query.
  SchemaReader(f, r, "").run([&](SchemaReader& reader) { VisitScenario(reader, s); });
  const YAML::Node w = r["world"];
  if (!w) throw InputError("scenario '" + path + "': the 'world' section is missing");
  f.CheckKeys(w, "world", {"bounds", "obstacles", "moving", "arm_obstacles"});
  if (w["bounds"]) {
    const auto b = f.Numbers(w["bounds"], "world.bounds (x_min, y_min, x_max, y_max)", 4, 4);
    s.scene.bounds_min = {b[0], b[1]};
    s.scene.bounds_max = {b[2], b[3]};
  }
  ReadStaticObstacles(f, w, path, &s);
  ReadMovingObstacles(f, w, path, &s);
  ReadArmObstacles(f, w, path, &s);
  ReadLabelsAndQuery(f, r, path, &s);
  s.platform.turning_radius = s.roadmap.turning_radius;
  std::string& nm = s.closed_loop.nominal_model;
  const std::string base = std::filesystem::path(path).parent_path().string();
  if (nm != "identified" && nm != "robot" && !nm.empty() && nm[0] != '/')
    nm = (base.empty() ? std::string(".") : base) + "/" + nm;
  std::string& ce = s.closed_loop.certified_envelope;
  if (ce != "shipped" && ce != "none" && !ce.empty() && ce[0] != '/')
    ce = (base.empty() ? std::string(".") : base) + "/" + ce;
  s.run.sonar = s.sonar;
  return s;
}

nlohmann::ordered_json ScenarioJson(const Scenario& s) {
  using J = nlohmann::ordered_json;
  auto pose = [](const Pose2& p) { return J::array({p.x, p.y, p.theta}); };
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
  SchemaJson schema;
  VisitScenario(schema, s);
  J j = {{"source", s.source}};
  j.update(schema.json());
  j["world"] = world;
  j["roadmap"]["labels"] = labels;
  j["query"] = {{"start", pose(s.start)}, {"goal", pose(s.goal)}, {"via", s.via}};
  if (s.band.rules.empty()) j["band"]["rules"] = DefaultPlatformRules();
  // Infinity (never) is written as null: JSON has no infinity.
  for (J& t : j["faults"]) {
    if (!std::isfinite(t.get<double>())) t = nullptr;
  }
  return j;
}

}  // namespace mobman
