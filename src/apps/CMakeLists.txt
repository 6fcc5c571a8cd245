add_executable(formsim main.cpp cmd_run.cpp cmd_model.cpp cmd_dmpc_solve.cpp cmd_render.cpp cmd_plot.cpp cmd_sweep.cpp cmd_report.cpp cmd_view.cpp progress.cpp render_options.cpp data_dirs.cpp)
target_link_libraries(formsim PRIVATE formsim_options formsim::core CLI11::CLI11 nlohmann_json::nlohmann_json)
foreach(m scenario sim runner control render study)
  if(TARGET formsim_${m})
    target_link_libraries(formsim PRIVATE formsim::${m})
  endif()
endforeach()
# The plotting script and the worlds are found in the installed share dir, else in this source tree.
include(GNUInstallDirs)
target_compile_definitions(formsim PRIVATE FORMSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FORMSIM_INSTALL_DATADIR="${CMAKE_INSTALL_FULL_DATADIR}/formsim")
install(PROGRAMS ${PROJECT_SOURCE_DIR}/tools/plot_run.py ${PROJECT_SOURCE_DIR}/tools/sweep_report.py DESTINATION ${CMAKE_INSTALL_DATADIR}/formsim)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/worlds/ DESTINATION ${CMAKE_INSTALL_DATADIR}/formsim/worlds)
if(TARGET formsim_render)
  target_compile_definitions(formsim PRIVATE FORMSIM_HAVE_RENDER=1)
endif()
# formsim view's page parts, in share/formsim/viewer: formsim's own (viewer/src) and uPlot's (MIT), which
# tools/install-deps.sh installs into viewer/node_modules with npm (viewer/package-lock.json pins it). An
# install without them still works but for `formsim view`, which then says what is missing.
if(TARGET formsim_render)
  install(FILES ${PROJECT_SOURCE_DIR}/viewer/src/page.html ${PROJECT_SOURCE_DIR}/viewer/src/viewer.js
                ${PROJECT_SOURCE_DIR}/viewer/src/viewer.css DESTINATION ${CMAKE_INSTALL_DATADIR}/formsim/viewer)
  set(_uplot ${PROJECT_SOURCE_DIR}/viewer/node_modules/uplot)
  install(CODE "if(NOT EXISTS \"${_uplot}/dist/uPlot.iife.min.js\")
    message(WARNING \"${_uplot} is missing (run tools/install-deps.sh): the installed 'formsim view' cannot make pages\")
  endif()")
  install(FILES ${_uplot}/dist/uPlot.iife.min.js ${_uplot}/dist/uPlot.min.css DESTINATION ${CMAKE_INSTALL_DATADIR}/formsim/viewer OPTIONAL)
  install(FILES ${_uplot}/LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/formsim/viewer RENAME uPlot.LICENSE OPTIONAL)
endif()
