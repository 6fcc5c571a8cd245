formsim_add_gtest(test_simulation SOURCES test_simulation.cpp DEPS formsim::runner LABELS unit TIMEOUT 600)
formsim_add_gtest(test_threads SOURCES test_threads.cpp DEPS formsim::runner LABELS unit TIMEOUT 600)
# Its own binary: it replaces the global allocator to count allocations in the loop (not with the sanitizers).
if(NOT FORMSIM_SANITIZE)
  formsim_add_gtest(test_runner_alloc SOURCES test_alloc.cpp DEPS formsim::runner LABELS unit)
endif()
