# expect: obstacle_sizes.yaml:7:41: error: value 0 in 'size' is out of range: expected > 0 [m] [obstacles[0].size]
# expect: obstacle_sizes.yaml:8:42: error: 'radius' = -0.2 is out of range: expected > 0 [m] [obstacles[1].radius]
# expect: obstacle_sizes.yaml:9:67: error: 'thickness' = 0 is out of range: expected > 0 [m] [obstacles[2].thickness]
# expect: obstacle_sizes.yaml:10:49: error: a wall's 'from' and 'to' must differ [obstacles[3].to]
duration: 1.0
obstacles:
  - {name: flat, kind: box, size: [1.0, 0.0, 0.5], pose: {x: 3, y: 0}}
  - {name: hole, kind: cylinder, radius: -0.2, position: [3, 3]}
  - {name: thin, kind: wall, from: [0, 5], to: [4, 5], thickness: 0}
  - {name: point, kind: wall, from: [6, 5], to: [6, 5]}
robots:
  - name: first
    urdf: ../../../models/formsim_diffbot.urdf
    start: {x: 0.0, y: 0.0, yaw: 0.0}
