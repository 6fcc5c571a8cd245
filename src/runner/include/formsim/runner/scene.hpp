// scene.json (docs/run-directory.md): the parts of a run that do not change, for renderers and plots.
#pragma once
#include <array>
#include <string>

#include "formsim/runner/runner.hpp"

namespace formsim::runner {

// The colour of robot `index` when the world gives none (a colour-blind-safe palette), RGB in [0, 1].
std::array<double, 3> DefaultRobotColor(std::size_t index);
// scene.json for a prepared world, as text.
std::string SceneJson(const PreparedWorld& world);

}  // namespace formsim::runner
