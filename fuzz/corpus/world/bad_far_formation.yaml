# expect: far_formation.yaml:5:12: error: formation centre x 3.5e+38 m is farther than 10000 m from the origin: single-precision Bullet is not accurate there (worlds/README.md, 'Ranges'); move the world closer to the origin
# expect: far_formation.yaml:14:12: error: start x 3.5e+38 m is farther than 10000 m from the origin: single-precision Bullet is not accurate there (worlds/README.md, 'Ranges'); move the world closer to the origin
duration: 1.0
formation:
  center: [3.5e38, 0]
  omega_r: 0.2
  base_radius: 1.0
  edges: []
controller: {}
robots:
  - name: r1
    urdf: ../../../models/formsim_diffbot.urdf
    path_radius: 1.0
    start: {angle: 0.0, distance: 1.0}
