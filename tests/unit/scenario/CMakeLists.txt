formsim_add_gtest(test_scenario_overrides SOURCES test_overrides.cpp DEPS formsim::scenario LABELS unit)
formsim_add_gtest(test_scenario_paths SOURCES test_paths.cpp DEPS formsim::scenario LABELS unit)
formsim_add_gtest(test_scenario_events SOURCES test_events.cpp DEPS formsim::scenario LABELS unit)
formsim_add_gtest(test_scenario_choices SOURCES test_choices.cpp DEPS formsim::scenario LABELS unit)
