formsim_add_gtest(test_bad_input SOURCES test_bad_input.cpp DEPS formsim::runner LABELS integration)
formsim_add_gtest(test_runner SOURCES test_runner.cpp DEPS formsim::runner LABELS integration)
formsim_add_gtest(test_world_checks SOURCES test_world_checks.cpp DEPS formsim::runner LABELS integration)
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:formsim> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli PROPERTIES LABELS integration TIMEOUT 120)
formsim_add_gtest(test_baselines SOURCES test_baselines.cpp DEPS formsim::runner LABELS integration TIMEOUT 300)
target_link_libraries(test_baselines PRIVATE nlohmann_json::nlohmann_json)

# Plug-ins: the example plug-in built in tree (for the error cases and quick runs) and two bad ones.
add_library(test_plugin_follower MODULE ${PROJECT_SOURCE_DIR}/examples/controllers/proportional_follower.cpp)
target_link_libraries(test_plugin_follower PRIVATE formsim::control)
add_library(test_plugin_no_entry MODULE ${PROJECT_SOURCE_DIR}/tests/data/plugins/no_entry.cpp)
add_library(test_plugin_bad_abi MODULE ${PROJECT_SOURCE_DIR}/tests/data/plugins/bad_abi.cpp)
target_link_libraries(test_plugin_bad_abi PRIVATE formsim::control)
add_test(NAME plugin_errors COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plugin_errors_test.sh $<TARGET_FILE:formsim>
         ${PROJECT_SOURCE_DIR} $<TARGET_FILE:test_plugin_follower> $<TARGET_FILE:test_plugin_no_entry>
         $<TARGET_FILE:test_plugin_bad_abi>)
set_tests_properties(plugin_errors PROPERTIES LABELS integration TIMEOUT 120)
# The installed package as another project uses it (cmake --install into a temp prefix, examples/ built
# out of tree against it, the installed binary run outside the source tree).
add_test(NAME package COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(package PROPERTIES LABELS integration TIMEOUT 900)
formsim_add_gtest(test_health SOURCES test_health.cpp DEPS formsim::runner LABELS integration)
formsim_add_gtest(test_controller_contract SOURCES test_controller_contract.cpp DEPS formsim::runner LABELS integration TIMEOUT 600)
target_link_libraries(test_controller_contract PRIVATE nlohmann_json::nlohmann_json)
# The example plug-in goes through the same contract (built above, in this test suite).
target_compile_definitions(test_controller_contract PRIVATE FORMSIM_TEST_PLUGIN="$<TARGET_FILE:test_plugin_follower>")
add_dependencies(test_controller_contract test_plugin_follower)
# Sweeps (issue 12): the local pool, resume, SIGTERM, the report, GNU parallel; and a Slurm job array on a
# single-node cluster the test starts (SKIPPED, exit 77, when its daemons cannot start here).
add_test(NAME sweep COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_test.sh $<TARGET_FILE:formsim> ${PROJECT_SOURCE_DIR})
set_tests_properties(sweep PROPERTIES LABELS integration TIMEOUT 600)
add_test(NAME sweep_slurm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_slurm_test.sh $<TARGET_FILE:formsim> ${PROJECT_SOURCE_DIR})
set_tests_properties(sweep_slurm PROPERTIES LABELS integration TIMEOUT 900 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
formsim_add_gtest(test_estimation_targets SOURCES test_estimation_targets.cpp DEPS formsim::runner LABELS integration TIMEOUT 600)
# The controller boundary (runner/controller_guard.hpp): a controller that breaks the contract, as a
# program's factory (gtest) and as a plug-in through `formsim run` (shell test).
formsim_add_gtest(test_controller_boundary SOURCES test_controller_boundary.cpp DEPS formsim::runner LABELS integration)
target_link_libraries(test_controller_boundary PRIVATE nlohmann_json::nlohmann_json)
add_library(test_plugin_faulty MODULE ${PROJECT_SOURCE_DIR}/tests/data/plugins/faulty_plugin.cpp)
target_link_libraries(test_plugin_faulty PRIVATE formsim::control)
add_test(NAME controller_boundary COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/controller_boundary_test.sh $<TARGET_FILE:formsim>
         ${PROJECT_SOURCE_DIR} $<TARGET_FILE:test_plugin_faulty>)
set_tests_properties(controller_boundary PROPERTIES LABELS integration TIMEOUT 300)
# Files never lie (issue 24): one run per --out, refused commands leave no folder, range-checked numbers,
# paths from the file that wrote them, interrupted runs with a slow encoder; a full disk (root: a tmpfs).
add_test(NAME run_files COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_files_test.sh $<TARGET_FILE:formsim> ${PROJECT_SOURCE_DIR}
         $<TARGET_FILE:test_plugin_faulty>)
set_tests_properties(run_files PROPERTIES LABELS integration TIMEOUT 300)
add_test(NAME disk_full COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/disk_full_test.sh $<TARGET_FILE:formsim> ${PROJECT_SOURCE_DIR})
set_tests_properties(disk_full PROPERTIES LABELS integration TIMEOUT 300 SKIP_RETURN_CODE 77)
# Sweep and report agree on every run's state; resume re-validates; the manifest is checked (issue 24).
add_test(NAME sweep_states COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_states_test.sh $<TARGET_FILE:formsim>
         ${PROJECT_SOURCE_DIR} $<TARGET_FILE:test_plugin_faulty>)
set_tests_properties(sweep_states PROPERTIES LABELS integration TIMEOUT 600)
# formsim view (issue 23): bad input, the page's files, run --view and report's links (view); the pages in
# headless Chromium through Playwright (view_browser; SKIPPED, exit 77, only without node or chromium); the
# viewer's JavaScript linted (viewer_lint; SKIPPED without node).
if(TARGET formsim_render)
  add_test(NAME view COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/view_test.sh $<TARGET_FILE:formsim> ${PROJECT_SOURCE_DIR})
  set_tests_properties(view PROPERTIES LABELS integration TIMEOUT 300)
  add_test(NAME view_browser COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/view_browser_test.sh $<TARGET_FILE:formsim>
           ${PROJECT_SOURCE_DIR} $<TARGET_FILE:formsim_synthetic_run>)
  set_tests_properties(view_browser PROPERTIES LABELS integration TIMEOUT 600 SKIP_RETURN_CODE 77)
  add_test(NAME viewer_lint COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/viewer_lint.sh ${PROJECT_SOURCE_DIR})
  set_tests_properties(viewer_lint PROPERTIES LABELS integration TIMEOUT 120 SKIP_RETURN_CODE 77)
endif()
# Obstacles: contacts from Bullet's manifolds and footprint overlaps, distances, their expect: metrics.
formsim_add_gtest(test_obstacles SOURCES test_obstacles.cpp DEPS formsim::runner LABELS integration)
formsim_add_gtest(test_keep_out SOURCES test_keep_out.cpp DEPS formsim::runner LABELS integration)
