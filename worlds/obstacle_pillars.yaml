# Pillars near the paper's circles (docs/obstacles.md, "The shipped obstacle worlds"): the paper's formation
# (Liu et al. 2016, section 5: r1 and r3 on the 2 m circle, r2 on the 1 m base path, chain 1-2-3, s^R = pi/6,
# the paper's start poses) with four pillars of 0.1 m radius, two just outside the 2 m circle (at +-y) and two
# just inside the 1 m circle: each overlaps a robot's footprint on its circle by 5 cm, so every robot meets two
# pillars a lap. With the safety layer each robot swerves round them and the formation pays for every
# swerve; without it (--set safety.enabled=false) the robots graze the pillars lap after lap and the grazes
# knock the formation into robot-robot contacts. Not the paper's speed: at omega_r = 1.5 rad/s (3 m/s on the
# 2 m circle) the swerves broke the formation (several metres of formation error); here omega_r = 0.5 rad/s,
# with the path worlds' tuning of the Nash DMPC (P = 6, M = 2, Q = diag(100, 400, 100), progress from the
# forward speed), under which the paper's horizon converges too slowly at this speed. The layer is tuned
# (min_distance 0.05 m, gamma 4 /s) to swerve less than its defaults do. Bullet, EKF estimates.
name: obstacle_pillars
seed: 1
duration: 30.0
plant: bullet
physics:
  dt: 0.004166666666666667   # 1/240 s; the controller runs every T = 0.15 s = 36 steps and holds its command
formation:
  center: [0.0, 0.0]
  omega_r: 0.5
  base_radius: 1.0
  virtual_vehicle: path_following
  edges:
    - {i: r1, j: r2, separation: 0.5235987755982988, weight: 100}
    - {i: r2, j: r3, separation: 0.5235987755982988, weight: 100}
controller:
  period: 0.15
  prediction_horizon: 6
  control_horizon: 2
  Q: [100, 400, 100]
  S: 1
  arc_progress: speed
  eps: 1.0e-6
  max_iter: 1000
obstacles:
  - {name: pillar_n, kind: cylinder, radius: 0.1, position: [0.0, 2.25], height: 0.5}
  - {name: pillar_s, kind: cylinder, radius: 0.1, position: [0.0, -2.25], height: 0.5}
  - {name: pillar_ne, kind: cylinder, radius: 0.1, position: [0.5303300858899106, 0.5303300858899106], height: 0.5}
  - {name: pillar_w, kind: cylinder, radius: 0.1, position: [-0.75, 0.0], height: 0.5}
safety: {enabled: true, min_distance: 0.05, gamma: 4.0}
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
# What this world's regression test holds it to (tests/regression/test_obstacle_worlds.cpp; sweeps/world_seeds.yaml
# checks every seed). Set from 20 seeds (1-20) with the layer: no contact on any (without it 6-38 contact
# events on every seed, robot-robot ones among them on all 20); smallest separation measured 0.591 m, bound
# 0.45; smallest clearance measured 0.094 m, bound 0.065; formation RMS over the last 10 s measured 106 mm,
# bound 150; largest formation error over the run measured 0.559 m, bound 0.75; y_e RMS measured 77 mm,
# bound 110. No verdict: the swerves come back every lap (12.6 s), so the formation never settles, and the
# verdict's drift test, which compares the last 10 s with the 10 s before, says `diverging` on every seed;
# over 120 s (seed 1) the mean |formation error| per lap stays at 7.4-7.7 cm from the second lap on.
expect:
  collisions_max: 0
  min_separation_m: 0.45
  min_clearance_m: 0.065
  formation_rms_max: 0.150
  formation_run_max: 0.75
  y_e_rms_max: 0.110
