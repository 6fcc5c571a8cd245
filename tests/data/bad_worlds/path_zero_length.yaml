# expect: path_zero_length.yaml:6:45: error: 'length' = 0 is out of range: expected in (0, 20000] [m] [formation.path.length]
name: path_zero_length
duration: 5.0
formation:
  speed: 0.5
  path: {kind: line, start: [0, 0], length: 0}
  edges: []
controller: {period: 0.15, arc_progress: speed}
robots:
  - {name: r1, urdf: ../../../models/formsim_diffbot.urdf, start: {x: 0, y: 0, yaw: 0}}
