formsim_add_gtest(test_bad_input SOURCES test_bad_input.cpp DEPS formsim::runner LABELS integration)
formsim_add_gtest(test_runner SOURCES test_runner.cpp DEPS formsim::runner LABELS integration)
