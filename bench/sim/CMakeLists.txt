add_executable(bench_physics bench_physics.cpp)
target_link_libraries(bench_physics PRIVATE formsim::runner formsim::sim formsim_options benchmark::benchmark)
target_compile_definitions(bench_physics PRIVATE FORMSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_setup bench_setup.cpp)
target_link_libraries(bench_setup PRIVATE formsim::sim formsim_options)
target_compile_definitions(bench_setup PRIVATE FORMSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_scaling bench_scaling.cpp)
target_link_libraries(bench_scaling PRIVATE formsim::sim formsim_options)
target_compile_definitions(bench_scaling PRIVATE FORMSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The ODE peer comparison is built only where ODE is installed (Debian libode-dev); formsim never needs it.
pkg_check_modules(ODE QUIET IMPORTED_TARGET ode)
if(ODE_FOUND)
  add_executable(bench_ode_peer bench_ode_peer.cpp)
  target_link_libraries(bench_ode_peer PRIVATE formsim::sim formsim_options PkgConfig::ODE)
  target_compile_definitions(bench_ode_peer PRIVATE FORMSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
