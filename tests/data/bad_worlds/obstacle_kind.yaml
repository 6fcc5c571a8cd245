# expect: obstacle_kind.yaml:7:24: error: 'kind' = 'sphere' is not one of: box, cylinder, wall, polygon [obstacles[0].kind]
# expect: obstacle_kind.yaml:8:5: error: missing required key 'kind' (one of: box, cylinder, wall, polygon) [obstacles[1].kind]
# expect: obstacle_kind.yaml:9:58: error: the polygon is not convex (or repeats a point, or has three in a line) at this point
# expect: obstacle_kind.yaml:10:66: error: unknown key 'size' in 'obstacles[3]' [obstacles[3].size]
duration: 1.0
obstacles:
  - {name: blob, kind: sphere, radius: 0.3, position: [3, 0]}
  - {name: nokind, radius: 0.3, position: [3, 3]}
  - {name: star, kind: polygon, points: [[0, 0], [2, 0], [1, 0.3], [2, 2], [0, 2]]}
  - {name: extra, kind: cylinder, radius: 0.3, position: [5, 5], size: [1, 1, 1]}
robots:
  - name: first
    urdf: ../../../models/formsim_diffbot.urdf
    start: {x: -3.0, y: 0.0, yaw: 0.0}
