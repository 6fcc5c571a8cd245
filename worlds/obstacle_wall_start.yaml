# A start next to a wall (docs/obstacles.md, "The shipped obstacle worlds"): the wedge of lane_wedge.yaml
# on a straight 12 m lane with a wall along its left side (0.1 m thick, centre line y = 1.13 m): r2's own
# path (0.8 m left of the centre line) runs 8 cm from the wall, and r2 starts 3.2 cm from it, headed 0.5 rad
# into it. Without the safety layer (--set safety.enabled=false) the path following's first swing takes r2
# into the wall; with it the start is already inside the barrier (the layer keeps 0.1 m between discs
# that cover the footprints), so the filter turns r2 away from the wall first and keeps it a few cm inside its
# lane for the rest of the run (its y_e). gamma 4 /s: with the default 2 the layer, which treats the other
# robots as standing still, held r2 and r3 back behind r1. Bullet, EKF estimates, the Nash DMPC.
# The run goes on for 9.9 s after the reference stops at the lane's end (formsim warns about that): the
# robots at rest in formation.
name: obstacle_wall_start
seed: 1
duration: 25.0
plant: bullet
physics:
  dt: 0.004166666666666667   # 1/240 s; the controller runs every T = 0.15 s = 36 steps and holds its command
formation:
  path: {kind: line, start: [0.0, 0.0], heading: 0.0, length: 12.0}
  speed: 0.8                 # [m/s] along the lane
  edges:
    - {i: r1, j: r2, separation: 0.6, weight: 100}
    - {i: r1, j: r3, separation: 0.6, weight: 100}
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
  - {name: wall, kind: wall, from: [-1.0, 1.13], to: [14.0, 1.13], thickness: 0.1, height: 0.4}
safety: {enabled: true, gamma: 4.0}
robots:
  - {name: r1, urdf: ../models/formsim_diffbot.urdf, offset: 0.0, start: {along: 1.2, lateral: 0.1, heading_error: 0.1}}
  - {name: r2, urdf: ../models/formsim_diffbot.urdf, offset: 0.8, start: {along: 0.6, lateral: 0.865, heading_error: -0.5}}
  - {name: r3, urdf: ../models/formsim_diffbot.urdf, offset: -0.8, start: {along: 0.6, lateral: -0.9, heading_error: 0.0}}
output:
  trace_rate: 60
# What this world's regression test holds it to (tests/regression/test_obstacle_worlds.cpp; sweeps/world_seeds.yaml
# checks every seed). Set from 20 seeds (1-20) with the layer: no contact on any (without it r2 hits the
# wall at 0.125 s on every seed); smallest clearance measured 16.5 mm (from 32 mm at the start), bound 10;
# smallest separation measured 0.554 m, bound 0.45; formation RMS over the last 10 s measured 2.5 mm, bound
# 5.0; settle measured 2.3 s, bound 3.0; y_e RMS measured 72 mm (r2, which the layer keeps off the wall:
# its lane is nearer the wall than the layer's margin), bound 90; converged on all 20.
expect:
  collisions_max: 0
  min_separation_m: 0.45
  min_clearance_m: 0.010
  formation_rms_max: 0.0050
  settle_time_max: 3.0
  y_e_rms_max: 0.090
  verdict: converged
