# The paper's scenario (paper_three_robots.yaml) under the centralized MPC: one joint minimization of
# sum_i J_i over every robot's plan each step - the optimum the Nash equilibrium is compared with
# (summary.json: controller.nash_dmpc.nash_gap_* on the paper's world). Needs every robot's belief at once.
name: paper_centralized_mpc
seed: 1
duration: 45.0
plant: bullet
physics:
  dt: 0.004166666666666667   # 1/240 s; the controller runs every T = 0.15 s = 36 steps and holds its command
formation:
  center: [0.0, 0.0]
  omega_r: 1.5
  base_radius: 1.0
  virtual_vehicle: path_following
  edges:
    - {i: r1, j: r2, separation: 0.5235987755982988, weight: 100}
    - {i: r2, j: r3, separation: 0.5235987755982988, weight: 100}
controller:
  type: centralized_mpc   # the same cost (eq. 8-9 summed over robots) minimized jointly every step
  period: 0.15
  prediction_horizon: 3
  control_horizon: 1
  Q: 100
  S: 1
  tail: hold
  arc_progress: omega
  eps: 1.0e-6
  max_iter: 1000
robots:
  - name: r1
    urdf: ../models/formsim_diffbot.urdf
    path_radius: 2.0
    start: {angle: 0.15, distance: 2.4, heading_error: -0.35}
  - name: r2
    urdf: ../models/formsim_diffbot.urdf
    path_radius: 1.0
    start: {angle: 0.0, distance: 0.6, heading_error: 0.30}
  - name: r3
    urdf: ../models/formsim_diffbot.urdf
    path_radius: 2.0
    start: {angle: -1.0, distance: 1.6, heading_error: -0.25}
output:
  trace_rate: 60
# Set from seeds 1-20 (sweeps/world_seeds.yaml checks that every one passes): the RMS error and the settle
# time at about 2x the worst seed's; every seed converges.
expect:
  formation_rms_max: 0.009
  settle_time_max: 28.0
  verdict: converged
