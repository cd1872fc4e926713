#include "mobman/integrators/trajectory.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace mobman {

EventLocation PlantEventLocation(const Plant& plant) {
  EventLocation e;
  const std::vector<SwitchingFunction> functions = plant.switchingFunctions();
  e.count = static_cast<int>(functions.size());
  for (const SwitchingFunction& f : functions) e.restart.push_back(f.kink ? 1 : 0);
  e.evaluate = [&plant](const SimTK::State& s, double* g) {
    plant.evaluateSwitchingFunctions(s, g);
  };
  e.applies = [&plant](const SimTK::State& s, int i) {
    return plant.switchingFunctionApplies(s, i);
  };
  return e;
}

Trajectory SampleTrajectory(const Plant& plant, const SimTK::State& initial,
                            const IntegratorOptions& options, double duration, double dt,
                            bool locate_events) {
  Trajectory tr;
  auto record = [&](const SimTK::State& s) {
    tr.t.push_back(s.getTime());
    tr.q.push_back(plant.configuration(s));
    tr.nu.push_back(plant.speeds(s));
    tr.current.push_back(plant.currents(s));
    tr.constraint_error.push_back(plant.constraintError(s));
  };
  std::unique_ptr<Integrator> integ = MakeIntegrator(plant.system(), options);
  if (locate_events) tr.events_located = integ->setEventLocation(PlantEventLocation(plant));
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
  tr.events = integ->events();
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

EventAgreement CompareEvents(const std::vector<LocatedEvent>& run,
                             const std::vector<LocatedEvent>& reference, double window) {
  EventAgreement a;
  a.reference = static_cast<int>(reference.size());
  std::vector<char> used(run.size(), 0);
  for (const LocatedEvent& r : reference) {
    size_t best = run.size();
    for (size_t i = 0; i < run.size(); ++i) {
      if (used[i] || run[i].index != r.index || run[i].direction != r.direction) continue;
      const double dt = std::abs(run[i].t - r.t);
      if (dt <= window && (best == run.size() || dt < std::abs(run[best].t - r.t))) best = i;
    }
    if (best == run.size()) continue;
    used[best] = 1;
    ++a.matched;
    a.max_time_error = std::max(a.max_time_error, std::abs(run[best].t - r.t));
  }
  a.extra = static_cast<int>(std::count(used.begin(), used.end(), 0));
  return a;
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
