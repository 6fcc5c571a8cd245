# expect: safety_beacons.yaml:10:18: error: 'beacon_period' = 0.005 s must be a whole number of physics steps (dt = 0.00416667 s) [safety.beacon_period]
# expect: safety_beacons.yaml:11:12: error: 'max_age' = -0.1 is out of range: expected >= 0 [s] [safety.max_age]
# expect: safety_beacons.yaml:12:10: error: 'stale' = 'ignore' is not one of: inflate, keep, drop [safety.stale]
duration: 1.0
comms:
  loss: 0.5
# The position beacons of the safety layer: a period that is not a whole number of ticks, a negative age
# bound and an unknown stale policy.
safety:
  beacon_period: 0.005
  max_age: -0.1
  stale: ignore
robots:
  - name: r1
    urdf: ../../../models/formsim_diffbot.urdf
    start: {x: 0.0, y: 0.0, yaw: 0.0}
    command: {type: twist, segments: [{until: 1.0, v: 0.1}]}
