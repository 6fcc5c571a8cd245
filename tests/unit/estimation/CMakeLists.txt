formsim_add_gtest(test_estimation SOURCES test_ekf.cpp DEPS formsim::estimation formsim::sim LABELS unit)
