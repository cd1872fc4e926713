# mobman idloop: identification closing the loop. The arm on the plant
# carries a payload its prior model does not know; it is excited, identified
# from the measured log, and the identified model drives the arm controller.
# These are the built-in defaults; docs/identification.md explains them.

excite:                     # the excitation run: the sections of studies/configs/excite.yaml
  excitation: {harmonics: 5, base_frequency: 0.1, evaluations: 1500, seed: 1}
  run: {duration: 20.0, rate: 1000, payload: 0.5, controller: computed_torque}
  sensors: {encoder_counts: 4096, current_noise: 0.01, seed: 2}

identify:                   # as mobman identify's options
  method: ceres
  loss: huber
  loss_scale: 1.345
  consistent: true          # a physical arm for the controller
  cutoff: 20.0              # derivative filter [Hz]

tracking:                   # fresh references: minimum-jerk move plus a sinusoid on every joint
  trials: 4
  seed: 3
  duration: 8.0             # [s]
  transient: 1.0            # error RMS over t >= transient [s]
  laws: [computed_torque, menn]   # each with the prior, identified and true model
  move_time: 3.0
  sine_amplitude: 0.15      # [rad]
  sine_frequency: 0.4       # [Hz]
  range_margin: 0.3         # start and goal this far inside the joint limits [rad]
  rtol: 1.0e-5
