# expect: events_bad_entries.yaml:25:35: error: no robot named 'r9' [events[0].robot_stop.robot]
# expect: events_bad_entries.yaml:26:26: error: event 'motor_off': it acts on the robot's wheel motors, which the unicycle plant does not have
# expect: events_bad_entries.yaml:27:51: error: an event holds one action; this one has 'robot_stop' and 'link_down'
# expect: events_bad_entries.yaml:28:51: error: 'max_speed' = -3 is out of range: expected > 0 [rad/s]
# expect: events_bad_entries.yaml:29:39: error: unknown key 'when' in 'events[4].robot_stop'
# expect: events_bad_entries.yaml:30:26: error: event 'link_down': it acts on the simulated radio: the world needs a 'comms' section
# expect: events_bad_entries.yaml:31:42: error: no edge r1-r3 in the formation at t = 7 s to remove
# expect: events_bad_entries.yaml:32:39: error: edge r1-r2 is already in the formation at t = 8 s
# Issue 22: an events list with a wrong entry of every kind, all reported at once (the line numbers above
# count these comment lines).
duration: 10.0
plant: unicycle
formation:
  omega_r: 1.5
  base_radius: 1.0
  edges:
    - {i: r1, j: r2, separation: 0.5}
    - {i: r2, j: r3, separation: 0.5}
controller: {period: 0.15}
robots:
  - {name: r1, urdf: ../../../models/formsim_diffbot.urdf, path_radius: 2.0, start: {angle: 0.5, distance: 2.0, heading_error: 0}}
  - {name: r2, urdf: ../../../models/formsim_diffbot.urdf, path_radius: 1.0, start: {angle: 0.0, distance: 1.0, heading_error: 0}}
  - {name: r3, urdf: ../../../models/formsim_diffbot.urdf, path_radius: 2.0, start: {angle: -0.5, distance: 2.0, heading_error: 0}}
events:
  - {at: 1.0, robot_stop: {robot: r9}}
  - {at: 2.0, motor_off: {robot: r1}}
  - {at: 3.0, robot_stop: {robot: r1}, link_down: {robot: r2}}
  - {at: 4.0, wheel_limit: {robot: r2, max_speed: -3}}
  - {at: 5.0, robot_stop: {robot: r2, when: now}}
  - {at: 6.0, link_down: {robot: r2}}
  - {at: 7.0, formation: {remove_edges: [{i: r1, j: r3}]}}
  - {at: 8.0, formation: {add_edges: [{i: r1, j: r2, separation: 0.5}]}}
  - {at: 20.0, robot_stop: {robot: r3}}
