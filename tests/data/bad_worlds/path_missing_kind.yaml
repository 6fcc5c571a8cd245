# expect: error: missing 'kind' of the path (circle | line | arc | waypoints)
# expect: path_missing_kind.yaml:6:3: error: missing required key 'speed' (a number [m/s], > 0) [formation.speed]
name: path_missing_kind
duration: 5.0
formation:
  path:
    start: [0, 0]
    length: 10
  edges:
    - {i: r1, j: r2, separation: 0.5}
  omega_r: 1.5
controller: {period: 0.15, arc_progress: speed}
robots:
  - {name: r1, urdf: ../../../models/formsim_diffbot.urdf, start: {x: 0, y: 0, yaw: 0}}
  - {name: r2, urdf: ../../../models/formsim_diffbot.urdf, start: {x: -1, y: 0, yaw: 0}}
