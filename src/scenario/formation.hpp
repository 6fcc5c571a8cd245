// The `formation` section's path and reference speed, each robot's place on it (offset, start), and the
// checks that need the built path (cusps, starts far from their paths). worlds/README.md, "formation";
// docs/paths.md.
#pragma once
#include <yaml-cpp/yaml.h>

#include "formsim/scenario/scenario.hpp"
#include "formsim/scenario/yaml_reader.hpp"

namespace formsim::scenario::detail {

// The path, the speed and the deceleration of the `formation` map `f` (its edges are read elsewhere), and the
// built base path (left null when the definition has errors).
void ReadFormationPath(YamlMap& f, FormationSpec& fs);

// A formation robot's own keys: `offset` or `path_radius`, `phase`, `reference_along`.
void ReadRobotPlace(YamlMap& m, RobotSpec& r, const FormationSpec& f);

// A robot's `start`: {x, y, yaw}, {along, lateral, heading_error} on the base path, or the paper's {angle,
// distance, heading_error} about a circle's centre.
void ReadStart(YamlMap& m, RobotSpec& r, const FormationSpec& f, Diagnostics& diags);

// After robots and edges: offsets of robots given by path_radius, the paper's clockwise separations in the
// direction of travel, parallels that would form a cusp (errors) and starts far from their paths (warnings).
void CheckFormation(Scenario& sc, Diagnostics& diags);

// A start this far from its robot's path or farther is reported [m]: farther than any shipped world starts
// (0.9 m, low_grip's r1 0.4 m; the generated teams' start_offset.distance), near enough to be a typo.
inline constexpr double kFarStartM = 1.5;

}  // namespace formsim::scenario::detail
