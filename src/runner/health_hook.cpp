// The runner's physics health hooks (kept apart from runner.cpp so that the loop only calls them): the
// overlap check of the start poses, the health checker of a physical world and its per-step check with the
// failure message (run.json's health figures: run_summary.cpp).
#include "health_hook.hpp"

#include <algorithm>
#include <cstdio>

#include "formsim/sim/physics_world.hpp"

namespace formsim::runner {
namespace {

// Robots whose collision shapes intersect by more than this at t = 0 overlap [m]: above the 1 mm collision
// margin of boxes and cylinders, so robots that merely touch are not refused.
constexpr double kStartOverlapToleranceM = 1e-3;

}  // namespace

// Overlapping start poses are an input error naming both robots: a world made only for the check places
// every robot as a run would and asks Bullet's collision detection which robots intersect.
void CheckStartOverlaps(const PreparedWorld& pw, const sim::PhysicsSettings& settings, Diagnostics& diags) {
  const scenario::Scenario& sc = pw.scenario;
  if (sc.plant != scenario::Plant::kBullet || pw.models.size() != sc.robots.size()) return;
  sim::PhysicsWorld check(settings, sim::GroundSettings{});  // materials do not change what intersects
  for (std::size_t i = 0; i < sc.robots.size(); ++i) check.AddRobot(pw.models[i], sc.robots[i].start, {});
  for (const auto& [a, b] : check.OverlappingRobots(kStartOverlapToleranceM)) {
    const scenario::RobotSpec& ra = sc.robots[static_cast<std::size_t>(a)];
    const scenario::RobotSpec& rb = sc.robots[static_cast<std::size_t>(b)];
    diags.Error(ra.location, "robots '" + ra.name + "' and '" + rb.name + "' (" + rb.location.file + ":" + std::to_string(rb.location.line) +
                                 ":" + std::to_string(rb.location.column) + ") overlap at their start poses: their collision shapes intersect at t = 0; move them apart");
  }
}

// Physics health hook: the health checker of a physical world (its limits from the world's own numbers).
std::unique_ptr<sim::WorldHealth> MakeHealth(const PreparedWorld& world, const sim::PhysicsSettings& settings) {
  const scenario::Scenario& sc = world.scenario;
  std::vector<const sim::RobotModel*> models;
  std::vector<double> max_friction;
  for (std::size_t i = 0; i < sc.robots.size(); ++i) {
    const scenario::RobotSpec& r = sc.robots[i];
    double mu = std::max({r.wheel_surface.lateral, r.caster_surface.lateral, r.body_surface.lateral});
    for (const auto& [link, o] : r.link_surfaces) mu = std::max(mu, o.lateral.value_or(0.0));
    models.push_back(&world.models[i]);
    max_friction.push_back(mu * sc.ground.surface.lateral);
  }
  return std::make_unique<sim::WorldHealth>(models, settings, max_friction);
}

// Physics health hook: checks every robot after the step that reached `tick`; a message naming the robot,
// the tick, the time and the quantity when one has blown up.
std::optional<std::string> CheckHealth(sim::WorldHealth& health, const sim::PhysicsWorld& physics,
                                       const scenario::Scenario& sc, long long tick, const Parallel& parallel) {
  parallel.For(static_cast<std::size_t>(physics.RobotCount()),
               [&](std::size_t begin, std::size_t end) { health.CheckRange(physics, begin, end); });
  const auto f = health.FirstFailure();
  if (!f) return std::nullopt;
  char t[32];
  std::snprintf(t, sizeof t, "%.6g", static_cast<double>(tick) * sc.physics.dt);
  return "physics failure: robot '" + sc.robots[static_cast<std::size_t>(f->robot)].name + "' at tick " +
         std::to_string(tick) + " (t = " + t + " s): " + f->failure.Describe() +
         " (the simulation has blown up or left the range where it is meaningful; see worlds/README.md, 'Ranges')";
}

}  // namespace formsim::runner
