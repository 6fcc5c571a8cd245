# expect: error: estimator 'ekf' needs wheel encoders: use plant 'bullet', or estimator 'ground_truth' on the unicycle [estimator]
duration: 5.0
plant: unicycle
estimator: ekf
formation:
  omega_r: 1.5
  base_radius: 1.0
  edges: []
controller: {}
robots:
  - name: r1
    urdf: ../../../models/formsim_diffbot.urdf
    path_radius: 1.0
