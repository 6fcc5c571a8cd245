# expect: inconsistent_ring.yaml:15:7: error: the desired separations do not add up around the cycle r5 -> r1 -> r2 -> r3 -> r4 -> r5: they sum to 12.5664 m, not 0
# expect: this edge (r5 - r1) must be -10.053096491487338 m [formation.edges[4].separation]
# Issue 10: five robots on one 2 m circle, 2 pi/5 R on every edge of the ring 1-2-3-4-5-1 - natural to write,
# impossible with unwrapped arc positions (the sum round the ring is 2 pi R, not 0).
duration: 5.0
plant: unicycle
formation:
  omega_r: 1.0
  base_radius: 2.0
  edges:
    - {i: r1, j: r2, separation: 2.5132741228718345}
    - {i: r2, j: r3, separation: 2.5132741228718345}
    - {i: r3, j: r4, separation: 2.5132741228718345}
    - {i: r4, j: r5, separation: 2.5132741228718345}
    - {i: r5, j: r1, separation: 2.5132741228718345}
controller: {Q: 100}
robots:
  - {name: r1, urdf: ../../../models/formsim_diffbot.urdf, path_radius: 2.0, start: {angle: 0.0, distance: 2.0, heading_error: 0.0}}
  - {name: r2, urdf: ../../../models/formsim_diffbot.urdf, path_radius: 2.0, start: {angle: -1.2, distance: 2.0, heading_error: 0.0}}
  - {name: r3, urdf: ../../../models/formsim_diffbot.urdf, path_radius: 2.0, start: {angle: -2.5, distance: 2.0, heading_error: 0.0}}
  - {name: r4, urdf: ../../../models/formsim_diffbot.urdf, path_radius: 2.0, start: {angle: 2.5, distance: 2.0, heading_error: 0.0}}
  - {name: r5, urdf: ../../../models/formsim_diffbot.urdf, path_radius: 2.0, start: {angle: 1.2, distance: 2.0, heading_error: 0.0}}
