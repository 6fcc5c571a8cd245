# The safety layer boxed in (issue 21): r1 starts in a 0.6 m corridor between two walls, 0.1 m from each
# with its footprint but nearer than the layer's 0.1 m plus its disc's allowance: no command keeps both
# barriers, the QP is infeasible every tick and the robot is stopped (and counted) instead of driving on.
name: boxed_in
duration: 1.0
safety: {min_distance: 0.1}
obstacles:
  - {name: left, kind: wall, from: [-2.0, 0.4], to: [2.0, 0.4], thickness: 0.2}
  - {name: right, kind: wall, from: [-2.0, -0.4], to: [2.0, -0.4], thickness: 0.2}
robots:
  - name: r1
    urdf: ../../../models/formsim_diffbot.urdf
    start: {x: 0.0, y: 0.0, yaw: 0.0}
    command: {type: twist, segments: [{until: 1.0, v: 0.5}]}
