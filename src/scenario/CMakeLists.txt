formsim_add_module(scenario
  SOURCES scenario.cpp yaml_reader.cpp
  PUBLIC_DEPS formsim::core yaml-cpp)
