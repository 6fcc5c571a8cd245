# A 3 x 3 m square with 2 m corners: each corner sets back 2 m along its legs, and two of them do not fit on a 3 m leg.
# expect: corner_does_not_fit.yaml:12:14: error: corner radius does not fit: the corners at points 0 and 1 need 2 + 2 m of the 3 m leg from point 0 to point 1; radii up to 0.75 times the given ones fit (e.g. corner_radius 1.5 m) [formation.path.points[0]]
name: corner_does_not_fit
duration: 5.0
formation:
  speed: 0.5
  path:
    kind: waypoints
    closed: true
    corner_radius: 2.0
    transition: 0
    points: [[0, 0], [3, 0], [3, 3], [0, 3]]
  edges: []
controller: {period: 0.15, arc_progress: speed}
robots:
  - {name: r1, urdf: ../../../models/formsim_diffbot.urdf, start: {along: 0.5}}
