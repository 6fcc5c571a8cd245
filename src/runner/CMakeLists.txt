formsim_add_module(runner
  SOURCES runner.cpp scene.cpp
  PUBLIC_DEPS formsim::core formsim::scenario formsim::sim
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
