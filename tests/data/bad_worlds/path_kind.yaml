# expect: path_kind.yaml:7:11: error: 'kind' = 'spiral' is not one of: circle, line, arc, waypoints [formation.path.kind]
name: path_kind
duration: 5.0
formation:
  speed: 0.5
  path:
    kind: spiral
    length: 10
  edges: []
controller: {period: 0.15, arc_progress: speed}
robots:
  - {name: r1, urdf: ../../../models/formsim_diffbot.urdf, start: {x: 0, y: 0, yaw: 0}}
