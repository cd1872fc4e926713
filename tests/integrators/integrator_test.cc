// One suite that every integrator behind the Integrator interface runs.
#include "mobman/integrators/integrator.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "mobman/integrators/work_precision.h"

namespace mobman {
namespace {

using ::testing::HasSubstr;

// m x'' + c x' + k x = 0 on a Slider, plus one z-state with z' = lambda z
// (the Dahlquist test equation, stiff for lambda = -1e3).
class TestSystem {
 public:
  TestSystem(double mass, double k, double c, double lambda) : matter_(system_), forces_(system_) {
    SimTK::Body::Rigid body(SimTK::MassProperties(mass, SimTK::Vec3(0), SimTK::Inertia(1)));
    SimTK::MobilizedBody::Slider slider(matter_.updGround(), body);
    SimTK::Force::MobilityLinearSpring(forces_, slider, SimTK::MobilizerQIndex(0), k, 0.0);
    if (c > 0) SimTK::Force::MobilityLinearDamper(forces_, slider, SimTK::MobilizerUIndex(0), c);
    SimTK::Force::Custom(forces_, new Dahlquist(forces_, lambda));
    system_.realizeTopology();
    slider_ = slider.getMobilizedBodyIndex();
  }
  SimTK::State initial(double x0, double z0) const {
    SimTK::State s = system_.getDefaultState();
    matter_.getMobilizedBody(slider_).setOneQ(s, 0, x0);
    s.updZ()[0] = z0;
    return s;
  }
  double x(const SimTK::State& s) const { return matter_.getMobilizedBody(slider_).getOneQ(s, 0); }
  double v(const SimTK::State& s) const { return matter_.getMobilizedBody(slider_).getOneU(s, 0); }
  double z(const SimTK::State& s) const { return s.getZ()[0]; }
  const SimTK::System& system() const { return system_; }

 private:
  class Dahlquist : public SimTK::Force::Custom::Implementation {
   public:
    Dahlquist(const SimTK::GeneralForceSubsystem& f, double lambda) : forces_(f), lambda_(lambda) {}
    void realizeTopology(SimTK::State& s) const override {
      s.allocateZ(forces_.getMySubsystemIndex(), SimTK::Vector(1, 0.0));
    }
    void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>&,
                   SimTK::Vector_<SimTK::Vec3>&, SimTK::Vector&) const override {
      const SimTK::SubsystemIndex sub = forces_.getMySubsystemIndex();
      s.updZDot(sub)[0] = lambda_ * s.getZ(sub)[0];
    }
    SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0.0; }

   private:
    const SimTK::GeneralForceSubsystem& forces_;
    double lambda_;
  };
  SimTK::MultibodySystem system_;
  SimTK::SimbodyMatterSubsystem matter_;
  SimTK::GeneralForceSubsystem forces_;
  SimTK::MobilizedBodyIndex slider_;
};

// Underdamped oscillator from x0 at rest: m = 1, k = 100 (w0 = 10 rad/s).
double Analytic(double t, double c) {
  const double w0 = 10.0, zeta = c / (2.0 * w0);
  const double wd = w0 * std::sqrt(1 - zeta * zeta);
  return std::exp(-zeta * w0 * t) * (std::cos(wd * t) + zeta * w0 / wd * std::sin(wd * t));
}

IntegratorOptions Options(const std::string& method, double accuracy_or_step) {
  IntegratorOptions o;
  o.method = method;
  if (o.fixedStep()) {
    o.step = accuracy_or_step;
  } else {
    o.rtol = accuracy_or_step;
    o.atol_q = o.atol_u = o.atol_z = 1e-2 * accuracy_or_step;
  }
  return o;
}

// Tight setting per method: tolerance 1e-9 for the higher-order adaptive
// methods, 1e-7 for the second-order SemiExplicitEuler2, and steps for the
// fixed-step ones.
double Tight(const std::string& method) {
  if (method == "euler") return 1e-5;
  if (method == "rk4") return 1e-3;
  if (method == "semi-explicit-euler2") return 1e-7;
  return 1e-9;
}

