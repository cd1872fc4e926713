// The shipped robot (RV-M1 arm on its differential-drive platform) under a
// voltage step on all seven motors, integrated with CVODE: the stiff rise
// of the armature currents (eq. 4, L/r about 0.2 ms) and the platform
// driving off. Prints the state every 0.1 s and the integrator's counters.
// Usage: voltage_step [duration_s]
#include <cstdlib>
#include <exception>
#include <iomanip>
#include <iostream>
#include <string>

#include "mobman/integrators/integrator.h"
#include "mobman/model/plant.h"
#include "mobman/model/robot_description.h"

int main(int argc, char** argv) {
  try {
    const double duration = argc > 1 ? std::stod(argv[1]) : 1.0;
    if (!(duration > 0.0 && duration <= 60.0)) {
      std::cerr << "voltage_step: duration " << argv[1] << " s, expected 0 < duration <= 60\n";
      return 2;
    }
    // The data directory is the installed package's (mobman::DataDirectory).
    const mobman::RobotDescription robot =
        mobman::LoadRobotDescription(mobman::DefaultUrdfPath(), mobman::DefaultActuationPath());
    const mobman::Plant plant(robot);

    SimTK::State s = plant.defaultState();
    Eigen::VectorXd q = Eigen::VectorXd::Zero(plant.numCoordinates());  // x, y, theta, arm
    q.tail(plant.numArmJoints()) << 0.0, 0.2, 1.4, 0.8, 0.0;
    plant.setConfiguration(s, q);
    Eigen::VectorXd volts = Eigen::VectorXd::Constant(plant.numMotors(), 3.0);
    volts.tail(2).setConstant(6.0);  // the wheels' motors
    plant.setHeldVoltages(s, volts);

    mobman::IntegratorOptions options;  // CVODE, rtol 1e-6
    const auto integrator = mobman::MakeIntegrator(plant.system(), options);
    integrator->initialize(s);
    std::cout << std::fixed << std::setprecision(5);
    std::cout << "t x y theta v omega i_waist i_wheel_right\n";
    for (int k = 1; k * 0.1 <= duration + 1e-12; ++k) {
      const mobman::StepResult r = integrator->stepTo(k * 0.1);
      if (!r.ok) {
        std::cerr << "voltage_step: " << r.message << "\n";
        return 1;
      }
      const SimTK::State& x = integrator->state();
      const Eigen::VectorXd pos = plant.configuration(x);
      const Eigen::VectorXd nu = plant.speeds(x);
      const Eigen::VectorXd current = plant.currents(x);
      std::cout << x.getTime() << " " << pos(0) << " " << pos(1) << " " << pos(2) << " " << nu(0)
                << " " << nu(1) << " " << current(0) << " " << current(plant.numArmJoints())
                << "\n";
    }
    const mobman::IntegratorStatistics st = integrator->statistics();
    std::cout << "integrator " << integrator->name() << "\n"
              << "steps " << st.steps << "\n"
              << "rhs_evals " << st.rhs_evals << "\n"
              << "constraint_error " << std::scientific
              << plant.constraintError(integrator->state()) << "\n"
              << "data " << mobman::DataDirectory() << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "voltage_step: " << e.what() << "\n";
    return 1;
  }
}
