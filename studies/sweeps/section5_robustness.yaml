# The paper's experiment on other samples of its roadmap: the shipped
# scenario (studies/scenarios/section5.yaml) with roadmap.seed 1 ... 50, each
# with two seeds of the sonar noise and the MENNs' initial weights (what
# `mobman navigate --seed S` sets). aggregate.csv has the rate of arrival,
# of each paper check and of contact, and the operating envelope each run
# used (the shoulder's, joint 1, of the arm's quantities) with whether it
# left the certified one; sweep.json's all_runs the sweep-wide extremes (the
# largest envelope any run used); results.csv every run.
# docs/navigation.md#robustness.
#   mobman sweep studies/sweeps/section5_robustness.yaml --jobs 2
study: navigate
grid:
  roadmap.seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20,
                 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31, 32, 33, 34, 35, 36, 37, 38, 39, 40,
                 41, 42, 43, 44, 45, 46, 47, 48, 49, 50]
  sonar.seed+closed_loop.seed: [1, 2]
metrics: [status, success, reached_goal, collisions, arm.collisions, arm.min_clearance,
          time_to_goal, replans, paper_checks.slows_in_doorway.pass,
          paper_checks.steady_speed_after_doorway.pass,
          paper_checks.only_waist_and_shoulder_move.pass,
          paper_checks.returns_to_node_e_and_replans.pass,
          paper_checks.goal_without_collision_stable.pass, time_simulated,
          envelope.all.v, envelope.all.omega, envelope.all.v_dot, envelope.all.omega_dot,
          envelope.all.arm_speed.1, envelope.all.arm_acceleration.1, envelope.all.force.1,
          envelope.all.force_rate.1, envelope.turning.arm_speed.1, envelope.turning.force.1,
          envelope_monitor.left_certified_envelope, envelope_monitor.records_outside]