// Error bound on O(1) solutions at the Tight() settings: explicit Euler at
// h = 1e-5 has a global error ~ h w0^2 t / 2 ~ 5e-4. SemiExplicitEuler2's
// global error grows like the square root of its accuracy setting here
// (measured 1.1e-5 at 1e-9 and 1.1e-4 at 1e-7): bound 3e-4 at 1e-7. The
// others stay below 1e-5.
double Bound(const std::string& method) {
  if (method == "euler") return 1e-3;
  if (method == "semi-explicit-euler2") return 3e-4;
  return 1e-5;
}

class EveryIntegrator : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryIntegrator, MassSpringDamperAndStiffDahlquistMatchAnalytic) {
  const std::string method = GetParam();
  const double c = 2.0, lambda = -1e3;
  TestSystem sys(1.0, 100.0, c, lambda);
  auto integ = MakeIntegrator(sys.system(), Options(method, Tight(method)));
  integ->initialize(sys.initial(1.0, 1.0));
  double worst_x = 0.0, worst_z = 0.0;
  for (int k = 1; k <= 20; ++k) {
    const double t = 0.05 * k;
    const StepResult r = integ->stepTo(t);
    ASSERT_TRUE(r.ok) << r.message;
    ASSERT_DOUBLE_EQ(r.time, t);
    worst_x = std::max(worst_x, std::abs(sys.x(integ->state()) - Analytic(t, c)));
    worst_z = std::max(worst_z, std::abs(sys.z(integ->state()) - std::exp(lambda * t)));
  }
  EXPECT_LT(worst_x, Bound(method)) << method;
  EXPECT_LT(worst_z, Bound(method)) << method;
  EXPECT_GT(integ->statistics().steps, 0);
  EXPECT_GE(integ->statistics().rhs_evals, integ->statistics().steps);
}

TEST_P(EveryIntegrator, EnergyDriftOnPassiveOscillator) {
  const std::string method = GetParam();
  TestSystem sys(1.0, 100.0, 0.0, -1.0);
  auto integ = MakeIntegrator(sys.system(), Options(method, Tight(method)));
  integ->initialize(sys.initial(1.0, 0.0));
  const double e0 = 0.5 * 100.0;
  ASSERT_TRUE(integ->stepTo(2.0).ok);
  const SimTK::State& s = integ->state();
  const double e = 0.5 * sys.v(s) * sys.v(s) + 0.5 * 100.0 * sys.x(s) * sys.x(s);
  // Euler gains energy by a factor (1 + h^2 w0^2) per step: 2e5 steps of
  // 1e-5 s give 2e-3 relative (bound 5e-3); the others drift less than their
  // error bound.
  const double bound = method == "euler" ? 5e-3 : Bound(method);
  EXPECT_LT(std::abs(e - e0) / e0, bound) << method;
}

TEST_P(EveryIntegrator, BadSetupThrowsWithMessage) {
  TestSystem sys(1.0, 100.0, 0.0, -1.0);
  IntegratorOptions o = Options(GetParam(), Tight(GetParam()));
  if (o.fixedStep()) {
    o.step = -1e-3;
    try {
      MakeIntegrator(sys.system(), o);
      FAIL();
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("integrator.step = -0.001, must be > 0 s"));
    }
    o.step = 2.0;
    EXPECT_THAT(
        [&] {
          try {
            o.Validate(1.0);
          } catch (const InputError& e) {
            return std::string(e.what());
          }
          return std::string();
        }(),
        HasSubstr("longer than the run"));
  } else {
    o.rtol = std::nan("");
    try {
      MakeIntegrator(sys.system(), o);
      FAIL();
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("integrator.rtol = nan"));
    }
  }
  o = Options(GetParam(), Tight(GetParam()));
  o.newton_coefficient = 0.0;
  try {
    MakeIntegrator(sys.system(), o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("integrator.newton_coefficient = 0, must be > 0"));
  }
}

