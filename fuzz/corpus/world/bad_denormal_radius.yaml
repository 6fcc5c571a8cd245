# expect: denormal_radius.yaml:12:18: error: 'path_radius' = 1e-310 m is below 0.001 m: the controller divides by it
duration: 1.0
formation:
  omega_r: 0.2
  base_radius: 1.0
  edges: []
controller: {}
robots:
  - name: r1
    urdf: ../../../models/formsim_diffbot.urdf
    start: {x: 1.0, y: 0.0, yaw: 1.57}
    path_radius: 1e-310
