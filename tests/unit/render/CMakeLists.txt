formsim_add_gtest(test_render
  SOURCES test_frame_builder.cpp test_run_data.cpp test_renderer.cpp test_video.cpp test_rerender.cpp
          test_view_page.cpp
  DEPS formsim::render formsim_render_testing formsim::core nlohmann_json::nlohmann_json
  LABELS unit)
formsim_add_gtest(test_render_cli
  SOURCES test_cli.cpp
  DEPS formsim_render_testing formsim::core
  LABELS unit)
add_dependencies(test_render_cli formsim)
