#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <tuple>
#include <utility>

#include "mobman/integrators/cvode_core.h"
#include "mobman/integrators/integrator.h"
#include "mobman/integrators/simbody_cvode.h"
#include "mobman/model/plant.h"
#include "support/test_support.h"

namespace mobman {
namespace {

using ::testing::HasSubstr;

cvode::Problem Dahlquist(double lambda) {
  cvode::Problem p;
  p.n = 1;
  p.rhs = [lambda](double, const double* y, double* yd) {
    yd[0] = lambda * y[0];
    return 0;
  };
  return p;
}

TEST(Cvode, StiffDahlquistIsAccurateAndCheap) {
  const double lambda = -1e4;
  cvode::Settings s;
  s.rtol = 1e-8;
  s.atol = {1e-14};
  cvode::Solver solver(Dahlquist(lambda), s, 0.0, {1.0});
  ASSERT_TRUE(solver.advance(5e-4, false).ok);
  // Global error of BDF at rtol 1e-8 over a few time constants: 1e-6 relative.
  EXPECT_NEAR(solver.y()[0], std::exp(lambda * solver.t()), 1e-6 * std::exp(lambda * solver.t()));
  ASSERT_TRUE(solver.advance(1.0, true).ok);
  EXPECT_EQ(solver.t(), 1.0);  // stop time honoured exactly
  EXPECT_LT(std::abs(solver.y()[0]), 1e-12);
  // An explicit method would need > 1e4 steps for stability; BDF does not.
  EXPECT_LT(solver.statistics().steps, 500);
}

// max_jacobian_age reaches CVODE: on a stiff problem with slowly varying
// forcing, y' = -1e4 (y - cos t) - sin t (solution cos t), a Jacobian that
// may serve 1000 steps is formed far less often than one that may serve 5
// (CVODE sets the Newton matrix up every 20 steps at most); the solution
// is the same to its tolerance (Newton converges to the same BDF solution).
TEST(Cvode, JacobianAgeSetsHowOftenTheJacobianIsFormed) {
  auto run = [](long age, int iterations) {
    cvode::Problem p;
    p.n = 1;
    p.rhs = [](double t, const double* y, double* yd) {
      yd[0] = -1e4 * (y[0] - std::cos(t)) - std::sin(t);
      return 0;
    };
    p.jacobian = [](double, const double*, const double*, double* J) {
      J[0] = -1e4;
      return 0;
    };
    cvode::Settings s;
    s.rtol = 1e-8;
    s.atol = {1e-10};
    s.max_jacobian_age = age;
    s.max_newton_iterations = iterations;
    cvode::Solver solver(p, s, 0.0, {1.0});
    EXPECT_TRUE(solver.advance(20.0, true).ok);
    EXPECT_NEAR(solver.y()[0], std::cos(20.0), 1e-6);  // rtol 1e-8 over 20 s
    return solver.statistics();
  };
  const cvode::Statistics often = run(5, 3), seldom = run(1000, 5);
  EXPECT_GT(often.steps, 100);  // premise: enough steps for the age to matter
  EXPECT_GE(often.jacobian_evals, 3 * seldom.jacobian_evals)
      << often.jacobian_evals << " against " << seldom.jacobian_evals;
}

TEST(Cvode, BadSettingsNameTheField) {
  cvode::Settings s;
  s.rtol = -1;
  s.atol = {1e-8};
  try {
    cvode::Solver solver(Dahlquist(-1.0), s, 0.0, {1.0});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("tolerance.rtol = -1, must be > 0"));
  }
  s.rtol = 1e-6;
  s.atol = {0.0};
  EXPECT_THROW(cvode::Solver(Dahlquist(-1.0), s, 0.0, {1.0}), InputError);
  s.atol = {1e-8};
  s.max_jacobian_age = 0;
  try {
    cvode::Solver solver(Dahlquist(-1.0), s, 0.0, {1.0});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("max_jacobian_age = 0, must be > 0"));
  }
  s.max_jacobian_age = 51;
  s.max_newton_iterations = 0;
  EXPECT_THROW(cvode::Solver(Dahlquist(-1.0), s, 0.0, {1.0}), InputError);
}

