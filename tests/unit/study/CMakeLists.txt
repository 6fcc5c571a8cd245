formsim_add_gtest(test_study SOURCES test_sweep.cpp DEPS formsim::study LABELS unit)
