formsim_add_module(scenario
  SOURCES scenario.cpp yaml_reader.cpp ranges.cpp overrides.cpp team.cpp
  PUBLIC_DEPS formsim::core yaml-cpp)