TEST(Cvode, StepLimitIsAStatusNamingTheFunction) {
  cvode::Settings s;
  s.rtol = 1e-10;
  s.atol = {1e-12, 1e-12};
  s.max_steps = 5;
  cvode::Problem p;
  p.n = 2;
  p.rhs = [](double, const double* y, double* yd) {  // fast oscillator
    yd[0] = 1e3 * y[1];
    yd[1] = -1e3 * y[0];
    return 0;
  };
  cvode::Solver solver(p, s, 0.0, {1.0, 0.0});
  const cvode::Status st = solver.advance(10.0, false);
  EXPECT_FALSE(st.ok);
  EXPECT_THAT(st.message, HasSubstr("CVode failed at t = "));
  EXPECT_THAT(st.message, HasSubstr("CV_TOO_MUCH_WORK"));
}

TEST(Cvode, RootfindingLocatesZeroCrossing) {
  cvode::Problem p;
  p.n = 2;
  p.rhs = [](double, const double* y, double* yd) {  // x'' = -100 x
    yd[0] = 10.0 * y[1];
    yd[1] = -10.0 * y[0];
    return 0;
  };
  p.num_roots = 1;
  p.roots = [](double, const double* y, double* g) {
    g[0] = y[0];
    return 0;
  };
  cvode::Settings s;
  s.rtol = 1e-10;
  s.atol = {1e-12, 1e-12};
  cvode::Solver solver(p, s, 0.0, {1.0, 0.0});
  const cvode::Status st = solver.advance(1.0, false);
  ASSERT_TRUE(st.ok) << st.message;
  ASSERT_TRUE(st.root);
  EXPECT_EQ(st.roots_found[0], -1);  // x decreasing through zero
  // x = cos(10 t): first zero at pi / 20; CVODE locates roots to ~1e-10 s
  // here (its root tolerance is ~100 unit roundoffs of t times the step).
  EXPECT_NEAR(solver.t(), M_PI / 20.0, 1e-8);
}

// The fixed-base arm, and its state with the shoulder, elbow and wrist
// pitch at 0.3, 0.4 and 0.6 rad, from which the tests below let it fall.
Plant FixedBaseArm() {
  PlantOptions o;
  o.fixed_base = true;
  return Plant(testing::DefaultRobot(), o);
}

SimTK::State ShoulderRaised(const Plant& plant) {
  SimTK::State s0 = plant.defaultState();
  Eigen::VectorXd q(5);
  q << 0.0, 0.3, 0.4, 0.6, 0.0;
  plant.setConfiguration(s0, q);
  return s0;
}

TEST(Cvode, EventOnThePlantStopsAtTheCrossing) {
  // The shoulder falls under gravity against its motor's back-EMF; an event
  // at q_shoulder = 0.5 rad (a joint-stop contact would be such an event).
  Plant plant = FixedBaseArm();
  SimTK::State s0 = ShoulderRaised(plant);
  CvodeOptions co;
  co.rtol = 1e-8;
  CvodeSimbodyIntegrator cv(plant.system(), co);
  cv.setEventFunctions(
      1, [&](const SimTK::State& s, double* g) { g[0] = plant.configuration(s)[1] - 0.5; });
  cv.initialize(s0);
  const cvode::Status st = cv.stepTo(5.0);
  ASSERT_TRUE(st.ok) << st.message;
  ASSERT_TRUE(st.root);
  EXPECT_LT(cv.state().getTime(), 5.0);
  // The state at the root is interpolated to the solver's accuracy.
  EXPECT_NEAR(plant.configuration(cv.state())[1], 0.5, 1e-6);
}

