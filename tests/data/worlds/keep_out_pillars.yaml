# The paper's formation (worlds/paper_three_robots.yaml: r1, r3 on the 2 m circle, r2 on the 1 m one, chain
# 1-2-3, the paper's start poses) with a pillar (radius 0.1 m) touching r2's 1 m circle from outside, for the
# Nash DMPC's keep-out constraints (docs/controller.md, "Keep-out"; tests/integration/test_keep_out.cpp).
# r2 meets it every lap (12.6 s). Without keep-out r2 grazes it; `--set controller.keep_out=true` plans round
# it (towards the centre, away from the other robots' circle); `--set safety=true` filters the commands
# instead. At a third of the paper's speed (omega_r = 0.5 rad/s) with the path worlds' tuning
# (docs/paths.md, "Tuning on paths"): at the paper's 3 m/s with P = 3, M = 1 and the omega progress model
# every run with pillars on the circles (with or without keep-out or the safety layer) ended diverging.
name: keep_out_pillars
seed: 1
duration: 20.0
plant: bullet
physics:
  dt: 0.004166666666666667   # 1/240 s; the controller runs every T = 0.15 s = 36 steps
formation:
  center: [0.0, 0.0]
  omega_r: 0.5
  base_radius: 1.0
  virtual_vehicle: path_following
  edges:
    - {i: r1, j: r2, separation: 0.5235987755982988, weight: 100}
    - {i: r2, j: r3, separation: 0.5235987755982988, weight: 100}
controller:                  # the path worlds' tuning (docs/paths.md, "Tuning on paths")
  period: 0.15
  prediction_horizon: 6
  control_horizon: 2
  Q: [100, 400, 100]
  S: 1
  arc_progress: speed
  eps: 1.0e-6
  max_iter: 1000
obstacles:
  - {name: inner_pillar, kind: cylinder, radius: 0.1, position: [-0.8111, 0.7430], height: 0.4} # 1.1 m at 2.4 rad
robots:
  - {name: r1, urdf: ../../../models/formsim_diffbot.urdf, path_radius: 2.0, start: {angle: 0.15, distance: 2.4, heading_error: -0.35}}
  - {name: r2, urdf: ../../../models/formsim_diffbot.urdf, path_radius: 1.0, start: {angle: 0.0, distance: 0.6, heading_error: 0.30}}
  - {name: r3, urdf: ../../../models/formsim_diffbot.urdf, path_radius: 2.0, start: {angle: -1.0, distance: 1.6, heading_error: -0.25}}
output:
  trace_rate: 60
