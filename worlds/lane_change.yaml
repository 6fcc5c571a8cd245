# A line of three abreast changing lanes: the base path runs along y = 0, bends left into an S-curve and
# runs on along y = 3 m (waypoints (0, 0) -> (10, 0) -> (16, 3) -> (34, 3), corners rounded to 6 m with
# clothoid blends: the curvature changes sign in the middle). r1 drives 0.8 m left of the base path, r2 on
# it, r3 0.8 m right; all three abreast (separations 0). Offsets make the parallels differ: through the
# first bend r1 is on the inside, through the second on the outside. formsim's own robot on Bullet with EKF
# estimates, the Nash DMPC. The same world on the ideal kinematic model: lane_change_kinematic.yaml.
name: lane_change
seed: 1
duration: 40.0
plant: bullet
physics:
  dt: 0.004166666666666667   # 1/240 s; the controller runs every T = 0.15 s = 36 steps and holds its command
formation:
  path: {kind: waypoints, points: [[0.0, 0.0], [10.0, 0.0], [16.0, 3.0], [34.0, 3.0]], corner_radius: 6.0, transition: 0.5}
  speed: 0.8                 # [m/s]
  edges:
    - {i: r1, j: r2, separation: 0.0, weight: 100}
    - {i: r2, j: r3, separation: 0.0, weight: 100}
controller:                  # as lane_wedge.yaml (docs/paths.md, "Tuning on paths")
  period: 0.15
  prediction_horizon: 6
  control_horizon: 2
  Q: [100, 400, 100]
  S: 1
  arc_progress: speed
  eps: 1.0e-6
  max_iter: 1000
robots:
  - {name: r1, urdf: ../models/formsim_diffbot.urdf, offset: 0.8, start: {along: 1.0, lateral: 0.9, heading_error: 0.0}}
  - {name: r2, urdf: ../models/formsim_diffbot.urdf, offset: 0.0, start: {along: 1.3, lateral: 0.1, heading_error: 0.0}}
  - {name: r3, urdf: ../models/formsim_diffbot.urdf, offset: -0.8, start: {along: 0.8, lateral: -0.6, heading_error: 0.1}}
output:
  trace_rate: 60
# What this world's regression test holds it to, from 20 seeds (sweeps/path_seeds.yaml, docs/paths.md): worst
# seed's formation RMS over the last 10 s 2.21 mm, settle 1.67 s, y_e RMS 1.85 mm; thresholds about twice the
# worst figure (settle: + 5 s). `formsim run` exits 3 if a run misses one.
expect:
  formation_rms_max: 0.0045
  settle_time_max: 7.0
  y_e_rms_max: 0.0040
  verdict: converged
