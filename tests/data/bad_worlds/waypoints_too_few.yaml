# expect: error: a open waypoints path needs at least 2 points, got 1 [formation.path.points]
name: waypoints_too_few
duration: 5.0
formation:
  speed: 0.5
  path: {kind: waypoints, points: [[0, 0]], corner_radius: 1.0}
  edges: []
controller: {period: 0.15, arc_progress: speed}
robots:
  - {name: r1, urdf: ../../../models/formsim_diffbot.urdf, start: {x: 0, y: 0, yaw: 0}}
