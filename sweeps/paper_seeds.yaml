# The paper's world over 20 seeds: the README's headline figures (median and range of each edge's RMS
# formation error over the last 10 s, settle times) come from this sweep, not from one seed.
#   formsim sweep sweeps/paper_seeds.yaml --out studies/paper_seeds && formsim report studies/paper_seeds
name: paper_seeds
base: ../worlds/paper_three_robots.yaml
axes:
  seed: {range: [1, 20]}
