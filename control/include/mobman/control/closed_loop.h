// The closed loop of the controllers and the high-fidelity plant: the
// controllers' continuous states (MENN weights, context units, filters) are
// integrated by CVODE together with the plant's [q, u, z], so what is
// simulated is the system the UUB theorem of the paper speaks of; or, in the
// sampled-data mode, the controllers run at a fixed rate with zero-order
// hold of the voltages (docs/control.md).
#ifndef MOBMAN_CONTROL_CLOSED_LOOP_H_
#define MOBMAN_CONTROL_CLOSED_LOOP_H_

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "mobman/control/arm_controller.h"
#include "mobman/control/platform_controller.h"
#include "mobman/integrators/simbody_cvode.h"
#include "mobman/model/plant.h"

namespace mobman {

/// How ClosedLoop integrates the plant with its controllers (CVODE settings, recording, fault
/// injection).
struct ClosedLoopOptions {
  /// Tolerances of the plant's states; min_step 1e-10 s (four orders below
  /// the fastest time constant, the current loops' ~15 us) makes a
  /// non-finite signal end the run instead of collapsing the step.
  CvodeOptions integrator = [] {
    CvodeOptions o;
    o.min_step = 1e-10;
    return o;
  }();
  double atol_controller = 1e-6;  ///< absolute tolerance of the controller states, > 0
  /// 0: continuous controllers integrated with the plant; > 0: sampled-data
  /// control at this rate [Hz]: the digital controller computes the desired
  /// currents at the samples (zero-order hold, its states advanced by forward
  /// Euler over the period, the current command's rate by the backward
  /// difference) and the servo amplifiers close the current loops of eq. (18)
  /// in continuous time, as on a real robot.
  double sample_rate = 0.0;
  /// Time constant of the filters whose derivatives estimate the
  /// accelerations measured for x_1 on a mobile base [s], > 0.
  double acceleration_filter_time_constant = 5e-3;
  double record_interval = 0.01;  ///< [s], > 0
  /// Continuous mode: the integrator stops exactly at every record instant
  /// (never steps past it), so the record callback may change what the
  /// controllers' references do after it (a planner's commands) without
  /// the integrator having used the old ones beyond it. The references must
  /// stay continuous there (the solver is not restarted).
  bool stop_at_records = false;
  /// Fault injection (`docs/reliability.md#fault-injection`): from this time
  /// the arm's voltages are applied with the wrong sign, as by motors wired
  /// the wrong way round: positive feedback, the arm's control diverges.
  /// Infinity: never.
  double arm_voltage_reversed_from = std::numeric_limits<double>::infinity();
  /// F_art of eq. (15) at time t [N m] (n arm joints), the arm's reactive
  /// planner's force that the arm controller adds to its known torques
  /// (ArmMeasurement::artificial_force). It must be C1 in t (the solver is
  /// not restarted where it changes). Empty: none.
  std::function<Eigen::VectorXd(double t)> artificial_force;
  void Validate() const;
};

/// One recorded instant.
struct ClosedLoopSample {
  double t = 0.0;
  Eigen::VectorXd q, nu, currents,
      voltages;                         ///< plant coordinates, speeds, currents, applied voltages
  ArmOutput arm;                        ///< valid with an arm controller
  PlatformOutput platform;              ///< valid with a platform controller
  const double* x = nullptr;            ///< controller state (size size())
  const SimTK::State* state = nullptr;  ///< plant state, realized to Velocity
};

/// How a closed-loop run ended: success or what failed and when, the time reached and CVODE's
/// counters.
struct ClosedLoopSummary {
  bool ok = true;
  std::string message;  ///< what failed and when (empty on success)
  double t_end = 0.0;   ///< time reached [s]
  cvode::Statistics statistics;
  bool stopped_by_recorder = false;
};

/// The plant driven by an arm controller and, on a mobile plant, a platform
/// controller (either may be null). Not thread-safe; one per thread.
class ClosedLoop : public VoltageLaw, public StateAugmentation {
 public:
  /// The controllers are not owned and must outlive the loop. Throws
  /// InputError if their sizes do not fit the plant.
  ClosedLoop(Plant& plant, const ArmController* arm, const PlatformController* platform,
             const ClosedLoopOptions& options);
  ~ClosedLoop() override;

