# The paper's scenario (paper_three_robots.yaml) with limits that bind: the motors top out at
# 66 rad/s, just above the 64.5 rad/s the outer wheel of a robot on the 2 m circle needs in steady state
# ((3 m/s + 1.5 rad/s * 0.15 m) / 0.05 m), and each robot's local MPC plans within those wheel limits and
# within acceleration limits of 1 m/s^2 and 3 rad/s^2 (controller.constraints) instead of being clipped by
# the motor afterwards. The same world without the `constraints` section is the "unconstrained +
# saturation" case of docs/controller.md.
name: paper_constrained
seed: 1
duration: 45.0
plant: bullet
physics:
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
  constraints:
    wheels: true                       # |v +- omega track/2| <= r * 66 rad/s (the drive's motor.max_speed)
    acceleration: {v: 1.0, omega: 3.0} # [m/s^2], [rad/s^2] between consecutive control steps
robots:
  - name: r1
    urdf: ../models/formsim_diffbot.urdf
    motor: {max_speed: 66.0}
    path_radius: 2.0
    start: {angle: 0.15, distance: 2.4, heading_error: -0.35}
  - name: r2
    urdf: ../models/formsim_diffbot.urdf
    motor: {max_speed: 66.0}
    path_radius: 1.0
    start: {angle: 0.0, distance: 0.6, heading_error: 0.30}
  - name: r3
    urdf: ../models/formsim_diffbot.urdf
    motor: {max_speed: 66.0}
    path_radius: 2.0
    start: {angle: -1.0, distance: 1.6, heading_error: -0.25}
output:
  trace_rate: 60
# What this world's regression test holds it to, set from seeds 1-20 as for the paper's world
# (sweeps/world_seeds.yaml): errors about 2x the worst seed's, the settle time 10 % above it, no verdict,
# no saturated tick. Without `constraints` the same world saturates r1's motor (docs/controller.md).
expect:
  formation_rms_max: 0.013
  formation_max: 0.025
  settle_time_max: 40.0
  y_e_rms_max: 0.0065
  saturated_ticks_max: 0
