# expect: obstacle_overlaps_start.yaml:5:5: error: obstacle 'pillar' overlaps robot 'first' (
# expect: obstacle_overlaps_start.yaml:8:5) at its start pose: their collision shapes intersect at t = 0; move one of them
duration: 1.0
obstacles:
  - {name: pillar, kind: cylinder, radius: 0.3, position: [1.1, 2.0]}
  - {name: far_wall, kind: wall, from: [0, 5], to: [4, 5]}
robots:
  - name: first
    urdf: ../../../models/formsim_diffbot.urdf
    start: {x: 1.0, y: 2.0, yaw: 0.0}
