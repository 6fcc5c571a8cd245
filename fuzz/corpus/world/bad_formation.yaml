# expect: error: no robot named 'r9' [formation.edges[0].j]
# expect: error: 'control_horizon' (M = 4) must not exceed 'prediction_horizon' (P = 3) [controller.control_horizon]
# expect: error: missing required key 'path_radius'
# expect: bad_formation.yaml:14:11: error: 'period' = 0.151000 s must be a whole number of physics steps
duration: 5.0
formation:
  omega_r: 1.5
  base_radius: 1.0
  edges:
    - {i: r1, j: r9, separation: 0.5}
controller:
  prediction_horizon: 3
  control_horizon: 4
  period: 0.151
robots:
  - name: r1
    urdf: ../../../models/formsim_diffbot.urdf
