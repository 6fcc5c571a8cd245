configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/formsim/core/version.hpp @ONLY)
formsim_add_module(core
  SOURCES diagnostics.cpp rng.cpp logging.cpp atomic_file.cpp hash.cpp
  PUBLIC_DEPS spdlog::spdlog)
target_include_directories(formsim_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/formsim/core/version.hpp DESTINATION include/formsim/core)
