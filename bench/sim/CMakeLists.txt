add_executable(bench_physics bench_physics.cpp)
target_link_libraries(bench_physics PRIVATE formsim::runner formsim::sim formsim_options benchmark::benchmark)
target_compile_definitions(bench_physics PRIVATE FORMSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_setup bench_setup.cpp)
target_link_libraries(bench_setup PRIVATE formsim::sim formsim_options)
target_compile_definitions(bench_setup PRIVATE FORMSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_scaling bench_scaling.cpp)
target_link_libraries(bench_scaling PRIVATE formsim::sim formsim_options)
target_compile_definitions(bench_scaling PRIVATE FORMSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