// Injected faults (docs/reliability.md#fault-injection) end the integration
// with a failed status at their time, the state before them intact; without
// them the same run succeeds.
TEST(Cvode, InjectedFaultsFailTheIntegrationAtTheirTime) {
  Plant plant = FixedBaseArm();
  SimTK::State s0 = ShoulderRaised(plant);
  auto run = [&](const CvodeOptions& co) {
    CvodeSimbodyIntegrator cv(plant.system(), co);
    cv.initialize(s0);
    cvode::Status st = cv.stepTo(0.1);
    EXPECT_TRUE(st.ok) << st.message;  // before the faults
    st = cv.stepTo(0.5);
    return std::make_pair(st, cv.state().getTime());
  };
  CvodeOptions co;
  co.rtol = 1e-6;
  co.min_step = 1e-10;
  co.max_step = 0.01;  // the failure is then located to within 0.01 s
  EXPECT_TRUE(run(co).first.ok);
  CvodeOptions nan = co;
  nan.faults.nan_from = 0.2;
  auto [st, t] = run(nan);
  EXPECT_FALSE(st.ok);
  EXPECT_THAT(st.message, HasSubstr("RHSFUNC"));
  // The solver stops where the NaN starts, within its largest step.
  EXPECT_NEAR(t, 0.2, 0.01);
  CvodeOptions noise = co;
  noise.faults.noise_from = 0.2;
  std::tie(st, t) = run(noise);
  EXPECT_FALSE(st.ok);
  EXPECT_THAT(st.message, HasSubstr("hmin"));
  EXPECT_NEAR(t, 0.2, 0.01);
}

TEST(Cvode, ToleranceScalesAskTheSameAccuracyOfTheJointsForFewerSteps) {
  // The shoulder falls against its motor's back-EMF. The rotors turn N times
  // faster than their joints: their tolerances scaled by N (the plant's
  // toleranceScales) ask the joints' accuracy of them, not N times more.
  Plant plant = FixedBaseArm();
  SimTK::State s0 = ShoulderRaised(plant);
  auto run = [&](const std::vector<double>& scale, long* steps) {
    CvodeOptions co;
    co.rtol = 1e-6;
    co.atol_scale = scale;
    CvodeSimbodyIntegrator cv(plant.system(), co);
    cv.initialize(s0);
    const cvode::Status st = cv.stepTo(1.0);
    EXPECT_TRUE(st.ok) << st.message;
    *steps = cv.statistics().steps;
    return plant.configuration(cv.state());
  };
  long plain = 0, scaled = 0;
  const Eigen::VectorXd a = run({}, &plain);
  const Eigen::VectorXd b = run(plant.toleranceScales(s0), &scaled);
  // The joints agree to the tolerance asked (1e-6 relative of ~1 rad, ten
  // times for the accumulation over the run).
  EXPECT_TRUE(testing::CompareMatrices(a, b, 1e-5));
  EXPECT_LE(scaled, plain);
  // A scale of the wrong size, or not positive, is an error naming it.
  CvodeOptions bad;
  bad.atol_scale = {1.0, 2.0};
  CvodeSimbodyIntegrator cv(plant.system(), bad);
  EXPECT_THROW(
      {
        try {
          cv.initialize(s0);
        } catch (const InputError& e) {
          EXPECT_THAT(e.what(), ::testing::HasSubstr("atol_scale has 2 entries"));
          throw;
        }
      },
      InputError);
}

// CVODE and Simbody's CPodes (which carries its own old SUNDIALS) in one
// process, on the same plant: both run and agree (ENVIRONMENT pitfall 2).
TEST(Cvode, RunsBesideSimbodyCPodesAndAgrees) {
  Plant plant = FixedBaseArm();
  SimTK::State s0 = ShoulderRaised(plant);
  plant.setHeldVoltages(s0, Eigen::VectorXd::Constant(5, 1.0));

  SimTK::CPodesIntegrator cp(plant.system(), SimTK::CPodes::BDF);
  cp.setAccuracy(1e-8);
  cp.setInternalStepLimit(1000000);
  cp.initialize(s0);
  while (cp.getTime() < 0.3) cp.stepTo(0.3);
  ASSERT_EQ(cp.getTime(), 0.3);
  const Eigen::VectorXd q_cpodes = plant.configuration(cp.getState());

  CvodeOptions co;
  co.rtol = 1e-8;
  co.atol_q = 1e-10;
  co.atol_u = 1e-8;
  co.atol_z = 1e-8;
  CvodeSimbodyIntegrator cv(plant.system(), co);
  cv.initialize(s0);
  const cvode::Status st = cv.stepTo(0.3);
  ASSERT_TRUE(st.ok) << st.message;
  const Eigen::VectorXd q_cvode = plant.configuration(cv.state());
  // Two BDF codes at 1e-8: global errors ~1e-7 rad after 0.3 s.
  EXPECT_TRUE(testing::CompareMatrices(q_cvode, q_cpodes, 1e-5));
  EXPECT_GT((q_cvode - plant.configuration(s0)).norm(), 1e-2);  // the arm really moved
  EXPECT_GT(cv.statistics().jacobian_evals, 0);
}

