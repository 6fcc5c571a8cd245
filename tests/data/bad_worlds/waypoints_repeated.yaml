# expect: waypoints_repeated.yaml:9:30: error: point 2 repeats point 1 (a leg of zero length) [formation.path.points[2]]
name: waypoints_repeated
duration: 5.0
formation:
  speed: 0.5
  path:
    kind: waypoints
    corner_radius: 1.0
    points: [[0, 0], [5, 0], [5, 0], [5, 5]]
  edges: []
controller: {period: 0.15, arc_progress: speed}
robots:
  - {name: r1, urdf: ../../../models/formsim_diffbot.urdf, start: {x: 0, y: 0, yaw: 0}}
