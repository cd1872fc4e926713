#include "replay.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "mobman/model/atomic_file.h"
#include "mobman/model/errors.h"
#include "mobman/model/input_limits.h"
#include "trajectory_csv.h"

namespace mobman {

namespace {

namespace fs = std::filesystem;
using J = nlohmann::json;

J Vec(const Eigen::Vector3d& v) { return J::array({v.x(), v.y(), v.z()}); }
J Quat(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return J::array({q.w(), q.x(), q.y(), q.z()});
}

// The link no joint moves: the platform's root, or the URDF's.
std::string RootLink(const RobotDescription& robot) {
  if (!robot.platform.root_link.empty()) return robot.platform.root_link;
  for (const Link& l : robot.links) {
    const bool child = std::any_of(robot.joints.begin(), robot.joints.end(),
                                   [&](const Joint& j) { return j.child == l.name; });
    if (!child) return l.name;
  }
  return robot.links.empty() ? "" : robot.links.front().name;
}

J RobotJson(const RobotDescription& robot, double link_radius) {
  J links = J::array(), joints = J::array(), arm_links = J::array();
  for (const Link& l : robot.links) {
    J link = {{"name", l.name}};
    if (l.has_box) {
      link["box"] = {{"size", Vec(l.box_size)},
                     {"xyz", Vec(l.box_pose.translation())},
                     {"quat", Quat(l.box_pose.rotation())}};
    }
    if (l.has_cylinder) {
      link["cylinder"] = {{"radius", l.cylinder_radius},
                          {"length", l.cylinder_length},
                          {"xyz", Vec(l.cylinder_pose.translation())},
                          {"quat", Quat(l.cylinder_pose.rotation())}};
    }
    links.push_back(link);
  }
  const std::vector<std::string> arm = robot.armJoints();
  for (const Joint& j : robot.joints) {
    joints.push_back({{"name", j.name},
                      {"type", j.type == JointType::kFixed ? "fixed" : "revolute"},
                      {"parent", j.parent},
                      {"child", j.child},
                      {"xyz", Vec(j.origin.translation())},
                      {"quat", Quat(j.origin.rotation())},
                      {"axis", Vec(j.axis)}});
    if (std::find(arm.begin(), arm.end(), j.name) != arm.end()) arm_links.push_back(j.child);
  }
  J r = {{"name", robot.name},
         {"root", RootLink(robot)},
         {"links", links},
         {"joints", joints},
         {"arm_links", arm_links},
         {"link_radius", link_radius},
         {"wheel_radius", robot.platform.wheel_radius},
         {"wheel_joints", J::array()}};
  if (robot.has_platform)
    r["wheel_joints"] = {robot.platform.left_wheel_joint, robot.platform.right_wheel_joint};
  if (!robot.payload.link.empty()) {
    r["payload"] = {{"link", robot.payload.link},
                    {"xyz", Vec(robot.payload.position)},
                    {"mass", robot.payload.mass}};
  }
  return r;
}

// The records as a JSON array of arrays, 7 significant digits (the page
// draws them and shows them to 3 decimals; 17 digits would triple the page).
std::string RecordsJson(const std::vector<std::vector<double>>& records) {
  std::string s = "[";
  char buf[32];
  for (size_t i = 0; i < records.size(); ++i) {
    s += i ? ",[" : "[";
    for (size_t k = 0; k < records[i].size(); ++k) {
      const double v = records[i][k];
      if (std::isfinite(v)) {
        std::snprintf(buf, sizeof buf, "%.7g", v);
      } else {
        std::snprintf(buf, sizeof buf, "null");  // a diverged run's records
      }
      if (k) s += ',';
      s += buf;
    }
    s += ']';
  }
  return s + "]";
}

// What the side panel shows at the current record: label, column, scale, unit.
J ShownColumns(const ReplayInputs& in) {
  J shown =
      J::array({J::array({"v", "v", 1.0, "m/s"}), J::array({"omega", "omega", 1.0, "rad/s"})});
  for (const std::string& j : in.robot.armJoints())
    shown.push_back(J::array({j, j, 180.0 / M_PI, "deg"}));
  for (const std::string& c : in.columns)
    if (c.rfind("i_", 0) == 0) shown.push_back(J::array({c, c, 1.0, "A"}));
  return shown;
}

J SummaryJson(const J& s) {
  J out = J::object();
  for (const char* k :
       {"status", "message", "reached_goal", "time_to_goal", "collisions", "success", "failures"})
    if (s.contains(k)) out[k] = s[k];
  out["paper_checks"] = J::object();
  if (s.contains("paper_checks") && s["paper_checks"].is_object()) {
    for (const auto& [name, c] : s["paper_checks"].items()) {
      J check = J::object();
      for (const char* k : {"pass", "paper", "criterion"})
        if (c.is_object() && c.contains(k)) check[k] = c[k];
      out["paper_checks"][name] = check;
    }
  }
  return out;
}

// The text with "</" written "<\/" (the same JSON): no "</script>" ends the
// data's script element early.
std::string ScriptSafe(const std::string& text) {
  std::string s;
  s.reserve(text.size());
  for (size_t i = 0; i < text.size(); ++i) {
    s += text[i];
    if (text[i] == '<' && i + 1 < text.size() && text[i + 1] == '/') s += '\\';
  }
  return s;
}

// Text for the page's HTML (its <title>).
std::string HtmlEscaped(const std::string& text) {
  std::string s;
  for (const char c : text) {
    switch (c) {
      case '<':
        s += "&lt;";
        break;
      case '>':
        s += "&gt;";
        break;
      case '&':
        s += "&amp;";
        break;
      case '"':
        s += "&quot;";
        break;
      default:
        s += c;
    }
  }
  return s;
}

J ReadJson(const std::string& path, const std::string& what) {
  try {
    return J::parse(ReadInputFile(path, what, limits::kMaxLogBytes));
  } catch (const J::exception& e) {
    throw InputError("view: '" + path + "': not valid JSON (" + e.what() + ")");
  }
}

}  // namespace

std::vector<std::pair<double, std::vector<std::string>>> ReadReplayEvents(const std::string& path) {
  std::vector<std::pair<double, std::vector<std::string>>> events;
  std::error_code ec;
  if (!fs::exists(path, ec)) return events;
  std::istringstream in(ReadInputFile(path, "events", limits::kMaxLogBytes));
  std::string line;
  std::getline(in, line);  // the header
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cell;
    bool quoted = false;
    for (size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (c == '"') {
        if (quoted && i + 1 < line.size() && line[i + 1] == '"') {
          cell += '"';
          ++i;
        } else {
          quoted = !quoted;
        }
      } else if (c == ',' && !quoted) {
        cells.push_back(cell);
        cell.clear();
      } else {
        cell += c;
      }
    }
    cells.push_back(cell);
    char* end = nullptr;
    const double t = cells.empty() ? NAN : std::strtod(cells[0].c_str(), &end);
    if (cells.size() < 2 || !std::isfinite(t)) continue;
    cells.erase(cells.begin());
    cells.resize(3);
    events.emplace_back(t, cells);
    if (long(events.size()) > limits::kMaxLogRows)
      throw InputError("view: '" + path + "': more rows than the limit of a log");
  }
  return events;
}

