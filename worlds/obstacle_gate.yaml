# A gate narrower than the formation (docs/obstacles.md, "The shipped obstacle worlds"): an echelon of three
# drives down a straight 20 m lane - r1 on the lane's centre line, r2 1.0 m behind it and 0.8 m to its left,
# r3 2.0 m behind and 0.8 m to its right, 2.0 m wide over the footprints - into two walls that funnel it to a
# 1.0 m opening at x = 7 m (each wall 0.1 m thick, 0.4 m tall, from (2, +-2) to (7, +-0.55)). The Nash DMPC
# keeps each robot on its own offset path, which runs into a wall for r2 and r3. With the safety layer the
# robots squeeze through one at a time: the barrier takes the part of r2's and r3's commands that drives
# into a wall and leaves the part along it, so they slide down the funnel behind r1, pass the opening and
# return to their offsets beyond it. Without it (--set safety.enabled=false) r2 and r3 drive into the walls
# and Bullet shoves them through. gamma 4 /s rather than the default 2: the layer treats every other robot
# as standing still, so with 2 /s the robots behind r1 were held back and pushed aside (r2 5 cm off its path
# at the end). formsim's own robot on Bullet with EKF estimates.
# The run goes on for 11.7 s after the reference stops at the lane's end (formsim warns about that), so that
# the last 10 s, which the expect: thresholds judge, are the echelon at rest.
name: obstacle_gate
seed: 1
duration: 36.0
plant: bullet
physics:
  dt: 0.004166666666666667   # 1/240 s; the controller runs every T = 0.15 s = 36 steps and holds its command
formation:
  path: {kind: line, start: [0.0, 0.0], heading: 0.0, length: 20.0}
  speed: 0.8                 # [m/s] along the lane
  edges:
    - {i: r1, j: r2, separation: 1.0, weight: 100}
    - {i: r1, j: r3, separation: 2.0, weight: 100}
controller:                  # as lane_wedge.yaml (docs/paths.md, "Tuning on paths")
  period: 0.15
  prediction_horizon: 6
  control_horizon: 2
  Q: [100, 400, 100]
  S: 1
  arc_progress: speed
  eps: 1.0e-6
  max_iter: 1000
obstacles:
  - {name: gate_left, kind: wall, from: [2.0, 2.0], to: [7.0, 0.55], thickness: 0.1, height: 0.4}
  - {name: gate_right, kind: wall, from: [2.0, -2.0], to: [7.0, -0.55], thickness: 0.1, height: 0.4}
safety: {enabled: true, gamma: 4.0}
robots:
  - {name: r1, urdf: ../models/formsim_diffbot.urdf, offset: 0.0, start: {along: 1.8, lateral: 0.1, heading_error: 0.1}}
  - {name: r2, urdf: ../models/formsim_diffbot.urdf, offset: 0.8, start: {along: 0.9, lateral: 0.7, heading_error: 0.0}}
  - {name: r3, urdf: ../models/formsim_diffbot.urdf, offset: -0.8, start: {along: -0.3, lateral: -0.9, heading_error: 0.0}}
output:
  trace_rate: 60
# What this world's regression test holds it to (tests/regression/test_obstacle_worlds.cpp; sweeps/world_seeds.yaml
# checks every seed). Set from 20 seeds (1-20) with the layer: no contact on any (without it 12-18 contact
# events on every seed, the first at 5.6 s); smallest separation measured 0.669 m, bound 0.5; smallest
# clearance measured 0.138 m, bound 0.10; formation RMS over the last 10 s measured 1.2 mm, bound 2.5;
# settle measured 13.7 s, bound 15; y_e RMS measured 2.0 mm, bound 4.0; converged on all 20.
expect:
  collisions_max: 0
  min_separation_m: 0.5
  min_clearance_m: 0.10
  formation_rms_max: 0.0025
  settle_time_max: 15.0
  y_e_rms_max: 0.0040
  verdict: converged
