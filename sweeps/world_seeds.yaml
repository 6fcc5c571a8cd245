# The shipped worlds with an `expect:` over seeds 1-20: each world's own thresholds were set from this
# distribution, and the sweep fails (exit 3) unless every seed of every world meets them. The path worlds
# have their own (path_seeds.yaml).
#   formsim sweep sweeps/world_seeds.yaml --out studies/world_seeds && formsim report studies/world_seeds
name: world_seeds
axes:
  world: [../worlds/paper_three_robots.yaml, ../worlds/paper_constrained.yaml, ../worlds/lossy_links.yaml,
          ../worlds/paper_centralized_mpc.yaml, ../worlds/swarm_100.yaml]
  seed: {range: [1, 20]}
expect:
  passed_fraction: 1.0
