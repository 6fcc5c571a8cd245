formsim_add_gtest(test_study SOURCES test_sweep.cpp test_sweep_expect.cpp DEPS formsim::study LABELS unit)
