# Events (docs/events.md): the paper's example (paper_three_robots.yaml) with robot r2's pose fixes lost from
# t = 20 s to t = 30 s (a motion-capture marker occluded): its EKF runs on encoders and gyro alone and its
# estimate drifts; when the fixes return the estimate jumps back and the formation takes the jump. The same
# outage as `sensors.fix.outages` would give, for one robot instead of all (tests/unit/runner: the two forms
# give the same bytes).
name: paper_fix_outage
seed: 1
duration: 50.0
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
  - {at: 20.0, name: fixes_lost, sensor_off: {robot: r2, sensor: fixes}}
  - {at: 30.0, name: fixes_back, sensor_on: {robot: r2, sensor: fixes}}
output:
  trace_rate: 60
# Thresholds about twice the worst of 20 seeds (sweeps/events_seeds.yaml; measured worst: formation error RMS
# over the last 10 s 7.6 mm, cross-track RMS 3.2 mm, the largest formation error during the outage 18.4 mm,
# settled again 14.1 s after the fixes came back). One seed of 20 ends not quite converged (its largest error
# over the last 10 s is 1.06 cm against the 1 cm tolerance): the verdict asked for is "not diverging".
expect:
  formation_rms_max: 0.015
  y_e_rms_max: 0.0065
  recovery_peak_max: {fixes_lost: 0.037}
  recovery_time_max: {fixes_back: 28.0}
  verdict: not_converged
