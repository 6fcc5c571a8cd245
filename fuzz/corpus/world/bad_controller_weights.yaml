# expect: bad_controller_weights.yaml:10:5: error: controller: Q[0] is not positive definite
# expect: [robots[0].Q]
duration: 5.0
formation:
  omega_r: 1.5
  base_radius: 1.0
  edges: []
controller: {}
robots:
  - name: r1
    urdf: ../../../models/formsim_diffbot.urdf
    path_radius: 1.0
    Q: [1, -1, 1]
