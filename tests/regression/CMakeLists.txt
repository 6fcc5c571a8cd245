formsim_add_gtest(test_regression SOURCES test_formation_regression.cpp DEPS formsim::runner LABELS regression TIMEOUT 900)
target_link_libraries(test_regression PRIVATE nlohmann_json::nlohmann_json)
# Every shipped world's trace, formation and summary values, by column and key name, against the digests
# stored by tools/update-goldens.sh: a refactor must leave them identical.
add_test(NAME ShippedWorlds.ResultsEqualStoredDigests
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/world_digests.py --formsim $<TARGET_FILE:formsim>
                 check ${CMAKE_CURRENT_SOURCE_DIR}/digests.json)
# COST: the suite's longest test (asan preset: 242 s of its 1146 s at -j2) starts first, so that it runs beside
# the others instead of alone at the end (a fresh tree has no CTest cost data to order by).
set_tests_properties(ShippedWorlds.ResultsEqualStoredDigests PROPERTIES LABELS regression TIMEOUT 600 COST 1000)
# worlds/paper_constrained.yaml: the commanded wheel speeds stay within the limits (issue 11).
formsim_add_gtest(test_constrained_world SOURCES test_constrained_world.cpp DEPS formsim::runner LABELS regression TIMEOUT 600)
target_link_libraries(test_constrained_world PRIVATE nlohmann_json::nlohmann_json)
# Formations along paths other than circles (docs/paths.md).
formsim_add_gtest(test_paths_regression SOURCES test_paths.cpp DEPS formsim::runner LABELS regression TIMEOUT 600)
target_link_libraries(test_paths_regression PRIVATE nlohmann_json::nlohmann_json)
