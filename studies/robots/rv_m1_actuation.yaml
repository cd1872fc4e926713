# mobman actuation file: what URDF cannot say about the robot in
# rv_m1_platform.urdf. SI units throughout. Every value not in the paper
# (all motor constants, gears, friction) is justified in
# docs/robot-parameters.md.
#
# Per motor (paper eqs. 3-4): r [Ohm], L [H], K_T [N m/A], K_e [V s/rad],
# N (motor speed / joint speed), rotor inertia [kg m^2] about the motor axis,
# viscous [N m s/rad] and Coulomb [N m] friction on the joint side, and the
# amplifier's voltage limit [V].

platform:
  root_link: platform
  left_wheel_joint: wheel_left_joint
  right_wheel_joint: wheel_right_joint
  wheel_radius: 0.08        # r_v in eq. 5 [m]
  track: 0.32               # b in eq. 5, distance between the wheels [m]
  com_offset: 0.05          # d in eq. 5, axle midpoint P0 to the platform's centre of mass [m]
  caster_points:            # passive casters' floor contacts, platform frame (x, y) [m]
    - [0.27, 0.14]
    - [0.27, -0.14]
    - [-0.17, 0.14]
    - [-0.17, -0.14]

arm:
  base_link: arm_base
  base_footprint:           # RV-M1 base, 250 x 190 mm (Table 1), arm_base frame (x, y) [m]
    - [0.125, 0.095]
    - [-0.125, 0.095]
    - [-0.125, -0.095]
    - [0.125, -0.095]

payload:                    # point mass at the hand's tip; Table 1 allows up to 1.2 kg
  link: hand
  position: [0.0, 0.0, 0.145]
  mass: 0.0

friction:
  coulomb_smoothing_speed: 0.01   # tanh(qdot / s) smoothing of Coulomb friction [rad/s]

joint_stops:
  stiffness: 2000.0         # one-sided spring beyond a joint's range [N m/rad]
  damping: 1.0              # Hunt-Crossley damping [s/rad]

# How the plant builds the rotors (docs/model.md#rotor-models): gyrostat, the
# rotor-body dynamics without rotor bodies (each rotor's inertia in its
# carrier, its spin as internal angular momentum: 14 fewer states); bodies, a
# rotor body geared to each joint (the same dynamics, the reference); or
# armature, N^2 J_m on the joint's diagonal of the mass matrix only (MuJoCo's
# armature, which neglects the rotors' own angular momentum).
rotor_model: gyrostat

motors:
  waist:
    resistance: 1.6
    inductance: 3.0e-4
    torque_constant: 0.035
    back_emf_constant: 0.035
    gear_ratio: 100
    rotor_inertia: 1.2e-5
    viscous_friction: 0.20
    coulomb_friction: 0.30
    voltage_limit: 12.0
  shoulder:
    resistance: 0.8
    inductance: 1.6e-4
    torque_constant: 0.040
    back_emf_constant: 0.040
    gear_ratio: 160
    rotor_inertia: 2.0e-5
    viscous_friction: 0.40
    coulomb_friction: 0.60
    voltage_limit: 12.0
  elbow:
    resistance: 1.2
    inductance: 2.4e-4
    torque_constant: 0.035
    back_emf_constant: 0.035
    gear_ratio: 120
    rotor_inertia: 1.2e-5
    viscous_friction: 0.20
    coulomb_friction: 0.30
    voltage_limit: 12.0
  wrist_pitch:
    resistance: 2.0
    inductance: 4.0e-4
    torque_constant: 0.030
    back_emf_constant: 0.030
    gear_ratio: 120
    rotor_inertia: 6.0e-6
    viscous_friction: 0.05
    coulomb_friction: 0.10
    voltage_limit: 12.0
  wrist_roll:
    resistance: 2.4
    inductance: 3.6e-4
    torque_constant: 0.025
    back_emf_constant: 0.025
    gear_ratio: 80
    rotor_inertia: 4.0e-6
    viscous_friction: 0.03
    coulomb_friction: 0.05
    voltage_limit: 12.0
  wheel_left_joint:
    resistance: 0.6
    inductance: 1.5e-4
    torque_constant: 0.050
    back_emf_constant: 0.050
    gear_ratio: 50
    rotor_inertia: 3.0e-5
    viscous_friction: 0.5
    coulomb_friction: 0.5
    voltage_limit: 24.0
  wheel_right_joint:
    resistance: 0.6
    inductance: 1.5e-4
    torque_constant: 0.050
    back_emf_constant: 0.050
    gear_ratio: 50
    rotor_inertia: 3.0e-5
    viscous_friction: 0.5
    coulomb_friction: 0.5
    voltage_limit: 24.0
