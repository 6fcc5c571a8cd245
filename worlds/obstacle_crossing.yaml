# Two teams crossing (docs/obstacles.md, "The shipped obstacle worlds"): a world holds one formation, so the
# two teams are its two parts - a1, a2 and b1, b2, two columns of two (2 m apart) with no edge between the
# teams - on one closed figure-eight (the bow tie of figure_eight.yaml, 43.79 m a lap). The bow tie maps onto
# itself mirrored and shifted by half a lap, so team b, which starts half a lap (less 0.8 m) ahead of team
# a, reaches the crossing at the origin 1 s after it, from the other diagonal, and b1 arrives between a1 and
# a2. With the safety layer b1 and b2 yield and pass between and behind team a; without it
# (--set safety.enabled=false) they run into it. The teams are not linked by an edge: with an edge the
# Nash DMPC made team a wait for the yielding team b, and the four robots stood still at the crossing for the
# rest of the run (the layer keeps them apart but cannot resolve that). leader_follower needs a connected
# graph and so does not run on this world. Bullet, EKF estimates, the Nash DMPC tuned as figure_eight.yaml.
name: obstacle_crossing
seed: 1
duration: 20.0
plant: bullet
physics:
  dt: 0.004166666666666667   # 1/240 s; the controller runs every T = 0.15 s = 36 steps and holds its command
formation:
  path: {kind: waypoints, points: [[-8.0, -4.0], [8.0, 4.0], [8.0, -4.0], [-8.0, 4.0]], closed: true, corner_radius: 1.5, transition: 0.5}
  speed: 0.8                 # [m/s]
  edges:
    - {i: a1, j: a2, separation: 2.0, weight: 100}
    - {i: b1, j: b2, separation: 2.0, weight: 100}
controller:                  # as figure_eight.yaml (docs/paths.md, "Tuning on paths")
  period: 0.15
  prediction_horizon: 6
  control_horizon: 2
  Q: [100, 400, 100]
  S: 1
  arc_progress: speed
  eps: 1.0e-6
  max_iter: 1000
safety: {enabled: true, gamma: 4.0}
robots:
  - {name: a1, urdf: ../models/formsim_diffbot.urdf, offset: 0.0, start: {along: 3.0, lateral: 0.1, heading_error: 0.0}}
  - {name: a2, urdf: ../models/formsim_diffbot.urdf, offset: 0.0, start: {along: 1.0, lateral: -0.1, heading_error: 0.05}}
  - {name: b1, urdf: ../models/formsim_diffbot.urdf, offset: 0.0, start: {along: 24.095081934879005, lateral: 0.1, heading_error: -0.05}}
  - {name: b2, urdf: ../models/formsim_diffbot.urdf, offset: 0.0, start: {along: 22.095081934879005, lateral: -0.1, heading_error: 0.0}}
output:
  trace_rate: 60
# What this world's regression test holds it to (tests/regression/test_obstacle_worlds.cpp; sweeps/world_seeds.yaml
# checks every seed). Set from 20 seeds (1-20) with the layer: no contact on any (without it 3-4 robot-robot
# contact events on every seed, the first at 3.7 s); smallest separation measured 0.142 m, bound 0.10;
# formation RMS over the last 10 s measured 2.5 mm, bound 5.0; settle measured 8.9 s, bound 10; y_e RMS
# measured 2.2 mm, bound 4.5; converged on all 20.
expect:
  collisions_max: 0
  min_separation_m: 0.10
  formation_rms_max: 0.0050
  settle_time_max: 10.0
  y_e_rms_max: 0.0045
  verdict: converged
