// `mobman identify`: base parameters of an arm from a motion log, by Ceres
// (robust loss, covariance, optionally physically consistent) side by side
// with the linear least-squares baseline (OLS, WLS), motor electrics when
// the log has voltages, written as an identified model file the controllers
// read (LoadNominalArmModel). docs/identification.md.
#include "identify.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <tuple>

#include "commands.h"
#include "mobman/identification/base_parameters.h"
#include "mobman/identification/ceres_estimate.h"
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

}  // namespace

IdentifyResult IdentifyToFile(const RobotDescription& robot, const std::string& log_path,
                              const std::string& validate_path, const IdentifyOptions& a,
                              const std::string& out, std::ostream& report) {
  a.Validate();
  CeresOptions co;
  co.loss = ParseRobustLoss(a.loss, "--loss");
  co.loss_scale = a.loss_scale;
  ConsistentOptions cons;
  cons.prior_weight = a.prior_weight;
  LogOptions lo;
  lo.derivative_cutoff_hz = a.cutoff_hz;
  const ArmStructure arm = BuildArmStructure(robot);
  const int n = arm.n();
  const BaseParameters base = ComputeBaseParameters(arm, arm.q_lower, arm.q_upper);
  const int min_rows = (base.rank + n - 1) / n + 1;
  MotionLog log = ReadMotionLog(log_path, arm.joint_names, lo, min_rows);
  if (log.rows() > limits::kMaxIdentificationSamples) {
    throw InputError("log '" + log_path + "': " + std::to_string(log.rows()) +
                     " samples, more than the identification's limit of " +
                     std::to_string(limits::kMaxIdentificationSamples) +
                     " (its memory grows by about 15 KiB per sample: "
                     "docs/reliability.md#input-limits); downsample the log");
  }
  std::string torque_source = "tau columns";
  std::vector<MotorElectricsEstimate> electrics;
  std::vector<double> torque_constant = NominalTorqueConstants(robot, arm.joint_names);
  bool kt_identified = false;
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
  const int skip = SkipRows(log, a.skip_s);
  const Regression data = StackRegression(arm, base, log, skip);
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
  std::map<std::string, Eigen::VectorXd> validation;
  if (!validate_path.empty()) {
    MotionLog v = ReadMotionLog(validate_path, arm.joint_names, lo, 2);
    if (v.effort == EffortKind::kCurrent) TorquesFromCurrents(&v, robot, torque_constant);
    const Regression vd = StackRegression(arm, base, v, SkipRows(v, a.skip_s));
    auto rms = [&](const Eigen::VectorXd& theta) {
      const Eigen::VectorXd err = vd.tau - vd.Y * theta;
      Eigen::VectorXd sum = Eigen::VectorXd::Zero(n);
      const int samples = static_cast<int>(err.size()) / n;
      for (int k = 0; k < samples; ++k) sum += err.segment(k * n, n).cwiseAbs2();
      return Eigen::VectorXd((sum / samples).cwiseSqrt());
    };
    validation["chosen"] = rms(chosen.theta);
    validation["ceres"] = rms(ceres.theta);
    validation["wls"] = rms(wls.theta);
    validation["ols"] = rms(ols.theta);
  }
  // Standard parameters: the consistent mode's own; otherwise dynamically
  // equivalent to the base ones: theta at the base set, zero elsewhere
  // (Y pi = Y_I theta for every motion), not a physical body.
  Eigen::VectorXd pi = Eigen::VectorXd::Zero(arm.numParameters());
  if (a.consistent) {
    pi = ceres.standard;
  } else {
    for (int k = 0; k < base.rank; ++k) pi[base.independent[k]] = chosen.theta[k];
  }

  YAML::Emitter y;
  y.SetDoublePrecision(17);
  y << YAML::BeginMap;
  y << YAML::Key << "robot" << YAML::Value << robot.urdf_path;
  y << YAML::Key << "log" << YAML::Value << log_path;
  y << YAML::Key << "method" << YAML::Value << (a.consistent ? "ceres-consistent" : a.method);
  y << YAML::Key << "physically_consistent" << YAML::Value << a.consistent;
  y << YAML::Key << "torques" << YAML::Value << torque_source;
  y << YAML::Key << "samples_used" << YAML::Value << log.rows() - 2 * skip;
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
  AtomicFile file(out);
  file.stream() << "# mobman identified arm model (docs/identification.md)\n" << y.c_str() << "\n";
  file.commit();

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
    report << "\n  validation torque RMS per joint [N m] (" << validate_path << "):";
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
  report << "\n" << out << std::endl;
  IdentifyResult result;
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
  const RobotDescription robot = LoadRobotDescription(a.files.urdfPath(), a.files.actuationPath());
  IdentifyToFile(robot, a.log, a.validate, a.options, a.out, std::cout);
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
  cmd->add_flag("--force", a->force, "overwrite an existing --out file");
  cmd->callback([a] { RunIdentify(*a); });
}

}  // namespace mobman
