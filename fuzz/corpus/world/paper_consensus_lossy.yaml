# paper_consensus.yaml with its messages over lossy links: 20 % of messages lost, no latency (the one exchange
# round runs at the control tick). A lost message leaves the last one heard, dead-reckoned at the reference
# rate; the steps that had to do so are counted in summary.json (controller.consensus).
name: paper_consensus_lossy
seed: 1
duration: 45.0
plant: bullet
physics:
  dt: 0.004166666666666667   # 1/240 s; the controller runs every T = 0.15 s = 36 steps and holds its command
formation:
  center: [0.0, 0.0]
  omega_r: 1.5
  base_radius: 1.0
  virtual_vehicle: path_following
  edges:
    - {i: r1, j: r2, separation: 0.5235987755982988, weight: 100}
    - {i: r2, j: r3, separation: 0.5235987755982988, weight: 100}
controller:
  type: consensus
  period: 0.15
  params: {k_c: 1.0, max_correction: 0.3, bandwidth: 1.5, damping: 1.0}
robots:
  - name: r1
    urdf: ../models/formsim_diffbot.urdf
    path_radius: 2.0
    start: {angle: 0.15, distance: 2.4, heading_error: -0.35}
  - name: r2
    urdf: ../models/formsim_diffbot.urdf
    path_radius: 1.0
    start: {angle: 0.0, distance: 0.6, heading_error: 0.30}
  - name: r3
    urdf: ../models/formsim_diffbot.urdf
    path_radius: 2.0
    start: {angle: -1.0, distance: 1.6, heading_error: -0.25}
comms:
  latency: 0.0
  loss: 0.2             # one message in five is lost
output:
  trace_rate: 60
