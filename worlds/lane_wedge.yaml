# A wedge of three driving down a straight 30 m lane (formation.path kind line): r1 leads on the lane's
# centre line, r2 and r3 follow 0.6 m behind it (along the lane), 0.8 m to its left and right (their offsets
# from the base path). They start off their places - up to 0.5 m sideways, 0.3 m out of step, headings
# 0.1-0.2 rad off - in formsim's own robot on Bullet with EKF estimates, and the Nash DMPC closes the wedge.
# The lane ends: the reference brakes at 0.25 m/s^2 (the default) from t = 34.4 s so that the wedge's front
# place stops at the lane's end at t = 37.6 s, and the robots come to rest there in formation; the run goes on
# for 10.4 s more (formsim warns about that, as it should for any world that outlasts its open path), so that
# the last 10 s, which the expect: thresholds judge, are the wedge at rest. The same world on the ideal
# kinematic model: lane_wedge_kinematic.yaml.
name: lane_wedge
seed: 1
duration: 48.0
plant: bullet
physics:
  dt: 0.004166666666666667   # 1/240 s; the controller runs every T = 0.15 s = 36 steps and holds its command
formation:
  path: {kind: line, start: [0.0, 0.0], heading: 0.0, length: 30.0}
  speed: 0.8                 # [m/s] along the lane
  deceleration: 0.25         # [m/s^2] braking at the end of the lane (0.5 jolts the wedge by 1-2 cm: docs/paths.md)
  edges:                     # sigma_r1 - sigma_r2 = 0.6 m: r2's place is 0.6 m behind r1's
    - {i: r1, j: r2, separation: 0.6, weight: 100}
    - {i: r1, j: r3, separation: 0.6, weight: 100}
# The paper's Nash DMPC with a longer horizon and more weight on the cross-track error than its circle
# example: on a straight path the cross-track error is driven only through the heading (y_e' = v alpha_e),
# and P = 3, M = 1, Q = 100 I leave it to decay with a 9 s time constant (docs/paths.md, "Tuning on paths").
controller:
  period: 0.15
  prediction_horizon: 6
  control_horizon: 2
  Q: [100, 400, 100]
  S: 1
  arc_progress: speed        # progress from the forward speed: the paper's yaw-rate model needs a circle
  eps: 1.0e-6
  max_iter: 1000
robots:
  - name: r1
    urdf: ../models/formsim_diffbot.urdf
    offset: 0.0
    start: {along: 1.2, lateral: 0.2, heading_error: 0.2}
  - name: r2
    urdf: ../models/formsim_diffbot.urdf
    offset: 0.8
    start: {along: 0.3, lateral: 0.5, heading_error: -0.1}
  - name: r3
    urdf: ../models/formsim_diffbot.urdf
    offset: -0.8
    start: {along: 0.8, lateral: -1.0, heading_error: 0.1}
output:
  trace_rate: 60
# What this world's regression test holds it to, from 20 seeds (sweeps/path_seeds.yaml, docs/paths.md): worst
# seed's formation RMS over the last 10 s 1.7 mm, settle 1.88 s, y_e RMS 2.07 mm; thresholds about twice the
# worst figure (settle: + 5 s). `formsim run` exits 3 if a run misses one.
expect:
  formation_rms_max: 0.0035
  settle_time_max: 7.0
  y_e_rms_max: 0.0045
  verdict: converged
