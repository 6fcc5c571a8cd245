# expect: arc_sweep.yaml:6:57: error: 'sweep' = 0 rad must be nonzero and less than a full turn (2 pi) in size; positive turns counter-clockwise (a full circle is kind: circle) [formation.path.sweep]
name: arc_sweep
duration: 5.0
formation:
  speed: 0.5
  path: {kind: arc, center: [0, 0], radius: 3.0, sweep: 0}
  edges: []
controller: {period: 0.15, arc_progress: speed}
robots:
  - {name: r1, urdf: ../../../models/formsim_diffbot.urdf, start: {along: 0.5}}
