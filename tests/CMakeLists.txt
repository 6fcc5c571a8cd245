include(GoogleTest)

# formsim_add_gtest(NAME SOURCES ... DEPS ... [LABELS ...]): one GoogleTest binary, tests registered in CTest.
# FORMSIM_SOURCE_DIR and FORMSIM_SHARED_DIR (../shared, the read-only third-party models) are compiled in.
function(formsim_add_gtest name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} formsim_options GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    FORMSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FORMSIM_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    FORMSIM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}")
endfunction()

foreach(dir unit/core unit/scenario unit/sim unit/estimation unit/comms unit/control unit/runner
            unit/render integration regression)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
