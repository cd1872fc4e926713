// What one closed-loop run measures for the UUB verification of Section 4.1
// of the paper (Mbede et al., see menn.h): the errors the theorem bounds,
// its measured premises (rho_2 of eq. 41, the approximation ball of
// ||x_1||), the tight bound's measurements of docs/control.md, Section 4b
// (the lumped disturbance in the energy metric, the inertia's extremes, the
// skew-symmetry residual of dM/dt - 2 C) for the arm and the platform, and
// the samples of the function the MENN approximates (for the pilots' fit of
// the bound's constants). The uub study records one monitor per run.
#ifndef MOBMAN_CONTROL_UUB_MONITOR_H_
#define MOBMAN_CONTROL_UUB_MONITOR_H_

#include <Eigen/Core>
#include <array>
#include <limits>
#include <string>
#include <vector>

#include "mobman/control/arm_controller.h"
#include "mobman/control/closed_loop.h"
#include "mobman/control/platform_controller.h"
#include "mobman/model/nominal_model.h"
#include "mobman/model/plant.h"

namespace mobman {

/// The tight bound's measurements of one controlled error x (docs/control.md,
/// Section 4b), from t_w = transient / 2 on: sup ||w||_{M^-1} of the lumped
/// disturbance, the extremes of the eigenvalues of M, the energy norm
/// nu = ||x||_M at t_w and its sup after the transient, and the largest
/// skew-symmetry residual |a^T (dM/dt / 2 - C) a| / ||a||^2 [N m s/rad] (the
/// arm; the platform's M is constant).
struct UubTightMeasure {
  double w_sup = 0.0;           ///< sup ||w||_{M^-1} from t_w on
  double lambda_max_sup = 0.0;  ///< sup lambda_max(M) from t_w on
  /// inf lambda_min(M) from t_w on
  double lambda_min_inf = std::numeric_limits<double>::infinity();
  double nu_tw = std::numeric_limits<double>::quiet_NaN();  ///< ||x||_M at t_w (NaN: not reached)
  double nu_ultimate = 0.0;                                 ///< sup ||x||_M after the transient
  double skew_residual = 0.0;  ///< the largest skew-symmetry residual [N m s/rad]
  /// One sample at time t: the energy norm nu, ||w||_{M^-1} and M's extreme
  /// eigenvalues (ignored before t_w).
  void Add(double t, double t_w, double transient, double nu, double w_m, double lmin, double lmax);
};

/// The probe of the damping verdict (docs/uub.md, "The damping verdict"): a small known
/// torque on every motor, motor k at A sin(2 pi f (1 + 0.1 k) t) (the arm's
/// joints, then the right and the left wheel), above the disturbance's band
/// and within the loop's bandwidth. The monitor correlates it with the
/// errors it drives to measure the damping the loop delivers.
struct DampingProbe {
  double amplitude = 0.0;  ///< [N m]; 0: no probe, no damping measure
  double frequency = 8.0;  ///< motor 0's [Hz]
  /// The probe's torque on each of n_motors motors at t [N m].
  Eigen::VectorXd Torque(double t, int n_motors) const;
  /// Its quadrature: the cosines of the same frequencies, amplitude 1 (the
  /// second instrument).
  Eigen::VectorXd Quadrature(double t, int n_motors) const;
};

/// The damping a loop delivers, measured along a run with the probe as the
/// instrument (docs/uub.md, "The damping verdict"). The design's error equation is
/// M0 x' = -(K_design + C0) x + w; with r = w + f_d, the lumped disturbance
/// less the plant's known disturbance f_d (the probe with it), a loop that
/// delivers K to the true plant M x' = -(K + C) x - f_d + eps has
///   r = (K_design - K) x + (M0 - M) x' + (C0 - C) x + eps.
/// The two-instrument estimate of r = delta K_design x + mu M0 x' (the
/// probe z and its quadrature z_q, which drive x but not eps) gives the
/// delivered fraction 1 - delta of the design's damping (1: all of it),
/// whatever the probe's phase lag and the nominal inertia's error.
struct UubDampingMeasure {
  /// The instruments' moments: rows z, z_q; columns K_design x, M0 x'.
  Eigen::Matrix2d moments = Eigen::Matrix2d::Zero();
  Eigen::Vector2d residual = Eigen::Vector2d::Zero();  ///< [sum z^T r, sum z_q^T r]
  int samples = 0;                                     ///< samples summed
  /// One sample: the probe's generalized force z, its quadrature z_q,
  /// K_design x, M0 x' and r.
  void Add(const Eigen::VectorXd& z, const Eigen::VectorXd& z_q, const Eigen::VectorXd& design_x,
           const Eigen::VectorXd& inertia_xdot, const Eigen::VectorXd& r);
  /// Adds another run's sums (the pooled estimate of several runs).
  void Merge(const UubDampingMeasure& other);
  /// The delivered fraction 1 - delta (NaN: no sample, or moments singular:
  /// the probe drove nothing).
  double fraction() const;
};

/// A run's damping measure in consecutive blocks of time from t_w on,
/// each one period of the probe's frequency spacing (10 / frequency): the
/// verdict's jackknife leaves out one block at a time to know its noise.
struct UubDampingBlocks {
  double block_length = 0.0;              ///< [s]
  std::vector<UubDampingMeasure> blocks;  ///< in time order
  /// The block of time tau after t_w (created as needed).
  UubDampingMeasure& At(double tau);
  /// The Hann taper's weight sin^2(pi s / block_length) of a sample at
  /// tau, s its time since its block began (1 without blocks). The monitor
  /// weights the instruments by it: a block cut square leaks a slow error
  /// into the probe's band by about 1 / (pi df T) of its size (df the
  /// frequencies' distance, T the block), the taper by about its cube, so
  /// the large slow errors of a badly damped loop do not drown the probe's
  /// response (docs/uub.md, "The damping verdict").
  double Taper(double tau) const;
  /// Merges a last block shorter than half the first into the one before.
  void Close();
  /// Every block's sums together.
  UubDampingMeasure total() const;
  /// total().fraction().
  double fraction() const;
};

/// Everything a run measured (NaN where a quantity was not measured: the
/// platform's on a fixed base, the ultimate errors of a run that stopped).
struct UubRunMeasures {
  bool ok = true;       ///< the run reached its end with finite signals
  std::string failure;  ///< why not (the integrator's or the monitor's message)
  double initial_error = std::numeric_limits<double>::quiet_NaN();  ///< ||a(0)|| [rad/s]
  /// sup ||a|| after the transient [rad/s] (NaN: incomplete or not run)
  double ultimate_error = std::numeric_limits<double>::quiet_NaN();
  /// When ||a|| entered the options' bound for good [s] (NaN: never, or
  /// the run stopped).
  double entered_at = std::numeric_limits<double>::quiet_NaN();
  /// The first time after which ||a|| <= 2 ultimate_error [s].
  double settled_at = std::numeric_limits<double>::quiet_NaN();
  double weight_norm_max = 0.0;       ///< sup ||Z_hat||_F
  double weight_norm_ultimate = 0.0;  ///< sup ||Z_hat||_F after the transient
  double rms_error = std::numeric_limits<double>::quiet_NaN();   ///< RMS of ||e|| [rad]
  double peak_error = std::numeric_limits<double>::quiet_NaN();  ///< sup ||e|| after the transient
  double effort_rms = std::numeric_limits<double>::quiet_NaN();  ///< RMS of the arm's ||u|| [V]
  double eta_ultimate = 0.0;   ///< sup ||eta|| (current error) after the transient [A]
  double rho2_measured = 0.0;  ///< sup ||f2 - f2_hat|| of eq. (20) [V]
  double x1_norm_max = 0.0;    ///< sup ||x_1||
  double a_max = 0.0;          ///< sup ||a|| [rad/s]
  /// sqrt(lambda_max / lambda_min) of M_a0 over the pilot fit's samples (1: none).
  double inertia_condition = 1.0;
  UubTightMeasure arm_tight;  ///< the tight bound's measures of a
  /// The platform (mobile runs): ||e_v|| after the transient and its RMS.
  double ev_ultimate = std::numeric_limits<double>::quiet_NaN();
  double ev_rms = std::numeric_limits<double>::quiet_NaN();  ///< RMS of ||e_v||
  UubTightMeasure platform_tight;     ///< the tight bound's measures of e_v (mobile runs)
  UubDampingBlocks arm_damping;       ///< the damping of a the loop delivers (with a probe)
  UubDampingBlocks platform_damping;  ///< the damping of e_v (mobile runs with a probe)
  /// The design's damping rate of e_v with this run's Mv0_bar (mobile runs,
  /// PlatformDampingRate) [1/s]; 0 on a fixed base.
  double platform_rate = 0.0;
  /// With UubMonitorOptions::keep_series: t, ||a||, ||Z_hat||, ||e|| per sample.
  std::vector<std::array<double, 4>> series;
  /// With UubMonitorOptions::pilot_fit: sigma = [1; sigma(V^T x_1)] and the
  /// function the MENN approximates (eq. 10) at each sample from t = 0.
  std::vector<Eigen::VectorXd> fit_sigma;
  std::vector<Eigen::VectorXd> fit_target;  ///< g of eq. (10) at the same samples [N m]
};

/// What a monitor measures and how the design damps the errors.
struct UubMonitorOptions {
  double transient = 5.0;         ///< the ultimate errors are sups after it [s]
  double record_interval = 0.01;  ///< of the closed loop's samples [s]
  /// The bound on ||a|| that entered_at refers to (inf: none).
  double bound = std::numeric_limits<double>::infinity();
  bool mobile = false;       ///< the whole robot: the platform's measures too
  bool pilot_fit = false;    ///< collect the MENN fit's samples from t = 0 (fixed base only)
  bool keep_series = false;  ///< keep the series of the norms
  double lambda = 1.0;       ///< Lambda of the filtered error a = edot + Lambda e
  /// The design's damping of a ([D4], [D5] of docs/control.md): K_D, plus
  /// K_z (||Z_hat||_F + z_max) for the MENN law (with its corrected sign).
  double kd = 0.0;
  bool menn = true;    ///< the MENN law (its robust term damps too)
  double kz = 0.0;     ///< K_z of eq. (38)
  double z_max = 0.0;  ///< z_max of eq. (38)
  /// The platform's design gains (mobile runs) and its nominal Mv0_bar.
  PlatformControllerOptions platform;
  /// The platform controller's nominal Mv0_bar (mobile runs).
  Eigen::Matrix2d platform_mass = Eigen::Matrix2d::Identity();
  /// The probe the plant's disturbance contains (amplitude 0: none): the
  /// damping measures correlate with it from t_w on.
  DampingProbe probe;
};

/// Records the measures of one closed-loop run, sample by sample
/// (ClosedLoop::Run's recorder calls Record). The plant, the nominal model,
/// the references, the true motors and the disturbance law are those of the
/// run and must outlive the monitor.
class UubMonitor {
 public:
  /// true_motors: the plant's arm motors (its true electrics, for the
  /// measured ||f2 - f2_hat||); disturbance: the plant's joint disturbance
  /// (the pilot fit's samples and the damping measures remove it; may be
  /// null without pilot_fit and probe);
  /// platform_reference: the platform's (mobile runs; may be null otherwise).
  UubMonitor(const Plant& plant, const NominalArmModel& nominal, const ArmReference& reference,
             const VelocityReference* platform_reference, std::vector<Motor> true_motors,
             const DisturbanceLaw* disturbance, const UubMonitorOptions& options);

