# Every shipped controller (docs/controllers.md) on every path world (docs/paths.md), over 5 seeds:
# 4 x 5 x 5 = 100 runs in 20 cells. Controller parameters are each type's defaults; the MPC weights and
# horizons are the worlds' own.
#   formsim sweep sweeps/path_controllers.yaml --out studies/path_controllers && formsim report studies/path_controllers
name: path_controllers
axes:
  world: [../worlds/lane_wedge.yaml, ../worlds/corner_column.yaml, ../worlds/lane_change.yaml,
          ../worlds/track_loop.yaml, ../worlds/figure_eight.yaml]
  controller.type: [nash_dmpc, centralized_mpc, consensus, leader_follower]
  seed: {range: [1, 5]}
