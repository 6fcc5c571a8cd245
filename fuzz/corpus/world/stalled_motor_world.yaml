# A robot whose motors are far too weak to move it (max_torque 0.001 N*m on a 6 kg robot): the motors sit
# at their torque limit while the wheels do not follow, which the stall counter must report.
name: stalled_motor_world
duration: 2.0
robots:
  - name: weak
    urdf: ../../models/formsim_diffbot.urdf
    motor: {max_torque: 0.001}
    command:
      type: twist
      segments:
        - {until: 2.0, v: 0.5, omega: 0.0}
