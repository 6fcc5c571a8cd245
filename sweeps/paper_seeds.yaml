# The paper's world over 20 seeds: the README's headline figures (median and range of each edge's RMS
# formation error over the last 10 s, settle times) come from this sweep, not from one seed. Its expect:
# makes the study a regression test (the release suite runs it: tests/regression/CMakeLists.txt): bounds on
# the distribution's centre and tail, each about 1.3x what seeds 1-20 gave when they were set, so that a
# change which moves the team's typical error or its bad seeds fails even when each seed alone still passes.
#   formsim sweep sweeps/paper_seeds.yaml --out studies/paper_seeds && formsim report studies/paper_seeds
name: paper_seeds
base: ../worlds/paper_three_robots.yaml
axes:
  seed: {range: [1, 20]}
expect:
  formation_rms_max: {median: 0.006, q90: 0.008}   # [m]
  formation_max: {median: 0.0095}                  # [m], the largest |error| over the last 10 s
  settle_time_max: {median: 33.0}                  # [s]
  converged_fraction: 0.9                          # verdict converged: 19 of 20 when set
  passed_fraction: 1.0                             # every seed meets the world's own expect:
