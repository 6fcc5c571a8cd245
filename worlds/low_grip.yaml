# The paper's example (Liu et al. 2016, section 5) at the paper's speeds on a low-grip floor (mu = 0.3):
# 3 m/s on the 2 m circles needs v^2/R = 4.5 m/s^2 of lateral grip and the floor gives mu g = 2.94 m/s^2, so
# the outer robots slide sideways whenever they are on their circle (the pre-run check warns). The wheels slip
# and the encoders lie; the EKF must see it in its uncertainty (gyro against encoder yaw rate, gated fixes) and
# keep its estimate within the estimation targets (tests/integration/test_low_grip.cpp). Otherwise the same
# robots, controller and start as paper_three_robots.yaml.
name: low_grip
seed: 1
duration: 45.0
plant: bullet
ground:
  friction: 0.3             # wheel 1.0 x ground 0.3: mu = 0.3, mu g = 2.94 m/s^2 against the 4.5 m/s^2 the 2 m circle needs
physics:   # 1/240 s (docs/physics-rate.md): the outer robots slide at every step from 1/60 to 1/1000 s (slip RMS 0.78-0.81); kept equal to paper_three_robots'.
  dt: 0.004166666666666667   # 1/240 s; the controller runs every T = 0.15 s = 36 steps and holds its command
formation:
  center: [0.0, 0.0]
  omega_r: 1.5
  base_radius: 1.0
  virtual_vehicle: path_following
  edges:
    - {i: r1, j: r2, separation: 0.5235987755982988, weight: 100}
    - {i: r2, j: r3, separation: 0.5235987755982988, weight: 100}
controller:
  period: 0.15
  prediction_horizon: 3
  control_horizon: 1
  Q: 100
  S: 1
  tail: hold
  arc_progress: omega
  eps: 1.0e-6
  max_iter: 1000
robots:
  - name: r1
    urdf: ../models/formsim_diffbot.urdf
    path_radius: 2.0
    start: {angle: 0.15, distance: 2.4, heading_error: -0.35}
  - name: r2
    urdf: ../models/formsim_diffbot.urdf
    path_radius: 1.0
    start: {angle: 0.0, distance: 0.6, heading_error: 0.30}
  - name: r3
    urdf: ../models/formsim_diffbot.urdf
    path_radius: 2.0
    start: {angle: -1.0, distance: 1.6, heading_error: -0.25}
output:
  trace_rate: 60
