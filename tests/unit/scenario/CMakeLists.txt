formsim_add_gtest(test_scenario_overrides SOURCES test_overrides.cpp DEPS formsim::scenario LABELS unit)
