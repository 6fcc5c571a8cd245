add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE formsim::render formsim_render_testing formsim_options benchmark::benchmark)
