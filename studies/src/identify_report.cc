// `mobman identify`'s result as its files: the identified model file (the
// keys model/'s reader takes, and the identification's record) and the
// report on the terminal. identify_report.h, docs/identification.md.
#include "identify_report.h"

#include <sstream>
#include <tuple>

#include "mobman/model/model_file.h"

namespace mobman {

namespace {

// Motor constants the controllers may use: those the log determines,
// value > 3 standard deviations (so also > 0). The others (typically L:
// eq. 4's L dI/dt is small below the filter's cut-off) are reported apart
// and the controllers keep the actuation file's nominal values for them.
bool Significant(double v, double sd) { return v > 3.0 * sd && v > 0.0; }

// The motors map (used: the constants the controllers take) or the
// motors_not_used map, if any constant belongs in it.
void WriteMotors(ArmModelFileWriter* w, const IdentifyResult& r, const char* key, bool used) {
  bool any = false;
  for (const MotorElectricsEstimate& e : r.electrics) {
    for (const auto& [v, sd] :
         {std::pair{e.resistance, e.resistance_sd}, std::pair{e.inductance, e.inductance_sd},
          std::pair{e.back_emf_constant, e.back_emf_constant_sd}})
      any |= Significant(v, sd) == used;
  }
  if (!any) return;
  w->beginMotors(key);
  for (const MotorElectricsEstimate& e : r.electrics) {
    const std::tuple<const char*, double, double> fields[] = {
        {"resistance", e.resistance, e.resistance_sd},
        {"inductance", e.inductance, e.inductance_sd},
        {"back_emf_constant", e.back_emf_constant, e.back_emf_constant_sd}};
    std::vector<std::pair<std::string, double>> constants;
    for (const auto& [name, v, sd] : fields) {
      if (Significant(v, sd) != used) continue;
      constants.push_back({name, v});
      constants.push_back({std::string(name) + "_sd", sd});
    }
    if (constants.empty()) continue;
    if (used && r.kt_identified) constants.push_back({"torque_constant", e.back_emf_constant});
    constants.push_back({"residual_rms", e.residual_rms});
    w->motor(e.joint, constants);
  }
  w->endMotors();
}

// The base parameters with every method's value.
void WriteBaseParameters(ArmModelFileWriter* w, const IdentifyResult& r) {
  w->beginSequence("base_parameters");
  for (int k = 0; k < r.base.rank; ++k) {
    w->item({"name", r.base.names[k]}, {{"value", r.theta[k]},
                                        {"std_dev", r.std_dev[k]},
                                        {"ceres", r.ceres.theta[k]},
                                        {"wls", r.wls.theta[k]},
                                        {"wls_std_dev", r.wls.std_dev[k]},
                                        {"ols", r.ols.theta[k]}});
  }
  w->endSequence();
}

void WriteCeres(ArmModelFileWriter* w, const IdentifyResult& r) {
  const IdentifyOptions& a = r.options;
  w->beginMap("ceres");
  w->scalar("loss", a.loss);
  w->scalar("loss_scale", a.loss_scale);
  w->list("joint_sigma", r.unconstrained.joint_sigma);
  w->scalar("outliers", r.unconstrained.outliers);
  w->scalar("iterations", r.unconstrained.iterations);
  w->scalar("termination", r.unconstrained.termination);
  if (a.consistent) {
    w->scalar("consistent_iterations", r.ceres.iterations);
    w->scalar("consistent_termination", r.ceres.termination);
    w->scalar("prior_weight", a.prior_weight);
  }
  w->endMap();
}

void WriteFriction(ArmModelFileWriter* w, const IdentifyResult& r) {
  w->beginMap("friction");
  for (size_t j = 0; j < r.joints.size(); ++j) {
    std::vector<std::pair<std::string, double>> values;
    for (const FrictionValue& f : r.friction[j]) {
      values.push_back({f.name, f.value});
      values.push_back({f.name + "_sd", f.std_dev});
    }
    w->flowMap(r.joints[j], {"model", r.friction_models[j]}, values);
  }
  w->endMap();
}

// The cross-validation's candidates (docs/identification.md).
void WriteSelection(ArmModelFileWriter* w, const IdentifyResult& r) {
  if (r.cv_rms.size() == 0) return;
  w->beginMap("selection");
  w->scalar("folds", r.options.folds);
  w->scalar("method_chosen", r.method_chosen);
  w->scalar("friction_chosen", r.friction_chosen);
  w->list("cv_torque_rms", r.cv_torque_rms);
  w->list("cv_rms", r.cv_rms);
  w->list("description_rms", r.description_rms);
  for (const CandidateScore& c : r.candidates) {
    w->list(c.stage + "_" + c.name + (c.chosen ? "_chosen" : ""), c.rms);
  }
  w->endMap();
}

void WriteValidation(ArmModelFileWriter* w, const IdentifyResult& r) {
  if (!r.validated()) return;
  if (r.options.consistent) w->list("validation_rms_unconstrained", r.validation_rms_unconstrained);
  w->list("validation_torque_rms", r.validation_torque_rms);
  w->list("validation_relative_rms",
          r.validation.at("chosen").cwiseQuotient(r.validation_torque_rms));
}

}  // namespace

std::string IdentifiedModelText(const IdentifyResult& r) {
  const IdentifyOptions& a = r.options;
  ArmModelFileWriter w("mobman identified arm model (docs/identification.md)");
  w.scalar("robot", r.robot_urdf);
  w.scalar("log", r.log_path);
  if (r.log_paths.size() > 1) w.list("logs", r.log_paths);
  if (r.validate_paths.size() > 1) w.list("validation_logs", r.validate_paths);
  w.scalar("method", a.consistent ? std::string("ceres-consistent") : a.method);
  w.scalar("physically_consistent", a.consistent);
  w.scalar("torques", r.torque_source);
  w.scalar("samples_used", r.samples_used);
  w.joints(r.joints);
  w.scalar("rank", r.base.rank);
  w.scalar("condition_number", r.condition_number);
  WriteBaseParameters(&w, r);
  w.list("unidentifiable", r.unidentifiable);
  w.list("residual_rms", r.residual_rms);
  w.list("residual_rms_ceres", r.ceres.residual_rms);
  w.list("residual_rms_wls", r.wls.residual_rms);
  w.list("residual_rms_ols", r.ols.residual_rms);
  WriteCeres(&w, r);
  for (const auto& [name, v] : r.validation)
    w.list(name == "chosen" ? std::string("validation_rms") : "validation_rms_" + name, v);
  w.standardParameters(r.standard);
  WriteFriction(&w, r);
  WriteSelection(&w, r);
  WriteValidation(&w, r);
  w.scalar("decimation", r.decimation);
  if (a.hasWindow()) w.list("validate_window", std::vector<double>{a.window_t0, a.window_t1});
  WriteMotors(&w, r, "motors", true);
  WriteMotors(&w, r, "motors_not_used", false);
  return w.text();
}

namespace {

void ReportFit(std::ostream& report, const IdentifyResult& r) {
  const IdentifyOptions& a = r.options;
  report << "mobman identify: " << r.log_path << ": " << r.log_rows << " samples, " << r.edge_rows
         << " left out at each end; " << r.base.rank << " base parameters of " << r.num_parameters
         << " (" << r.unidentifiable.size() << " parameters enter none); condition number "
         << FormatNumber(r.condition_number) << "\n  Ceres (" << a.loss << " loss, scale "
         << FormatNumber(a.loss_scale) << " sigma): " << r.unconstrained.iterations
         << " iterations, " << r.unconstrained.outliers << " equations beyond the loss scale";
  if (a.consistent) {
    report << "\n  physically consistent mode: " << r.ceres.iterations << " iterations, "
           << r.ceres.termination;
  }
  report << "\n  torque residual RMS per joint [N m]:";
  const std::pair<const char*, const Eigen::VectorXd*> rms[] = {
      {a.consistent ? "ceres-consistent" : "ceres", &r.ceres.residual_rms},
      {"wls", &r.wls.residual_rms},
      {"ols", &r.ols.residual_rms}};
  for (const auto& [name, v] : rms) {
    report << "\n    " << name << ":";
    for (int j = 0; j < v->size(); ++j) report << " " << FormatNumber((*v)[j]);
  }
  if (!r.validated()) return;
  report << "\n  validation torque RMS per joint [N m] ("
         << (a.hasWindow() ? "window " + FormatNumber(a.window_t0) + "-" +
                                 FormatNumber(a.window_t1) + " s of the log"
                           : r.validate_path)
         << "):";
  for (const char* name : {"ceres", "wls", "ols"}) {
    report << "\n    " << name << ":";
    const Eigen::VectorXd& v = r.validation.at(name);
    for (int j = 0; j < v.size(); ++j) report << " " << FormatNumber(v[j]);
  }
}

// The automatic choice's candidates and what was taken.
void ReportSelection(std::ostream& report, const IdentifyResult& r) {
  if (r.candidates.empty() && r.cv_rms.size() == 0) return;
  report << "\n  blocked cross-validation (" << r.options.folds
         << " blocks of time of the training rows), held-out torque RMS per joint [N m]:";
  for (const CandidateScore& c : r.candidates) {
    report << "\n    " << (c.stage == "friction" ? "friction " + c.name + " (ols)" : c.name) << ":";
    for (Eigen::Index j = 0; j < c.rms.size(); ++j) report << " " << FormatNumber(c.rms[j], 4);
    if (c.chosen) report << (c.stage == "friction" ? "  (chosen for some joint)" : "  (chosen)");
  }
  report << "\n    the description's own model (nothing fitted):";
  for (Eigen::Index j = 0; j < r.description_rms.size(); ++j)
    report << " " << FormatNumber(r.description_rms[j], 4);
  report << "\n    measured torque RMS:";
  for (Eigen::Index j = 0; j < r.cv_torque_rms.size(); ++j)
    report << " " << FormatNumber(r.cv_torque_rms[j], 4);
  report << "\n  chosen: method " << r.options.method
         << (r.method_chosen ? " (cross-validation)" : " (--method)") << ", friction "
         << r.options.friction << (r.friction_chosen ? " (cross-validation)" : " (--friction)");
}

void ReportMotorsAndFriction(std::ostream& report, const IdentifyResult& r) {
  for (const MotorElectricsEstimate& e : r.electrics) {
    report << "\n  motor " << e.joint << ":";
    const std::tuple<const char*, double, double, const char*> fields[] = {
        {"r", e.resistance, e.resistance_sd, "Ohm"},
        {"L", e.inductance, e.inductance_sd, "H"},
        {"K_e", e.back_emf_constant, e.back_emf_constant_sd, "V s/rad"}};
    for (const auto& [name, v, sd, unit] : fields) {
      report << " " << name << " = " << FormatNumber(v) << " +- " << FormatNumber(sd, 2) << " "
             << unit << (Significant(v, sd) ? "" : " (not determined: nominal kept)")
             << (name[0] == 'K' ? "" : ",");
    }
  }
  report << "\n  friction:";
  for (size_t j = 0; j < r.joints.size(); ++j) {
    report << "\n    " << r.joints[j] << " (" << r.friction_models[j] << "):";
    for (const FrictionValue& f : r.friction[j])
      report << " " << f.name << " = " << FormatNumber(f.value) << " +- "
             << FormatNumber(f.std_dev, 2);
  }
}

void ReportValidation(std::ostream& report, const IdentifyResult& r) {
  const IdentifyOptions& a = r.options;
  if (!r.validated()) return;
  const int n = static_cast<int>(r.joints.size());
  report << "\n  validation RMS relative to the measured torque's RMS per joint ("
         << (a.method == "ceres" && a.consistent ? "ceres-consistent" : a.method) << "):";
  for (int j = 0; j < n; ++j)
    report << " " << FormatNumber(r.validation.at("chosen")[j] / r.validation_torque_rms[j], 3);
  if (!a.consistent) return;
  report << "\n  consistent / unconstrained validation RMS per joint:";
  for (int j = 0; j < n; ++j)
    report << " "
           << FormatNumber(r.validation_rms_consistent[j] / r.validation_rms_unconstrained[j], 3);
}

}  // namespace

std::string IdentifyReportText(const IdentifyResult& r) {
  std::ostringstream report;
  ReportFit(report, r);
  ReportSelection(report, r);
  ReportMotorsAndFriction(report, r);
  ReportValidation(report, r);
  for (const std::string& w : r.warnings) report << "\n  warning: " << w;
  report << "\n  wall time " << FormatNumber(r.seconds_total, 3) << " s (reading "
         << FormatNumber(r.seconds_read, 3) << " s, regression "
         << FormatNumber(r.seconds_regression, 3) << " s, estimation "
         << FormatNumber(r.seconds_estimation, 3) << " s); " << r.samples_used
         << " samples used (every " << r.decimation << ")";
  return report.str();
}

}  // namespace mobman
