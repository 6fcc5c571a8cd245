formsim_add_module(runner
  SOURCES runner.cpp formation_geometry.cpp scene.cpp metrics.cpp settings.cpp plant.cpp exchange.cpp controllers.cpp controller_registry.cpp baselines.cpp plugin.cpp simulation.cpp run_writer.cpp run_status.cpp health_hook.cpp world_checks.cpp parallel.cpp controller_guard.cpp proximity.cpp safety_layer.cpp events.cpp
  PUBLIC_DEPS formsim::core formsim::geom formsim::scenario formsim::sim formsim::control formsim::estimation formsim::comms
  PRIVATE_DEPS nlohmann_json::nlohmann_json TBB::tbb ${CMAKE_DL_LIBS})
# A run's outcome as data: Summarize, Judge and the summary.json / run.json writers (run_summary.hpp).
target_sources(formsim_runner PRIVATE run_summary.cpp)
