# The paper's scenario in Bullet with the Nash rounds of Algorithm 1 run as messages over lossy, late
# links: 20 % message loss and 10 ms latency per message. Only 3 rounds fit before the command deadline,
# lost plans are replaced by the last one heard; the formation still converges, more slowly.
name: lossy_links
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
comms:
  latency: 0.010        # 10 ms per message, so 3 Nash rounds fit before the 30 ms command deadline
  loss: 0.2             # one message in five is lost (the robot keeps the last plan it heard)
  command_deadline: 0.03
output:
  trace_rate: 60
# What this world's regression test holds it to, set from seeds 1-20 (sweeps/world_seeds.yaml checks that
# every one passes): the errors at about 2x the worst seed's. No settle time: with one message in five lost,
# some seeds do not stay within 1 cm for good in 45 s.
expect:
  formation_rms_max: 0.022
  formation_max: 0.035
