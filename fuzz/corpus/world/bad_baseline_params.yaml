# expect: baseline_params.yaml:18:44: error: unknown parameter 'kc' of controller type 'consensus' (known: k_c, max_correction, bandwidth, damping, extrapolate)
# expect: [controller.params.kc]
# expect: baseline_params.yaml:18:65: error: parameter 'max_correction' of controller type 'consensus' must be a number in [0, 1), not 1.5 [controller.params.max_correction]
# expect: baseline_params.yaml:18:83: error: parameter 'extrapolate' of controller type 'consensus' must be 0 or 1, not 0.5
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
controller: {type: consensus, params: {kc: 1.0, max_correction: 1.5, extrapolate: 0.5}}
