# Module 'control': the Nash-optimization DMPC controller (Liu et al. 2016) and the non-MPC baselines. Eigen;
# nlohmann_json for the offline problem file (problem_io). See docs/controller.md and docs/controllers.md.
formsim_add_module(control
  SOURCES reference.cpp safety_filter.cpp params.cpp model.cpp error_state.cpp qp.cpp local_problem.cpp keep_out.cpp nash.cpp controller.cpp nash_robot.cpp centralized.cpp path_following.cpp consensus_robot.cpp leader_follower_robot.cpp stability.cpp problem_io.cpp
  PUBLIC_DEPS formsim::core formsim::path formsim::geom Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
# Controller figures and how the team's are made from the robots' (figures.hpp).
target_sources(formsim_control PRIVATE figures.cpp)
