# expect: far_from_origin.yaml:7:16: error: start x 3.5e+38 m is farther than 10000 m from the origin: single-precision Bullet is not accurate there (worlds/README.md, 'Ranges'); move the world closer to the origin
# expect: far_from_origin.yaml:10:24: error: start y -20000 m is farther than 10000 m from the origin: single-precision Bullet is not accurate there (worlds/README.md, 'Ranges'); move the world closer to the origin
duration: 1.0
robots:
  - name: far
    urdf: ../../../models/formsim_diffbot.urdf
    start: {x: 3.5e38, y: 0.0, yaw: 0.0}
  - name: beyond_accuracy
    urdf: ../../../models/formsim_diffbot.urdf
    start: {x: 0.0, y: -20000, yaw: 0.0}
