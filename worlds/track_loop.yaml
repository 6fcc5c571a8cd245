# A team of four lapping a closed track: a 12 x 6 m rectangle of waypoints, its corners rounded with
# clothoid blends of smallest radius 2 m (closed: true; progress sigma keeps counting laps). A diamond:
# r1 leads on the base path, r2 and r3 follow 0.7 m behind, 0.7 m to its left (inside the counter-clockwise
# track) and right, r4 1.4 m behind on the base path; the graph is the ring r1-r2-r4-r3-r1, whose separations
# add up around it. formsim's own robot on Bullet with EKF estimates, the Nash DMPC, 1.0 m/s: about 1.8 laps.
# The same world on the ideal kinematic model: track_loop_kinematic.yaml.
name: track_loop
seed: 1
duration: 60.0
plant: bullet
physics:
  dt: 0.004166666666666667   # 1/240 s; the controller runs every T = 0.15 s = 36 steps and holds its command
formation:
  path: {kind: waypoints, points: [[0.0, 0.0], [12.0, 0.0], [12.0, 6.0], [0.0, 6.0]], closed: true, corner_radius: 2.0, transition: 0.5}
  speed: 1.0                 # [m/s]
  edges:
    - {i: r1, j: r2, separation: 0.7, weight: 100}
    - {i: r1, j: r3, separation: 0.7, weight: 100}
    - {i: r2, j: r4, separation: 0.7, weight: 100}
    - {i: r3, j: r4, separation: 0.7, weight: 100}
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
  - {name: r1, urdf: ../models/formsim_diffbot.urdf, offset: 0.0, start: {along: 3.0, lateral: 0.2, heading_error: 0.1}}
  - {name: r2, urdf: ../models/formsim_diffbot.urdf, offset: 0.7, start: {along: 2.0, lateral: 0.9, heading_error: 0.0}}
  - {name: r3, urdf: ../models/formsim_diffbot.urdf, offset: -0.7, start: {along: 2.4, lateral: -0.5, heading_error: -0.1}}
  - {name: r4, urdf: ../models/formsim_diffbot.urdf, offset: 0.0, start: {along: 1.5, lateral: 0.0, heading_error: 0.0}}
output:
  trace_rate: 60
# What this world's regression test holds it to, from 20 seeds (sweeps/path_seeds.yaml, docs/paths.md): worst
# seed's formation RMS over the last 10 s 2.61 mm, settle 2.02 s, y_e RMS 2.45 mm; thresholds about twice the
# worst figure (settle: + 5 s). `formsim run` exits 3 if a run misses one.
expect:
  formation_rms_max: 0.0055
  settle_time_max: 7.0
  y_e_rms_max: 0.0050
  verdict: converged
