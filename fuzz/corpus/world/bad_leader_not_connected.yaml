# expect: leader_not_connected.yaml:19:54: error: controller type 'leader_follower' (leader r2): robot r3 is not connected to the leader by formation edges
duration: 5.0
formation:
  omega_r: 1.5
  base_radius: 1.0
  edges:
    - {i: r1, j: r2, separation: 0.5}
robots:
  - name: r1
    urdf: ../../../models/formsim_diffbot.urdf
    path_radius: 1.0
  - name: r2
    urdf: ../../../models/formsim_diffbot.urdf
    path_radius: 2.0
  - name: r3
    urdf: ../../../models/formsim_diffbot.urdf
    path_radius: 2.0
    start: {x: 0.0, y: 2.0, yaw: 3.14}
controller: {type: leader_follower, params: {leader: 1}}