// The platform driving and turning (8 V right, 5 V left held), the arm locked.
SimTK::State DrivingAndTurning(const Plant& plant) {
  SimTK::State s = plant.defaultState();
  plant.lockArm(s, true);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(7);
  u[5] = 8.0;
  u[6] = 5.0;
  plant.setHeldVoltages(s, u);
  return s;
}

TEST(Cvode, ProjectionKeepsRollingConstraintWhileDriving) {
  // 20 s of driving and turning at rtol 1e-6: CVODE's projection onto
  // Simbody's constraint manifold keeps the axle's lateral speed at the
  // projection tolerance. That tolerance is a weighted norm over all speeds,
  // among them rotor speeds of up to ~300 rad/s (N = 50), so a single
  // constraint equation is held to ~1e-6 * O(1) m/s: 1e-5 bound.
  Plant plant(testing::DefaultRobot());
  const SimTK::State s = DrivingAndTurning(plant);
  CvodeOptions co;
  co.rtol = 1e-6;
  CvodeSimbodyIntegrator cv(plant.system(), co);
  cv.initialize(s);
  double worst = 0.0;
  for (int k = 1; k <= 40; ++k) {
    const cvode::Status st = cv.stepTo(0.5 * k);
    ASSERT_TRUE(st.ok) << st.message;
    worst = std::max(worst, std::abs(plant.lateralAxleSpeed(cv.state())));
  }
  EXPECT_LT(worst, 1e-5);
  EXPECT_GT(plant.speeds(cv.state())[0], 0.1);  // it drove
  EXPECT_GT(cv.statistics().projections, 0);
}

// Sampled-data PD on the arm voltages (zero-order hold every 10 ms): with
// stop times at the samples and a restart after each new hold, CVODE at
// rtol 1e-6 matches a CPodes reference at 1e-9 run the same way, and every
// sample is taken exactly at its instant.
Eigen::VectorXd SampledRun(const std::string& method, double rtol) {
  PlantOptions o;
  o.fixed_base = true;
  Plant plant(testing::DefaultRobot(), o);
  SimTK::State s = plant.defaultState();
  Eigen::VectorXd q0(5), goal(5);
  q0 << 0.0, 0.3, 0.4, 0.6, 0.0;
  goal << 0.5, 0.1, 0.9, 0.2, 0.3;
  plant.setConfiguration(s, q0);
  IntegratorOptions io;
  io.method = method;
  io.rtol = rtol;
  io.atol_q = io.atol_u = io.atol_z = 1e-2 * rtol;
  auto integ = MakeIntegrator(plant.system(), io);
  integ->initialize(s);
  const double dt = 0.01;
  for (int k = 0; k < 50; ++k) {
    SimTK::State held = integ->state();
    const Eigen::VectorXd e = goal - plant.configuration(held);
    plant.setHeldVoltages(held, 40.0 * e - 4.0 * plant.speeds(held));
    integ->reinitialize(held);
    const StepResult r = integ->stepTo((k + 1) * dt, /*stop_at_t=*/true);
    EXPECT_TRUE(r.ok) << r.message;
    EXPECT_DOUBLE_EQ(r.time, (k + 1) * dt);
  }
  return plant.configuration(integ->state());
}

TEST(Cvode, SampledDataWithStopTimesMatchesReference) {
  const Eigen::VectorXd ref = SampledRun("cpodes", 1e-9);
  const Eigen::VectorXd got = SampledRun("cvode", 1e-6);
  // Global error at rtol 1e-6 over 50 restarts (each at order 1 with a small
  // step): ~1e-5 rad; bound 1e-4 rad.
  EXPECT_TRUE(testing::CompareMatrices(got, ref, 1e-4));
  Eigen::VectorXd q0(5);
  q0 << 0.0, 0.3, 0.4, 0.6, 0.0;
  EXPECT_GT((ref - q0).norm(), 0.05);  // the controller moved the arm
}

}  // namespace
}  // namespace mobman

