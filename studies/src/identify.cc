// `mobman identify`: base parameters of an arm from a motion log, by Ceres
// (robust loss, covariance, optionally physically consistent) side by side
// with the linear least-squares baseline (OLS, WLS), motor electrics when
// the log has voltages. The steps are identification/'s; the model file and
// the report are identify_report.cc's, the command identify_command.cc's.
// docs/identification.md.
#include "identify.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "mobman/identification/cross_validation.h"
#include "mobman/identification/friction_model.h"
#include "mobman/identification/log_conditioning.h"
#include "mobman/model/input_limits.h"
#include "mobman/model/parametric_model.h"

namespace mobman {

void IdentifyOptions::Validate() const {
  if (torque_constant != "nominal" && torque_constant != "back-emf")
    throw InputError("--torque-constant '" + torque_constant + "': expected nominal or back-emf");
  if (method != "auto" && method != "ols" && method != "wls" && method != "ceres")
    throw InputError("--method '" + method + "': expected auto, ceres, wls or ols");
  if (consistent && method != "ceres" && method != "auto")
    throw InputError("--consistent needs --method ceres (it is a Ceres estimate)");
  if (folds < 2 || folds > 100)
    throw InputError("--folds " + std::to_string(folds) + ": expected 2 to 100 blocks");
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

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// A joint that does not move leaves its friction (and what it carries)
// unidentifiable: say which, before any estimate; and a log beyond the
// identification's sample limit.
void CheckLog(const MotionLog& log, const std::string& log_path, const ArmStructure& arm) {
  for (int j = 0; j < arm.n(); ++j) {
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
}

// The torques of a current log (N K_T i, with K_T the actuation file's or
// the identified K_e) and the motor electrics when the log has voltages.
// Returns the torque constants used.
std::vector<double> ResolveTorques(MotionLog* log, const RobotDescription& robot,
                                   const ArmStructure& arm, const LogOptions& lo,
                                   IdentifyResult* r) {
  const IdentifyOptions& a = r->options;
  const int n = arm.n();
  r->torque_source = "tau columns";
  std::vector<double> kt = robot.has_motors ? NominalTorqueConstants(robot, arm.joint_names)
                                            : std::vector<double>(n, 1.0);
  if (log->effort == EffortKind::kCurrent && !robot.has_motors) {
    throw InputError("log '" + r->log_path +
                     "': has armature currents (i_<joint>); turning them into torques needs the "
                     "motors' N K_T: give --actuation with a motors section");
  }
  if (log->effort != EffortKind::kCurrent) {
    if (a.torque_constant == "back-emf") {
      throw InputError("log '" + r->log_path +
                       "': --torque-constant back-emf needs a current log (i_<joint>, u_<joint>)");
    }
    return kt;
  }
  if (log->voltage.size() > 0) {
    std::vector<double> N;
    for (const std::string& j : arm.joint_names) N.push_back(robot.motorFor(j).gear_ratio);
    r->electrics = EstimateMotorElectrics(*log, N, lo, EdgeRows(*log, a.skip_s));
  }
  if (a.torque_constant == "back-emf") {
    // K_T = K_e of the ideal DC machine in SI units (its power balance):
    // motion alone cannot fix K_T, the torques of every joint scale with it.
    if (r->electrics.empty()) {
      throw InputError("log '" + r->log_path +
                       "': --torque-constant back-emf needs armature voltages (u_<joint> "
                       "columns) to identify K_e");
    }
    for (int j = 0; j < n; ++j) {
      const MotorElectricsEstimate& e = r->electrics[j];
      if (!(e.back_emf_constant > 3.0 * e.back_emf_constant_sd && e.back_emf_constant > 0)) {
        throw InputError("log '" + r->log_path + "', joint '" + e.joint +
                         "': K_e = " + FormatNumber(e.back_emf_constant) + " +- " +
                         FormatNumber(e.back_emf_constant_sd, 2) +
                         " is not determined; --torque-constant back-emf cannot use it");
      }
      kt[j] = e.back_emf_constant;
    }
    r->kt_identified = true;
    r->torque_source = "currents times N K_T with K_T = the identified K_e (ideal DC motor)";
  } else {
    r->torque_source =
        "currents times the actuation file's N K_T (torque constants not identified)";
  }
  TorquesFromCurrents(log, robot, kt);
  return kt;
}

// The URDF's effort limits: a torque beyond one is a saturated drive or a
// mis-scaled log (a wrong unit, torque constant or gear ratio).
void WarnBeyondEffortLimits(const MotionLog& log, const RobotDescription& robot,
                            const ArmStructure& arm, IdentifyResult* r) {
  for (int j = 0; j < arm.n(); ++j) {
    const double limit = robot.joint(arm.joint_names[j]).effort_limit;
    const double top = log.tau.col(j).cwiseAbs().maxCoeff();
    if (limit > 0 && top > limit) {
      r->warnings.push_back("joint '" + arm.joint_names[j] + "': |tau| reaches " +
                            FormatNumber(top, 4) + " N m, beyond the URDF's effort limit " +
                            FormatNumber(limit, 4) +
                            " N m: a saturated drive or a mis-scaled log (unit, torque "
                            "constant, gear ratio)?");
    }
  }
}

// Training rows: inside the edges, outside the held-out window, every K-th;
// the held-out window's rows apart (checked against the log).
void SplitRows(const MotionLog& log, IdentifyResult* r, std::vector<int>* train,
               std::vector<int>* held) {
  const IdentifyOptions& a = r->options;
  const int skip = r->edge_rows;
  for (int k = skip; k < log.rows() - skip; ++k) {
    const bool in_window = a.hasWindow() && log.t[k] >= a.window_t0 && log.t[k] <= a.window_t1;
    if ((k - skip) % r->decimation != 0) continue;
    (in_window ? held : train)->push_back(k);
  }
  if (!a.hasWindow()) return;
  if (held->size() < 2) {
    throw InputError("--validate-window " + FormatNumber(a.window_t0) + " " +
                     FormatNumber(a.window_t1) + ": holds " + std::to_string(held->size()) +
                     " samples of log '" + r->log_path + "' (t from " + FormatNumber(log.t[0]) +
                     " to " + FormatNumber(log.t[log.rows() - 1]) + " s)");
  }
  if (!r->validate_path.empty()) {
    throw InputError("--validate-window and --validate: give one validation set");
  }
  const double len = a.window_t1 - a.window_t0;
  if (r->detected_period > 0 && len < r->detected_period) {
    r->warnings.push_back(
        "the held-out window (" + FormatNumber(len, 3) + " s) is shorter than one period (" +
        FormatNumber(r->detected_period, 3) +
        " s) of the log's periodic excitation: the training part repeats it, so the "
        "validation tests memory, not physics; hold out at least a period, or validate on "
        "another trajectory");
  }
}

// Physical friction unless asked otherwise: fv >= 0, fc >= 0.
BaseParameters Physical(BaseParameters base, const ArmStructure& arm, const IdentifyOptions& a) {
  if (!a.free_friction_sign) base.nonnegative = NonNegativeFriction(base, arm);
  return base;
}

// A friction coefficient the estimate holds at its bound 0: the fit without
// the bound wants it negative, which no friction is.
void WarnAtFrictionBound(const IdentifyResult& r, IdentifyResult* out) {
  for (size_t j = 0; j < r.friction.size(); ++j) {
    for (const FrictionValue& f : r.friction[j]) {
      if ((f.name == "fv" || f.name == "fc" || f.name == "f1") && f.value == 0.0) {
        out->warnings.push_back("joint '" + r.joints[j] + "': " + f.name +
                                " is at its physical bound 0 (the fit wants it negative, which "
                                "no friction is): the rigid-body model or the friction model "
                                "misses something there; --free-friction-sign fits it without "
                                "the bound");
      }
    }
  }
}

CeresOptions CeresOptionsOf(const IdentifyOptions& a, const ArmStructure& arm) {
  CeresOptions co;
  co.loss = ParseRobustLoss(a.loss, "--loss");
  co.loss_scale = a.loss_scale;
  co.coulomb_smoothing_speed = arm.coulomb_smoothing_speed;
  return co;
}

// The held-out residual of an estimator in blocked cross-validation of the
// training regression (cross_validation.h).
Eigen::VectorXd CrossValidated(const Regression& data, const BaseParameters& base,
                               const std::string& method, const CeresOptions& co,
                               const IdentifyResult& r) {
  const auto fit = [&](const Regression& train, const Regression& test) -> Eigen::VectorXd {
    if (method != "ceres") {  // as Validate: the tanh shape on sigmoid joints
      return test.Y * LeastSquaresFit(train, method == "wls", base);
    }
    // Started at the whole regression's estimate when it has one: the
    // robust linear fit is convex, its optimum is the fold's own, reached
    // in fewer iterations (a sigmoid's shape is not convex: started cold).
    CeresOptions fold = co;
    fold.covariance = false;
    fold.threads = 1;  // the folds run side by side instead
    // A fold's fit scores the estimator; it need not be written to 1e-12:
    // stopped at a relative step of 1e-6 its held-out RMS agree with the
    // tight fit's to the 4 digits reported (the KUKA log, measured), in
    // half the iterations (about 35 of 70).
    fold.function_tolerance = 1e-8;
    fold.parameter_tolerance = 1e-6;
    if (r.unconstrained.theta.size() && train.numSigmoid() == 0)
      fold.initial = r.unconstrained.theta;
    const LinearEstimate ols = EstimateLeastSquares(train, base, false, r.log_path);
    const CeresEstimate c = EstimateCeres(train, base, fold, r.log_path, &ols);
    return test.Predict(c.theta, c.sigmoid);
  };
  const int threads =
      method == "ceres" ? int(std::max(1u, std::thread::hardware_concurrency())) : 1;
  return CrossValidationResidual(data, r.options.folds, fit, threads);
}

Eigen::VectorXd CrossValidatedRms(const Regression& data, const BaseParameters& base,
                                  const std::string& method, const CeresOptions& co,
                                  const IdentifyResult& r) {
  return JointRms(CrossValidated(data, base, method, co, r), data.joints);
}

// The linear friction models --friction auto chooses among, per joint (a
// sigmoid's shape needs Ceres' nonlinear fit: asked for by name).
// (asymmetric is left out: its constant column is the offset's, the same
// fit.)
const char* const kFrictionCandidates[] = {"coulomb", "coulomb+offset"};

// The training logs' regressions, one after the other (never a sample's
// neighbours across two logs: each log was filtered on its own).
Regression StackLogs(const ArmStructure& arm, const BaseParameters& base,
                     const std::vector<MotionLog>& logs) {
  std::vector<Regression> parts;
  for (const MotionLog& l : logs) parts.push_back(StackRegression(arm, base, l, 0));
  return StackRegressions(parts);
}

// --friction auto: each candidate for every joint, scored per joint by the
// least-squares estimate's held-out error; per joint the simplest within
// one standard error of the best (a richer model that wins by noise alone
// is not taken). Returns the chosen model as a --friction text.
std::string ChooseFriction(const ArmStructure& arm, const BaseParameters& rigid,
                           const std::vector<MotionLog>& train, IdentifyResult* r) {
  const int folds = r->options.folds, n = arm.n();
  std::vector<Eigen::MatrixXd> mse;
  for (const char* c : kFrictionCandidates) {
    const FrictionModel fm = ParseFrictionModel(c, arm.joint_names, "--friction");
    const BaseParameters base = Physical(WithFriction(rigid, arm, fm), arm, r->options);
    const Eigen::VectorXd residual = CrossValidated(StackLogs(arm, base, train), base, "ols",
                                                    CeresOptionsOf(r->options, arm), *r);
    mse.push_back(BlockJointMse(residual, n, folds));
    r->candidates.push_back({"friction", c, JointRms(residual, n), false});
  }
  std::string spec;
  for (int j = 0; j < n; ++j) {
    Eigen::MatrixXd joint(folds, Eigen::Index(mse.size()));
    for (size_t c = 0; c < mse.size(); ++c) joint.col(Eigen::Index(c)) = mse[c].col(j);
    const int best = OneStandardErrorChoice(joint);
    r->candidates[size_t(best)].chosen = true;
    spec += (j ? "," : "") + arm.joint_names[j] + "=" + kFrictionCandidates[best];
  }
  return spec;
}

// --method auto: the estimator whose held-out prediction, stacked over the
// joints, is best (--consistent: Ceres, the one that can be consistent).
std::string ChooseMethod(const Regression& data, const ArmStructure& arm, IdentifyResult* r) {
  const std::vector<std::string> methods = r->options.consistent
                                               ? std::vector<std::string>{"ceres"}
                                               : std::vector<std::string>{"ols", "wls", "ceres"};
  std::string best;
  double best_error = INFINITY;
  for (const std::string& m : methods) {
    const Eigen::VectorXd rms =
        CrossValidatedRms(data, r->base, m, CeresOptionsOf(r->options, arm), *r);
    r->candidates.push_back({"method", m, rms, false});
    if (rms.squaredNorm() < best_error) {
      best_error = rms.squaredNorm();
      best = m;
    }
  }
  for (CandidateScore& c : r->candidates)
    if (c.stage == "method" && c.name == best) c.chosen = true;
  return best;
}

// The base parameters of the description's own model (the constant
// columns, which it does not have, zero).
Eigen::VectorXd DescriptionTheta(const RobotDescription& robot, const ArmStructure& arm,
                                 const BaseParameters& base) {
  Eigen::VectorXd pi = Eigen::VectorXd::Zero(base.numStandard());
  pi.head(arm.numParameters()) = StandardParameters(robot, arm);
  return base.FromStandard(pi);
}

// The description's model against the data and the estimate: a joint it
// predicts worse than zero torque, or with more than kDescriptionOff times
// the estimate's held-out error, says the description is wrong there; a
// joint the estimate predicts worse than it by more than kEstimateWorse
// says the fit made it worse (within that, an estimate of a right
// description is a few per cent worse than it by its own variance).
constexpr double kDescriptionOff = 2.0, kEstimateWorse = 1.1;

void WarnAgainstDescription(const Eigen::VectorXd& description, const Eigen::VectorXd& estimate,
                            const Eigen::VectorXd& torque_rms, const std::string& where,
                            IdentifyResult* r) {
  for (Eigen::Index j = 0; j < description.size(); ++j) {
    const std::string joint = "joint '" + r->joints[size_t(j)] + "': ";
    if (estimate.size() && description[j] > kDescriptionOff * estimate[j]) {
      r->warnings.push_back(
          joint + "the description's own model predicts it with " +
          FormatNumber(description[j] / estimate[j], 3) + " times the estimate's error " + where +
          " (" + FormatNumber(description[j], 4) + " against " + FormatNumber(estimate[j], 4) +
          " N m RMS): the description is off there (its inertial data, or "
          "friction and offsets it does not have)");
    }
    if (torque_rms.size() && description[j] > torque_rms[j]) {
      r->warnings.push_back(
          joint + "the description's own model (its URDF's inertial data) predicts it worse " +
          "than zero torque " + where + " (" + FormatNumber(description[j], 4) + " against " +
          FormatNumber(torque_rms[j], 4) +
          " N m RMS): the description is wrong there (a unit, a link's mass or frame, the "
          "joint's zero) or the log's torque is not the joint's");
    }
    if (estimate.size() && estimate[j] > kEstimateWorse * description[j]) {
      r->warnings.push_back(joint + "the " + r->options.method +
                            " estimate predicts it worse than the description's own model " +
                            where + " (" + FormatNumber(estimate[j], 4) + " against " +
                            FormatNumber(description[j], 4) +
                            " N m RMS): the log does not excite it enough or its friction model "
                            "is wrong");
    }
  }
}

// A joint whose prediction is worse than none: its torque RMS error above
// the RMS of the measured torque itself (a model that says zero torque).
void WarnWorseThanZero(const std::string& where, const Eigen::VectorXd& rms,
                       const Eigen::VectorXd& torque_rms, IdentifyResult* r) {
  for (Eigen::Index j = 0; j < rms.size(); ++j) {
    if (!(rms[j] > torque_rms[j])) continue;
    r->warnings.push_back("joint '" + r->joints[size_t(j)] + "': the " + r->options.method +
                          " estimate's torque RMS error " + where + " (" + FormatNumber(rms[j], 4) +
                          " N m) is above the measured torque's RMS (" +
                          FormatNumber(torque_rms[j], 4) +
                          " N m): it predicts worse than a model of zero torque");
  }
}

// Every estimate of the training regression, and the chosen method's.
void Estimate(const Regression& data, const RobotDescription& robot, const ArmStructure& arm,
              IdentifyResult* r) {
  const IdentifyOptions& a = r->options;
  const CeresOptions co = CeresOptionsOf(a, arm);
  ConsistentOptions cons;
  cons.prior_weight = a.prior_weight;
  r->ols = EstimateLeastSquares(data, r->base, false, r->log_path);
  r->wls = EstimateLeastSquares(data, r->base, true, r->log_path);
  r->unconstrained = EstimateCeres(data, r->base, co, r->log_path, &r->ols);
  r->ceres = a.consistent ? EstimateConsistent(arm, r->base, data, r->unconstrained,
                                               StandardParameters(robot, arm), cons, r->log_path)
                          : r->unconstrained;
}

// A Ceres fit that stopped at its iteration cap has not converged: said,
// never passed off as an estimate at its tolerance.
void WarnNotConverged(const CeresEstimate& e, const std::string& which, int cap,
                      IdentifyResult* r) {
  if (e.termination.find("Maximum number of iterations") == std::string::npos) return;
  r->warnings.push_back("the " + which + " fit stopped at its iteration cap (" +
                        std::to_string(cap) + ") before it converged (" + e.termination +
                        "): its estimate is not at its tolerance");
}

// The estimate of the method (given or chosen) as the result's.
void TakeEstimate(IdentifyResult* r) {
  const IdentifyOptions& a = r->options;
  const auto choose = [&](const Eigen::VectorXd& theta, const Eigen::VectorXd& sd,
                          const Eigen::VectorXd& rms, double cond) {
    r->theta = theta;
    r->std_dev = sd;
    r->residual_rms = rms;
    r->condition_number = cond;
  };
  if (a.method == "ceres") {
    choose(r->ceres.theta, r->ceres.std_dev, r->ceres.residual_rms, r->ceres.condition_number);
  } else if (a.method == "wls") {
    choose(r->wls.theta, r->wls.std_dev, r->wls.residual_rms, r->wls.condition_number);
  } else {
    choose(r->ols.theta, r->ols.std_dev, r->ols.residual_rms, r->ols.condition_number);
  }
}

// Torque prediction RMS per joint on the validation set, every method, and
// the chosen method's prediction for the figure.
void Validate(const Regression& vd, const Eigen::VectorXd& description, IdentifyResult* r) {
  r->validation_rms_description = JointRms(vd.tau - vd.Y * description, vd.joints);
  const int n = static_cast<int>(r->joints.size());
  const bool ceres = r->options.method == "ceres";
  auto rms = [&](const Eigen::VectorXd& theta, const Eigen::VectorXd& sigmoid) {
    // The linear estimates use the tanh shape on sigmoid joints.
    return JointRms(vd.tau - (sigmoid.size() ? vd.Predict(theta, sigmoid) : vd.Y * theta), n);
  };
  const Eigen::VectorXd chosen_sigmoid = ceres ? r->ceres.sigmoid : Eigen::VectorXd();
  r->validation["chosen"] = rms(r->theta, chosen_sigmoid);
  r->validation["ceres"] = rms(r->ceres.theta, r->ceres.sigmoid);
  r->validation["wls"] = rms(r->wls.theta, Eigen::VectorXd());
  r->validation["ols"] = rms(r->ols.theta, Eigen::VectorXd());
  r->validation_rms = r->validation["chosen"];
  r->validation_rms_unconstrained = rms(r->unconstrained.theta, r->unconstrained.sigmoid);
  if (r->options.consistent) r->validation_rms_consistent = r->validation["ceres"];
  r->validation_torque_rms = JointRms(vd.tau, n);
  r->validation_measured = vd.tau;
  r->validation_predicted = chosen_sigmoid.size() ? vd.Predict(r->theta, chosen_sigmoid)
                                                  : Eigen::VectorXd(vd.Y * r->theta);
}

// Standard parameters: the consistent mode's own; otherwise dynamically
// equivalent to the base ones: theta at the base set, zero elsewhere
// (Y pi = Y_I theta for every motion), not a physical body.
Eigen::VectorXd StandardFromEstimate(const IdentifyResult& r, const ArmStructure& arm) {
  const int n13 = arm.numParameters();
  Eigen::VectorXd pi = Eigen::VectorXd::Zero(n13);
  if (r.options.consistent) {
    pi = r.ceres.standard.head(n13);
  } else {
    for (int k = 0; k < r.base.rank; ++k)
      if (r.base.independent[k] < n13) pi[r.base.independent[k]] = r.theta[k];
  }
  // A sigmoid joint's Coulomb column holds f1 in the Ceres estimate; the
  // model's tanh term closest to it has amplitude f1 / 2 (friction_model.h).
  if (r.options.method == "ceres") {
    for (int j = 0; j < arm.n(); ++j)
      if (r.base.sigmoid_column[j] >= 0) pi[arm.coulombFrictionIndex(j)] *= 0.5;
  }
  return pi;
}

// fc+- = fc +- dfc of an asymmetric joint, their standard deviations from
// the covariance of both (the chosen Ceres estimate's; none for least squares).
void AsymmetricCoulomb(const IdentifyResult& r, int kc, int kk, std::vector<FrictionValue>* row) {
  const Eigen::MatrixXd C = r.options.method == "ceres" ? r.ceres.covariance : Eigen::MatrixXd();
  const double v1 = r.std_dev[kc] * r.std_dev[kc];
  const double v2 = r.std_dev[kk] * r.std_dev[kk];
  const double c12 = C.size() ? C(kc, kk) : 0.0;
  row->push_back(
      {"fc_positive", r.theta[kc] + r.theta[kk], std::sqrt(std::max(0.0, v1 + v2 + 2 * c12))});
  row->push_back(
      {"fc_negative", r.theta[kc] - r.theta[kk], std::sqrt(std::max(0.0, v1 + v2 - 2 * c12))});
}

// The friction of each joint as the model states it, with standard
// deviations (of the chosen estimate; the consistent mode's are the
// unconstrained one's).
std::vector<std::vector<FrictionValue>> FrictionRows(const IdentifyResult& r,
                                                     const ArmStructure& arm,
                                                     const FrictionModel& friction) {
  std::vector<std::vector<FrictionValue>> rows(arm.n());
  int constant = 0, sig = 0;
  for (int j = 0; j < arm.n(); ++j) {
    const JointFriction& f = friction.joints[j];
    std::vector<FrictionValue>& row = rows[j];
    auto add = [&](const std::string& name, int k) {
      if (k >= 0) row.push_back({name, r.theta[k], r.std_dev[k]});
    };
    add("fv", r.base.baseIndexOf(arm.viscousFrictionIndex(j)));
    const int kc = r.base.baseIndexOf(arm.coulombFrictionIndex(j));
    if (f.sigmoid && r.options.method == "ceres") {
      add("f1", kc);
      row.push_back({"f2", r.ceres.sigmoid[2 * sig], r.ceres.sigmoid_std_dev[2 * sig]});
      row.push_back({"f3", r.ceres.sigmoid[2 * sig + 1], r.ceres.sigmoid_std_dev[2 * sig + 1]});
    } else {
      add("fc", kc);
    }
    if (f.sigmoid) ++sig;
    if (!f.constantColumn()) continue;
    const int kk = r.base.baseIndexOf(r.base.constantColumnIndex(constant++));
    if (f.asymmetric && kc >= 0 && kk >= 0) {
      AsymmetricCoulomb(r, kc, kk, &row);
    } else {
      add("tau0", kk);
    }
  }
  return rows;
}

std::string Joined(const std::vector<std::string>& paths) {
  std::string out;
  for (const std::string& p : paths) out += (out.empty() ? "" : ", ") + p;
  return out;
}

// A training log read and conditioned: its torques (from currents: the
// first log's torque constants for the others, as for a validation log),
// low-passed and decimated at its own rate, its edges left out and the
// held-out window apart; the first log's figures are the result's
// (decimation, period, edge rows, motor electrics).
struct TrainingLog {
  MotionLog log;          ///< conditioned, every row
  MotionLog train;        ///< the training rows
  std::vector<int> held;  ///< the window's rows
};

TrainingLog ConditionLog(const RobotDescription& robot, const ArmStructure& arm,
                         const LogSource& source, const LogOptions& lo, bool first,
                         IdentifyResult* r, std::vector<double>* torque_constant) {
  const IdentifyOptions& a = r->options;
  const int n = arm.n();
  TrainingLog t;
  const Clock::time_point t_read = Clock::now();
  t.log = source.read(lo, (r->base.rank + n - 1) / n + 1);
  r->seconds_read += SecondsSince(t_read);
  r->log_rows += t.log.rows();
  r->log_path = source.path;  // what the messages below name
  CheckLog(t.log, source.path, arm);
  if (first) {
    *torque_constant = ResolveTorques(&t.log, robot, arm, lo, r);
  } else if (t.log.effort == EffortKind::kCurrent) {
    TorquesFromCurrents(&t.log, robot, *torque_constant);
  }
  WarnBeyondEffortLimits(t.log, robot, arm, r);
  // Parallel filtering and decimation: the torques low-passed with the
  // derivatives' zero-phase filter, then every K-th sample.
  const int decimation =
      a.decimate > 0
          ? a.decimate
          : std::max(1,
                     static_cast<int>(std::floor(1.0 / (MedianStep(t.log) * 2.0 * a.cutoff_hz))));
  if (decimation > 1) {
    for (int j = 0; j < n; ++j) t.log.tau.col(j) = ZeroPhaseLowPass(t.log.t, t.log.tau.col(j), lo);
  }
  if (first) {
    r->decimation = decimation;
    r->detected_period = DetectPeriod(t.log);
    r->edge_rows = EdgeRows(t.log, a.skip_s);
  }
  IdentifyResult rows = *r;  // SplitRows reads this log's edges and decimation
  rows.decimation = decimation;
  rows.edge_rows = EdgeRows(t.log, a.skip_s);
  std::vector<int> train_rows;
  SplitRows(t.log, &rows, &train_rows, &t.held);
  if (first) r->warnings = rows.warnings;
  t.train = SelectRows(t.log, train_rows);
  return t;
}

}  // namespace

IdentifyResult IdentifyLog(const RobotDescription& robot, const std::string& log_path,
                           const LogReader& read_log, const std::string& validate_path,
                           const LogReader& read_validation, const IdentifyOptions& options) {
  std::vector<LogSource> validation;
  if (!validate_path.empty()) validation.push_back({validate_path, read_validation});
  return IdentifyLogs(robot, {{log_path, read_log}}, validation, options);
}

IdentifyResult IdentifyLogs(const RobotDescription& robot, const std::vector<LogSource>& logs,
                            const std::vector<LogSource>& validation, const IdentifyOptions& a) {
  a.Validate();
  if (logs.empty()) throw InputError("identify: no --log given");
  if (logs.size() > 1 && a.hasWindow()) {
    throw InputError("--validate-window with " + std::to_string(logs.size()) +
                     " training logs: hold out a log of its own with --validate instead");
  }
  const Clock::time_point t_start = Clock::now();
  IdentifyResult r;
  r.robot_urdf = robot.urdf_path;
  for (const LogSource& l : logs) r.log_paths.push_back(l.path);
  for (const LogSource& l : validation) r.validate_paths.push_back(l.path);
  r.log_path = Joined(r.log_paths);
  r.validate_path = Joined(r.validate_paths);
  r.options = a;
  LogOptions lo;
  lo.derivative_cutoff_hz = a.cutoff_hz;
  const ArmStructure arm = BuildArmStructure(robot);
  const int n = arm.n();
  r.joints = arm.joint_names;
  r.num_parameters = arm.numParameters();
  r.friction_chosen = a.friction == "auto";
  r.method_chosen = a.method == "auto";
  const BaseParameters rigid = ComputeBaseParameters(arm, arm.q_lower, arm.q_upper);
  // auto: the least rows of the largest candidate (a constant column each).
  FrictionModel friction = ParseFrictionModel(r.friction_chosen ? "coulomb+offset" : a.friction,
                                              arm.joint_names, "--friction");
  r.base = Physical(WithFriction(rigid, arm, friction), arm, a);
  std::vector<double> torque_constant;
  std::vector<TrainingLog> trained;
  for (size_t i = 0; i < logs.size(); ++i) {
    trained.push_back(ConditionLog(robot, arm, logs[i], lo, i == 0, &r, &torque_constant));
  }
  r.log_path = Joined(r.log_paths);
  const Clock::time_point t_regression = Clock::now();
  std::vector<MotionLog> train;
  for (const TrainingLog& t : trained) train.push_back(t.train);
  r.samples_used = 0;
  for (const MotionLog& t : train) r.samples_used += t.rows();
  if (r.friction_chosen) {
    r.options.friction = ChooseFriction(arm, rigid, train, &r);
    friction = ParseFrictionModel(r.options.friction, arm.joint_names, "--friction");
    r.base = Physical(WithFriction(rigid, arm, friction), arm, a);
  }
  for (const JointFriction& f : friction.joints) r.friction_models.push_back(f.name());
  const std::vector<std::string> names = arm.parameterNames();
  for (int k : r.base.unidentifiable) r.unidentifiable.push_back(names[k]);
  const Regression data = StackLogs(arm, r.base, train);
  r.seconds_regression = SecondsSince(t_regression);
  const Clock::time_point t_estimation = Clock::now();
  Estimate(data, robot, arm, &r);
  WarnNotConverged(r.unconstrained, "Ceres", CeresOptions{}.max_iterations, &r);
  if (a.consistent) {
    WarnNotConverged(r.ceres, "physically consistent", ConsistentOptions{}.max_iterations, &r);
  }
  if (r.method_chosen) r.options.method = ChooseMethod(data, arm, &r);
  TakeEstimate(&r);
  if (r.method_chosen || r.friction_chosen) {
    r.cv_torque_rms = JointRms(data.tau, n);
    for (const CandidateScore& c : r.candidates)
      if (c.stage == "method" && c.chosen) r.cv_rms = c.rms;
    if (!r.method_chosen)
      r.cv_rms = CrossValidatedRms(data, r.base, r.options.method, CeresOptionsOf(a, arm), r);
    WarnWorseThanZero("held out in cross-validation", r.cv_rms, r.cv_torque_rms, &r);
  }
  const Eigen::VectorXd description = DescriptionTheta(robot, arm, r.base);
  r.description_rms = JointRms(data.tau - data.Y * description, n);
  // Nothing of the description is fitted: the training rows test it.
  WarnAgainstDescription(r.description_rms, Eigen::VectorXd(), JointRms(data.tau, n),
                         "on the training rows", &r);
  r.seconds_estimation = SecondsSince(t_estimation);
  if (a.hasWindow()) {
    const TrainingLog& t = trained.front();
    Validate(StackRegression(arm, r.base, SelectRows(t.log, t.held), 0), description, &r);
  } else if (!validation.empty()) {
    std::vector<Regression> parts;
    for (const LogSource& v : validation) {
      MotionLog log = v.read(lo, 2);
      if (log.effort == EffortKind::kCurrent) TorquesFromCurrents(&log, robot, torque_constant);
      parts.push_back(StackRegression(arm, r.base, log, EdgeRows(log, a.skip_s)));
    }
    Validate(StackRegressions(parts), description, &r);
  }
  // The estimate against it where it is held out: the validation set, or
  // else the cross-validation.
  if (r.validated()) {
    WarnWorseThanZero("on the validation set", r.validation_rms, r.validation_torque_rms, &r);
    WarnAgainstDescription(r.validation_rms_description, r.validation_rms, Eigen::VectorXd(),
                           "on the validation set", &r);
  } else if (r.cv_rms.size()) {
    WarnAgainstDescription(r.description_rms, r.cv_rms, Eigen::VectorXd(),
                           "held out in cross-validation", &r);
  }
  r.standard = StandardFromEstimate(r, arm);
  r.friction = FrictionRows(r, arm, friction);
  if (!a.free_friction_sign && !a.consistent) WarnAtFrictionBound(r, &r);
  r.seconds_total = SecondsSince(t_start);
  return r;
}

}  // namespace mobman