TEST_P(EveryIntegrator, StepLimitIsAFailureNamingTheTime) {
  const std::string method = GetParam();
  TestSystem sys(1.0, 100.0, 2.0, -1e3);
  IntegratorOptions o = Options(method, Tight(method));
  o.max_steps = 20;
  auto integ = MakeIntegrator(sys.system(), o);
  integ->initialize(sys.initial(1.0, 1.0));
  const StepResult r = integ->stepTo(0.1);
  // The fixed-step methods too: 0.1 s needs more than 20 of their steps
  // (Tight gives them a step far below 5 ms).
  if (o.fixedStep()) {
    ASSERT_LT(o.step * 20, 0.1);
  }
  EXPECT_FALSE(r.ok);
  EXPECT_LT(r.time, 0.1);
  EXPECT_THAT(r.message, ::testing::AnyOf(HasSubstr("step limit"), HasSubstr("CV_TOO_MUCH_WORK")));
}

INSTANTIATE_TEST_SUITE_P(Integrators, EveryIntegrator, ::testing::ValuesIn(IntegratorNames()),
                         [](const auto& param_info) {
                           std::string n = param_info.param;
                           for (char& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

TEST(FixedStepIntegrators, ObservedOrderByStepHalving) {
  for (const auto& [method, order, h] :
       {std::tuple<std::string, double, double>{"euler", 1.0, 1e-3}, {"rk4", 4.0, 2e-2}}) {
    double err[2];
    for (int k = 0; k < 2; ++k) {
      TestSystem sys(1.0, 100.0, 2.0, -1.0);
      auto integ = MakeIntegrator(sys.system(), Options(method, h / (1 << k)));
      integ->initialize(sys.initial(1.0, 0.0));
      ASSERT_TRUE(integ->stepTo(1.0).ok);
      err[k] = std::abs(sys.x(integ->state()) - Analytic(1.0, 2.0));
    }
    const double observed = std::log2(err[0] / err[1]);
    // Asymptotic regime: within 0.2 of the theoretical order.
    EXPECT_NEAR(observed, order, 0.2) << method << " errors " << err[0] << ", " << err[1];
  }
}

TEST(Integrators, UnknownNameListsTheKnownOnes) {
  TestSystem sys(1.0, 100.0, 0.0, -1.0);
  IntegratorOptions o;
  o.method = "verlet";
  try {
    MakeIntegrator(sys.system(), o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'verlet' is unknown; expected one of cvode, rk-merson"));
  }
}

TEST(Stiffness, EigenvaluesOfTheOscillatorAndTheStiffState) {
  // m = 1, k = 100, c = 2: lambda = -1 +- i sqrt(99); z' = -1000 z.
  const TestSystem sys(1.0, 100.0, 2.0, -1000.0);
  const LinearisedStiffness st = Stiffness(sys.system(), sys.initial(0.1, 1.0));
  // Central differences of a linear right-hand side: exact up to rounding
  // of the step cbrt(eps) ~ 6e-6 relative.
  constexpr double kDifference = 1e-6;
  EXPECT_NEAR(st.fastest_decay_rate, 1000.0, 1000.0 * kDifference);
  EXPECT_NEAR(st.slowest_decay_rate, 1.0, kDifference);
  EXPECT_NEAR(st.stiffness_ratio(), 1000.0, 1000.0 * 2 * kDifference);
  double imag = 0.0;
  for (const auto& l : st.eigenvalues) imag = std::max(imag, std::abs(l.imag()));
  EXPECT_NEAR(imag, std::sqrt(99.0), kDifference);
  // Undamped: the oscillator's modes do not decay and do not count.
  const TestSystem lossless(1.0, 100.0, 0.0, -1000.0);
  const LinearisedStiffness l = Stiffness(lossless.system(), lossless.initial(0.1, 1.0));
  EXPECT_NEAR(l.slowest_decay_rate, 1000.0, 1000.0 * kDifference);
}

TEST(CostAtError, InterpolatesLogLogBetweenTheBracketingRuns) {
  // Errors 1e-4 and 1e-8 at 100 and 10000 evaluations: 1e-6 is half way in
  // log-log, at 1000 (and the wall times likewise).
  const std::vector<WorkPrecisionPoint> sweep = {
      {true, 1e-4, 100.0, 0.01}, {false, 1e-6, 1.0, 1.0}, {true, 1e-8, 10000.0, 1.0}};
  const auto [rhs, wall] = CostAtError(sweep, 1e-6);
  EXPECT_NEAR(rhs, 1000.0, 1e-9);  // an incomplete run is left out
  EXPECT_NEAR(wall, 0.1, 1e-12);
  // Not bracketed: no number.
  EXPECT_TRUE(std::isnan(CostAtError(sweep, 1e-10).first));
  EXPECT_TRUE(std::isnan(CostAtError({}, 1e-6).second));
}

// The tolerance-proportionality verdict and its negative controls: an error
// that rises as the tolerance tightens (CVODE's 1e-6 on the shipped
// scenario), one beyond the constant, and a run that failed.
TEST(EvaluateProportionality, HoldsOnlyWhenTheErrorFallsWithTheToleranceWithinTheConstant) {
  const std::vector<double> tol = {1e-3, 1e-4, 1e-5, 1e-6};
  const auto sweep = [](std::vector<double> errors, int failed = -1) {
    std::vector<WorkPrecisionPoint> s;
    for (size_t k = 0; k < errors.size(); ++k) s.push_back({int(k) != failed, errors[k], 1.0, 1.0});
    return s;
  };
  const ProportionalityVerdict ok =
      EvaluateProportionality(sweep({3e-3, 3e-4, 2e-5, 3e-6}), tol, 30);
  EXPECT_EQ(ok.verdict, "holds");
  EXPECT_TRUE(std::isnan(ok.breaks_at));
  EXPECT_NEAR(ok.worst_ratio, 3.0, 1e-12);
  // The order of the runs does not matter: the verdict walks the tolerances downwards.
  EXPECT_EQ(EvaluateProportionality(sweep({3e-6, 2e-5, 3e-4, 3e-3}), {1e-6, 1e-5, 1e-4, 1e-3}, 30)
                .verdict,
            "holds");
  const ProportionalityVerdict rises =
      EvaluateProportionality(sweep({3e-3, 3e-4, 2.4e-5, 8.2e-5}), tol, 30);
  EXPECT_EQ(rises.verdict, "violated");
  EXPECT_EQ(rises.breaks_at, 1e-6);
  EXPECT_NE(rises.reason.find("not below the looser tolerance's"), std::string::npos);
  const ProportionalityVerdict loose =
      EvaluateProportionality(sweep({3e-3, 3e-4, 1e-4, 5e-5}), tol, 30);
  EXPECT_EQ(loose.verdict, "violated");
  EXPECT_EQ(loose.breaks_at, 1e-6);  // 10 times its tolerance at 1e-5 passes, 50 at 1e-6 not
  EXPECT_NEAR(loose.worst_ratio, 50.0, 1e-9);
  EXPECT_EQ(EvaluateProportionality(sweep({3e-3, 3e-4, 2e-5, 3e-6}, 2), tol, 30).breaks_at, 1e-5);
  EXPECT_EQ(EvaluateProportionality(sweep({3e-3}), {1e-3}, 30).verdict, "not_applicable");
}

// The reference-free estimate's verdict and its negative control: an
// estimate 20 times below the truth (an error the tighter run shares).
TEST(JudgeErrorEstimates, HoldsWithinTheFactorOnEveryRunThatHasAnEstimate) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto held = JudgeErrorEstimates({3e-3, 2.4e-5, 8.2e-5}, {3.1e-3, 9.4e-5, nan}, 10.0);
  EXPECT_EQ(held.first, "holds");
  EXPECT_NEAR(held.second, 9.4e-5 / 2.4e-5, 1e-9);
  EXPECT_EQ(JudgeErrorEstimates({4e-5, 4e-5}, {2e-6, 4e-5}, 10.0).first, "violated");
  EXPECT_EQ(JudgeErrorEstimates({4e-5}, {0.0}, 10.0).first, "violated");
  EXPECT_EQ(JudgeErrorEstimates({4e-5}, {nan}, 10.0).first, "not_applicable");
}

}  // namespace
}  // namespace mobman
