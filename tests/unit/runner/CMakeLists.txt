formsim_add_gtest(test_simulation SOURCES test_simulation.cpp DEPS formsim::runner LABELS unit TIMEOUT 600)
formsim_add_gtest(test_threads SOURCES test_threads.cpp DEPS formsim::runner LABELS unit TIMEOUT 600)
