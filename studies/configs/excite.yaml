# mobman excite: an excitation trajectory for identification, run on the
# high-fidelity plant. These are the built-in defaults; docs/identification.md
# explains every field. Units SI.

excitation:                 # finite Fourier series per joint (Swevers et al. 1997)
  harmonics: 5              # per joint
  base_frequency: 0.1       # f_f [Hz]; the period is 1 / f_f
  range_margin: 0.15        # kept from each joint limit of the URDF [rad]
  speed_fraction: 0.6       # of each joint's URDF velocity limit
  acceleration_limit: 3.0   # every joint [rad/s^2]
  samples: 100              # regressor samples per period for the condition number
  evaluations: 1500         # condition-number evaluations of the search
  seed: 1                   # the search's random starts and mutations

run:
  duration: 20.0            # [s], two periods
  ramp_time: 3.0            # the oscillation fades in from rest over this [s]
  rate: 1000                # log rate [Hz]
  payload: 0.5              # at the hand [kg]: part of the truth, unknown to the controller
  controller: computed_torque   # pd_gravity, computed_torque or menn (with the prior model)
  rtol: 1.0e-5              # CVODE relative tolerance

sensors:
  encoder_counts: 4096      # per motor revolution (0: no quantisation); joint resolution
                            # 2 pi / (counts N)
  current_noise: 0.01       # standard deviation of the current sensors [A]
  seed: 2                   # the sensor noise