  /// One sample; false (and the run marked failed) if a measured norm is not
  /// finite: the recorder should stop the run.
  bool Record(const ClosedLoopSample& sample);

  /// The measures of the run, once it ended: integration_ok and message are
  /// the integrator's outcome. An incomplete run has no ultimate errors nor
  /// entry times.
  UubRunMeasures Finish(bool integration_ok, const std::string& message) const;

 private:
  void RecordTight(const ClosedLoopSample& smp, const Eigen::VectorXd& q,
                   const Eigen::VectorXd& qd);
  void RecordDamping(const ClosedLoopSample& smp, const Eigen::MatrixXd& M0,
                     const Eigen::VectorXd& adot, const Eigen::VectorXd& w,
                     const Eigen::Vector2d& ev_dot, const Eigen::Vector2d& wv,
                     const Eigen::Vector2d& K);
  double DesignDamping(double weight_norm) const;

  const Plant& plant_;
  const NominalArmModel& nominal_;
  const ArmReference& reference_;
  const VelocityReference* platform_reference_;
  std::vector<Motor> true_motors_;
  const DisturbanceLaw* disturbance_;
  UubMonitorOptions o_;
  Eigen::VectorXd k1_nominal_;
  UubRunMeasures m_;
  std::vector<std::pair<double, double>> norm_a_;  // (t, ||a||) for settled_at
  double sum_e2_ = 0.0, sum_u2_ = 0.0, sum_ev2_ = 0.0;
  long count_ = 0;
  double last_violation_ = -1.0, last_t_ = 0.0;
  double lambda_min_ = std::numeric_limits<double>::infinity(), lambda_max_ = 0.0;
};

/// The damping rate the platform design gives e_v in the energy metric of
/// Mv0_bar: alpha_v = lambda_min(Mv0^-1/2 K_min Mv0^-1/2), K_min =
/// diag(k_v, k_omega) + (K_z z_max + 1) I (eqs. 49, 58 with ||Z_hat|| >= 0) [1/s].
double PlatformDampingRate(const PlatformControllerOptions& o, const Eigen::Matrix2d& Mv0);

/// q_M of the bounds: the error-free part of ||x_1|| over the arm's
/// reference on [0, duration] (2001 samples), with the bias and the context
/// units at their bound (each c_i < 1):
/// ||x_1|| <= sqrt(1 + n_h + 2 ||q_d||^2 + 2 ||qdot_d||^2 + ||qddot_d||^2) + c_x ||a||.
double ArmReferenceBound(const ArmReference& reference, double duration, int hidden);

}  // namespace mobman

#endif  // MOBMAN_CONTROL_UUB_MONITOR_H_
