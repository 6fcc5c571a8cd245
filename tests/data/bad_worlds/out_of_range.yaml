# expect: out_of_range.yaml:4:11: error: 'duration' = -5 is out of range: expected in (0, 86400] [s]
# expect: out_of_range.yaml:6:13: error: 'friction' = -0.5 is out of range: expected >= 0
# expect: out_of_range.yaml:12:19: error: 'max_torque' = 0 is out of range: expected > 0 [N*m]
duration: -5
ground:
  friction: -0.5
robots:
  - name: r1
    urdf: ../../../models/formsim_diffbot.urdf
    start: {x: 0, y: 0, yaw: 0}
    motor:
      max_torque: 0
