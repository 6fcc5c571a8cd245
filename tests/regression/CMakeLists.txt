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
# sweeps/paper_seeds.yaml: the paper's world over seeds 1-20 against its expect: statistics (sweeps/README.md).
add_test(NAME PaperSeeds.StatisticsOverTwentySeeds
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/paper_seeds_test.sh $<TARGET_FILE:formsim> ${PROJECT_SOURCE_DIR})
set_tests_properties(PaperSeeds.StatisticsOverTwentySeeds PROPERTIES LABELS regression TIMEOUT 600 COST 500 PROCESSORS 2)
# Figures quoted in README.md and docs/ (tools/doc_figures.py blocks made from fresh runs) say what the
# program gives; the blocks made from sweeps/paper_seeds.yaml are checked by paper_seeds_test.sh.
add_test(NAME DocFigures.FromFreshRuns
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/doc_figures.py --formsim $<TARGET_FILE:formsim>
                 --only paper_seed1 --only constrained_table ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/docs)
set_tests_properties(DocFigures.FromFreshRuns PROPERTIES LABELS regression TIMEOUT 300)
# The obstacle worlds (docs/obstacles.md): no contact with the safety layer, at least one without it.
formsim_add_gtest(test_obstacle_worlds SOURCES test_obstacle_worlds.cpp DEPS formsim::runner LABELS regression TIMEOUT 600)
# tools/doc_figures.py's sweep tables (the obstacle studies' blocks in docs/obstacles.md) on a made-up sweep folder.
add_test(NAME DocFigures.SweepTableFromRuns
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/doc_figures_sweep_table_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(DocFigures.SweepTableFromRuns PROPERTIES LABELS regression TIMEOUT 120)
