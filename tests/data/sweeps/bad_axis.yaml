# A key that is not a dotted world key, and a zip group of unequal lengths.
base: ../../../worlds/paper_three_robots.yaml
axes:
  comms..loss: [0]
zip:
  - {comms.loss: [0, 0.1], comms.latency: [0]}
