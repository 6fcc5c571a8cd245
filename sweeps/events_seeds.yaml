# The event worlds (docs/events.md) over 20 seeds each: their expect: thresholds are set from these runs'
# worst figures with a margin (worlds/*.yaml say which), not from one seed.
#   formsim sweep sweeps/events_seeds.yaml --out studies/events_seeds && formsim report studies/events_seeds
name: events_seeds
axes:
  world: [../worlds/paper_radio_silence.yaml, ../worlds/paper_fix_outage.yaml, ../worlds/ring_motor_failure.yaml,
          ../worlds/track_shape_switch.yaml]
  seed: {range: [1, 20]}
