# mobman uub: Monte Carlo verification of the UUB claims of the robust MENN
# controllers (Section 4 of the paper) on the high-fidelity plant: the
# paper's theorem from its premises, and a tight bound for the arm on a fixed
# base, the arm on the moving platform and the platform, with negative controls.
# These are the built-in defaults; docs/uub.md explains every field and
# docs/control.md the bound. Units SI.

trials: 100                 # Monte Carlo trials per subsystem
seed: 1                     # every random draw derives from it
duration: 10.0              # per trial [s]
transient: 5.0              # the ultimate error is sup ||a(t)|| for t >= transient [s]
record_interval: 0.01       # [s]
baselines: [pd_gravity, computed_torque]   # run on the same trials
series_trials: 6            # trials whose ||a(t)|| goes to series.csv and the plot
nominal_model: robot        # the arm controller's nominal model: robot (the files' values, no
                            # payload), identified (studies/models/rv-m1-identified.yaml) or a file

plant:                      # the true plant of each trial
  payload_min: 0.0          # payload at the hand, uniform in [min, max] [kg]
  payload_max: 1.2          # Table 1's maximum payload
  mismatch: 0.3             # each link's mass and inertia, each motor's r, L, K_T = K_e,
                            # rotor inertia, viscous and Coulomb friction: nominal * U(1 - m, 1 + m)
  disturbance: 0.5          # joint torque disturbance A_i sin(2 pi f_i t + phi_i), A_i <= this [N m]
  disturbance_frequency: [0.2, 2.0]   # f_i uniform in this range [Hz]
  probe: 0.1                # the damping verdict's probe: motor k (the arm's joints, then the
  probe_frequency: 8.0      # wheels) gets probe * sin(2 pi probe_frequency (1 + 0.1 k) t) [N m, Hz]

initial_error:
  scale: 0.9                # ||a(0)|| uniform in the ball of radius scale * (eq. 36); > 1 is
                            # allowed (outside the ball: warned, the theorem does not apply)
  pilot: 0.5                # ||a(0)|| of the pilot trials, which set the ball [rad/s]

reference:                  # minimum-jerk move start -> goal, plus a sinusoid on every joint
  start: [0.0, 0.0, 0.0, 0.0, 0.0]
  goal: [0.8, 0.5, 0.6, -0.5, 0.8]
  move_time: 3.0
  sine_amplitude: [0.15, 0.15, 0.15, 0.15, 0.15]
  sine_frequency: 0.4

controller:
  kd: 10.0                  # K_D of eq. (15) [N m s/rad]
  lambda: 5.0               # a = edot + lambda e [1/s]
  kz: 0.05                  # K_z of eq. (38)
  z_max: 20.0               # Z_M of eq. (38)
  nominal_feedforward: true # f1_hat = f1_0 (nominal model) + MENN
  sample_rate: 0.0          # 0: continuous controller states; > 0: sampled at this rate [Hz]
  current:
    kp: 20.0                # K_P of eq. (18) [V/A]
    rho2: 2.0               # rho_2 of eq. (41) [V]
    eps2: 0.05              # eps_2 of eq. (41) [V]
    derivative_time_constant: 0.002   # filter giving dI_ad/dt [s]
  menn:
    hidden: 8
    context_time_constant: 0.05       # T_c of the context units [s]
    gain_w: 20.0            # G1 of eq. (39)
    gain_v: 5.0             # G2 of eq. (40)
    e_modification: 0.05    # k of eqs. (39)-(40)
    initial_v_scale: 0.5    # V(0) uniform in [-s, s], W(0) = 0

integrator:                 # CVODE on [plant; controller states]
  rtol: 1.0e-4
  atol_q: 1.0e-6
  atol_u: 1.0e-5
  atol_z: 1.0e-4
  atol_controller: 1.0e-4
  whole_robot_max_order: 2  # BDF order of the whole robot's runs (2 is A-stable; its lightly
                            # damped modes held orders 3-5 at microsecond steps)
  max_jacobian_age: 51      # CVODE: steps a Jacobian is reused at most (msbj), >= 1
  max_newton_iterations: 3  # CVODE: Newton iterations per step (maxcor), 1..100

bounds:                     # constants of eqs. (35)-(37); a number here replaces the estimate
  pilot_trials: 8           # per plant (fixed base, whole robot); they also set the tight
                            # bound's disturbance bound W_bar = margin * their sup ||w||
  margin: 1.2               # safety factor on the estimated eps_N and Z_M
  epsilon_n: estimate
  z_m: estimate
  r_x: estimate

kd_sweep:
  values: [2.5, 5.0, 10.0, 20.0, 40.0]
  trials: 8                 # the first trials, rerun at each K_D

subsystems: [arm_fixed_base, arm_on_platform, platform]   # the last two: the same whole-robot runs

platform:                   # the whole robot's runs: the platform drives this reference
  reference:                # segment i holds [v_i, omega_i] from times_i (minimum-jerk ramps)
    times: [0.0, 3.0, 6.0]
    v: [0.3, 0.4, 0.2]      # [m/s]
    omega: [0.0, 0.3, -0.2] # [rad/s]
    ramp_time: 1.0
  disturbance: 0.5          # wheel torque disturbance amplitude bound [N m], as plant.disturbance
  acceleration_filter_time_constant: 0.005   # the MENNs' acceleration estimates [s]
  controller:               # eqs. (49), (58)
    k_v: 1500.0
    k_omega: 150.0
    kz: 0.05
    z_max: 20.0

envelope:                   # the whole robot's runs draw their references within a navigation
                            # scenario's planner limits (docs/uub.md#operating-envelope):
  scenario: section5        # section5 (the shipped scenario), a scenario file, or none
                            # (platform.reference and reference.* for every run)
  arm_margin: 0.2           # arm targets: per joint the range of the scenario's arm poses
                            # (travel, narrow, task) widened by this, within the joint limits [rad]
  limit_margin: 0.1         # the trials drive this fraction beyond the scenario's limits (speeds,
                            # accelerations, arm speed, F_art's bound and rate): navigation's
                            # references overshoot their planner's limits by a few per cent
  from_runs: ""             # a directory of navigate runs whose references the trials replay
                            # (mobman uub --from-runs); empty: none

negative_controls:          # deliberately broken loops; the verification must find each violated
  names: [adaptation_off, robust_sign_as_printed, kd_hundredth, disturbance_beyond_bound,
          platform_gains_hundredth]       # the last: the platform controller's bound
  trials: 3                 # the first trials' plants, per control

damping:                    # the damping verdict (docs/uub.md#the-damping-verdict)
  tolerance: 0.1            # a loop holds if it delivers >= 1 - this of the design's damping
  losses: [0.05, 0.1, 0.15, 0.2, 0.3]   # its power: the design's arm damping lowered by these fractions
