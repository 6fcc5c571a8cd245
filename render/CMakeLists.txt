# Renderer (OSMesa): plain Frame snapshot -> pixels -> PNG / MP4. The only module that includes GL.
# OSMesa exports the GL entry points itself: link `pkg-config osmesa` only, never libGL / OpenGL::GL.
formsim_add_module(render
  SOURCES src/run_data.cpp src/frame_builder.cpp src/view_page.cpp src/text.cpp src/renderer.cpp src/image.cpp
          src/video_encoder.cpp src/pipeline.cpp
  PUBLIC_DEPS formsim::core
  PRIVATE_DEPS PkgConfig::OSMESA PNG::PNG Freetype::Freetype nlohmann_json::nlohmann_json spdlog::spdlog
               Threads::Threads)

# Synthetic run directories (a scripted formation on circles) for tests, benchmarks and docs.
# Not installed: test support only.
add_library(formsim_render_testing STATIC testing/synthetic_run.cpp)
target_include_directories(formsim_render_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/testing)
target_link_libraries(formsim_render_testing PUBLIC formsim::render PRIVATE formsim_options nlohmann_json::nlohmann_json)
add_executable(formsim_synthetic_run testing/synthetic_run_main.cpp)
target_link_libraries(formsim_synthetic_run PRIVATE formsim_render_testing formsim_options)