  /// [arm filters; platform filters; acceleration filters (mobile, with a
  /// platform controller or platform inputs); arm MENN; platform MENN]: the
  /// controllers' stiff parts first, their MENN weights last (numSlow()).
  int size() const override { return n_arm_x_ + n_platform_x_ + n_filter_; }
  int numSlow() const override { return arm_slow_ + platform_slow_; }
  /// Controller state at the plant state s (realized to Velocity).
  Eigen::VectorXd initialState(const SimTK::State& s, std::uint64_t seed) const;
  /// The start held under control (every study's start at rest): sets the
  /// plant's armature currents in s to the controllers' first desired
  /// currents (I_ad of eq. 18 for the arm's motors, the platform
  /// controller's i_d for the wheels'; a motor without a controller keeps
  /// its current), realizes s to Velocity and returns the controller state
  /// there. s must be realized to Velocity.
  Eigen::VectorXd restingStart(SimTK::State& s, std::uint64_t seed) const;

  /// Simulates from (s0, x0) to duration; record is called at t0 and every
  /// record_interval (return false to stop). Numerical failures are in the
  /// summary, not thrown.
  ClosedLoopSummary Run(const SimTK::State& s0, const Eigen::VectorXd& x0, double duration,
                        const std::function<bool(const ClosedLoopSample&)>& record);

  // VoltageLaw
  void Compute(const Plant& plant, const SimTK::State& state,
               Eigen::VectorXd* voltages) const override;
  // StateAugmentation
  double absoluteTolerance(int) const override { return options_.atol_controller; }
  void Load(double t, const double* x) override;
  void Derivatives(const SimTK::State& s, double* xdot) override;
  bool JacobianColumns(const SimTK::State& s, const double* x, int ld, double* columns) override;

 private:
  struct Measured {
    double t = 0.0;
    ArmMeasurement arm;
    PlatformMeasurement platform;
    Eigen::VectorXd nu;  // plant speeds
  };
  Measured Measure(const SimTK::State& s, const double* x) const;
  // Measure plus the controllers' x-independent parts.
  struct Prepared {
    Measured m;
    ArmPrepared arm;
    // Added to the platform's tau_v_bar (the Jacobian's chain rule).
    Eigen::Vector2d platform_offset = Eigen::Vector2d::Zero();
  };
  Prepared Prepare(const SimTK::State& s, const double* x) const;
  // Voltages (commanded, before saturation) and, if xdot, dx/dt.
  void Evaluate(const Prepared& p, const double* x, Eigen::VectorXd* voltages, double* xdot,
                ArmOutput* arm_out, PlatformOutput* platform_out) const;

  Plant& plant_;
  const ArmController* arm_;
  const PlatformController* platform_;
  ClosedLoopOptions options_;
  int n_arm_ = 0;
  int n_arm_x_ = 0, n_platform_x_ = 0, n_filter_ = 0;
  int arm_slow_ = 0, platform_slow_ = 0;
  mutable std::vector<double> xa_, xp_, xa_dot_, xp_dot_;  // controllers' own layouts
  mutable std::vector<double> cache_xdot_;                 // dx/dt of the last Compute()
  mutable bool cache_valid_ = false;
  bool held_mode_ = false;                           // sampled-data: only the current loops run
  Eigen::VectorXd held_current_, held_rate_;         // desired currents and rates, per motor
  Eigen::Matrix2d E_ = Eigen::Matrix2d::Identity();  // true tau_v_bar = E tau_w
  std::vector<double> x_;                            // x seen by the voltage law
  std::vector<int> current_index_;
  Eigen::VectorXd inductance_;
};

}  // namespace mobman

#endif  // MOBMAN_CONTROL_CLOSED_LOOP_H_
