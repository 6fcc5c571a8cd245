# Every shipped controller (docs/controllers.md) on the paper's world and on six_robots_ring, with ideal
# links (the radio with no loss or latency) and lossy ones (20 % loss, 10 ms), over 10 seeds:
# 4 x 2 x 2 x 10 = 160 runs in 16 cells. Controller parameters are each type's defaults.
#   formsim sweep sweeps/controllers.yaml --out studies/controllers && formsim report studies/controllers
name: controllers
zip:
  - comms.loss: [0, 0.2]          # ideal | lossy, varying together
    comms.latency: [0, 0.010]     # [s]
axes:
  world: [../worlds/paper_three_robots.yaml, ../worlds/six_robots_ring.yaml]
  controller.type: [nash_dmpc, centralized_mpc, consensus, leader_follower]
  seed: {range: [1, 10]}
