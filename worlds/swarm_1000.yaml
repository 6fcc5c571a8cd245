# A generated team of 1000 own robots in Bullet (worlds/README.md, "team"): 17 concentric rings of radius
# 2 to 18 m, one robot per metre of arc (the outer ring holds the last 54), a chain graph r1 - ... - r1000
# with the separations of their places, EKF estimates and the paper's Nash DMPC. omega_r = 0.15 rad/s keeps
# the outer ring at 2.7 m/s (the own robot's rim limit is 5 m/s). Starts off the places by up to 0.1 m
# across and along the ring and 0.1 rad of heading. A benchmark world (bench/, BENCHMARKS.md): the test
# suite does not run it.
name: swarm_1000
seed: 1000
duration: 10.0
physics:
  dt: 0.004166666666666667
formation:
  center: [0.0, 0.0]
  omega_r: 0.15
  base_radius: 2.0
team:
  count: 1000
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
