formsim_add_gtest(test_path SOURCES test_path.cpp test_waypoints.cpp test_parallel.cpp test_reference.cpp
  DEPS formsim::path LABELS unit)
