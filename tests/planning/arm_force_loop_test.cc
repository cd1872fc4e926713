// The arm loop under the arm planner's F_art (eq. 15): a fixed-base RV-M1
// with its MENN controller holds a pose right under a box (the duct's
// influence), and the reactive planner feeds F_art every 0.1 s as the
// navigation does (QuinticShaper over the period). With F_art within its
// bound and rate (ArtificialForceLimitsOf) the loop stays in its amplifiers'
// range and its error within what the bound allows; the planner's raw force
// leaves that range.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "mobman/control/arm_controller.h"
#include "mobman/control/closed_loop.h"
#include "mobman/control/reference_shaper.h"
#include "mobman/model/nominal_model.h"
#include "mobman/planning/arm_planner.h"
#include "support/test_support.h"

namespace mobman {
namespace {

using testing::DefaultRobot;

constexpr double kPeriod = 0.1;    // the planner's period (run.dt) [s]
constexpr double kRecord = 0.005;  // [s]
constexpr double kPayload = 1.0;   // the Section 5 scenario's [kg]

Eigen::VectorXd Pose() { return (Eigen::VectorXd(5) << 0.0, 0.3, 1.0, 0.3, 0.0).finished(); }
const Eigen::Vector3d kTool(0.0, 0.0, 0.145);  // the hand's tip (the actuation file's payload)

struct ForceRun {
  bool ok = false;
  double planned_max = 0.0;    // largest ||F_art|| the planner computed [N m]
  double fed_max = 0.0;        // largest ||F_art|| fed to the controller [N m]
  double a_max = 0.0;          // sup ||a|| [rad/s]
  double e_max = 0.0;          // sup ||e|| [rad]
  double voltage_ratio = 0.0;  // largest |u_j| / u_max,j commanded
  double weight_max = 0.0;     // sup ||Z_hat||_F
  double min_distance = 1e9;   // the control points' least distance to the box [m]
};

// The pose held for `duration` with a box whose bottom face is `gap` above
// the highest control point; F_art through `limits` (empty: as planned);
// planner off: no F_art at all.
ForceRun HoldUnderTheBox(const ArtificialForceLimits& limits, double gap, bool planner_on,
                         double duration = 6.0) {
  const RobotDescription robot = DefaultRobot();
  PlantOptions po;
  po.fixed_base = true;
  po.payload_mass = kPayload;
  Plant plant(robot, po);
  ArmReference ref;
  ref.start = ref.goal = Pose();
  const NominalArmModel nominal = MakeNominalArmModel(robot, kPayload);
  ArmController controller(nominal, ArmControllerOptions{}, ref, false);
  const ArmStructure arm = BuildArmStructure(robot);
  const Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const ArmControlPoints cp0 = ComputeArmControlPoints(arm, X, Pose(), kTool);
  double top = -1e9;
  for (const auto& p : cp0.p_W) top = std::max(top, p.z());
  Scene scene;
  ArmObstacle box;
  box.name = "duct";
  box.kind = ArmObstacle::Kind::kBox;
  box.size = {1.0, 1.0, 0.2};
  box.center = Eigen::Vector3d(cp0.p_W[2].x(), cp0.p_W[2].y(), top + gap + 0.1);
  scene.arm_obstacles.push_back(box);
  const ArmReactivePlanner planner{ArmPlannerOptions{}};

  QuinticShaper f_art(Eigen::VectorXd::Zero(5));
  ClosedLoopOptions lo;
  lo.record_interval = kRecord;
  if (planner_on) {
    lo.artificial_force = [&](double t) {
      Eigen::VectorXd f, fd, fdd;
      f_art.Evaluate(t, &f, &fd, &fdd);
      return f;
    };
  }
  ClosedLoop loop(plant, &controller, nullptr, lo);
  SimTK::State s = plant.defaultState();
  plant.setConfiguration(s, Pose());
  plant.system().realize(s, SimTK::Stage::Velocity);
  const Eigen::VectorXd x0 = loop.restingStart(s, 7);
  ForceRun r;
  Eigen::VectorXd fed = Eigen::VectorXd::Zero(5);
  long k = 0;
  const long per_tick = std::lround(kPeriod / kRecord);
  const ClosedLoopSummary sum = loop.Run(s, x0, duration, [&](const ClosedLoopSample& smp) {
    r.a_max = std::max(r.a_max, smp.arm.a.norm());
    r.e_max = std::max(r.e_max, smp.arm.e.norm());
    r.weight_max = std::max(r.weight_max, smp.arm.weight_norm);
    for (int j = 0; j < 5; ++j) {
      r.voltage_ratio =
          std::max(r.voltage_ratio, std::abs(smp.arm.voltage[j]) / nominal.motors[j].voltage_limit);
    }
    const ArmControlPoints cp = ComputeArmControlPoints(arm, X, smp.q, kTool);
    r.min_distance = std::min(r.min_distance, ArmProximityOf(scene, cp.p_W).distance);
    if (planner_on && k++ % per_tick == 0) {
      const Eigen::Vector3d goal = ComputeArmControlPoints(arm, X, Pose(), kTool).p_W.back();
      const ArmPlan plan = planner.plan(scene, cp, goal);
      fed = LimitArtificialForce(plan.f_art, fed, smp.t > 0 ? kPeriod : 0.0, limits);
      r.planned_max = std::max(r.planned_max, plan.f_art.norm());
      r.fed_max = std::max(r.fed_max, fed.norm());
      f_art.Retarget(smp.t, fed, kPeriod);
    }
    return true;
  });
  r.ok = sum.ok;
  return r;
}

ArtificialForceLimits Limits() {
  const NominalArmModel m = MakeNominalArmModel(DefaultRobot(), kPayload);
  return ArtificialForceLimitsOf(ArmPlannerOptions{}, m.motors);
}

TEST(ArtificialForceLimits, BoundIsAFractionOfTheStallTorqueAndTheRateItsRiseTime) {
  const ArtificialForceLimits l = Limits();
  const std::vector<Motor> m = MakeNominalArmModel(DefaultRobot(), kPayload).motors;
  ASSERT_EQ(l.bound.size(), 5);
  for (int j = 0; j < 5; ++j) {
    // 0.2 N K_T u_max / r, from the actuation file's constants.
    const double stall =
        m[j].gear_ratio * m[j].torque_constant * m[j].voltage_limit / m[j].resistance;
    EXPECT_NEAR(l.bound[j], 0.2 * stall, 1e-9 * stall) << j;
    EXPECT_NEAR(l.rate[j], l.bound[j] / 0.5, 1e-9 * stall) << j;
  }
  // The limiter: from 0 toward 10x the bound, one 0.1 s step moves by rate
  // dt, and the result never leaves +-bound.
  const Eigen::VectorXd big = 10.0 * l.bound;
  const Eigen::VectorXd one = LimitArtificialForce(big, Eigen::VectorXd::Zero(5), 0.1, l);
  EXPECT_TRUE(testing::CompareMatrices(one, 0.1 * l.rate, 1e-12));
  Eigen::VectorXd f = Eigen::VectorXd::Zero(5);
  for (int k = 0; k < 20; ++k) f = LimitArtificialForce(-big, f, 0.1, l);
  EXPECT_TRUE(testing::CompareMatrices(f, -l.bound, 1e-12));
}

TEST(ArtificialForceLimits, TheArmLoopStaysInItsRangeUnderTheLargestArtificialForce) {
  // 5 mm under the box: the planner's repulsion at its cap (40 N at the
  // nearest control point).
  const ForceRun none = HoldUnderTheBox({}, 0.005, false);
  const ForceRun limited = HoldUnderTheBox(Limits(), 0.005, true);
  const ForceRun raw = HoldUnderTheBox({}, 0.005, true);
  ASSERT_TRUE(none.ok && limited.ok);
  // Measured: the planner asks up to 75.4 N m, 21.4 N m are fed; ||a|| up
  // to 0.65 rad/s, |u| up to 0.56 u_max, ||Z|| up to 10.3, the arm 1.5 mm
  // from the box at the closest. As planned (raw), 75.6 N m fed: |u|
  // commanded at 5 u_max, ||Z|| 24.6, and the arm oscillates 5 cm into the box.
  // The limits bind: the planner asks more than the bound allows.
  EXPECT_GT(limited.planned_max, 1.2 * Limits().bound.norm()) << limited.planned_max;
  EXPECT_LE(limited.fed_max, Limits().bound.norm() * (1 + 1e-9));
  // Within the amplifiers' range throughout: the premise of the UUB
  // analysis (the controller's voltage is the one applied).
  EXPECT_LT(limited.voltage_ratio, 1.0) << limited.voltage_ratio;
  // The filtered error: eq. (16) with F_art a known input bounded by
  // ||F_art||_max gives (K_D) ||a|| <= ||F_art||_max + what the loop leaves
  // without it; 25 % for the MENN's transient and the arm's coupling (M_a
  // is not diagonal).
  const double kd = ArmControllerOptions{}.kd;
  EXPECT_LT(limited.a_max, 1.25 * (limited.fed_max / kd + none.a_max))
      << limited.a_max << " fed " << limited.fed_max << " none " << none.a_max;
  // The weights stay bounded (Z_M of eq. 38: 20).
  EXPECT_LT(limited.weight_max, ArmControllerOptions{}.z_max);
  // The arm is pushed away from the box, not into it.
  EXPECT_GT(limited.min_distance, 0.0);
  // The negative control: the planner's force as computed drives the
  // amplifiers into saturation (the loop leaves the range it is verified in).
  EXPECT_GT(raw.planned_max, limited.fed_max);
  EXPECT_GE(raw.voltage_ratio, 1.0) << raw.voltage_ratio << " fed " << raw.fed_max;
  EXPECT_LT(raw.min_distance, 0.0) << raw.min_distance;  // and the arm into the box
}

}  // namespace
}  // namespace mobman
