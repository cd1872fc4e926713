study: navigate                 # navigate | accuracy | uub
base: ../scenarios/section5.yaml   # the study's file the values are written into
                                # (relative to the sweep file; default: the
                                # study's shipped one: scenarios/section5.yaml,
                                # configs/accuracy.yaml, configs/uub.yaml)
args: [--t-max, "120"]          # more arguments of every run (not --out,
                                # --force, --scenario, --config)
grid:                           # every combination, the last key fastest
  run.planner: [fuzzy-band, dwa]
  closed_loop.velocity_ramp: [0.2, 0.4]
random:                         # `count` draws for each grid combination
  count: 10
  seed: 1                       # each point draws from (seed, point index)
  uniform:     {platform.max_speed: [0.2, 0.4]}
  log_uniform: {closed_loop.rtol: [1.0e-5, 1.0e-3]}   # a key is swept once
  integer:     {sonar.seed: [1, 1000]}
  choice:      {closed_loop.arm_law: [menn, pd_gravity]}
worlds:                         # navigate only: random worlds instead of base
  count: 20
  seed: 1
metrics: [status, reached_goal, time_to_goal]   # summary.json keys, dotted
                                # for nested ones (paper_checks.slows_in_doorway.pass)
