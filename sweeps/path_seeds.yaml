# The path worlds (docs/paths.md) over 20 seeds each: their expect: thresholds are set from these runs'
# worst figures with a margin (worlds/*.yaml say which), not from one seed.
#   formsim sweep sweeps/path_seeds.yaml --out studies/path_seeds && formsim report studies/path_seeds
name: path_seeds
axes:
  world: [../worlds/lane_wedge.yaml, ../worlds/corner_column.yaml, ../worlds/lane_change.yaml,
          ../worlds/track_loop.yaml, ../worlds/figure_eight.yaml]
  seed: {range: [1, 20]}
