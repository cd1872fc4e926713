// `mobman model inspect` as a function: the joint-space dynamics of the
// robot at a state, without I/O (the command prints it, the Python module
// returns it).
#ifndef MOBMAN_STUDIES_MODEL_INSPECT_H_
#define MOBMAN_STUDIES_MODEL_INSPECT_H_

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "commands.h"
#include "mobman/model/plant.h"

namespace mobman {

/// What to inspect: the robot files, the base, the state.
struct InspectRequest {
  RobotFiles files;         ///< empty: the shipped robot
  bool fixed_base = false;  ///< weld the platform to the ground
  /// Mobile base: x, y, theta, the arm's joints; fixed base: the arm's joints [m, rad].
  std::vector<double> q;
  /// v, omega, the arm's joint speeds (fixed base: the joints'); empty: zero.
  std::vector<double> qdot;
  double payload = -1.0;  ///< at the hand [kg]; < 0: the actuation file's
};

/// The robot's dynamics at the request's state (SI units).
struct ModelInspection {
  std::string robot_name;                ///< the URDF's robot name
  std::string urdf_path;                 ///< the URDF it was read from
  bool fixed_base = false;               ///< the platform welded to the ground
  std::vector<std::string> coordinates;  ///< names of q: x, y, theta (mobile), the arm's joints
  std::vector<std::string> joints;       ///< names of the speeds: the rows and columns of M
  std::vector<double> q;                 ///< the configuration [m, rad]
  std::vector<double> qdot;              ///< the speeds [m/s, rad/s] (zero if not given)
  Eigen::MatrixXd mass_matrix;           ///< M(q)
  Eigen::VectorXd bias;                  ///< h(q, qdot) = C(q, qdot) qdot + G(q)
  Eigen::VectorXd gravity;               ///< G(q)
  ZmpReport zmp;                         ///< quasi-static (nudot = 0)
};

/// Builds the plant and evaluates it. Throws InputError naming `--q` or
/// `--qdot` when a vector has the wrong size (with the expected names).
ModelInspection InspectModel(const InspectRequest& request);

/// The JSON `mobman model inspect --json` prints (keys: joints, mass_matrix,
/// bias, gravity, zmp, stability_margin, coordinates, q, qdot, fixed_base,
/// zmp_plane_height, units).
nlohmann::ordered_json InspectionJson(const ModelInspection& inspection);

}  // namespace mobman

#endif  // MOBMAN_STUDIES_MODEL_INSPECT_H_
