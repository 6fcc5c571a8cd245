add_executable(bench_control bench_control.cpp)
target_link_libraries(bench_control PRIVATE formsim::control formsim_options benchmark::benchmark)
