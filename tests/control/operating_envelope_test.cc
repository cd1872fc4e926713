// The operating envelope: what an extent takes in and merges, when an
// instant is beyond a certified envelope, and the drawn references that
// cover a planner's limits without leaving them.
#include "mobman/control/operating_envelope.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "mobman/model/errors.h"

namespace mobman {
namespace {

EnvelopeLimits Limits() {
  EnvelopeLimits L;
  L.arm_low = Eigen::Vector3d(-0.2, -0.4, 0.7);
  L.arm_high = Eigen::Vector3d(0.2, 0.9, 1.4);
  L.force_bound = Eigen::Vector3d(5.0, 19.0, 8.0);
  L.force_rate = L.force_bound / 0.5;
  return L;
}

EnvelopeSample Turning(double omega, double shoulder_speed) {
  EnvelopeSample s;
  s.omega = omega;
  s.arm_speed = Eigen::Vector3d(0.0, shoulder_speed, 0.0);
  s.arm_acceleration = Eigen::Vector3d::Zero();
  return s;
}

TEST(OperatingEnvelope, KeepsTheLargestMagnitudesAndTheTurningInstantsApart) {
  OperatingEnvelope e;
  EnvelopeSample straight;
  straight.v = -0.4;  // backwards: the magnitude counts
  straight.arm_speed = Eigen::Vector3d(0.0, 0.5, 0.0);
  e.Observe(straight);
  e.Observe(Turning(-0.8, 0.2));
  EXPECT_DOUBLE_EQ(e.all.v, 0.4);
  EXPECT_DOUBLE_EQ(e.all.omega, 0.8);
  EXPECT_DOUBLE_EQ(e.all.arm_speed[1], 0.5);
  // Only the turning instant is in the turning extent.
  EXPECT_EQ(e.turning.samples, 1);
  EXPECT_DOUBLE_EQ(e.turning.v, 0.0);
  EXPECT_DOUBLE_EQ(e.turning.arm_speed[1], 0.2);
  OperatingEnvelope other;
  other.Observe(Turning(1.0, 0.1));
  e.Merge(other);
  EXPECT_DOUBLE_EQ(e.turning.omega, 1.0);
  EXPECT_DOUBLE_EQ(e.turning.arm_speed[1], 0.2);
  EXPECT_EQ(e.all.samples, 3);
}

TEST(OperatingEnvelope, AnInstantBeyondTheCertifiedExtentIsNamedAndOneInsideIsNot) {
  OperatingEnvelope certified;
  certified.Observe(Turning(0.3, 0.4));
  EXPECT_TRUE(certified.Excesses(Turning(0.3, 0.4)).empty());
  EXPECT_TRUE(certified.Excesses(Turning(-0.25, 0.1)).empty());
  // Turning faster than certified.
  const auto fast = certified.Excesses(Turning(1.0, 0.1));
  ASSERT_EQ(fast.size(), 1u);
  EXPECT_EQ(fast[0].quantity, "omega");
  EXPECT_DOUBLE_EQ(fast[0].value, 1.0);
  EXPECT_DOUBLE_EQ(fast[0].limit, 0.3);
  // The shoulder faster during a turn than any certified turn moved it.
  const auto shoulder = certified.Excesses(Turning(0.2, 0.5));
  ASSERT_EQ(shoulder.size(), 1u);
  EXPECT_EQ(shoulder[0].quantity, "arm_speed[1]");
  // A relative 1e-6 is rounding of a written envelope, not an excess.
  EXPECT_TRUE(certified.Excesses(Turning(0.3 * (1 + 1e-7), 0.4)).empty());
  // An artificial force where none was certified, and an arm of another size.
  EnvelopeSample pushed = Turning(0.2, 0.1);
  pushed.force = Eigen::Vector3d(0.0, 1.0, 0.0);
  EXPECT_EQ(certified.Excesses(pushed).size(), 1u);
  EnvelopeSample longer = Turning(0.2, 0.0);
  longer.arm_speed = Eigen::Vector4d(0.0, 0.0, 0.0, 0.1);
  ASSERT_EQ(certified.Excesses(longer).size(), 1u);
  EXPECT_EQ(certified.Excesses(longer)[0].quantity, "arm_speed[3]");
}

TEST(EnvelopeReference, CoversThePlannersLimitsWithoutLeavingThem) {
  const EnvelopeLimits L = Limits();
  const Eigen::VectorXd q0 = Eigen::Vector3d(0.0, 0.2, 1.2);
  const EnvelopeReference r(L, 20.0, 7, q0);
  OperatingEnvelope e;
  for (int k = 0; k <= 20000; ++k) {
    const double t = k * 1e-3;
    const EnvelopeSample s = r.Sample(t);
    e.Observe(s);
    Eigen::VectorXd q, qd, qdd;
    r.Arm(t, &q, &qd, &qdd);
    // The arm stays within its targets' box: a quintic between two points
    // of it, and a stop within min_time / 2 when retargeted mid-move
    // (ArmReferenceShaper), by at most its stopping distance.
    EXPECT_TRUE((q.array() >= L.arm_low.array() - 0.2).all() &&
                (q.array() <= L.arm_high.array() + 0.2).all())
        << t;
  }
  // Within the limits: the commands are clamped to them; the velocity
  // shaper, retargeted every period from a moving state, overshoots its
  // command by a little (0.6 % on this draw: 2 % allowed), and its rate of
  // change is at most the quintic's 1.875 peak factor over its ramp.
  constexpr double kRounding = 1e-9;
  EXPECT_LE(e.all.v, 1.02 * L.max_speed);
  EXPECT_LE(e.all.omega, 1.02 * L.max_yaw_rate);
  // A safety stop ramps from full speed to rest in one velocity ramp.
  EXPECT_LE(e.all.v_dot, 1.875 * L.max_speed / L.velocity_ramp);
  EXPECT_LE(e.all.omega_dot, 1.875 * L.max_yaw_rate / L.velocity_ramp);
  for (int j = 0; j < 3; ++j) {
    EXPECT_LE(e.all.arm_speed[j], L.arm_max_speed + kRounding) << j;
    EXPECT_LE(e.all.force[j], L.force_bound[j] + kRounding) << j;
    EXPECT_LE(e.all.force_rate[j], L.force_rate[j] + kRounding) << j;
  }
  // And covering them: a spot turn at the full yaw rate, the shoulder moving
  // while the platform turns, F_art at its bound and at its rate on every
  // joint (measured on this draw: each at 100 % of its limit; the shoulder
  // at 0.6 rad/s in a turn).
  std::set<std::string> kinds(r.segments().begin(), r.segments().end());
  EXPECT_EQ(kinds.size(), 4u);
  EXPECT_GE(e.turning.omega, 0.99 * L.max_yaw_rate);
  EXPECT_GE(e.turning.arm_speed[1], 0.3);
  for (int j = 0; j < 3; ++j) {
    EXPECT_GE(e.all.force[j], 0.99 * L.force_bound[j]) << j;
    EXPECT_GE(e.all.force_rate[j], 0.99 * L.force_rate[j]) << j;
  }
}

// What the corners' run of a pilot does in its measured window [2.5, 10] s.
struct CornersSeen {
  bool at_rest_before = true;  // before the cycle's start
  bool ahead_stop = false;     // from full speed ahead to rest
  bool arc_stop = false;       // from the full-speed arc to rest
  bool spot_turn = false;      // the full yaw rate at rest
  bool backwards = false;      // full speed backwards
};

CornersSeen Corners(const EnvelopeLimits& L, int first) {
  EnvelopeExtremes corners;
  corners.enabled = true;
  corners.start = 2.5;
  corners.first = first;
  const EnvelopeReference r(L, 10.0, 11, Eigen::Vector3d(0.0, 0.2, 1.2), corners);
  CornersSeen c;
  bool ahead = false, arc = false;
  for (double t = 0.0; t <= 10.0; t += 0.01) {
    Eigen::Vector2d v, vdot;
    r.Platform(t, &v, &vdot);
    if (t < 2.5) c.at_rest_before = c.at_rest_before && v.norm() == 0.0;
    const bool full = v[0] >= 0.99 * L.max_speed, turning = std::abs(v[1]) >= 0.99 * L.max_yaw_rate;
    ahead = ahead || (full && !turning);
    arc = arc || (full && turning);
    if (v.norm() < 1e-9 && ahead) c.ahead_stop = true, ahead = false;
    if (v.norm() < 1e-9 && arc) c.arc_stop = true, arc = false;
    c.spot_turn = c.spot_turn || (std::abs(v[0]) < 1e-9 && turning);
    c.backwards = c.backwards || v[0] <= -0.99 * L.max_reverse_speed;
  }
  return c;
}

TEST(EnvelopeReference, ThePilotsCornersFallInTheWindowTheirDisturbanceIsMeasuredIn) {
  // A 10 s pilot measured from t_w = 2.5 s holds two moves of the 12 s
  // cycle and their stops. Started at t = 0 from the first move, its stop
  // from full speed ahead came at 2 s, before t_w, and the arc's after the
  // end: on 2 of 8 seeds the pilots' W_bar fell below what the random trials
  // met. Each pilot now starts its cycle at t_w from its own move, so four
  // pilots see every corner, the stops from full speed among them.
  const EnvelopeLimits L = Limits();
  CornersSeen all;
  for (int first = 0; first < 4; ++first) {
    SCOPED_TRACE(first);
    const CornersSeen c = Corners(L, first);
    EXPECT_TRUE(c.at_rest_before);
    all.ahead_stop = all.ahead_stop || c.ahead_stop;
    all.arc_stop = all.arc_stop || c.arc_stop;
    all.spot_turn = all.spot_turn || c.spot_turn;
    all.backwards = all.backwards || c.backwards;
  }
  EXPECT_TRUE(Corners(L, 0).ahead_stop);
  EXPECT_TRUE(Corners(L, 3).arc_stop);
  EXPECT_TRUE(all.spot_turn && all.backwards);
  // The cycle's position is modulo 4: pilot 4 runs pilot 0's corners.
  EXPECT_TRUE(Corners(L, 4).ahead_stop);
}

TEST(EnvelopeReference, IsReproducibleAndTwiceContinuouslyDifferentiable) {
  const EnvelopeLimits L = Limits();
  const Eigen::VectorXd q0 = Eigen::Vector3d(0.0, 0.2, 1.2);
  const EnvelopeReference a(L, 10.0, 3, q0), b(L, 10.0, 3, q0), c(L, 10.0, 4, q0);
  double differs = 0.0;
  for (double t = 0.0; t < 10.0; t += 0.0137) {
    Eigen::Vector2d va, vb, vc, da, db, dc;
    a.Platform(t, &va, &da);
    b.Platform(t, &vb, &db);
    c.Platform(t, &vc, &dc);
    EXPECT_EQ(va, vb);
    differs = std::max(differs, (va - vc).norm());
  }
  EXPECT_GT(differs, 0.1);  // another seed, other references
  // Across a retarget instant (every planner period): the value and its
  // first derivative continuous to the offset times the next derivative.
  for (double t = 0.05; t < 10.0; t += 0.05) {
    const double h = 1e-7;
    Eigen::Vector2d v0, v1, d0, d1;
    a.Platform(t - h, &v0, &d0);
    a.Platform(t + h, &v1, &d1);
    EXPECT_LT((v1 - v0).norm(), 1e-5) << t;
    EXPECT_LT((d1 - d0).norm(), 1e-4) << t;
    Eigen::VectorXd f0, f1, g0, g1;
    a.Force(t - h, &f0, &g0);
    a.Force(t + h, &f1, &g1);
    EXPECT_LT((f1 - f0).norm(), 1e-4) << t;
  }
}

TEST(EnvelopeLimits, ABadLimitNamesItsField) {
  EnvelopeLimits L = Limits();
  L.max_yaw_rate = 0.0;
  try {
    L.Validate("scenario 's': ");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scenario 's': max_yaw_rate = 0"), std::string::npos);
  }
  L = Limits();
  L.arm_high[1] = -1.0;
  EXPECT_THROW(L.Validate(""), InputError);
}

}  // namespace
}  // namespace mobman

