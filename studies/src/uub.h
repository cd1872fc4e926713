// `mobman uub`: Monte Carlo verification of the UUB claim of Section 4.1 of
// the paper on the high-fidelity plant, with baselines and a K_D sweep.
#ifndef MOBMAN_STUDIES_UUB_H_
#define MOBMAN_STUDIES_UUB_H_

#include <optional>
#include <string>
#include <vector>

#include "mobman/control/arm_controller.h"
#include "mobman/control/platform_controller.h"

namespace mobman {

/// The study's configuration; maps one-to-one onto studies/configs/uub.yaml.
struct UubConfig {
  int trials = 100;               ///< Monte Carlo trials, >= 1
  int seed = 1;                   ///< every random draw derives from it
  double duration = 10.0;         ///< per trial [s], > 0
  double transient = 5.0;         ///< the ultimate error is the sup of ||a|| after it [s]
  double record_interval = 0.01;  ///< [s]
  std::vector<std::string> baselines = {"pd_gravity", "computed_torque"};
  int series_trials = 6;  ///< trials whose ||a(t)|| is written to series.csv
  // plant (truth) draws
  double payload_min = 0.0;                ///< [kg]
  double payload_max = 1.2;                ///< [kg] (Table 1's maximum payload)
  double mismatch = 0.3;                   ///< true = nominal * U(1 - m, 1 + m), 0 <= m < 1
  double disturbance = 0.5;                ///< amplitude bound per joint [N m], >= 0
  double disturbance_frequency_min = 0.2;  ///< [Hz]
  double disturbance_frequency_max = 2.0;  ///< [Hz]
  // initial errors
  double initial_error_scale = 0.9;  ///< ||a(0)|| <= scale * admissible ball (> 1 allowed, warned)
  double pilot_initial_error = 0.5;  ///< ||a(0)|| of the pilot trials [rad/s], > 0
  // reference
  std::vector<double> reference_start = {0.0, 0.0, 0.0, 0.0, 0.0};
  std::vector<double> reference_goal = {0.8, 0.5, 0.6, -0.5, 0.8};
  double move_time = 3.0;
  std::vector<double> sine_amplitude = {0.15, 0.15, 0.15, 0.15, 0.15};
  double sine_frequency = 0.4;
  /// The arm controller's nominal model: "robot" (the robot files' values,
  /// no payload: each trial's plant differs from it by the random mismatch),
  /// "identified" (studies/models/rv-m1-identified.yaml, identified by the
  /// idloop pipeline) or an identified model file (relative paths from the
  /// configuration file's directory).
  std::string nominal_model = "robot";
  // controller
  ArmControllerOptions controller;  ///< law is ignored: MENN, then each baseline
  double sample_rate = 0.0;         ///< 0: continuous controller states; > 0: sampled [Hz]
  // integrator
  double rtol = 1e-4;
  double atol_q = 1e-6, atol_u = 1e-5, atol_z = 1e-4, atol_controller = 1e-4;
  /// BDF order limit of the whole robot's runs (2: A-stable; the whole robot
  /// has lightly damped modes that orders 3-5 resolve with tiny steps).
  int whole_robot_max_order = 2;
  long max_jacobian_age = 51;     ///< CVODE's msbj (as navigate's closed_loop.max_jacobian_age)
  int max_newton_iterations = 3;  ///< CVODE's maxcor (closed_loop.max_newton_iterations)
  // subsystems: "arm_fixed_base", "arm_on_platform", "platform" (the last two
  // come from the same runs of the whole robot)
  std::vector<std::string> subsystems = {"arm_fixed_base", "arm_on_platform", "platform"};
  // the platform's velocity reference: segment i holds [v_i, omega_i] from times_i
  std::vector<double> platform_times = {0.0, 3.0, 6.0};
  std::vector<double> platform_v = {0.3, 0.4, 0.2};       ///< [m/s]
  std::vector<double> platform_omega = {0.0, 0.3, -0.2};  ///< [rad/s]
  double platform_ramp_time = 1.0;                        ///< [s]
  double wheel_disturbance = 0.5;  ///< amplitude bound on each wheel joint [N m], >= 0
  PlatformControllerOptions platform_controller;
  /// The whole robot's acceleration estimates (the MENNs' qddot inputs) are
  /// first-order filters of the speeds with this time constant [s], > 0.
  double acceleration_filter_time_constant = 0.005;
  // negative controls: deliberately broken loops the verification must find violated
  std::vector<std::string> negative_controls = {"adaptation_off", "robust_sign_as_printed",
                                                "kd_hundredth", "disturbance_beyond_bound",
                                                "platform_gains_hundredth"};
  int negative_control_trials = 3;  ///< the first trials' plants, per control
  // bound constants: absent (nullopt) = estimated from pilot trials
  int pilot_trials = 8;
  double margin = 1.2;  ///< safety factor on the estimated constants, >= 1
  std::optional<double> epsilon_n, z_m, r_x;
  // K_D sweep
  std::vector<double> kd_sweep = {2.5, 5.0, 10.0, 20.0, 40.0};
  int kd_sweep_trials = 8;

  UubConfig();
  /// Throws InputError naming the field, its value and the bound.
  void Validate() const;
};

/// Reads a configuration file (keys as in studies/configs/uub.yaml; missing
/// keys keep their defaults). Throws InputError naming the file, the line
/// and the key, including for an unknown key.
UubConfig LoadUubConfig(const std::string& path);

}  // namespace mobman

#endif  // MOBMAN_STUDIES_UUB_H_
