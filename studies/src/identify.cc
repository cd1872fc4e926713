// `mobman identify`: base parameters of an arm from a motion log, by Ceres
// (robust loss, covariance, optionally physically consistent) side by side
// with the linear least-squares baseline (OLS, WLS), motor electrics when
// the log has voltages, written as an identified model file the controllers
// read (LoadNominalArmModel). docs/identification.md.
#include "identify.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <tuple>

#include "commands.h"
#include "mobman/identification/base_parameters.h"
#include "mobman/identification/ceres_estimate.h"
#include "mobman/identification/friction_model.h"
#include "mobman/identification/least_squares.h"
#include "mobman/identification/motion_log.h"
#include "mobman/identification/motor_electrics.h"
#include "mobman/model/input_limits.h"
#include "mobman/model/parametric_model.h"
#include "output.h"

namespace mobman {

void IdentifyOptions::Validate() const {
  if (torque_constant != "nominal" && torque_constant != "back-emf")
    throw InputError("--torque-constant '" + torque_constant + "': expected nominal or back-emf");
  if (method != "ols" && method != "wls" && method != "ceres")
    throw InputError("--method '" + method + "': expected ceres, wls or ols");
  if (consistent && method != "ceres")
    throw InputError("--consistent needs --method ceres (it is a Ceres estimate)");
  ParseRobustLoss(loss, "--loss");
  CeresOptions co;
  co.loss_scale = loss_scale;
  co.Validate();
  ConsistentOptions cons;
  cons.prior_weight = prior_weight;
  cons.Validate();
  LogOptions lo;
  lo.derivative_cutoff_hz = cutoff_hz;
  lo.Validate();
}

namespace {

struct IdentifyArgs {
  RobotFiles files;
  std::string log, validate, out;
  IdentifyOptions options;
  std::vector<double> window;
  bool force = false;
};

// Torques of a current log from the actuation file's N K_T.
// Torques of a current log, N K_T i, with K_T per joint (motor side).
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

int SkipRows(const MotionLog& log, double skip_s) {
  if (skip_s < 0) skip_s = (log.dq_derived || log.ddq_derived) ? 0.2 : 0.0;
  int k = 0;
  while (k < log.rows() && log.t[k] - log.t[0] < skip_s) ++k;
  return k;
}

// The rows of a log (all signals).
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

// Period of a periodic excitation: the smallest lag (>= 1 s, <= half the
// log) at which every moving joint's angle correlates with itself by more
// than 0.99, on the log resampled at 50 Hz; 0 if none.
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

}  // namespace

IdentifyResult IdentifyToFile(const RobotDescription& robot, const std::string& log_path,
                              const std::string& validate_path, const IdentifyOptions& options,
                              const std::string& out, std::ostream& report) {
  const std::vector<std::string> joints = BuildArmStructure(robot).joint_names;
  const LogReader read_log = [&](const LogOptions& lo, int min_rows) {
    return ReadMotionLog(log_path, joints, lo, min_rows);
  };
  const LogReader read_validation = [&](const LogOptions& lo, int min_rows) {
    return ReadMotionLog(validate_path, joints, lo, min_rows);
  };
  std::string model;
  IdentifyResult result = IdentifyLog(robot, log_path, read_log, validate_path, read_validation,
                                      options, &model, report);
  AtomicFile file(out);
  file.stream() << model;
  file.commit();
  report << "\n" << out << std::endl;
  return result;
}

IdentifyResult IdentifyLog(const RobotDescription& robot, const std::string& log_path,
                           const LogReader& read_log, const std::string& validate_path,
                           const LogReader& read_validation, const IdentifyOptions& a,
                           std::string* model_text, std::ostream& report) {
  a.Validate();
  CeresOptions co;
  co.loss = ParseRobustLoss(a.loss, "--loss");
  co.loss_scale = a.loss_scale;
  ConsistentOptions cons;
  cons.prior_weight = a.prior_weight;
  LogOptions lo;
  lo.derivative_cutoff_hz = a.cutoff_hz;
  using Clock = std::chrono::steady_clock;
  const Clock::time_point t_start = Clock::now();
  auto since = [](Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
  };
  IdentifyResult result;
  const ArmStructure arm = BuildArmStructure(robot);
  const int n = arm.n();
  const FrictionModel friction = ParseFrictionModel(a.friction, arm.joint_names, "--friction");
  co.coulomb_smoothing_speed = arm.coulomb_smoothing_speed;
  const BaseParameters base =
      WithFriction(ComputeBaseParameters(arm, arm.q_lower, arm.q_upper), arm, friction);
  const int min_rows = (base.rank + n - 1) / n + 1;
  MotionLog log = read_log(lo, min_rows);
  result.seconds_read = since(t_start);
  // A joint that does not move leaves its friction (and what it carries)
  // unidentifiable: say which, before any estimate.
  for (int j = 0; j < n; ++j) {
    const double top = log.dq.col(j).cwiseAbs().maxCoeff();
    if (!(top > 1e-3)) {
      throw InputError("log '" + log_path + "', joint '" + arm.joint_names[j] +
                       "': does not move (|qdot| at most " + FormatNumber(top, 3) +
                       " rad/s): its friction cannot be identified; excite it, or make it a "
                       "fixed joint in the URDF");
    }
  }
  if (log.rows() > limits::kMaxIdentificationSamples) {
    throw InputError("log '" + log_path + "': " + std::to_string(log.rows()) +
                     " samples, more than the identification's limit of " +
                     std::to_string(limits::kMaxIdentificationSamples) +
                     " (its memory grows by about 15 KiB per sample: "
                     "docs/reliability.md#input-limits); downsample the log");
  }
  std::string torque_source = "tau columns";
  std::vector<MotorElectricsEstimate> electrics;
  std::vector<double> torque_constant = robot.has_motors
                                            ? NominalTorqueConstants(robot, arm.joint_names)
                                            : std::vector<double>(n, 1.0);
  bool kt_identified = false;
  if (log.effort == EffortKind::kCurrent && !robot.has_motors) {
    throw InputError("log '" + log_path +
                     "': has armature currents (i_<joint>); turning them into torques needs the "
                     "motors' N K_T: give --actuation with a motors section");
  }
  if (log.effort == EffortKind::kCurrent) {
    if (log.voltage.size() > 0) {
      std::vector<double> N;
      for (const std::string& j : arm.joint_names) N.push_back(robot.motorFor(j).gear_ratio);
      electrics = EstimateMotorElectrics(log, N, lo, SkipRows(log, a.skip_s));
    }
    if (a.torque_constant == "back-emf") {
      // K_T = K_e of the ideal DC machine in SI units (its power balance):
      // motion alone cannot fix K_T, the torques of every joint scale with it.
      if (electrics.empty()) {
        throw InputError("log '" + log_path +
                         "': --torque-constant back-emf needs armature voltages (u_<joint> "
                         "columns) to identify K_e");
      }
      for (int j = 0; j < n; ++j) {
        const MotorElectricsEstimate& e = electrics[j];
        if (!(e.back_emf_constant > 3.0 * e.back_emf_constant_sd && e.back_emf_constant > 0)) {
          throw InputError("log '" + log_path + "', joint '" + e.joint +
                           "': K_e = " + FormatNumber(e.back_emf_constant) + " +- " +
                           FormatNumber(e.back_emf_constant_sd, 2) +
                           " is not determined; --torque-constant back-emf cannot use it");
        }
        torque_constant[j] = e.back_emf_constant;
      }
      kt_identified = true;
      torque_source = "currents times N K_T with K_T = the identified K_e (ideal DC motor)";
    } else {
      torque_source = "currents times the actuation file's N K_T (torque constants not identified)";
    }
    TorquesFromCurrents(&log, robot, torque_constant);
  } else if (a.torque_constant == "back-emf") {
    throw InputError("log '" + log_path +
                     "': --torque-constant back-emf needs a current log (i_<joint>, u_<joint>)");
  }
  // The URDF's effort limits: a torque beyond one is a saturated drive or a
  // mis-scaled log (a wrong unit, torque constant or gear ratio).
  for (int j = 0; j < n; ++j) {
    const double limit = robot.joint(arm.joint_names[j]).effort_limit;
    const double top = log.tau.col(j).cwiseAbs().maxCoeff();
    if (limit > 0 && top > limit) {
      result.warnings.push_back("joint '" + arm.joint_names[j] + "': |tau| reaches " +
                                FormatNumber(top, 4) + " N m, beyond the URDF's effort limit " +
                                FormatNumber(limit, 4) +
                                " N m: a saturated drive or a mis-scaled log (unit, torque "
                                "constant, gear ratio)?");
    }
  }
  const Clock::time_point t_regression = Clock::now();
  // Parallel filtering and decimation: the torques low-passed with the
  // derivatives' zero-phase filter, then every K-th sample.
  const double step = MedianStep(log);
  result.decimation =
      a.decimate > 0 ? a.decimate
                     : std::max(1, static_cast<int>(std::floor(1.0 / (step * 2.0 * a.cutoff_hz))));
  if (result.decimation > 1) {
    for (int j = 0; j < n; ++j) log.tau.col(j) = ZeroPhaseLowPass(log.t, log.tau.col(j), lo);
  }
  result.detected_period = DetectPeriod(log);
  const int skip = SkipRows(log, a.skip_s);
  // Training rows: inside the skips, outside the held-out window, every K-th.
  std::vector<int> train_rows, held_rows;
  for (int k = skip; k < log.rows() - skip; ++k) {
    const bool held = a.hasWindow() && log.t[k] >= a.window_t0 && log.t[k] <= a.window_t1;
    if ((k - skip) % result.decimation != 0) continue;
    (held ? held_rows : train_rows).push_back(k);
  }
  if (a.hasWindow()) {
    if (held_rows.size() < 2) {
      throw InputError("--validate-window " + FormatNumber(a.window_t0) + " " +
                       FormatNumber(a.window_t1) + ": holds " + std::to_string(held_rows.size()) +
                       " samples of log '" + log_path + "' (t from " + FormatNumber(log.t[0]) +
                       " to " + FormatNumber(log.t[log.rows() - 1]) + " s)");
    }
    if (!validate_path.empty()) {
      throw InputError("--validate-window and --validate: give one validation set");
    }
    const double len = a.window_t1 - a.window_t0;
    if (result.detected_period > 0 && len < result.detected_period) {
      result.warnings.push_back(
          "the held-out window (" + FormatNumber(len, 3) + " s) is shorter than one period (" +
          FormatNumber(result.detected_period, 3) +
          " s) of the log's periodic excitation: the training part repeats it, so the "
          "validation tests memory, not physics; hold out at least a period, or validate on "
          "another trajectory");
    }
  }
  const MotionLog train = SelectRows(log, train_rows);
  const Regression data = StackRegression(arm, base, train, 0);
  result.seconds_regression = since(t_regression);
  const Clock::time_point t_estimation = Clock::now();
  const LinearEstimate ols = EstimateLeastSquares(data, base, false, log_path);
  const LinearEstimate wls = EstimateLeastSquares(data, base, true, log_path);
  const CeresEstimate unconstrained = EstimateCeres(data, base, co, log_path, &ols);
  const CeresEstimate ceres =
      a.consistent ? EstimateConsistent(arm, base, data, unconstrained,
                                        StandardParameters(robot, arm), cons, log_path)
                   : unconstrained;
  struct Chosen {
    Eigen::VectorXd theta, std_dev, residual_rms;
    double condition_number;
  };
  const Chosen chosen =
      a.method == "ceres"
          ? Chosen{ceres.theta, ceres.std_dev, ceres.residual_rms, ceres.condition_number}
      : a.method == "wls" ? Chosen{wls.theta, wls.std_dev, wls.residual_rms, wls.condition_number}
                          : Chosen{ols.theta, ols.std_dev, ols.residual_rms, ols.condition_number};
  // Torque prediction RMS per joint on the validation log, every method.
  result.seconds_estimation = since(t_estimation);
  std::map<std::string, Eigen::VectorXd> validation;
  Regression vd;
  if (!validate_path.empty() || a.hasWindow()) {
    if (a.hasWindow()) {
      vd = StackRegression(arm, base, SelectRows(log, held_rows), 0);
    } else {
      MotionLog v = read_validation(lo, 2);
      if (v.effort == EffortKind::kCurrent) TorquesFromCurrents(&v, robot, torque_constant);
      vd = StackRegression(arm, base, v, SkipRows(v, a.skip_s));
    }
    auto rms = [&](const Eigen::VectorXd& theta, const Eigen::VectorXd& sigmoid) {
      // The linear estimates use the tanh shape on sigmoid joints.
      return JointRms(vd.tau - (sigmoid.size() ? vd.Predict(theta, sigmoid) : vd.Y * theta), n);
    };
    const Eigen::VectorXd chosen_sigmoid = a.method == "ceres" ? ceres.sigmoid : Eigen::VectorXd();
    validation["chosen"] = rms(chosen.theta, chosen_sigmoid);
    validation["ceres"] = rms(ceres.theta, ceres.sigmoid);
    validation["wls"] = rms(wls.theta, Eigen::VectorXd());
    validation["ols"] = rms(ols.theta, Eigen::VectorXd());
    result.validation_rms_unconstrained = rms(unconstrained.theta, unconstrained.sigmoid);
    if (a.consistent) result.validation_rms_consistent = validation["ceres"];
    result.validation_torque_rms = JointRms(vd.tau, n);
    // Measured against predicted, for the figure.
    const Eigen::VectorXd pred = chosen_sigmoid.size() ? vd.Predict(chosen.theta, chosen_sigmoid)
                                                       : Eigen::VectorXd(vd.Y * chosen.theta);
    result.validation_measured = vd.tau;
    result.validation_predicted = pred;
  }
  // Standard parameters: the consistent mode's own; otherwise dynamically
  // equivalent to the base ones: theta at the base set, zero elsewhere
  // (Y pi = Y_I theta for every motion), not a physical body.
  const int n13 = arm.numParameters();
  Eigen::VectorXd pi = Eigen::VectorXd::Zero(n13);
  if (a.consistent) {
    pi = ceres.standard.head(n13);
  } else {
    for (int k = 0; k < base.rank; ++k)
      if (base.independent[k] < n13) pi[base.independent[k]] = chosen.theta[k];
  }
  // A sigmoid joint's Coulomb column holds f1 in the Ceres estimate; the
  // model's tanh term closest to it has amplitude f1 / 2 (friction_model.h).
  if (a.method == "ceres") {
    for (int j = 0; j < n; ++j)
      if (base.sigmoid_column[j] >= 0) pi[12 * n + j] *= 0.5;
  }
  // The friction of each joint as the model states it, with standard
  // deviations (of the chosen estimate; the consistent mode's are the
  // unconstrained one's).
  auto base_index = [&](int standard_index) {
    for (int k = 0; k < base.rank; ++k)
      if (base.independent[k] == standard_index) return k;
    return -1;
  };
  struct FrictionRow {
    std::vector<std::pair<std::string, std::pair<double, double>>> values;
  };
  std::vector<FrictionRow> friction_rows(n);
  {
    int constant = 0, sig = 0;
    for (int j = 0; j < n; ++j) {
      const JointFriction& f = friction.joints[j];
      FrictionRow& row = friction_rows[j];
      auto add = [&](const std::string& name, int k, double scale) {
        if (k < 0) return;
        row.values.push_back(
            {name, {scale * chosen.theta[k], std::abs(scale) * chosen.std_dev[k]}});
      };
      add("fv", base_index(11 * n + j), 1.0);
      const int kc = base_index(12 * n + j);
      const bool sigmoid_fit = f.sigmoid && a.method == "ceres";
      if (sigmoid_fit) {
        add("f1", kc, 1.0);
        const Eigen::VectorXd& sp = ceres.sigmoid;
        const Eigen::VectorXd& ss = ceres.sigmoid_std_dev;
        row.values.push_back({"f2", {sp[2 * sig], ss[2 * sig]}});
        row.values.push_back({"f3", {sp[2 * sig + 1], ss[2 * sig + 1]}});
      } else {
        add("fc", kc, 1.0);
      }
      if (f.sigmoid) ++sig;
      if (f.constantColumn()) {
        const int kk = base_index(n13 + constant);
        ++constant;
        if (f.asymmetric && kc >= 0 && kk >= 0) {
          // fc+- = fc +- dfc; their variance from the covariance of both.
          const Eigen::MatrixXd& C = a.method == "ceres" ? ceres.covariance
                                     : a.method == "wls" ? Eigen::MatrixXd()
                                                         : Eigen::MatrixXd();
          const double v1 = chosen.std_dev[kc] * chosen.std_dev[kc];
          const double v2 = chosen.std_dev[kk] * chosen.std_dev[kk];
          const double c12 = C.size() ? C(kc, kk) : 0.0;
          row.values.push_back(
              {"fc_positive",
               {chosen.theta[kc] + chosen.theta[kk], std::sqrt(std::max(0.0, v1 + v2 + 2 * c12))}});
          row.values.push_back(
              {"fc_negative",
               {chosen.theta[kc] - chosen.theta[kk], std::sqrt(std::max(0.0, v1 + v2 - 2 * c12))}});
        } else {
          add("tau0", kk, 1.0);
        }
      }
    }
  }

  YAML::Emitter y;
  y.SetDoublePrecision(17);
  y << YAML::BeginMap;
  y << YAML::Key << "robot" << YAML::Value << robot.urdf_path;
  y << YAML::Key << "log" << YAML::Value << log_path;
  y << YAML::Key << "method" << YAML::Value << (a.consistent ? "ceres-consistent" : a.method);
  y << YAML::Key << "physically_consistent" << YAML::Value << a.consistent;
  y << YAML::Key << "torques" << YAML::Value << torque_source;
  y << YAML::Key << "samples_used" << YAML::Value << train.rows();
  y << YAML::Key << "joints" << YAML::Value << YAML::Flow << arm.joint_names;
  y << YAML::Key << "rank" << YAML::Value << base.rank;
  y << YAML::Key << "condition_number" << YAML::Value << chosen.condition_number;
  y << YAML::Key << "base_parameters" << YAML::Value << YAML::BeginSeq;
  for (int k = 0; k < base.rank; ++k) {
    y << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << base.names[k]
      << YAML::Key << "value" << YAML::Value << chosen.theta[k] << YAML::Key << "std_dev"
      << YAML::Value << chosen.std_dev[k] << YAML::Key << "ceres" << YAML::Value << ceres.theta[k]
      << YAML::Key << "wls" << YAML::Value << wls.theta[k] << YAML::Key << "wls_std_dev"
      << YAML::Value << wls.std_dev[k] << YAML::Key << "ols" << YAML::Value << ols.theta[k]
      << YAML::EndMap;
  }
  y << YAML::EndSeq;
  std::vector<std::string> unidentifiable;
  const std::vector<std::string> names = arm.parameterNames();
  for (int k : base.unidentifiable) unidentifiable.push_back(names[k]);
  y << YAML::Key << "unidentifiable" << YAML::Value << YAML::Flow << unidentifiable;
  auto vec = [](const Eigen::VectorXd& v) {
    return std::vector<double>(v.data(), v.data() + v.size());
  };
  y << YAML::Key << "residual_rms" << YAML::Value << YAML::Flow << vec(chosen.residual_rms);
  y << YAML::Key << "residual_rms_ceres" << YAML::Value << YAML::Flow << vec(ceres.residual_rms);
  y << YAML::Key << "residual_rms_wls" << YAML::Value << YAML::Flow << vec(wls.residual_rms);
  y << YAML::Key << "residual_rms_ols" << YAML::Value << YAML::Flow << vec(ols.residual_rms);
  y << YAML::Key << "ceres" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "loss" << YAML::Value << a.loss << YAML::Key << "loss_scale" << YAML::Value
    << a.loss_scale << YAML::Key << "joint_sigma" << YAML::Value << YAML::Flow
    << vec(unconstrained.joint_sigma) << YAML::Key << "outliers" << YAML::Value
    << unconstrained.outliers << YAML::Key << "iterations" << YAML::Value
    << unconstrained.iterations << YAML::Key << "termination" << YAML::Value
    << unconstrained.termination;
  if (a.consistent) {
    y << YAML::Key << "consistent_iterations" << YAML::Value << ceres.iterations << YAML::Key
      << "consistent_termination" << YAML::Value << ceres.termination << YAML::Key << "prior_weight"
      << YAML::Value << a.prior_weight;
  }
  y << YAML::EndMap;
  for (const auto& [name, v] : validation) {
    y << YAML::Key << (name == "chosen" ? std::string("validation_rms") : "validation_rms_" + name)
      << YAML::Value << YAML::Flow << vec(v);
  }
  y << YAML::Key << "standard_parameters" << YAML::Value << YAML::Flow << vec(pi);
  y << YAML::Key << "friction" << YAML::Value << YAML::BeginMap;
  for (int j = 0; j < n; ++j) {
    y << YAML::Key << arm.joint_names[j] << YAML::Value << YAML::Flow << YAML::BeginMap;
    y << YAML::Key << "model" << YAML::Value << friction.joints[j].name();
    for (const auto& [name, v] : friction_rows[j].values) {
      y << YAML::Key << name << YAML::Value << v.first << YAML::Key << name + "_sd" << YAML::Value
        << v.second;
    }
    y << YAML::EndMap;
  }
  y << YAML::EndMap;
  if (!validation.empty() && a.consistent) {
    y << YAML::Key << "validation_rms_unconstrained" << YAML::Value << YAML::Flow
      << vec(result.validation_rms_unconstrained);
  }
  if (!validation.empty()) {
    y << YAML::Key << "validation_torque_rms" << YAML::Value << YAML::Flow
      << vec(result.validation_torque_rms);
    y << YAML::Key << "validation_relative_rms" << YAML::Value << YAML::Flow
      << vec(validation["chosen"].cwiseQuotient(result.validation_torque_rms));
  }
  y << YAML::Key << "decimation" << YAML::Value << result.decimation;
  if (a.hasWindow()) {
    y << YAML::Key << "validate_window" << YAML::Value << YAML::Flow
      << std::vector<double>{a.window_t0, a.window_t1};
  }
  // Motor constants the controllers may use: those the log determines,
  // value > 3 standard deviations (so also > 0). The others (typically L:
  // eq. 4's L dI/dt is small below the filter's cut-off) are reported apart
  // and the controllers keep the actuation file's nominal values for them.
  auto significant = [](double v, double sd) { return v > 3.0 * sd && v > 0.0; };
  auto motors = [&](const char* key, bool used) {
    bool any = false;
    for (const MotorElectricsEstimate& e : electrics) {
      for (const auto& [v, sd] :
           {std::pair{e.resistance, e.resistance_sd}, std::pair{e.inductance, e.inductance_sd},
            std::pair{e.back_emf_constant, e.back_emf_constant_sd}})
        any |= significant(v, sd) == used;
    }
    if (!any) return;
    y << YAML::Key << key << YAML::Value << YAML::BeginMap;
    for (const MotorElectricsEstimate& e : electrics) {
      const std::tuple<const char*, double, double> fields[] = {
          {"resistance", e.resistance, e.resistance_sd},
          {"inductance", e.inductance, e.inductance_sd},
          {"back_emf_constant", e.back_emf_constant, e.back_emf_constant_sd}};
      bool open = false;
      for (const auto& [name, v, sd] : fields) {
        if (significant(v, sd) != used) continue;
        if (!open) {
          y << YAML::Key << e.joint << YAML::Value << YAML::Flow << YAML::BeginMap;
          open = true;
        }
        y << YAML::Key << name << YAML::Value << v << YAML::Key << std::string(name) + "_sd"
          << YAML::Value << sd;
      }
      if (open && used && kt_identified) {
        y << YAML::Key << "torque_constant" << YAML::Value << e.back_emf_constant;
      }
      if (open) y << YAML::Key << "residual_rms" << YAML::Value << e.residual_rms << YAML::EndMap;
    }
    y << YAML::EndMap;
  };
  motors("motors", true);
  motors("motors_not_used", false);
  y << YAML::EndMap;
  *model_text =
      std::string("# mobman identified arm model (docs/identification.md)\n") + y.c_str() + "\n";

  report << "mobman identify: " << log_path << ": " << log.rows() << " samples, " << skip
         << " left out at each end; " << base.rank << " base parameters of " << arm.numParameters()
         << " (" << unidentifiable.size() << " parameters enter none); condition number "
         << FormatNumber(chosen.condition_number) << "\n  Ceres (" << a.loss << " loss, scale "
         << FormatNumber(a.loss_scale) << " sigma): " << unconstrained.iterations << " iterations, "
         << unconstrained.outliers << " equations beyond the loss scale";
  if (a.consistent) {
    report << "\n  physically consistent mode: " << ceres.iterations << " iterations, "
           << ceres.termination;
  }
  report << "\n  torque residual RMS per joint [N m]:";
  const std::pair<const char*, const Eigen::VectorXd*> rms[] = {
      {a.consistent ? "ceres-consistent" : "ceres", &ceres.residual_rms},
      {"wls", &wls.residual_rms},
      {"ols", &ols.residual_rms}};
  for (const auto& [name, v] : rms) {
    report << "\n    " << name << ":";
    for (int j = 0; j < n; ++j) report << " " << FormatNumber((*v)[j]);
  }
  if (!validation.empty()) {
    report << "\n  validation torque RMS per joint [N m] ("
           << (a.hasWindow() ? "window " + FormatNumber(a.window_t0) + "-" +
                                   FormatNumber(a.window_t1) + " s of the log"
                             : validate_path)
           << "):";
    for (const char* name : {"ceres", "wls", "ols"}) {
      report << "\n    " << name << ":";
      for (int j = 0; j < n; ++j) report << " " << FormatNumber(validation[name][j]);
    }
  }
  for (const MotorElectricsEstimate& e : electrics) {
    report << "\n  motor " << e.joint << ":";
    const std::tuple<const char*, double, double, const char*> fields[] = {
        {"r", e.resistance, e.resistance_sd, "Ohm"},
        {"L", e.inductance, e.inductance_sd, "H"},
        {"K_e", e.back_emf_constant, e.back_emf_constant_sd, "V s/rad"}};
    for (const auto& [name, v, sd, unit] : fields) {
      report << " " << name << " = " << FormatNumber(v) << " +- " << FormatNumber(sd, 2) << " "
             << unit << (significant(v, sd) ? "" : " (not determined: nominal kept)")
             << (name[0] == 'K' ? "" : ",");
    }
  }
  report << "\n  friction:";
  for (int j = 0; j < n; ++j) {
    report << "\n    " << arm.joint_names[j] << " (" << friction.joints[j].name() << "):";
    for (const auto& [name, v] : friction_rows[j].values)
      report << " " << name << " = " << FormatNumber(v.first) << " +- "
             << FormatNumber(v.second, 2);
  }
  if (!validation.empty()) {
    report << "\n  validation RMS relative to the measured torque's RMS per joint ("
           << (a.method == "ceres" && a.consistent ? "ceres-consistent" : a.method) << "):";
    for (int j = 0; j < n; ++j)
      report << " " << FormatNumber(validation["chosen"][j] / result.validation_torque_rms[j], 3);
    if (a.consistent) {
      report << "\n  consistent / unconstrained validation RMS per joint:";
      for (int j = 0; j < n; ++j)
        report << " "
               << FormatNumber(
                      result.validation_rms_consistent[j] / result.validation_rms_unconstrained[j],
                      3);
    }
  }
  for (const std::string& w : result.warnings) report << "\n  warning: " << w;
  result.seconds_total = since(t_start);
  report << "\n  wall time " << FormatNumber(result.seconds_total, 3) << " s (reading "
         << FormatNumber(result.seconds_read, 3) << " s, regression "
         << FormatNumber(result.seconds_regression, 3) << " s, estimation "
         << FormatNumber(result.seconds_estimation, 3) << " s); " << train.rows()
         << " samples used (every " << result.decimation << ")";
  result.base = base;
  result.theta = chosen.theta;
  result.std_dev = chosen.std_dev;
  result.residual_rms = chosen.residual_rms;
  if (validation.count("chosen")) result.validation_rms = validation["chosen"];
  result.standard = pi;
  result.condition_number = chosen.condition_number;
  return result;
}

namespace {

void RunIdentify(const IdentifyArgs& a) {
  a.options.Validate();
  if (!a.force && std::filesystem::exists(a.out)) {
    throw InputError("--out '" + a.out + "' exists; pass --force to overwrite it");
  }
  const std::string stem = std::filesystem::path(a.out).replace_extension("").string();
  const std::string csv = stem + ".validation.csv", png = stem + ".validation.png";
  const bool validating = !a.validate.empty() || a.options.hasWindow();
  if (validating && !a.force) {
    for (const std::string& f : {csv, png}) {
      if (std::filesystem::exists(f))
        throw InputError("'" + f + "' exists; pass --force to overwrite it");
    }
  }
  const RobotDescription robot = LoadRobotDescription(a.files.urdfPath(), a.files.actuationPath());
  const IdentifyResult r = IdentifyToFile(robot, a.log, a.validate, a.options, a.out, std::cout);
  if (validating) {
    // Measured against predicted torque per joint, and its figure.
    const int n = static_cast<int>(r.validation_torque_rms.size());
    const std::vector<std::string> joints = BuildArmStructure(robot).joint_names;
    AtomicFile f(csv);
    f.stream().precision(9);
    f.stream() << "sample";
    for (const std::string& j : joints) {
      f.stream() << ',' << CsvField("measured_" + j) << ',' << CsvField("predicted_" + j);
    }
    f.stream() << "\n";
    const int samples = static_cast<int>(r.validation_measured.size()) / std::max(1, n);
    for (int k = 0; k < samples; ++k) {
      f.stream() << k;
      for (int j = 0; j < n; ++j)
        f.stream() << "," << r.validation_measured[k * n + j] << ","
                   << r.validation_predicted[k * n + j];
      f.stream() << "\n";
    }
    f.commit();
    const std::string data = DataDirectory();
    std::string error;
    const int rc =
        RunProgram({"/usr/bin/python3", data + "/scripts/plot_identify.py", csv, png}, "", &error);
    if (rc != 0) {
      std::cerr << "mobman: warning: " << png << " not drawn: "
                << (rc < 0 ? error : "plot_identify.py exited with status " + std::to_string(rc))
                << "\n";
    } else {
      std::cout << png << std::endl;
    }
  }
  std::cout << "peak memory " << FormatNumber(PeakRssMib(), 3) << " MiB" << std::endl;
}

}  // namespace

void RegisterIdentify(CLI::App& app) {
  auto a = std::make_shared<IdentifyArgs>();
  CLI::App* cmd = app.add_subcommand("identify",
                                     "Base parameters of the arm from a motion log (Ceres, "
                                     "robust; OLS and WLS alongside; docs/identification.md), "
                                     "written as an identified model file.");
  a->files.add(*cmd);
  cmd->add_option("--log", a->log, "motion log (CSV, docs/log-format.md)")->required();
  cmd->add_option("--out", a->out, "identified model file to write (YAML)")->required();
  cmd->add_option("--validate", a->validate, "a second log: torque prediction RMS per joint");
  cmd->add_option("--method", a->options.method,
                  "ceres (default), wls or ols: the estimate written as the model");
  cmd->add_option("--loss", a->options.loss, "Ceres' robust loss: huber (default), cauchy or none");
  cmd->add_option("--loss-scale", a->options.loss_scale,
                  "the loss scale in units of each joint's noise, default 1.345");
  cmd->add_flag("--consistent", a->options.consistent,
                "physically consistent estimate (log-Cholesky links; masses and inertias "
                "physical, friction and rotor inertias >= 0)");
  cmd->add_option("--torque-constant", a->options.torque_constant,
                  "current logs: nominal (the actuation file's K_T, default) or back-emf "
                  "(K_T = the identified K_e; needs u_<joint> columns)");
  cmd->add_option("--prior-weight", a->options.prior_weight,
                  "consistent mode: pull towards the description's parameters, default 1e-6");
  cmd->add_option("--cutoff", a->options.cutoff_hz, "derivative filter cut-off [Hz], default 20");
  cmd->add_option(
      "--skip", a->options.skip_s,
      "seconds left out at each end (default 0.2 when derivatives are derived, else 0)");
  cmd->add_option("--friction", a->options.friction,
                  "friction model per joint: [JOINT=]MODEL,... with MODEL coulomb (default), "
                  "asymmetric or sigmoid, each optionally +offset (docs/identification.md)");
  cmd->add_option("--decimate", a->options.decimate,
                  "keep every K-th sample after low-passing the torques (0: auto, "
                  "rate / (2 cut-off); 1: all)");
  cmd->add_option("--validate-window", a->window,
                  "T0 T1: hold out this window of the log [s] and validate on it")
      ->expected(2);
  cmd->add_flag("--force", a->force, "overwrite an existing --out file (and its validation files)");
  cmd->callback([a] {
    if (a->window.size() == 2) {
      a->options.window_t0 = a->window[0];
      a->options.window_t1 = a->window[1];
      if (!(a->window[0] >= 0 && a->window[1] > a->window[0])) {
        throw InputError("--validate-window " + FormatNumber(a->window[0]) + " " +
                         FormatNumber(a->window[1]) + ": expected 0 <= T0 < T1 [s]");
      }
    }
    RunIdentify(*a);
  });
}

}  // namespace mobman