namespace mobman {
namespace {

// The whole robot driving and turning on held voltages with the arm free,
// 0.3 s after a start from rest: every speed, current and constraint force
// is non-zero where the Jacobian is compared.
struct DrivingRobot {
  Plant plant;
  SimTK::State s;
  CvodeOptions options;
  explicit DrivingRobot(const RobotDescription& description = testing::DefaultRobot())
      : plant(description) {
    options.rtol = 1e-6;
    s = plant.defaultState();
    Eigen::VectorXd q = Eigen::VectorXd::Zero(plant.numCoordinates());
    q.tail(5) << 0.2, 0.4, 0.8, 0.3, 0.1;
    plant.setConfiguration(s, q);
    Eigen::VectorXd u(7);
    u << 3.0, -4.0, 5.0, -2.0, 1.0, 8.0, 5.0;
    plant.setHeldVoltages(s, u);
    CvodeSimbodyIntegrator cv(plant.system(), options);
    cv.initialize(s);
    const cvode::Status st = cv.stepTo(0.3);
    if (!st.ok) throw std::runtime_error(st.message);
    s = cv.state();
    plant.system().realize(s, SimTK::Stage::Acceleration);
  }
  std::vector<double> y() const { return {&s.getY()[0], &s.getY()[0] + s.getNY()}; }
  std::vector<double> f() const { return {&s.getYDot()[0], &s.getYDot()[0] + s.getNY()}; }
  std::vector<double> atol() const {
    std::vector<double> a(s.getNQ(), options.atol_q);
    a.insert(a.end(), s.getNU(), options.atol_u);
    a.insert(a.end(), s.getNZ(), options.atol_z);
    return a;
  }
  std::vector<double> Jacobian(CvodeOptions::Jacobian method, std::vector<int> ignorable) const {
    CvodeOptions co = options;
    co.jacobian = method;
    co.ignorable_q = std::move(ignorable);
    CvodeSimbodyIntegrator cv(plant.system(), co);
    cv.initialize(s);  // already on the constraints: the projection keeps y
    return cv.jacobianAt(s.getTime(), y());
  }
};

// The structured Newton matrix (docs/integrators.md#newton-matrix) is the
// difference-quotient one: the u and z columns by differences of the
// forces and unconstrained accelerations with G M^-1 G^T factored once, the
// plant's ignorable positions as zero columns. Both take differences of
// the same functions with the same increments, so they differ by rounding
// (testing::JacobiansAgreeToRounding). The rotors' accelerations (N = 50
// times the joints') make |f| ~1e4: differences are no better than ~1e-5
// of a u column, by either method.
TEST(Cvode, StructuredJacobianMatchesDifferenceQuotients) {
  const DrivingRobot robot(testing::BodiesRobot());
  const std::vector<int> ignorable = robot.plant.ignorablePositions(robot.s);
  ASSERT_EQ(ignorable.size(), 2u + 7u);  // x, y and the seven rotors' angles
  const std::vector<double> full = robot.Jacobian(CvodeOptions::Jacobian::kDifferences, {});
  const std::vector<double> fast = robot.Jacobian(CvodeOptions::Jacobian::kStructured, ignorable);
  EXPECT_TRUE(testing::JacobiansAgreeToRounding(full, fast, robot.y(), robot.f(), robot.atol(),
                                                robot.options.rtol));
  // Not vacuous: a current's own entry is eq. (4)'s -r/L.
  const int n = robot.s.getNY(), z0 = robot.s.getNQ() + robot.s.getNU();
  EXPECT_LT(fast[z0 + static_cast<long>(n) * z0], -10.0);
  // Negative control: a position that matters (the heading, which turns
  // the platform's speeds in Ground) declared ignorable.
  std::vector<int> wrong = ignorable;
  wrong.insert(wrong.begin(), ignorable[0] - 1);  // the planar angle precedes x, y
  const std::vector<double> bad = robot.Jacobian(CvodeOptions::Jacobian::kStructured, wrong);
  EXPECT_FALSE(testing::JacobiansAgreeToRounding(full, bad, robot.y(), robot.f(), robot.atol(),
                                                 robot.options.rtol));
}

// The armature and gyrostat plants (RotorModel::kArmature, kGyrostat) form
// their own constrained dynamics with the full mass matrix inside a force
// element, a function of the state that the structured columns must see
// like any other force: the same verdict.
class CvodeRotorModel : public ::testing::TestWithParam<RotorModel> {};

TEST_P(CvodeRotorModel, StructuredJacobianMatchesDifferenceQuotientsWithoutRotorBodies) {
  RobotDescription description = testing::DefaultRobot();
  description.rotor_model = GetParam();
  const DrivingRobot robot(description);
  const std::vector<int> ignorable = robot.plant.ignorablePositions(robot.s);
  ASSERT_EQ(ignorable.size(), 2u);  // x, y: no rotor bodies
  const std::vector<double> full = robot.Jacobian(CvodeOptions::Jacobian::kDifferences, {});
  const std::vector<double> fast = robot.Jacobian(CvodeOptions::Jacobian::kStructured, ignorable);
  EXPECT_TRUE(testing::JacobiansAgreeToRounding(full, fast, robot.y(), robot.f(), robot.atol(),
                                                robot.options.rtol));
  std::vector<int> wrong = ignorable;
  wrong.insert(wrong.begin(), ignorable[0] - 1);  // the heading
  const std::vector<double> bad = robot.Jacobian(CvodeOptions::Jacobian::kStructured, wrong);
  EXPECT_FALSE(testing::JacobiansAgreeToRounding(full, bad, robot.y(), robot.f(), robot.atol(),
                                                 robot.options.rtol));
}
// CVODE on the right-hand side at Stage::Dynamics (CvodeOptions::
// dynamics_accelerations, Plant::dynamicsAccelerations) follows CVODE on
// Simbody's Stage::Acceleration: 0.3 s of the driving, powered robot at
// rtol 1e-9. The two right-hand sides differ by rounding (1.4e-14 of the
// accelerations, RotorModel.DynamicsAccelerationsAreSimbodys), and the runs
// by that rounding carried along: measured 8.2e-13 rad (armature) and
// 2.8e-14 rad (gyrostat); 1e-9 rad leaves room for other compilers. A wrong
// mapping of [qdot, udot, zdot] would move the robot elsewhere by far more
// (its configuration moves by 0.65 here).
TEST_P(CvodeRotorModel, RightHandSideAtStageDynamicsFollowsStageAcceleration) {
  RobotDescription description = testing::DefaultRobot();
  description.rotor_model = GetParam();
  const DrivingRobot robot(description);
  long calls = 0;
  auto run = [&](bool at_dynamics) {
    CvodeOptions o;
    o.rtol = 1e-9;
    o.atol_q = 1e-11;
    o.atol_u = 1e-9;
    o.atol_z = 1e-9;
    if (at_dynamics) {
      o.dynamics_accelerations = [&](const SimTK::State& s) {
        ++calls;
        return robot.plant.dynamicsAccelerations(s);
      };
    }
    CvodeSimbodyIntegrator cv(robot.plant.system(), o);
    cv.initialize(robot.s);
    const cvode::Status st = cv.stepTo(robot.s.getTime() + 0.3);
    EXPECT_TRUE(st.ok) << st.message;
    return robot.plant.configuration(cv.state());
  };
  const Eigen::VectorXd full = run(false);
  const Eigen::VectorXd fast = run(true);
  EXPECT_GT(calls, 100);  // the option was used
  EXPECT_TRUE(testing::CompareMatrices(fast, full, 1e-9));
  EXPECT_GT((full - robot.plant.configuration(robot.s)).norm(), 1e-2);  // the robot moved
}
INSTANTIATE_TEST_SUITE_P(Cvode, CvodeRotorModel,
                         ::testing::Values(RotorModel::kArmature, RotorModel::kGyrostat),
                         [](const ::testing::TestParamInfo<RotorModel>& i) {
                           return std::string(RotorModelName(i.param));
                         });

// Redundant constraints (the same speed prescribed twice) make G M^-1 G^T
// singular, where Simbody solves in the least-squares sense and the
// structured columns cannot: they are then taken by differences of the
// whole right-hand side, the same numbers as kDifferences' to the bit (a
// failed Jacobian instead would throw from jacobianAt).
TEST(Cvode, StructuredJacobianFallsBackOnRedundantConstraints) {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter(system);
  SimTK::GeneralForceSubsystem forces(system);
  SimTK::Force::Gravity gravity(forces, matter, -SimTK::YAxis, 9.81);
  SimTK::MobilizedBody::Pin link(
      matter.updGround(), SimTK::Transform(),
      SimTK::Body::Rigid(SimTK::MassProperties(1.0, SimTK::Vec3(0, -0.5, 0), SimTK::Inertia(0.5))),
      SimTK::Transform());
  SimTK::MobilizedBody::Pin second(
      link, SimTK::Transform(SimTK::Vec3(0, -1, 0)),
      SimTK::Body::Rigid(SimTK::MassProperties(1.0, SimTK::Vec3(0, -0.5, 0), SimTK::Inertia(0.5))),
      SimTK::Transform());
  SimTK::Constraint::ConstantSpeed(link, 0.5);
  SimTK::Constraint::ConstantSpeed(link, 0.5);
  system.realizeTopology();
  SimTK::State s = system.getDefaultState();
  second.setOneQ(s, 0, 0.4);
  link.setOneU(s, 0, 0.5);
  auto jacobian = [&](CvodeOptions::Jacobian method) {
    CvodeOptions co;
    co.jacobian = method;
    CvodeSimbodyIntegrator cv(system, co);
    cv.initialize(s);
    const SimTK::Vector& Y = cv.state().getY();
    return cv.jacobianAt(0.0, std::vector<double>(&Y[0], &Y[0] + Y.size()));
  };
  const std::vector<double> full = jacobian(CvodeOptions::Jacobian::kDifferences);
  const std::vector<double> fast = jacobian(CvodeOptions::Jacobian::kStructured);
  EXPECT_EQ(full, fast);
  // Not vacuous: the free link's acceleration depends on its angle.
  EXPECT_NE(full[3 + 4 * 1], 0.0);
}

TEST(Cvode, IgnorablePositionsOutOfRangeNameTheOption) {
  const DrivingRobot robot;
  for (const std::vector<int>& bad :
       {std::vector<int>{-1}, std::vector<int>{robot.s.getNQ()}, std::vector<int>{1, 1}}) {
    CvodeOptions co;
    co.ignorable_q = bad;
    CvodeSimbodyIntegrator cv(robot.plant.system(), co);
    try {
      cv.initialize(robot.s);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("ignorable_q"));
    }
  }
}

}  // namespace
}  // namespace mobman