std::string ReplayDataJson(const ReplayInputs& in) {
  J d = {{"title", in.title},
         {"columns", in.columns},
         {"robot", RobotJson(in.robot, in.link_radius)},
         {"scene", in.scene},
         {"summary", SummaryJson(in.summary)},
         {"events", J::array()},
         {"shown", ShownColumns(in)},
         {"wall_height", 1.0}};
  for (const auto& [t, cells] : in.events)
    d["events"].push_back(J::array({t, cells[0], cells[1], cells[2]}));
  // The records last, written by hand (RecordsJson).
  std::string text = d.dump();
  text.pop_back();  // the closing brace
  return text + ",\"records\":" + RecordsJson(in.records) + "}";
}

std::string ReplayHtml(const ReplayInputs& in, const std::string& three_js,
                       const std::string& orbit_controls_js) {
  const std::string page = kReplayPage;
  const std::vector<std::pair<std::string, std::string>> parts = {
      {"@@TITLE@@", in.title},
      {"@@THREE@@", three_js},
      {"@@ORBIT@@", orbit_controls_js},
      {"@@DATA@@", ScriptSafe(ReplayDataJson(in))}};
  std::string out;
  size_t from = 0;
  for (const auto& [mark, text] : parts) {
    const size_t at = page.find(mark, from);
    if (at == std::string::npos) throw std::logic_error("replay page: no " + mark);
    out += page.substr(from, at - from);
    out += mark == "@@TITLE@@" ? HtmlEscaped(in.title) : text;
    from = at + mark.size();
  }
  return out + page.substr(from);
}

