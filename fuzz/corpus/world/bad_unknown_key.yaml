# expect: unknown_key.yaml:5:3: error: unknown key 'solver_iteration' in 'physics' (did you mean 'solver_iterations'?)
# expect: unknown_key.yaml:6:1: error: unknown key 'robtos' (did you mean 'robots'?)
duration: 1.0
physics:
  solver_iteration: 20
robtos: []
robots:
  - urdf: ../../../models/formsim_diffbot.urdf
