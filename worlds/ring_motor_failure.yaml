# Events (docs/events.md): the six-robot ring of six_robots_ring.yaml (radii 1, 2, 3 m, ring graph
# r1 - ... - r6 - r1, places at polar angles 75, 45, 15, -15, -45, -75 degrees on the 2 m base path). At
# t = 20 s robot r4's motors die (no torque on either wheel: it coasts off its 3 m circle, outwards, and stays in
# the world); nobody is told. One second later (a detection delay) the formation is changed: r4 leaves (its
# edges r3-r4 and r4-r5 go) and r3 - r5 closes the gap, r5 and r6 moving up 30 degrees so that the five keep
# even places (75 ... -45 degrees): r3-r5 = 2 m x 30 deg, r6-r1 = 2 m x (-120 deg). The controllers are told
# of the new graph through their interface (OnTaskChange).
# MEASURED (20 seeds, sweeps/events_seeds.yaml): the five do not reliably re-converge here. The gap-closing
# change peaks at 1.05 - 1.71 m and settles in only 2 seeds of 20 (17.8 and 19.1 s); 17 seeds end
# "diverging". The likely cause, not yet confirmed: r4 coasts to rest just outside the 3 m circle that r3 keeps
# lapping, an obstacle in r3's way each lap (on the unicycle, without contacts, the same change re-converges:
# tests/unit/runner/test_events.cpp). No expect: thresholds until that is settled.
name: ring_motor_failure
seed: 6
duration: 45.0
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
events:
  - {at: 20.0, name: r4_motors_die, motor_off: {robot: r4}}
  - at: 21.0
    name: close_gap
    formation:
      leave: [r4]
      add_edges: [{i: r3, j: r5, separation: 1.0471975511965976, weight: 100}]   # 2 m x 30 deg
      separations: [{i: r6, j: r1, separation: -4.1887902047863905}]           # 2 m x (-120 deg)
output:
  trace_rate: 30
