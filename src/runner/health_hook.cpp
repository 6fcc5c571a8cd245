// The runner's physics health hooks (kept apart from runner.cpp so that the loop only calls them): the
// overlap check of the start poses, the health checker of a physical world and its per-step check with the
// failure message (run.json's health figures: run_summary.cpp).
#include "health_hook.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "formsim/scenario/ranges.hpp"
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
  if (pw.models.size() != sc.robots.size()) return;
  sim::PhysicsWorld check(settings, sim::GroundSettings{});  // materials do not change what intersects
  for (std::size_t i = 0; i < sc.robots.size(); ++i) check.AddRobot(pw.models[i], sc.robots[i].start, {});
  // Obstacles on a start pose, on either plant (the unicycle's robots would start inside them).
  for (const scenario::ObstacleSpec& o : sc.obstacles) check.AddStatic(o.body);
  for (const auto& [robot, body] : check.OverlappingStatics(kStartOverlapToleranceM)) {
    const scenario::RobotSpec& r = sc.robots[static_cast<std::size_t>(robot)];
    const scenario::ObstacleSpec& o = sc.obstacles[static_cast<std::size_t>(body)];
    diags.Error(o.location, "obstacle '" + o.body.name + "' overlaps robot '" + r.name + "' (" + r.location.file + ":" +
                                std::to_string(r.location.line) + ":" + std::to_string(r.location.column) +
                                ") at its start pose: their collision shapes intersect at t = 0; move one of them");
  }
  if (sc.plant != scenario::Plant::kBullet) return;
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

namespace {

// Floor on the kinematic plant's top speed [m/s] and spin rate [rad/s], for drives without speed limits.
constexpr double kMinKinematicSpeedMps = 1.0;
constexpr double kMinKinematicYawRateRadps = 10.0;

std::string FailureMessage(const scenario::Scenario& sc, int robot, long long tick, const sim::HealthFailure& f,
                           const char* what) {
  char t[32];
  std::snprintf(t, sizeof t, "%.6g", static_cast<double>(tick) * sc.physics.dt);
  return std::string(what) + ": robot '" + sc.robots[static_cast<std::size_t>(robot)].name + "' at tick " + std::to_string(tick) +
         " (t = " + t + " s): " + f.Describe() +
         " (the simulation has blown up or left the range where it is meaningful; see worlds/README.md, 'Ranges')";
}

}  // namespace

std::vector<sim::KinematicLimits> MakeKinematicLimits(const PreparedWorld& world) {
  std::vector<sim::KinematicLimits> out;
  for (const sim::RobotModel& m : world.models) {
    const sim::DriveModel& d = m.drive;
    const double top = d.max_speed * d.wheel_radius;
    const double v = std::isfinite(top) && top > 0.0 ? std::max(top, kMinKinematicSpeedMps) : kMinKinematicSpeedMps;
    const double spin = d.track > 0.0 ? 2.0 * v / d.track : 0.0;
    const double w = std::isfinite(spin) ? std::max(spin, kMinKinematicYawRateRadps) : kMinKinematicYawRateRadps;
    out.push_back({sim::kHealthMargin * scenario::kMaxCoordinateM, sim::kHealthMargin * v, sim::kHealthMargin * w});
  }
  return out;
}

std::optional<std::string> CheckKinematicHealth(const Plant& plant, const std::vector<sim::KinematicLimits>& limits,
                                                const scenario::Scenario& sc, long long tick) {
  for (std::size_t i = 0; i < limits.size(); ++i) {
    const TruthState s = plant.Truth(i);
    if (auto f = sim::CheckKinematicState(s.pose, s.twist, limits[i]))
      return FailureMessage(sc, static_cast<int>(i), tick, *f, "kinematic plant failure");
  }
  return std::nullopt;
}

// Physics health hook: checks every robot after the step that reached `tick`; a message naming the robot,
// the tick, the time and the quantity when one has blown up.
std::optional<std::string> CheckHealth(sim::WorldHealth& health, const sim::PhysicsWorld& physics,
                                       const scenario::Scenario& sc, long long tick, const Parallel& parallel) {
  // One robot's checks cost about 0.45 us (run.json stage_wall_time_s "health" per robot-step of
  // worlds/swarm_100.yaml, --threads 1, 2-vCPU AMD EPYC, 2026-12-22): inline below ~110 robots (parallel.hpp).
  constexpr double kHealthRobotS = 0.45e-6;
  parallel.For(static_cast<std::size_t>(physics.RobotCount()),
               [&](std::size_t begin, std::size_t end) { health.CheckRange(physics, begin, end); }, 8, kHealthRobotS);
  const auto f = health.FirstFailure();
  if (!f) return std::nullopt;
  return FailureMessage(sc, f->robot, tick, f->failure, "physics failure");
}

}  // namespace formsim::runner
