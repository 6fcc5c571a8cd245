# A generated team of 100 own robots in Bullet (worlds/README.md, "team"): five concentric rings of radius
# 2, 3, 4, 5, 6 m holding 12, 18, 25, 31 and 14 robots (one per metre of arc, the last ring holds the
# rest), a chain graph r1 - r2 - ... - r100 with the separations of their places, EKF estimates and the
# paper's Nash DMPC. omega_r = 0.25 rad/s keeps the outer ring at 1.5 m/s. Each robot starts off its place
# by up to 0.1 m across and along its ring and 0.1 rad of heading (a fixed low-discrepancy pattern).
name: swarm_100
seed: 100
duration: 10.0
physics:   # 1/240 s (docs/physics-rate.md): formation RMS 122-123 mm at every step from 1/60 to 1/1000 s; 1/120 s would cost 0.48x but move the regression results.
  dt: 0.004166666666666667
formation:
  center: [0.0, 0.0]
  omega_r: 0.25
  base_radius: 2.0
team:
  count: 100
  urdf: ../models/formsim_diffbot.urdf
  layout: rings
  inner_radius: 2.0
  ring_spacing: 1.0
  arc_spacing: 1.0
  graph: chain
  weight: 100
  start_offset: {distance: 0.1, arc: 0.1, heading_error: 0.1}
controller:
  period: 0.15
  prediction_horizon: 3
  control_horizon: 1
  Q: 100
  S: 1
  arc_progress: omega
  eps: 1.0e-6
  max_iter: 1000
output:
  trace_rate: 10
# What the regression run holds it to: the largest formation error of any edge over the run, which is the
# start's offsets, at about 1.5x the worst of seeds 1-20 (sweeps/world_seeds.yaml checks every one); the
# chain of 100 is slow (closed-loop spectral radius 0.99998 per step), so 10 s do not settle it.
expect:
  formation_run_max: 0.25
