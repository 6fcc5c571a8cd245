cmake_minimum_required(VERSION 3.25)
project(formsim VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Physics-simulation testbed for multi-robot formation control")

# Tests and benchmarks are built when formsim is the top-level project, not when it is added with
# add_subdirectory / FetchContent into another one.
option(FORMSIM_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(FORMSIM_BUILD_BENCHMARKS "Build the Google Benchmark targets" ${PROJECT_IS_TOP_LEVEL})
option(FORMSIM_WITH_RENDER "Build the OSMesa renderer (render/)" ON)
option(FORMSIM_WITH_PYTHON "Build the Python module 'formsim' (pybind11; skipped with a message when absent)" ON)
option(FORMSIM_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(FORMSIM_BUILD_FUZZERS "Build the libFuzzer harnesses in fuzz/ (clang only; preset fuzz)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(cmake/FormsimDeps.cmake)
include(cmake/FormsimTarget.cmake)

add_subdirectory(src/core)
add_subdirectory(src/path)
add_subdirectory(src/geom)
add_subdirectory(src/scenario)
add_subdirectory(src/sim)
add_subdirectory(src/estimation)
add_subdirectory(src/comms)
add_subdirectory(src/control)
add_subdirectory(src/runner)
add_subdirectory(src/study)
if(FORMSIM_WITH_RENDER)
  add_subdirectory(render)
endif()
add_subdirectory(src/apps)
if(FORMSIM_WITH_PYTHON)
  add_subdirectory(python)  # after the modules and the CLI; tests/python needs it, so before tests/
endif()

if(FORMSIM_BUILD_FUZZERS AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FORMSIM_BUILD_FUZZERS needs clang (libFuzzer): use the preset `fuzz` or -DCMAKE_CXX_COMPILER=clang++")
endif()
if(FORMSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FORMSIM_BUILD_TESTS OR FORMSIM_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
if(FORMSIM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

include(cmake/FormsimInstall.cmake)
