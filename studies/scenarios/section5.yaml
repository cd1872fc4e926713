# The navigation experiment of Section 5 of the paper (Figs. 11-19), the
# default scenario of `mobman navigate`. The paper gives no geometry for
# Fig. 11; this world does what its text says (docs/navigation.md): the
# global planner's shortest route crosses a 1 m doorway from the left room
# (at reduced speed) and takes the north corridor of the right room, where
# the robot drives at steady speed, meets a trolley that comes toward it and
# stops in the corridor, returns to roadmap node E (just past the doorway),
# takes the south corridor and reaches its goal. No route is prescribed:
# the labelled nodes A-E are the roadmap's nodes the route passes.
# Keys: docs/planning.md and docs/navigation.md. Units: m, s, rad.
world:
  bounds: [0, 0, 14, 6]
  obstacles:
    - name: wall_door_south
      polygon: [[5.9, 0], [6.1, 0], [6.1, 3.5], [5.9, 3.5]]
    - name: wall_door_north
      polygon: [[5.9, 4.5], [6.1, 4.5], [6.1, 6], [5.9, 6]]
    - name: island
      polygon: [[7.8, 1.9], [12.0, 1.9], [12.0, 3.2], [7.8, 3.2]]
    - name: wall_north
      polygon: [[6.1, 5.1], [12.0, 5.1], [12.0, 6], [6.1, 6]]
    - name: cabinet
      polygon: [[2.6, 4.6], [4.0, 4.6], [4.0, 6], [2.6, 6]]
  arm_obstacles:             # 3-D, for the arm's reactive planner (Section 3.1); the platform
    - name: duct            # passes below: an overhead duct across the north corridor
      box: {center: [7.9, 4.2, 1.2], size: [0.3, 1.8, 0.2]}
  moving:
    - name: trolley
      footprint: [[-0.3, -0.85], [0.3, -0.85], [0.3, 0.85], [-0.3, 0.85]]
      waypoints: [[0, 13.3, 4.15, 0], [28, 13.3, 4.15, 0], [40, 10.6, 4.15, 0]]
robot:
  footprint_margin: 0.0
roadmap:
  nodes: 600
  neighbours: 10
  turning_radius: 0.5
  resolution: 0.02
  clearance: 0.1
  seed: 3
  labels:
    A: [2.2, 1.6, 0.6]
    B: [4.8, 4.0, 0.0]
    E: [7.0, 4.0, 0.0]
    C: [12.6, 3.7, -0.3]
    D: [7.4, 1.0, -1.5708]
query:
  start: [0.8, 1.0, 0.0]
  goal: [13.2, 3.6, 1.5708]
sonar:
  count: 16
  beam_width: 0.26
  max_range: 3.0
  noise_sd: 0.01
  rate: 10
  seed: 1
platform:
  max_speed: 0.5            # 65 % of the wheels' no-load speed (docs/robot-parameters.md)
  min_speed: 0.05
  arrive_tolerance: 0.04    # the goal within 4 cm: the payload lands near closed_loop.task_point
band:
  longest_edge: 1.5         # chi of e_v: the rule base slows down within about 0.9 chi of the goal
navigator:
  memory_radius: 0.4
run:
  dt: 0.05
  t_max: 300
  planner: fuzzy-band
paper_checks:
  doorway: [5.9, 3.5, 6.1, 4.5]  # the opening between wall_door_south and wall_door_north
closed_loop:
  payload: 1.0              # at the hand [kg] (Table 1: up to 1.2 kg with the hand)
  task_pose: [0.0, 0.7, 0.9, 0.4, 0.0]   # Fig. 19: at the goal the arm reaches forward with it
  task_point: [13.2, 4.416, 0.63]        # where the payload goes: query.goal's x, y are placed for it
