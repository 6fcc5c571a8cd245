# expect: comms_without_controller.yaml:9:3: error: 'comms' carries the controller's messages and the safety layer's beacons: it needs a 'controller' or 'safety' [comms]
# expect: comms_without_controller.yaml:5:3: error: a 'formation' needs a 'controller' to drive its robots (they take no scripted commands) [formation]
duration: 5.0
formation:
  omega_r: 1.5
  base_radius: 1.0
  edges: []
comms:
  loss: 0.1
robots:
  - name: r1
    urdf: ../../../models/formsim_diffbot.urdf
    path_radius: 1.0
