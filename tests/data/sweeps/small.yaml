# A small sweep for the tests: the paper's world cut to 4 s (it does not settle, so every run exits 3,
# "complete, an expectation missed", which a sweep counts as complete), 2 loss rates x 3 seeds.
name: small
base: ../../../worlds/paper_three_robots.yaml
set:
  duration: 4.0
axes:
  comms.loss: [0, 0.3]
  seed: {range: [1, 3]}
