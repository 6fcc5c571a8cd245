# Benchmarks (Google Benchmark). Figures are recorded in BENCHMARKS.md; nothing here is a test.
foreach(dir sim control render)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
