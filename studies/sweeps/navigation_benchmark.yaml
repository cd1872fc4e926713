# The randomised navigation benchmark: seeded worlds (two rooms joined by a
# doorway of random position and width, boxes that make narrow passages,
# discs crossing the right room at random times), each driven by the
# paper's planner (the fuzzy elastic band) and by the dynamic-window
# baseline, in closed loop on the plant. aggregate.csv has per planner the
# success rate, collisions, time to goal, path length, minimum clearance and
# minimum stability margin. docs/sweeps.md.
#   mobman sweep studies/sweeps/navigation_benchmark.yaml --jobs 2
study: navigate
worlds:
  count: 100
  seed: 1
grid:
  run.planner: [fuzzy-band, dwa]
args: [--t-max, "240"]
metrics: [status, reached_goal, collisions, time_to_goal, path_length, min_clearance,
          min_stability_margin, replans, time_simulated, realtime_factor]
