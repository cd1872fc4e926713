// Cost of the plant's right-hand side and of the parametric model.
// Run: build/model/mobman_model_benchmark
#include <benchmark/benchmark.h>

#include <cstdio>
#include <fstream>
#include <random>
#include <string>

#include "mobman/model/errors.h"
#include "mobman/model/parametric_model.h"
#include "mobman/model/plant.h"

namespace mobman {
namespace {

const RobotDescription& Robot() {
  static const RobotDescription r =
      LoadRobotDescription(MOBMAN_DATA_DIR "/robots/rv_m1_platform.urdf",
                           MOBMAN_DATA_DIR "/robots/rv_m1_actuation.yaml");
  return r;
}

// The robot with the given rotor model (0: bodies, 1: armature, 2: gyrostat).
RobotDescription RobotWith(int64_t rotor_model) {
  RobotDescription r = Robot();
  r.rotor_model = rotor_model == 1   ? RotorModel::kArmature
                  : rotor_model == 2 ? RotorModel::kGyrostat
                                     : RotorModel::kBodies;
  return r;
}

SimTK::State MovingState(const Plant& plant) {
  SimTK::State s = plant.defaultState();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(plant.numCoordinates());
  Eigen::VectorXd nu = Eigen::VectorXd::Constant(plant.numSpeeds(), 0.3);
  q.tail(5) << 0.3, 0.4, 0.9, -0.3, 0.2;
  plant.setConfiguration(s, q);
  plant.setSpeeds(s, nu);
  plant.setCurrents(s, Eigen::VectorXd::Constant(plant.numMotors(), 1.0));
  return s;
}

// One right-hand side: set the time (invalidating everything) and realize
// to Acceleration, which evaluates udot, qdot and the current derivatives.
void BM_PlantRhs(benchmark::State& st) {
  PlantOptions o;
  o.fixed_base = st.range(0) != 0;
  Plant plant(RobotWith(st.range(1)), o);
  SimTK::State s = MovingState(plant);
  double t = 0.0;
  for (auto _ : st) {
    s.setTime(t += 1e-6);
    plant.system().realize(s, SimTK::Stage::Acceleration);
    benchmark::DoNotOptimize(s.getYDot()[0]);
  }
  if (st.range(1) == 0) {
    st.SetLabel(o.fixed_base ? "fixed base (5 joints + 5 rotors)"
                             : "full robot (17 mobilities, 10 constraints)");
  } else {
    st.SetLabel(std::string(o.fixed_base ? "fixed base, " : "full robot, ") +
                RotorModelName(plant.robot().rotor_model) +
                (o.fixed_base ? " (5 joints)" : " (10 mobilities, 3 constraints)"));
  }
}
// {fixed base, rotor model (0 bodies, 1 armature, 2 gyrostat)}
BENCHMARK(BM_PlantRhs)->ArgsProduct({{0, 1}, {0, 1, 2}});

// The right-hand side as CVODE's driver takes it under the controllers with
// the armature and gyrostat rotor models (CvodeOptions::
// dynamics_accelerations): realized to Stage::Dynamics only, udot from
// Plant::dynamicsAccelerations, qdot and the current derivatives as above.
void BM_PlantRhsAtDynamics(benchmark::State& st) {
  Plant plant(RobotWith(st.range(0)));
  SimTK::State s = MovingState(plant);
  double t = 0.0;
  for (auto _ : st) {
    s.setTime(t += 1e-6);
    plant.system().realize(s, SimTK::Stage::Dynamics);
    benchmark::DoNotOptimize((*plant.dynamicsAccelerations(s))[0]);
    benchmark::DoNotOptimize(s.getZDot()[0]);
  }
  st.SetLabel(std::string("full robot, ") + RotorModelName(plant.robot().rotor_model));
}
// {rotor model (1 armature, 2 gyrostat)}
BENCHMARK(BM_PlantRhsAtDynamics)->Arg(1)->Arg(2);

// The same right-hand side after a change of one kind of state only, as a
// Jacobian column by differences makes it: q (every stage from Position
// again), u (from Velocity), z, the currents (from Dynamics).
void BM_PlantRhsAfter(benchmark::State& st) {
  Plant plant(RobotWith(st.range(1)));
  SimTK::State s = MovingState(plant);
  plant.system().realize(s, SimTK::Stage::Acceleration);
  double d = 1e-9;
  for (auto _ : st) {
    d = -d;
    if (st.range(0) == 0) s.updQ()[3] += d;
    if (st.range(0) == 1) s.updU()[3] += d;
    if (st.range(0) == 2) s.updZ()[0] += d;
    plant.system().realize(s, SimTK::Stage::Acceleration);
    benchmark::DoNotOptimize(s.getYDot()[0]);
  }
  st.SetLabel(std::string(st.range(0) == 0   ? "q changed"
                          : st.range(0) == 1 ? "u changed"
                                             : "z changed") +
              (st.range(1) != 0
                   ? std::string(", ") + RotorModelName(RobotWith(st.range(1)).rotor_model)
                   : std::string()));
}
// {what changed (0 q, 1 u, 2 z), rotor model (0 bodies, 1 armature, 2 gyrostat)}
BENCHMARK(BM_PlantRhsAfter)->ArgsProduct({{0, 1, 2}, {0, 1, 2}});

void BM_ParametricMassMatrix(benchmark::State& st) {
  const ArmStructure arm = BuildArmStructure(Robot());
  const Eigen::VectorXd pi = StandardParameters(Robot(), arm);
  Eigen::VectorXd q(5);
  q << 0.3, 0.4, 0.9, -0.3, 0.2;
  for (auto _ : st) benchmark::DoNotOptimize(MassMatrix<double>(arm, pi, q));
}
BENCHMARK(BM_ParametricMassMatrix);

void BM_ParametricRegressor(benchmark::State& st) {
  const ArmStructure arm = BuildArmStructure(Robot());
  Eigen::VectorXd q(5), qd(5), qdd(5);
  q << 0.3, 0.4, 0.9, -0.3, 0.2;
  qd.setConstant(0.5);
  qdd.setConstant(1.0);
  for (auto _ : st) benchmark::DoNotOptimize(Regressor<double>(arm, q, qd, qdd));
}
BENCHMARK(BM_ParametricRegressor);

void BM_ParametricInverseDynamics(benchmark::State& st) {
  const ArmStructure arm = BuildArmStructure(Robot());
  const Eigen::VectorXd pi = StandardParameters(Robot(), arm);
  Eigen::VectorXd q(5), qd(5), qdd(5);
  q << 0.3, 0.4, 0.9, -0.3, 0.2;
  qd.setConstant(0.5);
  qdd.setConstant(1.0);
  for (auto _ : st) benchmark::DoNotOptimize(InverseDynamics<double>(arm, pi, q, qd, qdd));
}
BENCHMARK(BM_ParametricInverseDynamics);

// The timing guard of the robot file's reader (docs/reliability.md#input-limits):
// a chain of N revolute links up to the link limit, read and validated
// (refused for its missing actuation file after every check of the tree).
// Linear in N (Complexity fits O(N)); the tree checks were quadratic (a
// 20 000-link file took 46 s).
void BM_ReadRobotFileOfNLinks(benchmark::State& st) {
  const int n = int(st.range(0));
  std::string urdf = "<?xml version=\"1.0\"?>\n<robot name=\"chain\">\n";
  for (int i = 0; i < n; ++i) {
    urdf += "<link name=\"l" + std::to_string(i) +
            "\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" "
            "iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>\n";
    if (i > 0) {
      urdf += "<joint name=\"j" + std::to_string(i) + "\" type=\"revolute\"><parent link=\"l" +
              std::to_string(i - 1) + "\"/><child link=\"l" + std::to_string(i) +
              "\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" "
              "velocity=\"1\"/></joint>\n";
    }
  }
  urdf += "</robot>\n";
  const std::string path = "/tmp/mobman_benchmark_chain_" + std::to_string(n) + ".urdf";
  { std::ofstream(path) << urdf; }
  for (auto _ : st) {
    try {
      benchmark::DoNotOptimize(LoadRobotDescription(path, ""));
    } catch (const InputError&) {
    }
  }
  std::remove(path.c_str());
  st.SetComplexityN(n);
}
BENCHMARK(BM_ReadRobotFileOfNLinks)
    ->RangeMultiplier(2)
    ->Range(125, 1000)
    ->Complexity(benchmark::oN)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace mobman

BENCHMARK_MAIN();
