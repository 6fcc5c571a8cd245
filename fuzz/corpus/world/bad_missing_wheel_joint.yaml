# expect: missing_wheel_joint.yaml:7:7: error: wheel joint 'left_wheel' does not exist in
duration: 1.0
robots:
  - name: r1
    urdf: ../../../models/formsim_diffbot.urdf
    wheels:
      left: left_wheel
      right: right_wheel_joint
