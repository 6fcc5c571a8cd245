formsim_add_gtest(test_regression SOURCES test_formation_regression.cpp DEPS formsim::runner LABELS regression TIMEOUT 900)
target_link_libraries(test_regression PRIVATE nlohmann_json::nlohmann_json)
