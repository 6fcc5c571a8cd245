# expect: path_form_mixed.yaml:7:16: error: 'base_radius' belongs to the paper's circle form of a formation; with a 'path', give the circle as path: {kind: circle, center, radius} and the speed as 'speed' [formation.base_radius]
# expect: path_form_mixed.yaml:16:18: error: 'path_radius' is the radius of a robot's circle: the base path is a line, so give the robot's 'offset' from it [m] [robots[0].path_radius]
# expect: path_form_mixed.yaml:19:12: error: 'phase' is a polar angle on a circle; on this path give 'reference_along' [m] [robots[1].phase]
name: path_form_mixed
duration: 5.0
formation:
  base_radius: 1.0
  speed: 0.5
  path: {kind: line, length: 10}
  edges:
    - {i: r1, j: r2, separation: 0.5}
controller: {period: 0.15, arc_progress: speed}
robots:
  - name: r1
    urdf: ../../../models/formsim_diffbot.urdf
    path_radius: 2.0
    start: {x: 1, y: 0, yaw: 0}
  - name: r2
    phase: 0.2
    urdf: ../../../models/formsim_diffbot.urdf
    start: {x: 0, y: 0, yaw: 0}
