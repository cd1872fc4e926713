// Synthetic motion logs from the parametric model itself: every joint a sum
// of three sinusoids inside its range, torques tau = Y pi plus Gaussian noise.
// The truth is known exactly: for tests, benchmarks and examples.
#ifndef MOBMAN_IDENTIFICATION_SYNTHETIC_LOG_H_
#define MOBMAN_IDENTIFICATION_SYNTHETIC_LOG_H_

#include <cmath>
#include <cstdint>
#include <fstream>
#include <random>
#include <string>

#include "mobman/identification/motion_log.h"
#include "mobman/model/parametric_model.h"

namespace mobman {

/// `seconds` at `rate` Hz; sigma[j] is joint j's torque noise [N m]; with
/// only_first_joint the other joints rest at mid-range.
inline MotionLog SyntheticArmLog(const ArmStructure& arm, const Eigen::VectorXd& lower,
                                 const Eigen::VectorXd& upper, const Eigen::VectorXd& pi,
                                 double seconds, double rate, const Eigen::VectorXd& sigma,
                                 std::uint64_t seed, bool only_first_joint = false) {
  const int n = arm.n();
  const int rows = static_cast<int>(seconds * rate) + 1;
  MotionLog log;
  log.path = "synthetic";
  log.joints = arm.joint_names;
  log.t.resize(rows);
  log.q.resize(rows, n);
  log.dq.resize(rows, n);
  log.ddq.resize(rows, n);
  log.tau.resize(rows, n);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise;
  for (int k = 0; k < rows; ++k) {
    const double t = k / rate;
    log.t[k] = t;
    for (int j = 0; j < n; ++j) {
      const double mid = 0.5 * (lower[j] + upper[j]), amp = 0.2 * (upper[j] - lower[j]);
      double q = mid, qd = 0, qdd = 0;
      if (!only_first_joint || j == 0) {
        for (int h = 1; h <= 3; ++h) {
          const double w = 2 * M_PI * (0.2 * h + 0.07 * j), c = amp / (h * 1.5);
          q += c * std::sin(w * t + j);
          qd += c * w * std::cos(w * t + j);
          qdd -= c * w * w * std::sin(w * t + j);
        }
      }
      log.q(k, j) = q;
      log.dq(k, j) = qd;
      log.ddq(k, j) = qdd;
    }
    const Eigen::VectorXd tau = Regressor<double>(arm, Eigen::VectorXd(log.q.row(k).transpose()),
                                                  Eigen::VectorXd(log.dq.row(k).transpose()),
                                                  Eigen::VectorXd(log.ddq.row(k).transpose())) *
                                pi;
    for (int j = 0; j < n; ++j) log.tau(k, j) = tau[j] + sigma[j] * noise(rng);
  }
  return log;
}

/// Writes a torque log in the CSV format of docs/log-format.md.
inline void WriteTorqueLogCsv(const MotionLog& log, const std::string& path) {
  std::ofstream out(path);
  out.precision(17);
  out << "t";
  for (const char* p : {"q_", "dq_", "ddq_", "tau_"})
    for (const std::string& j : log.joints) out << "," << p << j;
  out << "\n";
  for (int k = 0; k < log.rows(); ++k) {
    out << log.t[k];
    for (const Eigen::MatrixXd* m : {&log.q, &log.dq, &log.ddq, &log.tau})
      for (int j = 0; j < m->cols(); ++j) out << "," << (*m)(k, j);
    out << "\n";
  }
}

}  // namespace mobman

#endif  // MOBMAN_IDENTIFICATION_SYNTHETIC_LOG_H_
