# Events (docs/events.md): the paper's example (paper_three_robots.yaml) with its Nash rounds as messages over
# an ideal radio (`comms: {}`: no latency, no loss - the same bytes as the in-process exchange until the
# event), and robot r2's radio silent from t = 20 s to t = 30 s. The robots are not told. Each Nash robot
# carries a neighbour's last plan forward by its age (its progress advanced with the formation's reference,
# its inputs shifted; docs/controller.md "Messages that arrive late or not at all"), and once that plan is
# older than the prediction horizon the neighbour pulls neither way: r1 and r3 keep their circles and their
# own edge, r2 keeps its circle alone, and the edges close again when the radio is back.
# MEASURED (20 seeds, sweeps/events_seeds.yaml): the formation error peaks at 12.0 - 30.3 mm during the
# silence (r2_silent peak) and settles 0 - 22.8 s after the radio is back in 19 seeds (one settles within
# 1 cm only after the end of its phase); 18 seeds end converged, 2 not_converged (none diverging); last-10 s
# formation RMS <= 8.0 mm, max <= 11.5 mm, path RMS y_e <= 2.6 mm. Before that extrapolation the Nash DMPC
# diverged on every seed (edge errors of 6 m during the silence). The thresholds below are about twice the
# worst seed.
name: paper_radio_silence
seed: 1
duration: 55.0
plant: bullet
physics:
  dt: 0.004166666666666667   # 1/240 s
formation:
  center: [0.0, 0.0]
  omega_r: 1.5
  base_radius: 1.0
  virtual_vehicle: path_following
  edges:
    - {i: r1, j: r2, separation: 0.5235987755982988, weight: 100}
    - {i: r2, j: r3, separation: 0.5235987755982988, weight: 100}
controller:
  period: 0.15
  prediction_horizon: 3
  control_horizon: 1
  Q: 100
  S: 1
  tail: hold
  arc_progress: omega
  eps: 1.0e-6
  max_iter: 1000
comms: {}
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
events:
  - {at: 20.0, name: r2_silent, link_down: {robot: r2}}
  - {at: 30.0, name: r2_back, link_up: {robot: r2}}
output:
  trace_rate: 60
expect:
  formation_rms_max: 0.016
  formation_max: 0.023
  y_e_rms_max: 0.0052
  recovery_peak_max: {r2_silent: 0.06}
  verdict: not_converged
