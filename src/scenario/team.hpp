// Generated teams: the world key `team` (worlds/README.md, "team") expanded into robots on concentric
// rings and the formation edges of a chain or a ring-consistent graph, so that a 1000-robot formation is
// a short world file. Private to the scenario module: scenario.cpp calls ReadTeam where it would read
// `robots` and `formation.edges`.
#pragma once
#include <filesystem>

#include "formsim/scenario/scenario.hpp"
#include "formsim/scenario/yaml_reader.hpp"

namespace formsim::scenario {

// Reads `top.team` (which must be present), validates it (errors with file:line:col into `diags`) and
// appends the robots and, for a formation, the edges it generates to `sc`. `sc.formation` must have been
// read already. `base`: the world file's folder (relative URDF paths).
void ReadTeam(YamlMap& top, Scenario& sc, const std::filesystem::path& base, Diagnostics& diags);

}  // namespace formsim::scenario
