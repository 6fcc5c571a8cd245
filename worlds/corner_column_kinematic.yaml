# corner_column.yaml on the paper's ideal kinematic model (eq. 1: no physics, no wheels, the controller sees the true
# pose): the reference the physics run is judged against.
extends: corner_column.yaml
set:
  name: corner_column_kinematic
  plant: unicycle
  # The ideal model converges further (measured: formation RMS over the last 10 s at most 0.42 mm, on
  # track_loop; the straight and single-corner worlds reach 1e-9 m): 1 mm holds every twin with a margin.
  expect: {formation_rms_max: 0.001, settle_time_max: 5.0, y_e_rms_max: 0.001, verdict: converged}
