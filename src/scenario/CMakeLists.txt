formsim_add_module(scenario
  SOURCES scenario.cpp formation.cpp yaml_reader.cpp ranges.cpp overrides.cpp team.cpp obstacles.cpp events.cpp
  PUBLIC_DEPS formsim::core formsim::path formsim::geom yaml-cpp)
