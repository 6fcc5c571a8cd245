# Every shipped controller (docs/controllers.md) on the four obstacle worlds (docs/obstacles.md), with the
# safety layer as each world sets it and without it (safety.enabled: false), over 5 seeds. leader_follower
# is left out on obstacle_crossing: its two teams share no edge, and leader_follower needs every robot linked
# to the leader. (4 x 4 - 1) x 2 x 5 = 150 runs in 30 cells. Controller parameters are each type's defaults;
# the MPC weights and horizons are the worlds' own. docs/obstacles.md has the table (tools/doc_figures.py).
#   formsim sweep sweeps/safety_controllers.yaml --out studies/safety_controllers && formsim report studies/safety_controllers
name: safety_controllers
zip:
  - world: [../worlds/obstacle_gate.yaml, ../worlds/obstacle_gate.yaml, ../worlds/obstacle_gate.yaml,
            ../worlds/obstacle_gate.yaml,
            ../worlds/obstacle_pillars.yaml, ../worlds/obstacle_pillars.yaml, ../worlds/obstacle_pillars.yaml,
            ../worlds/obstacle_pillars.yaml,
            ../worlds/obstacle_crossing.yaml, ../worlds/obstacle_crossing.yaml, ../worlds/obstacle_crossing.yaml,
            ../worlds/obstacle_wall_start.yaml, ../worlds/obstacle_wall_start.yaml,
            ../worlds/obstacle_wall_start.yaml, ../worlds/obstacle_wall_start.yaml]
    controller.type: [nash_dmpc, centralized_mpc, consensus, leader_follower,
                      nash_dmpc, centralized_mpc, consensus, leader_follower,
                      nash_dmpc, centralized_mpc, consensus,
                      nash_dmpc, centralized_mpc, consensus, leader_follower]
axes:
  safety.enabled: [true, false]
  seed: {range: [1, 5]}
