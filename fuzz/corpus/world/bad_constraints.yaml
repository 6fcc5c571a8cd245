# expect: bad_constraints.yaml:15:8: error: 'v' must be [min, max] with min <= max
# expect: 'wheel_speed_max' needs 'wheels: true'
# expect: unknown key
duration: 5.0
plant: unicycle
estimator: ground_truth
formation:
  omega_r: 1.5
  base_radius: 1.0
  edges: []
controller:
  constraints:
    wheel_speed_max: 60
    colour: blue
    v: [2.0, 1.0]
robots:
  - name: r1
    urdf: ../../../models/formsim_diffbot.urdf
    path_radius: 1.0
