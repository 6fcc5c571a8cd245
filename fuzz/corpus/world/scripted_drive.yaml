# A scripted drive of formsim's own robot: straight, a left arc at the paper's speed (3 m/s on a 2 m
# circle), a turn on the spot, and a stop. No controller: each robot follows its command segments.
name: scripted_drive
seed: 1
duration: 12.0
physics:
  dt: 0.004166666666666667   # 1/240 s
ground:
  friction: 1.0
robots:
  - name: r1
    urdf: ../models/formsim_diffbot.urdf
    start: {x: 0.0, y: 0.0, yaw: 0.0}
    command:
      type: twist
      segments:
        - {until: 2.0, v: 1.0, omega: 0.0}
        - {until: 8.0, v: 3.0, omega: 1.5}
        - {until: 10.0, v: 0.0, omega: 2.0}
        - {until: 12.0, v: 0.0, omega: 0.0}
  - name: r2
    urdf: ../models/formsim_diffbot.urdf
    start: {x: 0.0, y: -1.0, yaw: 0.0}
    command:
      type: wheel_speeds
      segments:
        - {until: 6.0, left: 20.0, right: 24.0}
        - {until: 12.0, left: 0.0, right: 0.0}
output:
  trace_rate: 60
