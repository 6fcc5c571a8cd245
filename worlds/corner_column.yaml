# A column of five robots taking a 90-degree left corner: the base path is waypoints (0, 0) -> (15, 0) ->
# (15, 25), the corner rounded with a clothoid-arc-clothoid blend of smallest radius 2.5 m (curvature
# continuous). All five drive on the base path itself, 1.0 m apart along it (a chain of separations). They
# start bunched and off the line; formsim's own robot on Bullet with EKF estimates, the Nash DMPC. The front
# robot enters the corner at about t = 14 s and the last leaves it at about t = 25 s. The same world on the
# ideal kinematic model: corner_column_kinematic.yaml.
name: corner_column
seed: 1
duration: 40.0
plant: bullet
physics:
  dt: 0.004166666666666667   # 1/240 s; the controller runs every T = 0.15 s = 36 steps and holds its command
formation:
  path: {kind: waypoints, points: [[0.0, 0.0], [15.0, 0.0], [15.0, 25.0]], corner_radius: 2.5, transition: 0.5}
  speed: 0.8                 # [m/s]
  edges:
    - {i: r1, j: r2, separation: 1.0, weight: 100}
    - {i: r2, j: r3, separation: 1.0, weight: 100}
    - {i: r3, j: r4, separation: 1.0, weight: 100}
    - {i: r4, j: r5, separation: 1.0, weight: 100}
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
  - {name: r1, urdf: ../models/formsim_diffbot.urdf, start: {along: 5.0, lateral: 0.1, heading_error: 0.0}}
  - {name: r2, urdf: ../models/formsim_diffbot.urdf, start: {along: 4.2, lateral: -0.2, heading_error: 0.1}}
  - {name: r3, urdf: ../models/formsim_diffbot.urdf, start: {along: 2.8, lateral: 0.1, heading_error: -0.1}}
  - {name: r4, urdf: ../models/formsim_diffbot.urdf, start: {along: 2.0, lateral: 0.0, heading_error: 0.0}}
  - {name: r5, urdf: ../models/formsim_diffbot.urdf, start: {along: 1.0, lateral: 0.2, heading_error: 0.1}}
output:
  trace_rate: 60
# What this world's regression test holds it to, from 20 seeds (sweeps/path_seeds.yaml, docs/paths.md): worst
# seed's formation RMS over the last 10 s 2.13 mm, settle 2.03 s, y_e RMS 1.86 mm; thresholds about twice the
# worst figure (settle: + 5 s). `formsim run` exits 3 if a run misses one.
expect:
  formation_rms_max: 0.0045
  settle_time_max: 7.0
  y_e_rms_max: 0.0040
  verdict: converged
