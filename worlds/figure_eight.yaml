# A wedge of three on a figure-eight: a closed bow tie of waypoints (-8, -4) -> (8, 4) -> (8, -4) ->
# (-8, 4), its corners rounded to 1.5 m with clothoid blends. The path crosses itself at the origin and its
# curvature changes sign between the two lobes (its total turning is 0): r2, 0.6 m left of the base path, is
# on the inside of the left lobe and the outside of the right one, r3 the other way round. r1 leads on the
# base path, r2 and r3 0.6 m behind it. formsim's own robot on Bullet with EKF estimates, the Nash DMPC,
# 0.8 m/s: about one lap. The same world on the ideal kinematic model: figure_eight_kinematic.yaml.
name: figure_eight
seed: 1
duration: 60.0
plant: bullet
physics:
  dt: 0.004166666666666667   # 1/240 s; the controller runs every T = 0.15 s = 36 steps and holds its command
formation:
  path: {kind: waypoints, points: [[-8.0, -4.0], [8.0, 4.0], [8.0, -4.0], [-8.0, 4.0]], closed: true, corner_radius: 1.5, transition: 0.5}
  speed: 0.8                 # [m/s]
  edges:
    - {i: r1, j: r2, separation: 0.6, weight: 100}
    - {i: r1, j: r3, separation: 0.6, weight: 100}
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
  - {name: r1, urdf: ../models/formsim_diffbot.urdf, offset: 0.0, start: {along: 2.0, lateral: 0.1, heading_error: 0.1}}
  - {name: r2, urdf: ../models/formsim_diffbot.urdf, offset: 0.6, start: {along: 1.2, lateral: 0.5, heading_error: 0.0}}
  - {name: r3, urdf: ../models/formsim_diffbot.urdf, offset: -0.6, start: {along: 1.6, lateral: -0.8, heading_error: 0.0}}
output:
  trace_rate: 60
# What this world's regression test holds it to, from 20 seeds (sweeps/path_seeds.yaml, docs/paths.md): worst
# seed's formation RMS over the last 10 s 2.47 mm, settle 2.07 s, y_e RMS 2.18 mm; thresholds about twice the
# worst figure (settle: + 5 s). `formsim run` exits 3 if a run misses one.
expect:
  formation_rms_max: 0.0050
  settle_time_max: 7.0
  y_e_rms_max: 0.0045
  verdict: converged
