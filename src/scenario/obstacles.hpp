// The `obstacles:` list (worlds/README.md, "obstacles"): each entry a static body with one shape - box,
// cylinder, wall or convex polygon prism - and its material, parsed into geom::StaticBodyDef; and the
// checks that need the rest of the world (an obstacle far outside the scene: a warning).
#pragma once
#include <yaml-cpp/yaml.h>

#include "formsim/scenario/scenario.hpp"
#include "formsim/scenario/yaml_reader.hpp"

namespace formsim::scenario::detail {

void ReadObstacles(YamlMap& top, Scenario& sc, Diagnostics& diags);
// `safety:` (a mapping; `safety: true` is the defaults).
void ReadSafety(YamlMap& top, Scenario& sc, Diagnostics& diags);

// After the robots and the formation: obstacles far outside the scene (the robots' starts and paths) are
// warned - farther from its bounding box than the larger of kFarObstacleM and the box's diagonal.
void CheckObstacles(const Scenario& sc, Diagnostics& diags);
inline constexpr double kFarObstacleM = 25.0;

}  // namespace formsim::scenario::detail
