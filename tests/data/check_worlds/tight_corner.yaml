# A 90-degree corner of radius 1 m (an arc-only blend, transition 0) at 1.9 m/s on a mu = 0.5 floor: r2, 0.6 m to
# the outside, needs (1.9 x 1.6)^2 / 1.6 = 5.8 m/s^2 of grip (mu g = 4.9; r1 on the base path 3.6); r3, 0.9 m inside, drives a 0.1 m
# radius and its inner wheel must turn backwards. The run lasts longer than the path. (tests/integration/test_world_checks.cpp)
name: tight_corner
duration: 30.0
ground: {friction: 0.5}
formation:
  path: {kind: waypoints, points: [[0, 0], [10, 0], [10, 10]], corner_radius: 1.0, transition: 0.0}
  speed: 1.9
  edges:
    - {i: r1, j: r2, separation: 0.0, weight: 100}
    - {i: r1, j: r3, separation: 0.0, weight: 100}
controller: {period: 0.15, arc_progress: speed}
robots:
  - {name: r1, urdf: ../../../models/formsim_diffbot.urdf, start: {along: 1.0}}
  - {name: r2, urdf: ../../../models/formsim_diffbot.urdf, offset: -0.6, start: {along: 1.0}}
  - {name: r3, urdf: ../../../models/formsim_diffbot.urdf, offset: 0.9, start: {along: 1.0}}
