# Scripted circles for the physics-rate study (sweeps/physics_rate.yaml, docs/physics-rate.md): each robot
# holds one constant twist (v, omega) from rest for the whole run, with no controller, so that the circle
# its true pose draws (trace.csv x, y) can be fitted and its radius compared with the ideal v / omega.
# The circles are the shipped worlds' own: the paper's outer (3 m/s on 2 m) and inner (1.5 m/s on 1 m)
# robots, swarm_100's outer ring (1.5 m/s on 6 m), the TurtleBot3 team's inner circle (0.15 m/s on 0.5 m),
# and the paper's outer circle on low_grip's floor (wheel friction 0.3: it slides). Far apart: no contact.
name: physics_rate_circle
seed: 1
duration: 12.0
physics:
  dt: 0.004166666666666667   # 1/240 s (the study varies it)
robots:
  - name: paper_outer
    urdf: ../../models/formsim_diffbot.urdf
    start: {x: 0.0, y: 0.0, yaw: 0.0}
    command:
      type: twist
      segments:
        - {until: 12.0, v: 3.0, omega: 1.5}
  - name: paper_inner
    urdf: ../../models/formsim_diffbot.urdf
    start: {x: 10.0, y: 0.0, yaw: 0.0}
    command:
      type: twist
      segments:
        - {until: 12.0, v: 1.5, omega: 1.5}
  - name: swarm_outer
    urdf: ../../models/formsim_diffbot.urdf
    start: {x: 30.0, y: 0.0, yaw: 0.0}
    command:
      type: twist
      segments:
        - {until: 12.0, v: 1.5, omega: 0.25}
  - name: turtlebot_inner
    urdf: ../../models/thirdparty/turtlebot3/turtlebot3_burger.urdf
    start: {x: 50.0, y: 0.0, yaw: 0.0}
    motor: {max_torque: 1.4, max_speed: 6.0}
    command:
      type: twist
      segments:
        - {until: 12.0, v: 0.15, omega: 0.3}
  - name: low_grip_outer
    urdf: ../../models/formsim_diffbot.urdf
    start: {x: 0.0, y: 20.0, yaw: 0.0}
    friction:
      wheel: {lateral: 0.3}
    command:
      type: twist
      segments:
        - {until: 12.0, v: 3.0, omega: 1.5}
output:
  trace_rate: 0
