# Six own robots on three concentric circles (radii 1, 2, 3 m, two robots each) with a ring graph:
# r1 - r2 - r3 - r4 - r5 - r6 - r1. Desired positions: polar angles 75, 45, 15, -15, -45, -75 degrees, so
# every desired separation is R (theta_i - theta_j) on the 2 m base path and they sum to zero round the ring.
# omega_r = 1 rad/s keeps the outer circle at 3 m/s (the own robot's rim limit is 5 m/s).
# arc_progress: speed - with the paper's progress model (omega) this ring does not converge, not even on
# the ideal unicycle (formation errors of metres after 40 s); see docs/controller.md.
name: six_robots_ring
seed: 6
duration: 40.0
physics:
  dt: 0.004166666666666667
formation:
  center: [0.0, 0.0]
  omega_r: 1.0
  base_radius: 2.0
  edges:
    - {i: r1, j: r2, separation: 1.0471975511965976, weight: 100}   # 2 m x 30 deg
    - {i: r2, j: r3, separation: 1.0471975511965976, weight: 100}
    - {i: r3, j: r4, separation: 1.0471975511965976, weight: 100}
    - {i: r4, j: r5, separation: 1.0471975511965976, weight: 100}
    - {i: r5, j: r6, separation: 1.0471975511965976, weight: 100}
    - {i: r6, j: r1, separation: -5.235987755982989, weight: 100}   # 2 m x (-150 deg)
controller:
  period: 0.15
  prediction_horizon: 3
  control_horizon: 1
  Q: 100
  S: 1
  arc_progress: speed
robots:
  - {name: r1, urdf: ../models/formsim_diffbot.urdf, path_radius: 1.0, start: {angle: 1.20, distance: 1.2, heading_error: 0.2}}
  - {name: r2, urdf: ../models/formsim_diffbot.urdf, path_radius: 2.0, start: {angle: 0.85, distance: 1.8, heading_error: -0.1}}
  - {name: r3, urdf: ../models/formsim_diffbot.urdf, path_radius: 3.0, start: {angle: 0.20, distance: 3.3, heading_error: 0.1}}
  - {name: r4, urdf: ../models/formsim_diffbot.urdf, path_radius: 3.0, start: {angle: -0.30, distance: 2.8, heading_error: -0.2}}
  - {name: r5, urdf: ../models/formsim_diffbot.urdf, path_radius: 2.0, start: {angle: -0.70, distance: 2.2, heading_error: 0.15}}
  - {name: r6, urdf: ../models/formsim_diffbot.urdf, path_radius: 1.0, start: {angle: -1.40, distance: 0.8, heading_error: -0.1}}
output:
  trace_rate: 30
