// The runner's physics health hooks, internal to the runner module (src/sim/health.hpp does the
// checking): runner::Run and runner::Prepare call each at one place, so a rewritten loop can call them
// the same way.
#pragma once
#include <memory>
#include <optional>
#include <string>

#include "formsim/core/diagnostics.hpp"
#include "formsim/runner/parallel.hpp"
#include "formsim/runner/runner.hpp"
#include "formsim/sim/health.hpp"

namespace formsim::runner {

// Input errors naming both robots for every pair whose collision shapes intersect at t = 0.
void CheckStartOverlaps(const PreparedWorld& pw, const sim::PhysicsSettings& settings, Diagnostics& diags);

// The health checker of a physical world (limits from the world's own numbers).
std::unique_ptr<sim::WorldHealth> MakeHealth(const PreparedWorld& world, const sim::PhysicsSettings& settings);

// Checks every robot after the step that reached `tick` (robots in parallel on `parallel`'s threads); the
// failure message (robot, tick, time, quantity) of the lowest-numbered robot that has blown up.
std::optional<std::string> CheckHealth(sim::WorldHealth& health, const sim::PhysicsWorld& physics,
                                       const scenario::Scenario& sc, long long tick, const Parallel& parallel);

}  // namespace formsim::runner
