# expect: events_inconsistent_change.yaml:21:16: error: after the formation change at t = 4 s the desired separations do not add up around the cycle r3 -> r1 -> r2 -> r3: they sum to 0.3 m, not 0
# expect: edge r3 - r1 must be -1.3 m [events[0].formation]
# Issue 22: a formation change that makes the ring's separations inconsistent: r1-r2 becomes 0.8 m while
# r2-r3 and r3-r1 stay, so the three no longer add up to 0 around the cycle.
duration: 10.0
plant: unicycle
formation:
  omega_r: 1.0
  base_radius: 2.0
  edges:
    - {i: r1, j: r2, separation: 0.5}
    - {i: r2, j: r3, separation: 0.5}
    - {i: r3, j: r1, separation: -1.0}
controller: {period: 0.15}
robots:
  - {name: r1, urdf: ../../../models/formsim_diffbot.urdf, path_radius: 2.0, start: {angle: 0.5, distance: 2.0, heading_error: 0}}
  - {name: r2, urdf: ../../../models/formsim_diffbot.urdf, path_radius: 2.0, start: {angle: 0.25, distance: 2.0, heading_error: 0}}
  - {name: r3, urdf: ../../../models/formsim_diffbot.urdf, path_radius: 2.0, start: {angle: 0.0, distance: 2.0, heading_error: 0}}
events:
  - at: 4.0
    formation: {separations: [{i: r1, j: r2, separation: 0.8}]}
