# expect: keep_out_not_nash.yaml:12:13: error: 'keep_out' is a key of the nash_dmpc controller (controller.type is 'consensus')
duration: 5.0
plant: unicycle
estimator: ground_truth
formation:
  omega_r: 1.5
  base_radius: 1.0
  virtual_vehicle: path_following
  edges: []
controller:
  type: consensus
  keep_out: true
robots:
  - name: r1
    urdf: ../../../models/formsim_diffbot.urdf
    path_radius: 1.0
