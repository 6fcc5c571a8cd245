formsim_add_module(runner
  SOURCES runner.cpp scene.cpp metrics.cpp
  PUBLIC_DEPS formsim::core formsim::scenario formsim::sim formsim::control
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
