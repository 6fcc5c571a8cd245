# expect: non_positive_definite_inertia.urdf:4:3: error: link 'base_link' has an inertia tensor that no rigid body can have (principal moments -0.01, 0.01, 0.03 kg*m^2: not positive definite) (the URDF of robots[1].urdf at 
# expect: urdf_error_in_world.yaml:9:11)
duration: 1.0
robots:
  - name: r1
    urdf: ../../../models/formsim_diffbot.urdf
  - name: r2
    start: {x: 2.0, y: 0.0, yaw: 0.0}
    urdf: ../bad_urdf/non_positive_definite_inertia.urdf
