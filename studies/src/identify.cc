// `mobman identify`: base parameters of an arm from a motion log by linear
// least squares (the baseline of issue 5's Ceres estimate, which is to
// come), motor electrics when the log has voltages, written as an identified
// model file the controllers read (LoadNominalArmModel).
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "commands.h"
#include "mobman/identification/base_parameters.h"
#include "mobman/identification/least_squares.h"
#include "mobman/identification/motion_log.h"
#include "mobman/identification/motor_electrics.h"
#include "mobman/model/parametric_model.h"
#include "output.h"

namespace mobman {

namespace {

struct IdentifyArgs {
  RobotFiles files;
  std::string log, validate, out;
  std::string method = "wls";
  double cutoff_hz = 20.0;
  double skip_s = -1.0;
  bool force = false;
};

// Torques of a current log from the actuation file's N K_T.
void TorquesFromCurrents(MotionLog* log, const RobotDescription& robot) {
  log->tau.resize(log->rows(), static_cast<int>(log->joints.size()));
  for (size_t j = 0; j < log->joints.size(); ++j) {
    const Motor& m = robot.motorFor(log->joints[j]);
    log->tau.col(j) = m.gear_ratio * m.torque_constant * log->current.col(j);
  }
}

int SkipRows(const MotionLog& log, double skip_s) {
  if (skip_s < 0) skip_s = (log.dq_derived || log.ddq_derived) ? 0.2 : 0.0;
  int k = 0;
  while (k < log.rows() && log.t[k] - log.t[0] < skip_s) ++k;
  return k;
}

void RunIdentify(const IdentifyArgs& a) {
  if (a.method != "ols" && a.method != "wls")
    throw InputError("--method '" + a.method + "': expected ols or wls");
  if (!a.force && std::filesystem::exists(a.out)) {
    throw InputError("--out '" + a.out + "' exists; pass --force to overwrite it");
  }
  LogOptions lo;
  lo.derivative_cutoff_hz = a.cutoff_hz;
  lo.Validate();
  const RobotDescription robot = LoadRobotDescription(a.files.urdfPath(), a.files.actuationPath());
  const ArmStructure arm = BuildArmStructure(robot);
  const int n = arm.n();
  Eigen::VectorXd lower(n), upper(n);
  for (int i = 0; i < n; ++i) {
    lower[i] = robot.joint(arm.joint_names[i]).lower;
    upper[i] = robot.joint(arm.joint_names[i]).upper;
  }
  const BaseParameters base = ComputeBaseParameters(arm, lower, upper);
  const int min_rows = (base.rank + n - 1) / n + 1;
  MotionLog log = ReadMotionLog(a.log, arm.joint_names, lo, min_rows);
  std::string torque_source = "tau columns";
  std::vector<MotorElectricsEstimate> electrics;
  if (log.effort == EffortKind::kCurrent) {
    TorquesFromCurrents(&log, robot);
    torque_source = "currents times the actuation file's N K_T (torque constants not identified)";
    if (log.voltage.size() > 0) {
      std::vector<double> N;
      for (const std::string& j : arm.joint_names) N.push_back(robot.motorFor(j).gear_ratio);
      electrics = EstimateMotorElectrics(log, N, lo, SkipRows(log, a.skip_s));
    }
  }
  const int skip = SkipRows(log, a.skip_s);
  const Regression data = StackRegression(arm, base, log, skip);
  const LinearEstimate ols = EstimateLeastSquares(data, base, false, a.log);
  const LinearEstimate wls = EstimateLeastSquares(data, base, true, a.log);
  const LinearEstimate& chosen = a.method == "ols" ? ols : wls;
  Eigen::VectorXd validation;
  if (!a.validate.empty()) {
    MotionLog v = ReadMotionLog(a.validate, arm.joint_names, lo, 2);
    if (v.effort == EffortKind::kCurrent) TorquesFromCurrents(&v, robot);
    const Regression vd = StackRegression(arm, base, v, SkipRows(v, a.skip_s));
    const Eigen::VectorXd err = vd.tau - vd.Y * chosen.theta;
    validation = Eigen::VectorXd::Zero(n);
    const int samples = static_cast<int>(err.size()) / n;
    for (int k = 0; k < samples; ++k) validation += err.segment(k * n, n).cwiseAbs2();
    validation = (validation / samples).cwiseSqrt();
  }
  // Standard parameters dynamically equivalent to the base ones: theta at
  // the base set, zero elsewhere (Y pi = Y_I theta for every motion).
  Eigen::VectorXd pi = Eigen::VectorXd::Zero(arm.numParameters());
  for (int k = 0; k < base.rank; ++k) pi[base.independent[k]] = chosen.theta[k];

  YAML::Emitter y;
  y.SetDoublePrecision(17);
  y << YAML::BeginMap;
  y << YAML::Key << "robot" << YAML::Value << robot.urdf_path;
  y << YAML::Key << "log" << YAML::Value << a.log;
  y << YAML::Key << "method" << YAML::Value << a.method;
  y << YAML::Key << "torques" << YAML::Value << torque_source;
  y << YAML::Key << "samples_used" << YAML::Value << log.rows() - 2 * skip;
  y << YAML::Key << "joints" << YAML::Value << YAML::Flow << arm.joint_names;
  y << YAML::Key << "rank" << YAML::Value << base.rank;
  y << YAML::Key << "condition_number" << YAML::Value << chosen.condition_number;
  y << YAML::Key << "base_parameters" << YAML::Value << YAML::BeginSeq;
  for (int k = 0; k < base.rank; ++k) {
    y << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << base.names[k]
      << YAML::Key << "value" << YAML::Value << chosen.theta[k] << YAML::Key << "std_dev"
      << YAML::Value << chosen.std_dev[k] << YAML::Key << "ols" << YAML::Value << ols.theta[k]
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
  y << YAML::Key << "residual_rms_ols" << YAML::Value << YAML::Flow << vec(ols.residual_rms);
  if (validation.size() > 0)
    y << YAML::Key << "validation_rms" << YAML::Value << YAML::Flow << vec(validation);
  y << YAML::Key << "standard_parameters" << YAML::Value << YAML::Flow << vec(pi);
  if (!electrics.empty()) {
    y << YAML::Key << "motors" << YAML::Value << YAML::BeginMap;
    for (const MotorElectricsEstimate& e : electrics) {
      y << YAML::Key << e.joint << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
        << "resistance" << YAML::Value << e.resistance << YAML::Key << "inductance" << YAML::Value
        << e.inductance << YAML::Key << "back_emf_constant" << YAML::Value << e.back_emf_constant
        << YAML::Key << "residual_rms" << YAML::Value << e.residual_rms << YAML::EndMap;
    }
    y << YAML::EndMap;
  }
  y << YAML::EndMap;
  AtomicFile file(a.out);
  file.stream() << "# mobman identified arm model (docs/identification.md)\n" << y.c_str() << "\n";
  file.commit();

  std::cout << "mobman identify: " << a.log << ": " << log.rows() << " samples, " << skip
            << " left out at each end; " << base.rank << " base parameters of "
            << arm.numParameters() << " (" << unidentifiable.size()
            << " parameters enter none); condition number " << FormatNumber(chosen.condition_number)
            << "\n  torque residual RMS per joint [N m], " << a.method << ":";
  for (int j = 0; j < n; ++j) std::cout << " " << FormatNumber(chosen.residual_rms[j]);
  std::cout << "\n  the same, ols:";
  for (int j = 0; j < n; ++j) std::cout << " " << FormatNumber(ols.residual_rms[j]);
  if (validation.size() > 0) {
    std::cout << "\n  validation torque RMS per joint [N m] (" << a.validate << "):";
    for (int j = 0; j < n; ++j) std::cout << " " << FormatNumber(validation[j]);
  }
  for (const MotorElectricsEstimate& e : electrics) {
    std::cout << "\n  motor " << e.joint << ": r = " << FormatNumber(e.resistance)
              << " Ohm, L = " << FormatNumber(e.inductance)
              << " H, K_e = " << FormatNumber(e.back_emf_constant) << " V s/rad";
  }
  std::cout << "\n" << a.out << std::endl;
}

}  // namespace

void RegisterIdentify(CLI::App& app) {
  auto a = std::make_shared<IdentifyArgs>();
  CLI::App* cmd = app.add_subcommand("identify",
                                     "Base parameters of the arm from a motion log (linear least "
                                     "squares; docs/identification.md), "
                                     "written as an identified model file.");
  a->files.add(*cmd);
  cmd->add_option("--log", a->log, "motion log (CSV, docs/log-format.md)")->required();
  cmd->add_option("--out", a->out, "identified model file to write (YAML)")->required();
  cmd->add_option("--validate", a->validate, "a second log: torque prediction RMS per joint");
  cmd->add_option("--method", a->method, "wls (default) or ols");
  cmd->add_option("--cutoff", a->cutoff_hz, "derivative filter cut-off [Hz], default 20");
  cmd->add_option(
      "--skip", a->skip_s,
      "seconds left out at each end (default 0.2 when derivatives are derived, else 0)");
  cmd->add_flag("--force", a->force, "overwrite an existing --out file");
  cmd->callback([a] { RunIdentify(*a); });
}

}  // namespace mobman
