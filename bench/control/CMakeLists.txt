add_executable(bench_control bench_control.cpp)
target_link_libraries(bench_control PRIVATE formsim::control formsim_options benchmark::benchmark)
# Every shipped controller per control step (issue 9); the example plug-in's source is compiled in.
add_executable(bench_controllers bench_controllers.cpp ${PROJECT_SOURCE_DIR}/examples/controllers/proportional_follower.cpp)
target_link_libraries(bench_controllers PRIVATE formsim::control formsim_options benchmark::benchmark)
