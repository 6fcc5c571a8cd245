include(GoogleTest)

# formsim_add_gtest(NAME SOURCES ... DEPS ... [LABELS ...]): one GoogleTest binary, tests registered in CTest.
# FORMSIM_SOURCE_DIR and FORMSIM_BINARY_DIR are compiled in; everything a test reads is inside the source tree.
function(formsim_add_gtest name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} formsim_options GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/support)
  target_compile_definitions(${name} PRIVATE
    FORMSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FORMSIM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  # Parametrized tests are named by their name generators; NO_PRETTY_VALUES keeps GetParam()'s printout
  # (build-dependent bytes for a struct without PrintTo) out of the CTest names.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES
    PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}")
endfunction()

foreach(dir unit/core unit/path unit/geom unit/scenario unit/sim unit/estimation unit/comms unit/control unit/runner
            unit/render unit/study integration regression)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

if(FORMSIM_HAVE_PYTHON_MODULE)  # python/CMakeLists.txt: pybind11 and the interpreter were found
  add_subdirectory(python)
endif()
