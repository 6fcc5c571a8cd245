# Contacts (issue 21): r1 drives into a wall at 0.5 m/s, r2 and r3 head-on into each other, r4 passes a
# pillar 0.3 m from its footprint, r5 stands alone. Scripted commands, no controller.
name: collisions
seed: 1
duration: 4.0
obstacles:
  - {name: wall, kind: wall, from: [2.0, -1.0], to: [2.0, 1.0], thickness: 0.1}
  - {name: pillar, kind: cylinder, radius: 0.2, position: [2.0, 6.0]}
  - {name: crate, kind: box, size: [0.5, 0.5, 0.4], pose: {x: 20, y: 20, yaw: 0.3}}
  - {name: wedge, kind: polygon, points: [[20, -20], [21, -20], [20.5, -19]]}
robots:
  - name: r1
    urdf: ../../../models/formsim_diffbot.urdf
    start: {x: 0.0, y: 0.0, yaw: 0.0}
    command: {type: twist, segments: [{until: 4.0, v: 0.5}]}
  - name: r2
    urdf: ../../../models/formsim_diffbot.urdf
    start: {x: 0.0, y: 3.0, yaw: 0.0}
    command: {type: twist, segments: [{until: 4.0, v: 0.5}]}
  - name: r3
    urdf: ../../../models/formsim_diffbot.urdf
    start: {x: 3.0, y: 3.0, yaw: 3.141592653589793}
    command: {type: twist, segments: [{until: 4.0, v: 0.5}]}
  - name: r4
    urdf: ../../../models/formsim_diffbot.urdf
    start: {x: 0.0, y: 5.5, yaw: 0.0}
    command: {type: twist, segments: [{until: 4.0, v: 1.0}]}
  - name: r5
    urdf: ../../../models/formsim_diffbot.urdf
    start: {x: -6.0, y: -6.0, yaw: 0.0}
    command: {type: twist, segments: [{until: 4.0, v: 0.0}]}
output:
  trace_rate: 30
