# lane_wedge.yaml on the paper's ideal kinematic model (eq. 1: no physics, no wheels, the controller sees the true
# pose): the reference the physics run is judged against.
extends: lane_wedge.yaml
set:
  name: lane_wedge_kinematic
  plant: unicycle
  # The ideal model converges further than the Bullet world: 1 mm holds every path world's twin with a
  # margin (tests/regression/test_paths.cpp holds the straight and single-corner twins to rounding).
  expect: {formation_rms_max: 0.001, settle_time_max: 5.0, y_e_rms_max: 0.001, verdict: converged}
