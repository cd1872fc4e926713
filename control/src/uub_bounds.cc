#include "mobman/control/uub_bounds.h"

#include <cmath>
#include <limits>
#include <sstream>

#include "mobman/model/robot_description.h"

namespace mobman {

namespace {
std::string Num4(double v) { return FormatNumber(v, 4); }
void Require(bool ok, const std::string& name, double v, const std::string& bound) {
  if (!ok) throw InputError("UUB constant " + name + " = " + Num4(v) + ", must be " + bound);
}
}  // namespace

UubBounds ComputeUubBounds(const UubConstants& c, double kd, double kz, double k) {
  Require(c.epsilon_n >= 0 && std::isfinite(c.epsilon_n), "epsilon_n", c.epsilon_n, ">= 0");
  Require(c.tau_dm >= 0 && std::isfinite(c.tau_dm), "tau_dm", c.tau_dm, ">= 0");
  Require(c.z_m > 0 && std::isfinite(c.z_m), "z_m", c.z_m, "> 0");
  Require(c.q_m > 0 && std::isfinite(c.q_m), "q_m", c.q_m, "> 0");
  Require(c.c_x > 0 && std::isfinite(c.c_x), "c_x", c.c_x, "> 0");
  Require(c.r_x > 0 && std::isfinite(c.r_x), "r_x", c.r_x, "> 0");
  Require(c.hidden > 0, "hidden", c.hidden, "> 0");
  Require(c.current_loop_torque >= 0, "current_loop_torque", c.current_loop_torque, ">= 0");
  Require(c.inertia_condition >= 1.0, "inertia_condition", c.inertia_condition, ">= 1");
  Require(kd > 0, "kd", kd, "> 0");
  Require(kz >= 0, "kz", kz, ">= 0");
  Require(k >= 0, "k (e-modification)", k, ">= 0");
  UubBounds b;
  // Lemma, eq. (35): ||w|| <= C_0 + C_1 ||Z~|| + C_2 ||Z~|| ||a|| with
  // C_0 = eps_N + tau_dM + c_3 Z_M (+ the current loop's torque error),
  // C_1 = c_6 Z_M, C_2 = c_7 Z_M; c_3 = sqrt(n_h) (|sigma~_i| <= 1),
  // c_6 = q_M / 2, c_7 = c_x / 2 (||sigma'|| <= 1/4, twice).
  b.c0 = c.epsilon_n + c.tau_dm + std::sqrt(static_cast<double>(c.hidden)) * c.z_m +
         c.current_loop_torque;
  b.c1 = 0.5 * c.q_m * c.z_m;
  b.c2 = 0.5 * c.c_x * c.z_m;
  const double inf = std::numeric_limits<double>::infinity();
  // Eq. (36) and its version with the inertia condition number.
  b.initial_ball = (c.r_x - c.q_m) / c.c_x;
  b.initial_ball_corrected = b.initial_ball / c.inertia_condition;
  if (k > 0) {
    // Completing the square in dL/dt <= -||a|| [K_D ||a|| + k (||Z~|| - s)^2 - C_0 - k s^2],
    // s = (k Z_M + C_1) / (2 k).
    const double s = (k * c.z_m + b.c1) / (2 * k);
    const double numerator = b.c0 + (k * c.z_m + b.c1) * (k * c.z_m + b.c1) / (4 * k);
    b.bound_a = numerator / kd;
    b.bound_z = s + std::sqrt(s * s + b.c0 / k);
    b.kd_min = b.initial_ball > 0 ? numerator / b.initial_ball : inf;  // eq. (37)
  } else {
    b.bound_a = inf;
    b.bound_z = inf;
    b.kd_min = inf;
    b.warnings.push_back("e-modification k = 0: the theorem gives no ultimate bound");
  }
  b.kd_sufficient = kd >= b.kd_min;
  b.kz_sufficient = kz >= b.c2;
  if (b.initial_ball <= 0) {
    b.warnings.push_back("r_x = " + Num4(c.r_x) + " <= q_M = " + Num4(c.q_m) +
                         ": the admissible initial-error ball (eq. 36) is empty");
  }
  if (!b.kd_sufficient && k > 0) {
    b.warnings.push_back("K_D = " + Num4(kd) + " < K_D,min = " + Num4(b.kd_min) +
                         " (eq. 37): the theorem does not guarantee that the ultimate bound "
                         "lies inside the approximation ball");
  }
  if (!b.kz_sufficient) {
    b.warnings.push_back("K_z = " + Num4(kz) + " < C_2 = " + Num4(b.c2) +
                         " (eq. 38): the robust term does not dominate the disturbance bound");
  }
  return b;
}

bool UubPremise::evaluable() const { return std::isfinite(required) && std::isfinite(actual); }

bool UubPremise::holds() const {
  if (!evaluable()) return false;
  return at_least ? actual >= required : actual <= required;
}

const char* ToString(UubVerdict v) {
  switch (v) {
    case UubVerdict::kHolds:
      return "holds";
    case UubVerdict::kViolated:
      return "violated";
    case UubVerdict::kNotApplicable:
      return "not_applicable";
    case UubVerdict::kInconclusive:
      return "inconclusive";
  }
  return "?";
}

bool InsideUubBounds(const UubTrialOutcome& t, double bound_a, double weight_bound) {
  const double bound = std::isnan(t.bound) ? bound_a : t.bound;
  return t.completed && t.ultimate_error <= bound &&
         (!std::isfinite(weight_bound) || t.ultimate_weight <= weight_bound);
}

double TightUltimateBound(double rate, double disturbance, double nu_start, double elapsed) {
  for (const auto& [v, name] : {std::pair{disturbance, "disturbance"},
                                std::pair{nu_start, "nu_start"}, std::pair{elapsed, "elapsed"}}) {
    if (!(v >= 0) || !std::isfinite(v))
      throw InputError(std::string("tight bound: ") + name + " = " + Num4(v) +
                       ", expected a finite number >= 0");
  }
  if (!(rate > 0)) return std::numeric_limits<double>::infinity();
  // Comparison lemma on d nu/dt <= -rate nu + ||w||_{M^-1} ([D12]).
  return nu_start * std::exp(-rate * elapsed) + disturbance / rate;
}

UubTheoremResult EvaluateUubTheorem(std::vector<UubPremise> premises,
                                    const std::vector<UubTrialOutcome>& trials, double bound_a,
                                    double weight_bound) {
  UubTheoremResult r;
  r.premises = std::move(premises);
  for (const UubPremise& p : r.premises) {
    if (p.holds()) continue;
    r.failed_premises.push_back(p.name + ": " + (p.evaluable() ? "" : "cannot be evaluated, ") +
                                "required " + (p.at_least ? ">= " : "<= ") + Num4(p.required) +
                                ", actual " + Num4(p.actual));
  }
  r.trials = int(trials.size());
  for (const UubTrialOutcome& t : trials) {
    if (!t.completed) {
      ++r.incomplete;
    } else if (InsideUubBounds(t, bound_a, weight_bound)) {
      ++r.inside;
    } else {
      ++r.outside;
    }
  }
  if (!r.failed_premises.empty()) {
    r.verdict = UubVerdict::kNotApplicable;
  } else if (r.outside > 0) {
    r.verdict = UubVerdict::kViolated;
  } else if (r.incomplete > 0 || r.trials == 0) {
    r.verdict = UubVerdict::kInconclusive;
  } else {
    r.verdict = UubVerdict::kHolds;
  }
  return r;
}

Eigen::VectorXd CurrentLoopMismatch(const std::vector<Motor>& true_motors,
                                    const std::vector<Motor>& nominal_motors,
                                    const Eigen::VectorXd& current,
                                    const Eigen::VectorXd& current_desired_rate,
                                    const Eigen::VectorXd& joint_speed) {
  const int n = static_cast<int>(joint_speed.size());
  Eigen::VectorXd f2(n);
  for (int k = 0; k < n; ++k) {
    const Motor& mt = true_motors[k];
    const Motor& mn = nominal_motors[k];
    f2[k] = (mt.resistance - mn.resistance) * current[k] +
            (mt.inductance - mn.inductance) * current_desired_rate[k] +
            (mt.gear_ratio * mt.back_emf_constant - mn.gear_ratio * mn.back_emf_constant) *
                joint_speed[k];
  }
  return f2;
}

Eigen::VectorXd ArmLumpedDisturbance(const Eigen::MatrixXd& M0, const Eigen::VectorXd& adot,
                                     const Eigen::VectorXd& c0a, double damping,
                                     const Eigen::VectorXd& a) {
  return M0 * adot + c0a + damping * a;
}

Eigen::VectorXd MennTarget(const Eigen::MatrixXd& M0, const Eigen::VectorXd& adot,
                           const Eigen::VectorXd& c0a, const Eigen::VectorXd& k1,
                           const Eigen::VectorXd& current, const Eigen::VectorXd& tau_dist,
                           const Eigen::VectorXd& f1_nominal) {
  const Eigen::Index n = adot.size();
  const Eigen::VectorXd f1 = M0 * adot + c0a + k1.cwiseProduct(current.head(n));
  const Eigen::VectorXd ff = f1_nominal.size() == n ? f1_nominal : Eigen::VectorXd::Zero(n);
  return f1 + tau_dist.head(n) - ff;
}

Eigen::Vector2d PlatformLumpedDisturbance(const Eigen::Matrix2d& Mv0, const Eigen::Vector2d& ev_dot,
                                          const Eigen::Vector2d& K, const Eigen::Vector2d& e_v) {
  return Mv0 * ev_dot + K.cwiseProduct(e_v);
}

}  // namespace mobman
