# The shipped worlds with an `expect:` over seeds 1-20: each world's own thresholds were set from this
# distribution, and the sweep fails (exit 3) unless every seed of every world meets them. The path worlds
# have their own (path_seeds.yaml). The obstacle worlds run with the safety layer as they set it; without it
# (safety.enabled: false) every one of their seeds has a contact (docs/obstacles.md; tests/regression
# checks one seed of each, since an expect: bound on collisions is an upper bound).
#   formsim sweep sweeps/world_seeds.yaml --out studies/world_seeds && formsim report studies/world_seeds
name: world_seeds
axes:
  world: [../worlds/paper_three_robots.yaml, ../worlds/paper_constrained.yaml, ../worlds/lossy_links.yaml,
          ../worlds/paper_centralized_mpc.yaml, ../worlds/swarm_100.yaml,
          ../worlds/obstacle_gate.yaml, ../worlds/obstacle_pillars.yaml, ../worlds/obstacle_crossing.yaml,
          ../worlds/obstacle_wall_start.yaml]
  seed: {range: [1, 20]}
expect:
  passed_fraction: 1.0
