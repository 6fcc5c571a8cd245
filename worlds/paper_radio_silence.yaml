# Events (docs/events.md): the paper's example (paper_three_robots.yaml) with its Nash rounds as messages over
# an ideal radio (`comms: {}`: no latency, no loss - the same bytes as the in-process exchange until the
# event), and robot r2's radio silent from t = 20 s to t = 30 s. The robots are not told: r1 and r3 keep the
# last plan they heard from r2 (its progress of t = 20 s, never updated), r2 keeps theirs, so each couples to
# a neighbour that stands still in its belief and the formation error grows until the radio is back.
# MEASURED (20 seeds, sweeps/events_seeds.yaml): nash_dmpc does NOT recover. During the silence the edge errors
# grow to 6.04 m (r1 and r3 speed up to 3.6 m/s, r2 slows), the outer robots leave their circles (cross-track
# error 1.4 m: at that speed the wheels saturate and cannot turn them), and after the radio is back the errors
# keep growing (15 - 22 m at 55 s): every seed ends "diverging". The Nash DMPC takes a stale plan as current
# (a neighbour's last progress, never extrapolated); this world shows it. No expect: thresholds (there is no
# recovery to bound); summary.json -> events[] has the figures of each event.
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
