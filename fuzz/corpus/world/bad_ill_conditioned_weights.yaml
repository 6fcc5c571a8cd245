# expect: ill_conditioned_weights.yaml:14:6: error: controller: robot 0's local Hessian G_0
# expect: is numerically singular
# expect: Q[0] (eigenvalues 100 to 4e+64)
# expect: [controller.Q]
# Q is symmetric positive definite, but its weights span 62 orders of magnitude: the MPC's Hessian
# B~^T Q~ B~ + S~ cannot be factorized in double precision (found by fuzz_dmpc_problem; before, this
# aborted with an internal error).
duration: 5.0
formation:
  omega_r: 1.5
  base_radius: 1.0
  edges: []
controller:
  Q: [100, 4e64, 100]
robots:
  - name: r1
    urdf: ../../../models/formsim_diffbot.urdf
    path_radius: 1.0
