# The paper's three-robot formation on a slippery floor (ground friction 0.35, so wheel-ground mu = 0.35)
# at omega_r = 1 rad/s: 2 m/s on the 2 m circle needs 2 m/s^2 of grip (mu >= 0.2). The wheels slip
# visibly while the formation forms; summary.json and run.json report the slip.
name: low_friction
seed: 3
duration: 45.0
physics:
  dt: 0.004166666666666667
ground:
  friction: 0.35
formation:
  center: [0.0, 0.0]
  omega_r: 1.0
  base_radius: 1.0
  edges:
    - {i: r1, j: r2, separation: 0.5235987755982988, weight: 100}
    - {i: r2, j: r3, separation: 0.5235987755982988, weight: 100}
controller:
  period: 0.15
  prediction_horizon: 3
  control_horizon: 1
  Q: 100
  S: 1
robots:
  - {name: r1, urdf: ../models/formsim_diffbot.urdf, path_radius: 2.0, start: {angle: 0.15, distance: 2.4, heading_error: -0.35}}
  - {name: r2, urdf: ../models/formsim_diffbot.urdf, path_radius: 1.0, start: {angle: 0.0, distance: 0.6, heading_error: 0.30}}
  - {name: r3, urdf: ../models/formsim_diffbot.urdf, path_radius: 2.0, start: {angle: -1.0, distance: 1.6, heading_error: -0.25}}
