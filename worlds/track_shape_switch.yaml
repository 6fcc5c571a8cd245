# Events (docs/events.md): the diamond of four of track_loop.yaml lapping a rounded 12 x 6 m rectangle
# (offsets 0, +0.7, -0.7, 0 m; ring graph r1 - r2 - r4 - r3 - r1) switches shape at t = 30 s: r1-r2 and r1-r3
# go from 0.7 to 0 m, bringing r2 and r3 up beside r1 (a line abreast of three), and r2-r4, r3-r4 stay 0.7 m,
# so r4 follows 0.7 m behind the line: r2, r3 and r4 each move up 0.7 m along the track relative to r1. Around
# the ring the separations still add up to 0 (checked at load). The controllers are told of their new
# separations through their interface (OnTaskChange).
name: track_shape_switch
seed: 1
duration: 60.0
plant: bullet
physics:
  dt: 0.004166666666666667   # 1/240 s
formation:
  path: {kind: waypoints, points: [[0.0, 0.0], [12.0, 0.0], [12.0, 6.0], [0.0, 6.0]], closed: true, corner_radius: 2.0, transition: 0.5}
  speed: 1.0                 # [m/s]
  edges:
    - {i: r1, j: r2, separation: 0.7, weight: 100}
    - {i: r1, j: r3, separation: 0.7, weight: 100}
    - {i: r2, j: r4, separation: 0.7, weight: 100}
    - {i: r3, j: r4, separation: 0.7, weight: 100}
controller:                  # as track_loop.yaml
  period: 0.15
  prediction_horizon: 6
  control_horizon: 2
  Q: [100, 400, 100]
  S: 1
  arc_progress: speed
  eps: 1.0e-6
  max_iter: 1000
robots:
  - {name: r1, urdf: ../models/formsim_diffbot.urdf, offset: 0.0, start: {along: 3.0, lateral: 0.2, heading_error: 0.1}}
  - {name: r2, urdf: ../models/formsim_diffbot.urdf, offset: 0.7, start: {along: 2.0, lateral: 0.9, heading_error: 0.0}}
  - {name: r3, urdf: ../models/formsim_diffbot.urdf, offset: -0.7, start: {along: 2.4, lateral: -0.5, heading_error: -0.1}}
  - {name: r4, urdf: ../models/formsim_diffbot.urdf, offset: 0.0, start: {along: 1.5, lateral: 0.0, heading_error: 0.0}}
events:
  - at: 30.0
    name: abreast
    formation:
      separations:
        - {i: r1, j: r2, separation: 0.0}
        - {i: r1, j: r3, separation: 0.0}
output:
  trace_rate: 60
# Thresholds about twice the worst of 20 seeds (sweeps/events_seeds.yaml; measured worst: formation error RMS
# over the last 10 s 2.62 mm, cross-track RMS 2.49 mm, the new shape reached (error < 1 cm to the end) 1.98 s
# after the switch, every seed converged before and after it).
expect:
  formation_rms_max: 0.0055
  y_e_rms_max: 0.0050
  recovery_time_max: {abreast: 4.0}
  verdict: converged
