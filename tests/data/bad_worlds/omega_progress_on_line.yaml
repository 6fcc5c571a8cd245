# The paper's yaw-rate model of progress (arc_progress: omega) divides by the curvature: a line has none.
# expect: error: controller: arc_progress omega (progress from the yaw rate, eq. 12) needs a path of constant nonzero curvature; robot 0's path is straight where it starts: use arc_progress speed
name: omega_progress_on_line
duration: 5.0
formation:
  speed: 0.5
  path: {kind: line, length: 20}
  edges:
    - {i: r1, j: r2, separation: 0.5}
controller: {period: 0.15, arc_progress: omega}
robots:
  - {name: r1, urdf: ../../../models/formsim_diffbot.urdf, start: {along: 1.0}}
  - {name: r2, urdf: ../../../models/formsim_diffbot.urdf, start: {along: 0.5, lateral: 0.5}, offset: 0.5}