namespace mobman {
namespace {

// CVodeReInit zeroes CVODE's counters (and the linear solver's at its next
// step): the driver's statistics sum them across restarts. The same drive
// restarted every 0.5 s takes at least as many steps as the unbroken run
// (each restart begins at order 1 with a small step), and every counter
// stays consistent with the steps: one projection per attempted step at
// most, so a counter CVODE did not zero would be counted twice and exceed it.
TEST(Cvode, StatisticsSumAcrossRestarts) {
  Plant plant(testing::DefaultRobot());
  const SimTK::State s = DrivingAndTurning(plant);
  auto run = [&](bool restart) {
    CvodeOptions co;
    co.rtol = 1e-6;
    CvodeSimbodyIntegrator cv(plant.system(), co);
    cv.initialize(s);
    for (int k = 1; k <= 8; ++k) {
      if (restart && k > 1) {
        EXPECT_TRUE(cv.reinitialize(cv.state()).ok);
      }
      EXPECT_TRUE(cv.stepTo(0.5 * k).ok);
    }
    return cv.statistics();
  };
  const cvode::Statistics whole = run(false), restarted = run(true);
  EXPECT_GE(restarted.steps, whole.steps);
  EXPECT_GE(restarted.rhs_evals, whole.rhs_evals);
  EXPECT_GE(restarted.jacobian_evals, 8);  // each restart forms a new Jacobian
  for (const cvode::Statistics& st : {whole, restarted}) {
    EXPECT_LE(st.projections, st.steps + st.error_test_failures + st.newton_failures);
    EXPECT_GE(st.rhs_evals, st.steps);
  }
}

}  // namespace
}  // namespace mobman
