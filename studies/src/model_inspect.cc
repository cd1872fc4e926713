// `mobman model inspect`: joint-space dynamics of the robot at a state.
#include "model_inspect.h"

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
  InspectRequest request;
  bool json = false;
  std::string q;
  std::string qdot;
};

std::string Units(const std::string& name, bool speed) {
  if (name == "x" || name == "y") return "m";
  if (name == "v") return "m/s";
  if (name == "omega") return "rad/s";
  return speed ? "rad/s" : "rad";
}

void PrintInspection(const ModelInspection& in) {
  const Eigen::MatrixXd& M = in.mass_matrix;
  const std::vector<std::string>& names = in.joints;
  std::ostringstream os;
  os << std::setprecision(6);
  os << "robot: " << in.robot_name << " (" << in.urdf_path << ")"
     << (in.fixed_base ? ", platform welded to the ground" : ", mobile base") << "\n";
  os << "joints (order of the rows and columns below):\n";
  for (size_t i = 0; i < names.size(); ++i)
    os << "  " << i << "  " << names[i] << "  [" << Units(names[i], true) << "]\n";
  os << "configuration q:";
  for (size_t i = 0; i < in.q.size(); ++i)
    os << " " << in.coordinates[i] << "=" << in.q[i] << " " << Units(in.coordinates[i], false);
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
  vec("bias forces h = C(q, qdot) qdot + G(q):", in.bias);
  vec("gravity forces G(q):", in.gravity);
  const ZmpReport& z = in.zmp;
  os << "zero-moment point (quasi-static, nudot = 0): x = " << z.zmp.x() << " m, y = " << z.zmp.y()
     << " m, on the plane z = " << z.plane_height << " m\n";
  os << "stability margin (signed distance to the support polygon's edge): " << z.stability_margin
     << " m (" << (z.stability_margin > 0 ? "stable" : "tipping") << ")\n";
  std::cout << os.str();
}

void RunInspect(InspectArgs a) {
  a.request.q = ParseNumberList("--q", a.q);
  if (!a.qdot.empty()) a.request.qdot = ParseNumberList("--qdot", a.qdot);
  const ModelInspection in = InspectModel(a.request);
  if (a.json) {
    std::cout << InspectionJson(in).dump(2) << "\n";
  } else {
    PrintInspection(in);
  }
}

}  // namespace

ModelInspection InspectModel(const InspectRequest& a) {
  const RobotDescription robot = LoadRobotDescription(a.files.urdfPath(), a.files.actuationPath());
  PlantOptions o;
  o.fixed_base = a.fixed_base;
  o.payload_mass = a.payload;
  const Plant plant(robot, o);
  CheckValueCount("--q", a.q.size(), plant.coordinateNames());
  ModelInspection in;
  in.qdot.assign(plant.numSpeeds(), 0.0);
  if (!a.qdot.empty()) {
    CheckValueCount("--qdot", a.qdot.size(), plant.speedNames());
    in.qdot = a.qdot;
  }
  in.q = a.q;
  in.robot_name = robot.name;
  in.urdf_path = robot.urdf_path;
  in.fixed_base = a.fixed_base;
  in.coordinates = plant.coordinateNames();
  in.joints = plant.speedNames();
  SimTK::State s = plant.defaultState();
  plant.setConfiguration(s, Eigen::Map<const Eigen::VectorXd>(in.q.data(), in.q.size()));
  plant.setSpeeds(s, Eigen::Map<const Eigen::VectorXd>(in.qdot.data(), in.qdot.size()));
  in.mass_matrix = plant.massMatrix(s);
  in.bias = plant.biasForces(s);
  in.gravity = plant.gravityForces(s);
  in.zmp = plant.zmp(s, Eigen::VectorXd::Zero(plant.numSpeeds()));
  return in;
}

nlohmann::ordered_json InspectionJson(const ModelInspection& in) {
  const Eigen::MatrixXd& M = in.mass_matrix;
  nlohmann::ordered_json j;
  j["joints"] = in.joints;
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (int r = 0; r < M.rows(); ++r) {
    std::vector<double> row(M.cols());
    for (int c = 0; c < M.cols(); ++c) row[c] = M(r, c);
    rows.push_back(row);
  }
  j["mass_matrix"] = rows;
  j["bias"] = std::vector<double>(in.bias.data(), in.bias.data() + in.bias.size());
  j["gravity"] = std::vector<double>(in.gravity.data(), in.gravity.data() + in.gravity.size());
  j["zmp"] = {in.zmp.zmp.x(), in.zmp.zmp.y()};
  j["stability_margin"] = in.zmp.stability_margin;
  j["coordinates"] = in.coordinates;
  j["q"] = in.q;
  j["qdot"] = in.qdot;
  j["fixed_base"] = in.fixed_base;
  j["zmp_plane_height"] = in.zmp.plane_height;
  j["units"] = {{"mass_matrix", "SI: kg, kg m, kg m^2 by row/column (m/s or rad/s speeds)"},
                {"bias", "N for v, N m otherwise"},
                {"zmp", "m, world frame"},
                {"stability_margin", "m, positive inside the support polygon"}};
  return j;
}

void RegisterModelCommands(CLI::App& app) {
  CLI::App* model = app.add_subcommand("model", "Inspect the robot model");
  model->require_subcommand(1);
  auto args = std::make_shared<InspectArgs>();
  CLI::App* inspect = model->add_subcommand(
      "inspect",
      "Print the joint names, mass matrix, bias and gravity forces, ZMP and stability margin at "
      "a state. Mobile base: q = x,y,theta,arm joints; qdot = v,omega,arm joint speeds. With "
      "--fixed-base: q, qdot are the arm joints in URDF order.");
  args->request.files.add(*inspect);
  inspect->add_flag("--fixed-base", args->request.fixed_base, "weld the platform to the ground");
  inspect->add_option("--q", args->q, "configuration, comma-separated (SI: m, rad)")->required();
  inspect->add_option("--qdot", args->qdot, "speeds, comma-separated (default: zero)");
  inspect->add_option("--payload", args->request.payload,
                      "payload at the hand [kg] (default: the actuation file's)");
  inspect->add_flag("--json", args->json,
                    "print JSON (keys: joints, mass_matrix, bias, gravity, zmp, stability_margin)");
  inspect->callback([args] { RunInspect(*args); });
}

}  // namespace mobman
