# Test world (not shipped): three robots on a rounded square (a closed waypoints path, offsets 0.4 / 0 / -0.4 m),
# 20 s on the ideal model: scene.json's paths are polylines, which formsim view draws (view_browser_test.sh).
name: view_square_track
seed: 1
duration: 20.0
plant: unicycle
physics:
  dt: 0.01
formation:
  path: {kind: waypoints, points: [[0, 0], [4, 0], [4, 4], [0, 4]], closed: true, corner_radius: 1.0}
  speed: 0.5
  edges:
    - {i: r1, j: r2, separation: 0.6, weight: 100}
    - {i: r2, j: r3, separation: 0.6, weight: 100}
controller:
  period: 0.15
  prediction_horizon: 3
  control_horizon: 1
  Q: 100
  S: 1
  arc_progress: speed
robots:
  - name: r1
    urdf: ../../../models/formsim_diffbot.urdf
    offset: 0.4
    start: {along: 1.4, heading_error: 0.1}
  - name: r2
    urdf: ../../../models/formsim_diffbot.urdf
    offset: 0.0
    start: {along: 0.8}
  - name: r3
    urdf: ../../../models/formsim_diffbot.urdf
    offset: -0.4
    start: {along: 0.0, lateral: -0.5}
output:
  trace_rate: 30
