#include "mobman/identification/log_conditioning.h"

#include <algorithm>
#include <cmath>

namespace mobman {

void TorquesFromCurrents(MotionLog* log, const RobotDescription& robot,
                         const std::vector<double>& torque_constant) {
  log->tau.resize(log->rows(), static_cast<int>(log->joints.size()));
  for (size_t j = 0; j < log->joints.size(); ++j) {
    const Motor& m = robot.motorFor(log->joints[j]);
    log->tau.col(j) = m.gear_ratio * torque_constant[j] * log->current.col(j);
  }
}

std::vector<double> NominalTorqueConstants(const RobotDescription& robot,
                                           const std::vector<std::string>& joints) {
  std::vector<double> k;
  for (const std::string& j : joints) k.push_back(robot.motorFor(j).torque_constant);
  return k;
}

int EdgeRows(const MotionLog& log, double skip_s) {
  if (skip_s < 0) skip_s = (log.dq_derived || log.ddq_derived) ? 0.2 : 0.0;
  int k = 0;
  while (k < log.rows() && log.t[k] - log.t[0] < skip_s) ++k;
  return k;
}

MotionLog SelectRows(const MotionLog& log, const std::vector<int>& rows) {
  MotionLog out = log;
  auto pick = [&](const Eigen::MatrixXd& m) {
    if (m.rows() != log.rows()) return m;
    Eigen::MatrixXd r(rows.size(), m.cols());
    for (size_t k = 0; k < rows.size(); ++k) r.row(k) = m.row(rows[k]);
    return r;
  };
  out.t.resize(rows.size());
  for (size_t k = 0; k < rows.size(); ++k) out.t[k] = log.t[rows[k]];
  out.q = pick(log.q);
  out.dq = pick(log.dq);
  out.ddq = pick(log.ddq);
  out.tau = pick(log.tau);
  out.current = pick(log.current);
  out.voltage = pick(log.voltage);
  return out;
}

double MedianStep(const MotionLog& log) {
  std::vector<double> h(log.rows() - 1);
  for (int k = 0; k + 1 < log.rows(); ++k) h[k] = log.t[k + 1] - log.t[k];
  std::nth_element(h.begin(), h.begin() + h.size() / 2, h.end());
  return h[h.size() / 2];
}

double DetectPeriod(const MotionLog& log) {
  const double T = log.t[log.rows() - 1] - log.t[0];
  const double h = 0.02;
  const int m = static_cast<int>(T / h);
  if (m < 100) return 0.0;
  const int n = static_cast<int>(log.joints.size());
  Eigen::MatrixXd q(m, n);
  int k = 0;
  for (int i = 0; i < m; ++i) {
    const double t = log.t[0] + i * h;
    while (k + 1 < log.rows() - 1 && log.t[k + 1] <= t) ++k;
    const double w = std::clamp((t - log.t[k]) / (log.t[k + 1] - log.t[k]), 0.0, 1.0);
    q.row(i) = (1 - w) * log.q.row(k) + w * log.q.row(k + 1);
  }
  for (int j = 0; j < n; ++j) q.col(j).array() -= q.col(j).mean();
  for (int lag = static_cast<int>(1.0 / h); lag <= m / 2; ++lag) {
    bool all = true, any = false;
    for (int j = 0; j < n && all; ++j) {
      const auto a = q.col(j).head(m - lag), b = q.col(j).tail(m - lag);
      const double den = std::sqrt(a.squaredNorm() * b.squaredNorm());
      if (den < 1e-12) continue;  // a joint at rest
      any = true;
      all = a.dot(b) / den > 0.99;
    }
    if (all && any) return lag * h;
  }
  return 0.0;
}

}  // namespace mobman