namespace mobman {
namespace {

TEST(RecordedReference, PassesThroughTheRecordsAndRisesFromRest) {
  // A recording of 2 s at 20 Hz: v_d = 0.3 + 0.1 sin t, omega_d = 0.5 cos 2t,
  // one arm joint q_d = 0.2 t^2.
  const int T = 41;
  Eigen::VectorXd t(T);
  Eigen::MatrixXd platform(2, T), arm(1, T);
  for (int i = 0; i < T; ++i) {
    t[i] = 0.05 * i;
    platform(0, i) = 0.3 + 0.1 * std::sin(t[i]);
    platform(1, i) = 0.5 * std::cos(2 * t[i]);
    arm(0, i) = 0.2 * t[i] * t[i];
  }
  const RecordedReference r(t, platform, arm, 0.5, 0.2);
  Eigen::VectorXd q, qd, qdd;
  Eigen::Vector2d v, vdot;
  // Through every record after the ramp (the spline interpolates): rounding.
  for (int i = 14; i < T; ++i) {
    r.Platform(t[i] - 0.5, &v, &vdot);
    EXPECT_NEAR(v[0], platform(0, i), 1e-12) << i;
    EXPECT_NEAR(v[1], platform(1, i), 1e-12) << i;
    r.Arm(t[i] - 0.5, &q, &qd, &qdd);
    EXPECT_NEAR(q[0], arm(0, i), 1e-12) << i;
  }
  // Between records the spline of a smooth signal is close to it (cubic
  // interpolation of 0.05 s steps: the error is ~h^4 |f''''| / 384 plus the
  // natural ends' second-derivative error, 1e-4 here away from the ends).
  r.Arm(1.0 - 0.5 + 0.025, &q, &qd, &qdd);
  EXPECT_NEAR(qd[0], 0.4 * 1.025, 1e-3);
  EXPECT_NEAR(qdd[0], 0.4, 1e-2);
  // From rest: the platform's reference starts at zero with zero slope.
  r.Platform(0.0, &v, &vdot);
  EXPECT_EQ(v.norm(), 0.0);
  EXPECT_EQ(vdot.norm(), 0.0);
  // Held after the last record.
  r.Arm(10.0, &q, &qd, &qdd);
  EXPECT_DOUBLE_EQ(q[0], arm(0, T - 1));
  EXPECT_EQ(qd[0], 0.0);
  // No artificial force is recorded.
  Eigen::VectorXd f, fdot;
  r.Force(1.0, &f, &fdot);
  EXPECT_EQ(f.size(), 0);
  EXPECT_EQ(r.Sample(1.0).force.size(), 0);
}

TEST(RecordedReference, IsTwiceContinuouslyDifferentiableAcrossTheRecords) {
  Eigen::VectorXd t(6);
  t << 0.0, 0.1, 0.2, 0.4, 0.5, 0.7;  // uneven steps
  Eigen::MatrixXd arm(1, 6), platform = Eigen::MatrixXd::Zero(2, 6);
  arm << 0.0, 0.3, -0.1, 0.2, 0.25, 0.0;
  const RecordedReference r(t, platform, arm, 0.0, 1.0);
  for (int i = 1; i < 5; ++i) {
    const double h = 1e-8;
    Eigen::VectorXd q0, qd0, qdd0, q1, qd1, qdd1;
    r.Arm(t[i] - h, &q0, &qd0, &qdd0);
    r.Arm(t[i] + h, &q1, &qd1, &qdd1);
    // Continuous to h times the next derivative (at most ~1e3 here).
    EXPECT_NEAR(q0[0], q1[0], 1e-6) << i;
    EXPECT_NEAR(qd0[0], qd1[0], 1e-5) << i;
    EXPECT_NEAR(qdd0[0], qdd1[0], 1e-4) << i;
  }
}

}  // namespace
}  // namespace mobman
