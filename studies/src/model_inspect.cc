// `mobman model inspect`: joint-space dynamics of the robot at a state.
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.h"
#include "mobman/model/plant.h"

namespace mobman {
namespace {

struct InspectArgs {
  RobotFiles files;
  bool fixed_base = false;
  bool json = false;
  std::string q;
  std::string qdot;
  double payload = -1.0;
};

std::string Units(const std::string& name, bool speed) {
  if (name == "x" || name == "y") return "m";
  if (name == "v") return "m/s";
  if (name == "omega") return "rad/s";
  return speed ? "rad/s" : "rad";
}

void RunInspect(const InspectArgs& a) {
  const RobotDescription robot = LoadRobotDescription(a.files.urdfPath(), a.files.actuationPath());
  PlantOptions o;
  o.fixed_base = a.fixed_base;
  o.payload_mass = a.payload;
  const Plant plant(robot, o);
  const std::vector<double> qv = ParseNumberList("--q", a.q);
  auto names_of = [](const std::vector<std::string>& n) {
    std::string s;
    for (size_t i = 0; i < n.size(); ++i) s += (i ? ", " : "") + n[i];
    return s;
  };
  if (static_cast<int>(qv.size()) != plant.numCoordinates()) {
    throw InputError("--q: expected " + std::to_string(plant.numCoordinates()) + " values (" +
                     names_of(plant.coordinateNames()) + "), got " + std::to_string(qv.size()));
  }
  std::vector<double> qdv(plant.numSpeeds(), 0.0);
  if (!a.qdot.empty()) {
    qdv = ParseNumberList("--qdot", a.qdot);
    if (static_cast<int>(qdv.size()) != plant.numSpeeds()) {
      throw InputError("--qdot: expected " + std::to_string(plant.numSpeeds()) + " values (" +
                       names_of(plant.speedNames()) + "), got " + std::to_string(qdv.size()));
    }
  }
  SimTK::State s = plant.defaultState();
  plant.setConfiguration(s, Eigen::Map<const Eigen::VectorXd>(qv.data(), qv.size()));
  plant.setSpeeds(s, Eigen::Map<const Eigen::VectorXd>(qdv.data(), qdv.size()));
  const Eigen::MatrixXd M = plant.massMatrix(s);
  const Eigen::VectorXd h = plant.biasForces(s);
  const Eigen::VectorXd g = plant.gravityForces(s);
  const ZmpReport z = plant.zmp(s, Eigen::VectorXd::Zero(plant.numSpeeds()));
  const std::vector<std::string>& names = plant.speedNames();

  if (a.json) {
    nlohmann::ordered_json j;
    j["joints"] = names;
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    for (int r = 0; r < M.rows(); ++r) {
      std::vector<double> row(M.cols());
      for (int c = 0; c < M.cols(); ++c) row[c] = M(r, c);
      rows.push_back(row);
    }
    j["mass_matrix"] = rows;
    j["bias"] = std::vector<double>(h.data(), h.data() + h.size());
    j["gravity"] = std::vector<double>(g.data(), g.data() + g.size());
    j["zmp"] = {z.zmp.x(), z.zmp.y()};
    j["stability_margin"] = z.stability_margin;
    j["coordinates"] = plant.coordinateNames();
    j["q"] = qv;
    j["qdot"] = qdv;
    j["fixed_base"] = a.fixed_base;
    j["zmp_plane_height"] = z.plane_height;
    j["units"] = {{"mass_matrix", "SI: kg, kg m, kg m^2 by row/column (m/s or rad/s speeds)"},
                  {"bias", "N for v, N m otherwise"},
                  {"zmp", "m, world frame"},
                  {"stability_margin", "m, positive inside the support polygon"}};
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::ostringstream os;
  os << std::setprecision(6);
  os << "robot: " << robot.name << " (" << robot.urdf_path << ")"
     << (a.fixed_base ? ", platform welded to the ground" : ", mobile base") << "\n";
  os << "joints (order of the rows and columns below):\n";
  for (size_t i = 0; i < names.size(); ++i)
    os << "  " << i << "  " << names[i] << "  [" << Units(names[i], true) << "]\n";
  os << "configuration q:";
  for (size_t i = 0; i < qv.size(); ++i)
    os << " " << plant.coordinateNames()[i] << "=" << qv[i] << " "
       << Units(plant.coordinateNames()[i], false);
  os << "\nmass matrix M(q) [kg for v, kg m^2 for joint angles, mixed kg m]:\n";
  for (int r = 0; r < M.rows(); ++r) {
    os << " ";
    for (int c = 0; c < M.cols(); ++c) os << " " << std::setw(13) << M(r, c);
    os << "\n";
  }
  auto vec = [&](const char* title, const Eigen::VectorXd& v) {
    os << title << "\n";
    for (int i = 0; i < v.size(); ++i)
      os << "  " << std::setw(12) << names[i] << "  " << std::setw(13) << v[i] << "  "
         << (names[i] == "v" ? "N" : "N m") << "\n";
  };
  vec("bias forces h = C(q, qdot) qdot + G(q):", h);
  vec("gravity forces G(q):", g);
  os << "zero-moment point (quasi-static, nudot = 0): x = " << z.zmp.x() << " m, y = " << z.zmp.y()
     << " m, on the plane z = " << z.plane_height << " m\n";
  os << "stability margin (signed distance to the support polygon's edge): " << z.stability_margin
     << " m (" << (z.stability_margin > 0 ? "stable" : "tipping") << ")\n";
  std::cout << os.str();
}

}  // namespace

void RegisterModelCommands(CLI::App& app) {
  CLI::App* model = app.add_subcommand("model", "Inspect the robot model");
  model->require_subcommand(1);
  auto args = std::make_shared<InspectArgs>();
  CLI::App* inspect = model->add_subcommand(
      "inspect",
      "Print the joint names, mass matrix, bias and gravity forces, ZMP and stability margin at "
      "a state. Mobile base: q = x,y,theta,arm joints; qdot = v,omega,arm joint speeds. With "
      "--fixed-base: q, qdot are the arm joints in URDF order.");
  args->files.add(*inspect);
  inspect->add_flag("--fixed-base", args->fixed_base, "weld the platform to the ground");
  inspect->add_option("--q", args->q, "configuration, comma-separated (SI: m, rad)")->required();
  inspect->add_option("--qdot", args->qdot, "speeds, comma-separated (default: zero)");
  inspect->add_option("--payload", args->payload,
                      "payload at the hand [kg] (default: the actuation file's)");
  inspect->add_flag("--json", args->json,
                    "print JSON (keys: joints, mass_matrix, bias, gravity, zmp, stability_margin)");
  inspect->callback([args] { RunInspect(*args); });
}

}  // namespace mobman
