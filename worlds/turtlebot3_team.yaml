# Three TurtleBot3 Burgers (ROBOTIS; models/thirdparty/turtlebot3) in the paper's formation, scaled to the
# robot: circles of 0.5 and 1.0 m at omega_r = 0.15 rad/s (0.15 m/s on the outer circle; the Burger's
# top speed is 0.22 m/s). Motor limits of its Dynamixel XL430 wheels: ~1.4 N*m stall, ~6 rad/s.
name: turtlebot3_team
seed: 4
duration: 120.0
physics:   # 1/240 s (docs/physics-rate.md): this world's formation RMS is 3.9-4.9 mm at every step from 1/60 to 1/1000 s; the default, which the paper's world needs.
  dt: 0.004166666666666667
formation:
  center: [0.0, 0.0]
  omega_r: 0.15
  base_radius: 0.5
  edges:
    - {i: tb1, j: tb2, separation: 0.2617993877991494, weight: 100}   # 0.5 m x 30 deg
    - {i: tb2, j: tb3, separation: 0.2617993877991494, weight: 100}
controller:
  period: 0.15
  prediction_horizon: 20     # 3 s: at 0.15 m/s a 3-step horizon (0.45 s) sees too little of y_e to correct it
  control_horizon: 5
  Q: 100
  S: 1
  arc_progress: speed
robots:
  - name: tb1
    urdf: ../models/thirdparty/turtlebot3/turtlebot3_burger.urdf
    path_radius: 1.0
    start: {angle: 0.15, distance: 1.1, heading_error: -0.2}
    motor: {max_torque: 1.4, max_speed: 6.0}
  - name: tb2
    urdf: ../models/thirdparty/turtlebot3/turtlebot3_burger.urdf
    path_radius: 0.5
    start: {angle: 0.0, distance: 0.4, heading_error: 0.2}
    motor: {max_torque: 1.4, max_speed: 6.0}
  - name: tb3
    urdf: ../models/thirdparty/turtlebot3/turtlebot3_burger.urdf
    path_radius: 1.0
    start: {angle: -0.8, distance: 0.9, heading_error: -0.15}
    motor: {max_torque: 1.4, max_speed: 6.0}
output:
  trace_rate: 30
