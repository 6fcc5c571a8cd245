# The paper's world (worlds/paper_three_robots.yaml) over the simulated radio: message loss x latency x
# seeds, 5 x 3 x 10 = 150 runs in 15 cells. With every run the Nash rounds go over the radio (a comms
# section is set), so loss 0 / latency 0 is the radio at its best, not the in-process exchange.
#   formsim sweep sweeps/loss_latency.yaml --out studies/loss_latency && formsim report studies/loss_latency
name: loss_latency
base: ../worlds/paper_three_robots.yaml
axes:
  comms.loss: [0, 0.1, 0.2, 0.3, 0.5]      # probability a message is lost
  comms.latency: [0, 0.010, 0.030]         # [s] per message (30 ms = the command deadline: one round fits)
  seed: {range: [1, 10]}
