# A robot 1.6 m inside a track whose corners have a 1.5 m radius: its parallel would turn back on itself there.
# expect: offset_cusp.yaml:17:13: error: robot 'r2': its offset 1.6 m from the base path is beyond the path's radius of curvature on that side, 1.5 m at sigma =
# expect: its path, the parallel at that offset, would form a cusp there [robots[1].offset]
name: offset_cusp
duration: 5.0
formation:
  speed: 0.5
  path: {kind: waypoints, points: [[0, 0], [12, 0], [12, 6], [0, 6]], closed: true, corner_radius: 1.5}
  edges:
    - {i: r1, j: r2, separation: 0.5}
controller: {period: 0.15, arc_progress: speed}
robots:
  - {name: r1, urdf: ../../../models/formsim_diffbot.urdf, start: {along: 2.0}}
  - name: r2
    urdf: ../../../models/formsim_diffbot.urdf
    start: {along: 1.5}
    offset: 1.6