ReplayInputs LoadReplayInputs(const std::string& run_dir, const std::string& urdf,
                              const std::string& actuation) {
  std::error_code ec;
  if (!fs::is_directory(run_dir, ec))
    throw InputError("view: '" + run_dir + "' is not a directory (a mobman navigate run)");
  for (const char* f : {"trajectory.csv", "scene.json", "summary.json", "config.json"}) {
    if (!fs::exists(fs::path(run_dir) / f, ec)) {
      throw InputError("view: '" + run_dir + "' has no " + f +
                       " (a mobman navigate run directory holds it)");
    }
  }
  ReplayInputs in;
  in.title = fs::absolute(run_dir).lexically_normal().filename().string();
  if (in.title.empty()) in.title = fs::absolute(run_dir).parent_path().filename().string();
  const J config = ReadJson(run_dir + "/config.json", "config");
  const auto text = [&](const char* key) {
    return config.contains(key) && config[key].is_string() ? config[key].get<std::string>() : "";
  };
  const std::string u = urdf.empty() ? text("robot") : urdf;
  const std::string a = urdf.empty() ? text("actuation") : actuation;
  if (u.empty())
    throw InputError("view: '" + run_dir + "/config.json' names no robot; give --robot");
  in.robot = LoadRobotDescription(u, a);
  if (config.contains("scenario") && config["scenario"].is_object()) {
    const J& s = config["scenario"];
    if (s.contains("cooperative") && s["cooperative"].contains("arm_link_radius"))
      in.link_radius = s["cooperative"]["arm_link_radius"].get<double>();
  }
  in.columns = {"t", "x", "y", "theta", "v", "omega"};
  for (const std::string& j : in.robot.armJoints()) in.columns.push_back(j);
  for (const Motor& m : in.robot.motors) in.columns.push_back("i_" + m.joint);
  in.records = ReadTrajectoryColumns(run_dir + "/trajectory.csv", in.columns,
                                     "view: '" + run_dir + "/trajectory.csv'", false);
  in.scene = ReadJson(run_dir + "/scene.json", "scene");
  in.summary = ReadJson(run_dir + "/summary.json", "summary");
  in.events = ReadReplayEvents(run_dir + "/events.csv");
  return in;
}

std::string ThreeJsDirectory() {
  const char* dir = std::getenv("MOBMAN_THREE_JS_DIR");
  return dir && *dir ? dir : "/usr/share/javascript/three";
}

void WriteReplay(const std::string& run_dir, const std::string& out, const std::string& urdf,
                 const std::string& actuation) {
  const ReplayInputs in = LoadReplayInputs(run_dir, urdf, actuation);
  const std::string dir = ThreeJsDirectory();
  const std::string three = dir + "/three.min.js",
                    orbit = dir + "/examples/js/controls/OrbitControls.js";
  std::error_code ec;
  for (const std::string& f : {three, orbit}) {
    if (!fs::is_regular_file(f, ec)) {
      throw InputError("view: '" + f +
                       "' not found: three.js comes from Debian's libjs-three (bash "
                       "scripts/install-deps.sh installs it)");
    }
  }
  const std::string html = ReplayHtml(in, ReadInputFile(three, "three.js", 8u << 20),
                                      ReadInputFile(orbit, "OrbitControls", 1u << 20));
  AtomicFile file(out.empty() ? run_dir + "/replay.html" : out);
  file.stream() << html;
  file.commit();
}

std::string WriteReplayOutcome(const std::string& run_dir) {
  try {
    WriteReplay(run_dir);
    return "written";
  } catch (const std::exception& e) {
    std::cerr << "mobman: warning: replay.html not written: " << e.what() << "\n";
    return std::string("failed: ") + e.what();
  }
}

}  // namespace mobman
