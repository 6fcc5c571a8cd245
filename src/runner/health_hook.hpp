// The runner's physics health hooks, internal to the runner module (src/sim/health.hpp does the
// checking): runner::Run and runner::Prepare call each at one place, so a rewritten loop can call them
// the same way.
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <vector>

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

// The kinematic plant's limits per robot (sim::CheckKinematicState): kHealthMargin times the world's
// coordinate range (scenario::kMaxCoordinateM) and the drive's top rim speed and spin rate.
std::vector<sim::KinematicLimits> MakeKinematicLimits(const PreparedWorld& world);

// Checks every robot of a kinematic plant after the step that reached `tick`: the same failure message
// as CheckHealth's for the lowest-numbered robot outside its limits.
std::optional<std::string> CheckKinematicHealth(const Plant& plant, const std::vector<sim::KinematicLimits>& limits,
                                                const scenario::Scenario& sc, long long tick);

}  // namespace formsim::runner
