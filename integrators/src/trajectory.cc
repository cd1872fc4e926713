#include "mobman/integrators/trajectory.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace mobman {

Trajectory SampleTrajectory(const Plant& plant, const SimTK::State& initial,
                            const IntegratorOptions& options, double duration, double dt) {
  Trajectory tr;
  auto record = [&](const SimTK::State& s) {
    tr.t.push_back(s.getTime());
    tr.q.push_back(plant.configuration(s));
    tr.nu.push_back(plant.speeds(s));
    tr.current.push_back(plant.currents(s));
    tr.constraint_error.push_back(plant.constraintError(s));
  };
  std::unique_ptr<Integrator> integ = MakeIntegrator(plant.system(), options);
  const auto t0 = std::chrono::steady_clock::now();
  double wall_outside = 0.0;  // sampling cost, excluded from wall_s
  integ->initialize(initial);
  auto sample = [&](const SimTK::State& s) {
    const auto a = std::chrono::steady_clock::now();
    record(s);
    wall_outside += std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
  };
  sample(integ->state());
  const int n = static_cast<int>(std::lround(duration / dt));
  tr.complete = true;
  for (int k = 1; k <= n; ++k) {
    const StepResult r = integ->stepTo(k == n ? duration : k * dt, true);
    tr.end_time = r.time;
    if (!r.ok) {
      tr.complete = false;
      tr.failure = r.message;
      break;
    }
    sample(integ->state());
  }
  tr.wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() - wall_outside;
  tr.statistics = integ->statistics();
  return tr;
}

std::vector<ErrorSample> TrajectoryErrorHistory(const Trajectory& a, const Trajectory& ref) {
  double mag_q = 0.0, mag_nu = 0.0, mag_i = 0.0;
  for (size_t k = 0; k < ref.t.size(); ++k) {
    mag_q = std::max(mag_q, ref.q[k].cwiseAbs().maxCoeff());
    mag_nu = std::max(mag_nu, ref.nu[k].cwiseAbs().maxCoeff());
    mag_i = std::max(mag_i, ref.current[k].cwiseAbs().maxCoeff());
  }
  auto rel = [](double err, double mag) { return mag > 0 ? err / mag : err; };
  std::vector<ErrorSample> history;
  const size_t n = std::min(a.t.size(), ref.t.size());
  for (size_t k = 0; k < n; ++k) {
    if (std::abs(a.t[k] - ref.t[k]) > 1e-9 * std::max(1.0, std::abs(ref.t[k]))) break;
    ErrorSample e;
    e.t = ref.t[k];
    e.q = (a.q[k] - ref.q[k]).cwiseAbs().maxCoeff();
    e.nu = (a.nu[k] - ref.nu[k]).cwiseAbs().maxCoeff();
    e.current = (a.current[k] - ref.current[k]).cwiseAbs().maxCoeff();
    e.constraint = a.constraint_error[k];
    e.relative = std::max({rel(e.q, mag_q), rel(e.nu, mag_nu), rel(e.current, mag_i)});
    history.push_back(e);
  }
  return history;
}

TrajectoryError CompareTrajectories(const Trajectory& a, const Trajectory& ref) {
  TrajectoryError e;
  for (const ErrorSample& s : TrajectoryErrorHistory(a, ref)) {
    e.q = std::max(e.q, s.q);
    e.nu = std::max(e.nu, s.nu);
    e.current = std::max(e.current, s.current);
    e.constraint = std::max(e.constraint, s.constraint);
    e.relative = std::max(e.relative, s.relative);
    ++e.samples;
  }
  if (e.samples == 0 || !std::isfinite(e.relative)) {
    e.relative = std::numeric_limits<double>::quiet_NaN();
  }
  return e;
}

}  // namespace mobman
