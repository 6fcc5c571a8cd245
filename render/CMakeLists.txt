# Renderer (OSMesa): plain Frame snapshot -> pixels -> PNG / MP4. The only module that includes GL.
# libOSMesa is not linked: the renderer loads it (dlopen) when the first Renderer is made (src/gl_api.hpp
# says why), by the soname of the library `pkg-config osmesa` finds. OSMesa exports the GL entry points
# itself; never libGL / OpenGL::GL beside it.
formsim_add_module(render
  SOURCES src/run_data.cpp src/frame_builder.cpp src/view_page.cpp src/text.cpp src/renderer.cpp src/gl_api.cpp
          src/image.cpp src/video_encoder.cpp src/pipeline.cpp
  PUBLIC_DEPS formsim::core
  PRIVATE_DEPS PNG::PNG Freetype::Freetype nlohmann_json::nlohmann_json spdlog::spdlog Threads::Threads
               ${CMAKE_DL_LIBS})
target_include_directories(formsim_render PRIVATE ${OSMESA_INCLUDE_DIRS})
find_library(FORMSIM_OSMESA_FILE NAMES ${OSMESA_LIBRARIES} HINTS ${OSMESA_LIBRARY_DIRS} REQUIRED)
execute_process(COMMAND ${CMAKE_OBJDUMP} -p ${FORMSIM_OSMESA_FILE} OUTPUT_VARIABLE osmesa_dynamic ERROR_QUIET)
string(REGEX MATCH "SONAME +([^ \r\n]+)" osmesa_soname_line "${osmesa_dynamic}")
if(NOT CMAKE_MATCH_1)
  message(FATAL_ERROR "render: cannot read the soname of ${FORMSIM_OSMESA_FILE} (objdump -p)")
endif()
target_compile_definitions(formsim_render PRIVATE FORMSIM_OSMESA_SONAME="${CMAKE_MATCH_1}")
message(STATUS "render: loads ${CMAKE_MATCH_1} at run time (${FORMSIM_OSMESA_FILE})")

# Synthetic run directories (a scripted formation on circles) for tests, benchmarks and docs.
# Not installed: test support only.
add_library(formsim_render_testing STATIC testing/synthetic_run.cpp)
target_include_directories(formsim_render_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/testing)
target_link_libraries(formsim_render_testing PUBLIC formsim::render PRIVATE formsim_options nlohmann_json::nlohmann_json)
add_executable(formsim_synthetic_run testing/synthetic_run_main.cpp)
target_link_libraries(formsim_synthetic_run PRIVATE formsim_render_testing formsim_options)
