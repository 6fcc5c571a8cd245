formsim_add_gtest(test_simulation SOURCES test_simulation.cpp DEPS formsim::runner LABELS unit TIMEOUT 600)
# A run's outcome as data: Summarize, Judge, the metric table, the figures' aggregation, both JSON files.
formsim_add_gtest(test_run_summary SOURCES test_run_summary.cpp DEPS formsim::runner LABELS unit)
target_link_libraries(test_run_summary PRIVATE nlohmann_json::nlohmann_json)
formsim_add_gtest(test_threads SOURCES test_threads.cpp DEPS formsim::runner LABELS unit TIMEOUT 600)
# Its own binary: it replaces the global allocator to count allocations in the loop (not with the sanitizers).
if(NOT FORMSIM_SANITIZE)
  formsim_add_gtest(test_runner_alloc SOURCES test_alloc.cpp DEPS formsim::runner LABELS unit)
endif()
formsim_add_gtest(test_events SOURCES test_events.cpp DEPS formsim::runner LABELS unit TIMEOUT 600)
target_link_libraries(test_events PRIVATE nlohmann_json::nlohmann_json)
# The table of controller types against the docs' tables and the controller section's keys.
formsim_add_gtest(test_controller_registry SOURCES test_controller_registry.cpp DEPS formsim::runner LABELS unit)
