# Convex footprints and their distances against closed forms; the grid broadphase against brute force.
formsim_add_gtest(test_geom SOURCES test_geom.cpp DEPS formsim::geom LABELS unit)
