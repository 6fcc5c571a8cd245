# expect: bad_keep_out.yaml:16:13: error: 'margin' = -0.1 is out of range: expected >= 0 [m] [controller.keep_out.margin]
# expect: bad_keep_out.yaml:17:19: error: 'max_per_step' = 0 is out of range: expected in [1, 16] [controller.keep_out.max_per_step]
# expect: bad_keep_out.yaml:18:19: error: 'slack_weight' = 0 is out of range: expected > 0 [controller.keep_out.slack_weight]
# expect: bad_keep_out.yaml:19:5: error: unknown key 'colour' in 'controller.keep_out'
duration: 5.0
plant: unicycle
estimator: ground_truth
formation:
  omega_r: 1.5
  base_radius: 1.0
  edges: []
controller:
  keep_out:
    enabled: true
    range: 1.0
    margin: -0.1
    max_per_step: 0
    slack_weight: 0
    colour: blue
robots:
  - name: r1
    urdf: ../../../models/formsim_diffbot.urdf
    path_radius: 1.0
