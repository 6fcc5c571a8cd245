# Every shipped controller (docs/controllers.md) through every event world (docs/events.md), over 5 seeds:
# 4 x 4 x 5 = 80 runs in 16 cells; which controller recovers from which event, and how fast (the report's
# event.<name>.recovery.* columns; docs/events.md has the table). Controller parameters are each type's
# defaults; the MPC weights and horizons are the worlds' own.
#   formsim sweep sweeps/events_controllers.yaml --out studies/events_controllers && formsim report studies/events_controllers
name: events_controllers
axes:
  world: [../worlds/paper_radio_silence.yaml, ../worlds/paper_fix_outage.yaml, ../worlds/ring_motor_failure.yaml,
          ../worlds/track_shape_switch.yaml]
  controller.type: [nash_dmpc, centralized_mpc, consensus, leader_follower]
  seed: {range: [1, 5]}
