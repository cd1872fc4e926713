# mobman accuracy: the default study (`mobman accuracy` with no --config).
# Every key maps one-to-one onto mobman::AccuracyConfig (studies/src/accuracy.h);
# a test checks that these values are the struct's defaults.
duration: 10.0            # simulated time [s]
sample_interval: 0.05     # global error measured at these instants [s]
seed: 0                   # the study draws nothing at random (--scenario-seed N draws its scenario); kept for the sweep runner

scenario:                 # full robot: voltage-level PD reach while the platform turns
  q0: [0.0, 0.0, 0.0, 0.0, 0.2, 1.2, 0.5, 0.0]   # x, y, theta, arm joints (URDF order) [m, rad]
  arm_goal: [1.2, 0.8, 0.4, -0.6, 1.0]           # arm joint goal [rad]
  kp: 40.0                # u = kp (q_goal - q) - kd qdot  [V/rad]
  kd: 4.0                 # [V s/rad]
  wheel_right_volts: 8.0  # held wheel voltages [V]: the platform turns left
  wheel_left_volts: 5.0
  payload: 0.0            # at the hand [kg]
  friction: true          # viscous and smooth Coulomb joint friction (false: none)
  joint_stops: true       # the arm's joint stops (false: none)

scenarios:                # further scenarios after this one, each its own adaptive sweep and verdict
  names: [arm_into_stop, turn_near_saturation]  # shoulder and elbow driven into their stops; wheels at 0.95 of their limit
  duration: 3.0           # each one's run [s]
  adaptive: [cvode, rk-merson, cpodes]          # the integrators swept on them (at sweep.tolerances)

reference:
  rtol: 1.0e-10           # CVODE reference; checked against CPodes at the same accuracy

sweep:
  adaptive: [cvode, rk-merson, cpodes, semi-explicit-euler2]
  tolerances: [1.0e-3, 1.0e-4, 1.0e-5, 1.0e-6, 1.0e-7, 1.0e-8]
  fixed: [euler, rk4]
  steps: [4.0e-4, 2.0e-4, 1.0e-4]   # [s]
  max_steps: 300000       # per run; a run that needs more is reported as failed
  proportionality: 30.0   # the tolerance-proportionality verdict: each adaptive run's error
                          # strictly below the looser tolerance's and at most this times its rtol
  cvode_newton_coefficient: 0.001  # CVODE's Newton convergence coefficient (its default 0.1
                          # lets a stale Jacobian's corrector error through in the friction's
                          # zero-speed region: docs/accuracy.md)
  locate_events: true     # CVODE locates the model's switching functions' zeros (stops,
                          # saturation, friction's zero speed) and restarts at each kink

inductance_sweep:         # every motor's L set to each value, shorter runs
  values: [2.0e-2, 2.0e-3, 2.0e-4, 2.0e-5, 2.0e-6]   # [H]
  duration: 0.2           # [s]
  rtol: 1.0e-6
  integrators: [cvode, rk-merson, rk4]
  rk4_step: 1.0e-4        # [s]

rotor_models:             # docs/model.md#rotor-models; each against the robot's own rotor_model
  compare: [bodies, armature]  # bodies, armature or gyrostat: its error against the reference, and its cost
  integrators: [cvode]    # adaptive; each at rtol on both models
  rtol: 1.0e-6
