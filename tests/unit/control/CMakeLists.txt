formsim_add_gtest(test_control
  SOURCES test_model.cpp test_error_state.cpp test_nash.cpp test_params.cpp test_paper_scenario.cpp test_baselines.cpp test_stability.cpp test_constraints.cpp test_centralized_limits.cpp test_scalable_rho.cpp
          test_problem_io.cpp test_paths.cpp test_safety_filter.cpp test_keep_out.cpp
  DEPS formsim::control formsim::sim LABELS unit)
# Its own binary: it replaces the global allocator (malloc family and operator new) to count allocations.
# Not with the sanitizers, whose runtime owns malloc.
if(NOT FORMSIM_SANITIZE)
  formsim_add_gtest(test_control_alloc SOURCES test_alloc.cpp DEPS formsim::control formsim::sim LABELS unit)
endif()
if(TARGET formsim)
  formsim_add_gtest(test_dmpc_cli SOURCES test_cli.cpp DEPS formsim::control nlohmann_json::nlohmann_json LABELS unit)
  target_compile_definitions(test_dmpc_cli PRIVATE FORMSIM_EXE="$<TARGET_FILE:formsim>")
  add_dependencies(test_dmpc_cli formsim)
endif()
# The QP solver against independent solvers (cvxopt, scipy/HiGHS from Debian): qp_tool solves, the script
# generates the problems (fixed seed), computes the references and compares.
add_executable(qp_tool qp_tool.cpp)
target_link_libraries(qp_tool PRIVATE formsim::control nlohmann_json::nlohmann_json formsim_options)
add_test(NAME test_qp_verify
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/verify_qp.py $<TARGET_FILE:qp_tool> ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(test_qp_verify PROPERTIES LABELS unit TIMEOUT 300)
