// The Fig. 14 doorway check on synthetic runs: a platform driving east
// along y = 4 through the doorway of the default scenario at x 5.9-6.1, its
// speed profile given, everything else at rest.
#include "paper_checks.h"

#include <gtest/gtest.h>

#include <functional>
#include <vector>

namespace mobman {
namespace {

constexpr double kDt = 0.05;  // the recorder's interval [s]

// The platform's footprint: 0.6 x 0.4 m about its reference point.
Polygon Footprint() { return {{0.3, 0.2}, {-0.3, 0.2}, {-0.3, -0.2}, {0.3, -0.2}}; }

// Samples of a platform driving east from x = 0 at the speed v(t) for
// t_end seconds.
std::vector<NavigationSample> Drive(const std::function<double(double)>& v, double t_end) {
  std::vector<NavigationSample> samples;
  double x = 0.0;
  for (double t = 0.0; t <= t_end + 1e-9; t += kDt) {
    NavigationSample s;
    s.t = t;
    s.v = v(t);
    s.pose = {x, 4.0, 0.0};
    s.q_arm = Eigen::VectorXd::Zero(5);
    s.arm_mode = "travel";
    samples.push_back(s);
    x += s.v * kDt;
  }
  return samples;
}

Scenario Doorway() {
  Scenario sc;
  sc.doorway = {5.9, 3.5, 6.1, 4.5};
  return sc;
}

// A run that went nowhere else: no events, the arm in its travel pose.
NavigationResult QuietRun() {
  NavigationResult r;
  r.travel_pose = Eigen::VectorXd::Zero(5);
  return r;
}

// The time the footprint's front reaches x [s].
double ArrivalAt(const std::vector<NavigationSample>& samples, double x) {
  for (const auto& s : samples)
    if (s.pose.x + 0.3 >= x) return s.t;
  return -1.0;
}

TEST(PaperChecks, SlowerInTheDoorwayThanTheCruiseAfterASlowApproach) {
  // Cruise at 0.3 m/s, slow to 0.15 m/s for the last 8 s before the
  // doorway (a turn on the route), 0.2 m/s in it: slower than the cruise,
  // not slower than the 10 s before it (the criterion this check had).
  const double slow_from = 14.0, door_from = 20.0;
  auto v = [&](double t) { return t < slow_from ? 0.3 : t < door_from ? 0.15 : 0.2; };
  const std::vector<NavigationSample> samples = Drive(v, 40.0);
  ASSERT_GT(ArrivalAt(samples, 5.9), door_from);  // the doorway after the slow stretch
  const PaperChecksResult r = EvaluatePaperChecks(Doorway(), Footprint(), QuietRun(), samples);
  const DoorwayCheck& d = r.slows_in_doorway;
  ASSERT_TRUE(std::isfinite(d.from));
  EXPECT_NEAR(d.mean_speed, 0.2, 1e-9);                  // constant in it
  EXPECT_NEAR(d.cruise_speed, 0.3, 1e-9);                // the median of the driving samples
  EXPECT_GT(d.mean_speed, 0.8 * d.approach_mean_speed);  // the 10 s before: 0.15-0.2 m/s
  EXPECT_TRUE(d.pass);
}

TEST(PaperChecks, NotSlowerInTheDoorwayFails) {
  // The negative control: one speed throughout (0.25 m/s; the doorway at
  // 0.8 of it would pass).
  const std::vector<NavigationSample> samples = Drive([](double) { return 0.25; }, 40.0);
  const PaperChecksResult r = EvaluatePaperChecks(Doorway(), Footprint(), QuietRun(), samples);
  EXPECT_NEAR(r.slows_in_doorway.mean_speed, 0.25, 1e-9);
  EXPECT_NEAR(r.slows_in_doorway.cruise_speed, 0.25, 1e-9);
  EXPECT_FALSE(r.slows_in_doorway.pass);
}

TEST(PaperChecks, StandingStillDoesNotLowerTheCruise) {
  // Held for 10 s at the start (|v| 0): the cruise speed is the driving
  // samples' (0.3 m/s), not a mean pulled down by the wait; the doorway at
  // 0.27 m/s (0.9 of it) is not slower.
  auto v = [](double t) { return t < 10.0 ? 0.0 : t < 25.0 ? 0.3 : 0.27; };
  const std::vector<NavigationSample> samples = Drive(v, 50.0);
  ASSERT_GT(ArrivalAt(samples, 5.9), 25.0);
  const PaperChecksResult r = EvaluatePaperChecks(Doorway(), Footprint(), QuietRun(), samples);
  EXPECT_NEAR(r.slows_in_doorway.cruise_speed, 0.3, 1e-9);
  EXPECT_FALSE(r.slows_in_doorway.pass);
}

}  // namespace
}  // namespace mobman
