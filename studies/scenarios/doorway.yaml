# The planning scenario shipped with mobman: two rooms joined by a 1 m
# doorway, an island in the right room with a corridor on either side,
# roadmap nodes A-E labelled, a trolley that slides into the lower corridor
# (the map does not know it; the sonar sees it) and cuts the band there.
# Keys: docs/planning.md. Units: m, s, rad.
world:
  bounds: [0, 0, 10, 6]
  obstacles:
    - name: wall_south
      polygon: [[4.9, 0], [5.1, 0], [5.1, 2.5], [4.9, 2.5]]
    - name: wall_north
      polygon: [[4.9, 3.5], [5.1, 3.5], [5.1, 6], [4.9, 6]]
    - name: island
      polygon: [[6.5, 1.5], [8.5, 1.5], [8.5, 4.5], [6.5, 4.5]]
    - name: pillar
      disc: {center: [2.2, 4.6], radius: 0.3}
  moving:
    - name: trolley
      footprint: [[-0.2, -0.8], [0.2, -0.8], [0.2, 0.8], [-0.2, 0.8]]
      waypoints: [[0, 7.5, -2.0], [6, 7.5, 0.75]]
robot:
  footprint_margin: 0.0
roadmap:
  nodes: 1000
  neighbours: 10
  turning_radius: 0.5
  resolution: 0.02
  clearance: 0.1
  seed: 4
  labels:
    A: [3.0, 3.0, 0.0]
    B: [6.0, 3.0, 0.0]
    C: [7.5, 5.2, 0.0]
    D: [9.3, 1.0, 1.5708]
    E: [9.3, 5.0, -1.5708]
query:
  start: [1.5, 3.0, 0.0]
  goal: [9.3, 3.0, 1.5708]
sonar:
  count: 16
  beam_width: 0.26
  max_range: 3.0
  noise_sd: 0.01
  rate: 10
  seed: 1
run:
  dt: 0.05
  t_max: 300
  planner: fuzzy-band
