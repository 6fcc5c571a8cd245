# The obstacle worlds (docs/obstacles.md) over 20 seeds, with the safety layer as each world sets it and
# without it (safety.enabled: false): 4 x 2 x 20 = 160 runs in 8 cells. The worlds' expect: thresholds are set
# from the runs with the layer (worlds/obstacle_*.yaml say which figures); the runs without it show that the
# obstacle is in the way (a contact on every seed: docs/obstacles.md's table).
#   formsim sweep sweeps/obstacle_seeds.yaml --out studies/obstacle_seeds && formsim report studies/obstacle_seeds
name: obstacle_seeds
axes:
  world: [../worlds/obstacle_gate.yaml, ../worlds/obstacle_pillars.yaml, ../worlds/obstacle_crossing.yaml,
          ../worlds/obstacle_wall_start.yaml]
  safety.enabled: [true, false]
  seed: {range: [1, 20]}
expect:
  - where: {safety.enabled: true}
    passed_fraction: 1.0          # every seed meets its world's own expect: (collisions_max: 0 among them)
    collisions_max: {max: 0}
