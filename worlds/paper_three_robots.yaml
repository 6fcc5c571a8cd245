# The paper's example (Liu et al. 2016, section 5) with formsim's own robot in Bullet: wheels, motors,
# friction. `formsim run` with no world runs this file.
# robots 1 and 3 on a 2 m circle, robot 2 on the 1 m base path, all concentric at the origin, travelling
# counter-clockwise at omega_r = 1.5 rad/s; chain 1-2-3 with s^R = pi/6 on the base path (the paper's
# text says pi/3 once, against its own Fig. 8 and theta_12 = pi/6 on R = 1). The same scenario on the
# ideal model is paper_three_robots_kinematic.yaml.
name: paper_three_robots
seed: 1
duration: 45.0
plant: bullet
physics:   # 1/240 s by the physics-rate study (docs/physics-rate.md): formation RMS 4.7 mm here, 5.0 at 1/480 s for 1.8x the cost, 6.1 at 1/120 s, 24 at 1/60 s.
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
# What this world's regression test holds it to; `formsim run` exits 3 if a run misses one (`expect` in
# worlds/README.md). Set from seeds 1-20 (sweeps/world_seeds.yaml checks that every one of them passes;
# sweeps/paper_seeds.yaml bounds the distribution): the errors at about 2x the worst seed's; the settle time,
# which the EKF's noise makes late on some seeds (the last excursion above 1 cm), 10 % above the worst seed's
# and short of the run's end. No verdict: on one seed in 20 an excursion above 1 cm falls in the last 10 s.
expect:
  formation_rms_max: 0.012
  formation_max: 0.025
  settle_time_max: 40.0
  y_e_rms_max: 0.007
