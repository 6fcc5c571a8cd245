# The physics-rate study (docs/physics-rate.md): what the physics step physics.dt does to the results of
# the shipped worlds it was chosen for, from 1/60 s to 1/1000 s, and to scripted circles against the ideal
# radius v / omega (worlds/physics_rate_circle.yaml). Every value divides the worlds' control period
# T = 0.15 s (9, 12, 18, 27, 36, 72 and 150 steps); 1/90 and 1/150 s do not and are refused
# ("'period' = 0.15 s must be a whole number of physics steps"). The values are the exact texts of 1/n.
#   formsim sweep sweeps/physics_rate.yaml --out studies/physics_rate --jobs 2
#   formsim report studies/physics_rate
#   /usr/bin/python3 tools/physics_rate_study.py studies/physics_rate
# 5 worlds x 7 steps x 3 seeds = 105 runs (the scripted circles do not depend on the seed: no sensor
# reaches their commands, so their three seeds give one result three times).
name: physics_rate
axes:
  world:
    - ../worlds/paper_three_robots.yaml
    - ../worlds/turtlebot3_team.yaml
    - ../worlds/low_grip.yaml
    - ../worlds/swarm_100.yaml
    - worlds/physics_rate_circle.yaml
  physics.dt:
    - 0.016666666666666666    # 1/60 s
    - 0.0125                  # 1/80 s
    - 0.008333333333333333    # 1/120 s
    - 0.005555555555555556    # 1/180 s
    - 0.004166666666666667    # 1/240 s: every shipped world's rate
    - 0.0020833333333333333   # 1/480 s
    - 0.001                   # 1/1000 s
  seed: {range: [1, 3]}
