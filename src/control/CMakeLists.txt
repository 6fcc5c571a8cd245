# Module 'control': the Nash-optimization DMPC controller (Liu et al. 2016). Eigen; nlohmann_json for the
# offline problem file (problem_io). See docs/controller.md.
formsim_add_module(control
  SOURCES params.cpp model.cpp error_state.cpp local_problem.cpp nash.cpp controller.cpp problem_io.cpp
  PUBLIC_DEPS formsim::core Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
