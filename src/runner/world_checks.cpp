// Pre-run checks of a loaded world: cycle consistency of the separations (error), grip, wheel speeds, inner
// wheel and closed-loop stability (warnings). See formsim/runner/world_checks.hpp.
#include "formsim/runner/world_checks.hpp"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <variant>

#include "formsim/control/stability.hpp"
#include "formsim/runner/controller_registry.hpp"
#include "formsim/runner/formation_geometry.hpp"
#include "formsim/control/leader_follower_robot.hpp"
#include "formsim/runner/baselines.hpp"
#include "formsim/runner/controllers.hpp"
#include "formsim/runner/runner.hpp"

namespace formsim::runner {
namespace {

std::string Name(const scenario::Scenario& sc, int i) { return sc.robots[static_cast<std::size_t>(i)].name; }

SourceLocation RobotKey(const scenario::RobotSpec& r, std::size_t i, const std::string& key) {
  SourceLocation where = r.location;
  where.key = "robots[" + std::to_string(i) + "]." + key;
  return where;
}

void CheckCycles(const scenario::Scenario& sc, Diagnostics& diags) {
  std::vector<control::SeparationEdge> edges;
  for (const auto& e : sc.formation.edges) edges.push_back({e.i, e.j, e.separation});
  for (const auto& c : control::FindInconsistentCycles(static_cast<int>(sc.robots.size()), edges)) {
    const scenario::FormationEdge& e = sc.formation.edges[static_cast<std::size_t>(c.closing_edge)];
    std::string cycle;
    for (std::size_t k = 0; k < c.robots.size(); ++k) cycle += (k ? " -> " : "") + Name(sc, c.robots[k]);
    SourceLocation where = e.location;
    where.key = "formation.edges[" + std::to_string(c.closing_edge) + "].separation";
    diags.Error(where, fmt::format("the desired separations do not add up around the cycle {}: they sum to {:.6g} m, "
                                   "not 0 (progress on the base path is unwrapped, so s^R_ij = sigma_i - sigma_j and every cycle "
                                   "sums to 0); with the other edges as given, this edge ({} - {}) must be {:.17g} m",
                                   cycle, c.sum, Name(sc, e.i), Name(sc, e.j), c.consistent_value));
  }
}

// The formation graph after each formation change of the world's events: its separations around every cycle
// add up, and under leader_follower every robot still in the formation stays connected to the leader (who
// cannot leave). Errors at the change's `formation` key.
void CheckEventFormations(const scenario::Scenario& sc, Diagnostics& diags) {
  const bool lf = sc.controller.enabled && sc.controller.type == "leader_follower";
  std::optional<RobotId> leader;
  if (lf) {
    try {
      leader = ReadLeaderFollowerParams(sc).leader;
    } catch (const InputError&) {
      // reported by CheckBaselineController
    }
  }
  for (const scenario::Event& ev : sc.events) {
    const auto* fc = std::get_if<scenario::FormationChange>(&ev.action);
    if (!fc) continue;
    const std::string when = fmt::format("after the formation change at t = {:.6g} s", ev.at);
    std::vector<control::SeparationEdge> edges;
    for (const auto& e : fc->after) edges.push_back({e.i, e.j, e.separation});
    for (const auto& c : control::FindInconsistentCycles(static_cast<int>(sc.robots.size()), edges)) {
      const scenario::ActiveEdge& e = fc->after[static_cast<std::size_t>(c.closing_edge)];
      std::string cycle;
      for (std::size_t k = 0; k < c.robots.size(); ++k) cycle += (k ? " -> " : "") + Name(sc, c.robots[k]);
      diags.Error(ev.action_location,
                  fmt::format("{} the desired separations do not add up around the cycle {}: they sum to {:.6g} m, not 0; "
                              "with the other edges as they are then, edge {} - {} must be {:.17g} m",
                              when, cycle, c.sum, Name(sc, e.i), Name(sc, e.j), c.consistent_value));
    }
    if (leader) {
      std::vector<control::RobotTask> formation(sc.robots.size()), star;
      for (std::size_t i = 0; i < formation.size(); ++i) formation[i].id = static_cast<RobotId>(i);
      AddFormationEdges(fc->after, formation);
      std::vector<std::string> names;
      for (const auto& r : sc.robots) names.push_back(r.name);
      if (const std::string err = control::LeaderStarTasks(formation, *leader, star, names, true); !err.empty())
        diags.Error(ev.action_location, "controller type 'leader_follower' (leader " +
                                            sc.robots[static_cast<std::size_t>(*leader)].name + ") " + when + ": " + err);
    }
  }
}

// Lateral friction coefficient of a robot's drive wheels against the ground (Bullet multiplies the two);
// per-link overrides of wheel links count, the smallest wheel wins.
double WheelGroundMu(const scenario::Scenario& sc, const scenario::RobotSpec& r, const sim::RobotModel& m) {
  double wheel = r.wheel_surface.lateral;
  bool any = false;
  double lowest = 0.0;
  for (const sim::Wheel& w : m.drive.wheels) {
    double mu = wheel;
    const sim::Body& body = m.bodies[static_cast<std::size_t>(m.joints[static_cast<std::size_t>(w.joint)].child_body)];
    for (const std::string& link : body.links) {
      const auto it = r.link_surfaces.find(link);
      if (it != r.link_surfaces.end() && it->second.lateral) mu = *it->second.lateral;
    }
    lowest = any ? std::min(lowest, mu) : mu;
    any = true;
  }
  return (any ? lowest : wheel) * sc.ground.surface.lateral;
}

// Where on its path a robot's reference asks the most: its speed v_i [m/s] and yaw rate |omega_i| [rad/s] there
// and its path's radius of curvature [m] (+inf straight), at base progress sigma [m].
struct Demand {
  double sigma = 0.0, v = 0.0, omega = 0.0, radius = std::numeric_limits<double>::infinity();
};

// The places that bound what the reference asks of robot i: on the paper's circles the one place (|omega_r|
// R_i, |omega_r|, R_i), else the curvature extremes of the base path's pieces (the curvature is linear within a
// piece, so the demands peak at their ends) at the cruise speed.
std::vector<Demand> Demands(const scenario::Scenario& sc, std::size_t i) {
  const scenario::RobotSpec& r = sc.robots[i];
  const auto& f = sc.formation;
  if (f.paper_circle) {
    const double w = std::abs(f.omega_r), radius = r.path_radius > 0 ? r.path_radius : f.base_radius - (f.omega_r < 0 ? -r.offset : r.offset);
    return {{0.0, w * radius, w, radius}};
  }
  std::vector<Demand> out;
  for (const path::Piece& p : f.base->pieces())
    for (const auto& [k, s] : {std::pair{p.k0, p.s0}, std::pair{p.k1, p.s0 + p.length}}) {
      const double ratio = 1.0 - k * r.offset;  // > 0: the scenario refuses cusps
      const double k_own = k / ratio;
      out.push_back({s, f.speed * ratio, std::abs(k) * f.speed, k_own == 0.0 ? std::numeric_limits<double>::infinity() : 1.0 / std::abs(k_own)});
    }
  return out;
}

std::string Where(const scenario::Scenario& sc, const Demand& d) {
  if (sc.formation.paper_circle) return fmt::format("on its {:.3g} m circle", d.radius);
  return std::isinf(d.radius) ? fmt::format("on its path at sigma = {:.4g} m (straight)", d.sigma)
                              : fmt::format("on its path at sigma = {:.4g} m (radius {:.3g} m)", d.sigma, d.radius);
}

void CheckRobot(const scenario::Scenario& sc, std::size_t i, const sim::RobotModel& m, std::vector<CheckWarning>& out) {
  const scenario::RobotSpec& r = sc.robots[i];
  const std::vector<Demand> demands = Demands(sc, i);
  const std::string key = sc.formation.paper_circle ? "path_radius" : "offset";
  const bool physical = sc.plant == scenario::Plant::kBullet;
  // The worst place for each check.
  auto worst = [&](auto figure) {
    const Demand* w = &demands.front();
    for (const Demand& d : demands)
      if (figure(d) > figure(*w)) w = &d;
    return *w;
  };
  const std::string rate = sc.formation.paper_circle ? fmt::format("omega_r = {:.3g} rad/s", std::abs(sc.formation.omega_r))
                                                     : fmt::format("v_r = {:.3g} m/s", sc.formation.speed);
  if (physical) {
    const double g = std::hypot(sc.physics.gravity[0], sc.physics.gravity[1], sc.physics.gravity[2]);
    const double mu = WheelGroundMu(sc, r, m);
    const Demand d = worst([](const Demand& x) { return x.v * x.v / x.radius; });
    const double need = d.v * d.v / d.radius, have = mu * g;
    if (need > kGripUsableFraction * have)
      out.push_back({"grip", RobotKey(r, i, key),
                     fmt::format("robot '{}' {} at {} needs {:.3g} m/s^2 of "
                                 "lateral grip (v_r^2/R_i, v_r = {:.3g} m/s); the wheel-ground friction mu = {:.3g} "
                                 "gives {:.3g} m/s^2 ({:.0f} %, more than {:.0f} %): expect the wheels to slide",
                                 r.name, Where(sc, d), rate, need, d.v, mu, have, 100.0 * need / have, 100.0 * kGripUsableFraction),
                     need, have});
  }
  const sim::DriveModel& dm = m.drive;
  const Demand tight = worst([](const Demand& x) { return -x.radius; });
  if (tight.radius < 0.5 * dm.track)
    out.push_back({"inner_wheel", RobotKey(r, i, key),
                   fmt::format("robot '{}': path radius {:.3g} m{} is below half its track ({:.3g} m): the inner wheel "
                               "must turn backwards", r.name, tight.radius,
                               sc.formation.paper_circle ? "" : fmt::format(" at sigma = {:.4g} m", tight.sigma), 0.5 * dm.track),
                   tight.radius, 0.5 * dm.track});
  const Demand fast = worst([&](const Demand& x) { return x.v + x.omega * 0.5 * dm.track; });
  const double outer = (fast.v + fast.omega * 0.5 * dm.track) / dm.wheel_radius;
  if (dm.max_speed > 0.0 && outer > kWheelSpeedUsableFraction * dm.max_speed) {
    const std::string consequence =
        physical ? (outer > dm.max_speed ? "commands are scaled down at the limit and the robot falls behind its reference"
                                         : "little is left for the controller to catch up an error")
                 : "the unicycle plant has no limits, so this run asks more than the robot can do";
    out.push_back({"wheel_speed", RobotKey(r, i, key),
                   fmt::format("robot '{}' {} needs {:.3g} m/s and {:.3g} rad/s on its outer wheel "
                               "((v_r + |omega_r| track/2)/r), {:.0f} % of the motor limit {:.3g} rad/s ({:.3g} m/s at "
                               "the rim): {}", r.name, Where(sc, fast), fast.v, outer, 100.0 * outer / dm.max_speed, dm.max_speed,
                               dm.max_speed * dm.wheel_radius, consequence),
                   outer, dm.max_speed});
  }
}

// An open path: the reference comes to rest at its end; say when, if the run lasts longer.
void CheckPathEnd(const scenario::Scenario& sc, std::vector<CheckWarning>& out) {
  const auto& f = sc.formation;
  if (!f.base || f.base->closed()) return;
  const FormationGeometry g = MakeFormationGeometry(sc);
  const double stop = g.reference.StopTime();
  SourceLocation where = f.speed_location;
  where.key = "formation.speed";
  if (g.reference.stop_distance <= 0.0) {
    out.push_back({"path_end", where,
                   fmt::format("the formation starts at or beyond the end of its open path (its front place at sigma = "
                               "{:.4g} m of {:.4g} m): its reference does not move", g.front_sigma0, f.base->length()),
                   g.front_sigma0, f.base->length()});
  } else if (stop < sc.duration) {
    out.push_back({"path_end", where,
                   fmt::format("the reference reaches the end of the open path ({:.4g} m, with the formation's front place) "
                               "at t = {:.4g} s, braking from t = {:.4g} s at {:.3g} m/s^2: the robots rest there for the "
                               "last {:.4g} s of the run (duration {:.4g} s)",
                               f.base->length(), stop, g.reference.BrakeTime(), g.reference.Braking(), sc.duration - stop, sc.duration),
                   stop, sc.duration});
  }
}

// A spectral radius for a message: {:.6g}, except within 1e-5 of 1, where six digits would print a barely
// stable 1 - 2e-8 as "1"; there the distance from 1 is what matters, so it is written out.
std::string FormatRho(double rho) {
  constexpr double kNearOne = 1e-5;
  const double d = rho - 1.0;
  if (d != 0.0 && std::abs(d) < kNearOne) return fmt::format("1 {} {:.3g}", d < 0 ? '-' : '+', std::abs(d));
  return fmt::format("{:.6g}", rho);
}

// The controller parameters linearized on a stretch of constant base curvature k at the cruise speed, as if
// the whole path were like it (the check holds for constant curvature only).
control::DmpcParams StretchParams(const scenario::Scenario& sc, double k) {
  control::DmpcParams p = ControllerParams(sc);
  const double v = sc.formation.speed;
  for (std::size_t i = 0; i < sc.robots.size(); ++i) {
    const double ratio = 1.0 - k * sc.robots[i].offset;
    p.nominal[i] = {{v * ratio, k * v}, {1.0 / ratio, k != 0.0 ? 1.0 / k : 0.0}};
  }
  return p;
}

void CheckClosedLoop(const scenario::Scenario& sc, std::vector<CheckWarning>& out) {
  // The linearization is of the Nash DMPC's feedback (and the centralized MPC shares its cost); other
  // controller types have their own dynamics.
  const ControllerTypeDef* type = FindControllerType(sc.controller.type);
  if (!type || !type->dmpc) return;
  const auto def = sc.formation.virtual_vehicle == scenario::VirtualVehicle::kTrajectory ? control::ErrorDefinition::kTrajectory
                                                                 : control::ErrorDefinition::kPathFollowing;
  control::DmpcParams p = ControllerParams(sc);
  std::string stretch;
  control::ClosedLoopReport r;
  if (sc.formation.paper_circle) {
    r = control::CheckClosedLoop(p, def);
  } else {
    // Each distinct constant curvature of the base path (its lines and arcs), the worst one reported.
    std::vector<std::pair<double, double>> ks;  // curvature, where
    for (const path::Piece& pc : sc.formation.base->pieces())
      if (pc.k0 == pc.k1 && std::none_of(ks.begin(), ks.end(), [&](const auto& q) { return q.first == pc.k0; }))
        ks.push_back({pc.k0, pc.s0});
    for (const auto& [k, at] : ks) {
      if (p.arc_progress == control::ArcProgress::kOmega && k == 0.0) continue;
      const control::ClosedLoopReport rk = control::CheckClosedLoop(StretchParams(sc, k), def);
      if (rk.spectral_radius >= r.spectral_radius) {
        r = rk;
        stretch = fmt::format(" on the stretch of curvature {:.3g} 1/m at sigma = {:.4g} m (the check holds for constant "
                              "curvature; it takes the whole path to be like that stretch)", k, at);
      }
    }
    if (!ks.empty()) p = StretchParams(sc, ks.front().first);
  }
  if (!r.barely_stable()) return;
  std::string advice;
  if (p.arc_progress == control::ArcProgress::kOmega) {
    p.arc_progress = control::ArcProgress::kSpeed;
    const control::ClosedLoopReport s = control::CheckClosedLoop(p, def);
    advice = s.barely_stable() ? fmt::format("; arc_progress: speed does not cure it ({})", FormatRho(s.spectral_radius))
                               : fmt::format("; with arc_progress: speed it is {}: use 'arc_progress: speed' "
                                             "(docs/controller.md)", FormatRho(s.spectral_radius));
  }
  const double T = sc.controller.period;
  const std::string what =
      r.stable() ? fmt::format("barely stable: its slowest mode decays with a time constant of {:.4g} s",
                               -T / std::log(r.spectral_radius))
                 : fmt::format("unstable: errors near the formation grow x{:.4g} per {:.3g} s step", r.spectral_radius, T);
  SourceLocation where = sc.controller_location;
  where.key = "controller.arc_progress";
  out.push_back({"closed_loop", where,
                 fmt::format("the DMPC closed loop linearized about the formation{} has spectral radius {} per "
                             "control step (>= {}), {}{}", stretch, FormatRho(r.spectral_radius), control::kBarelyStableRho, what, advice),
                 r.spectral_radius, control::kBarelyStableRho});
}

}  // namespace

std::string CheckWarning::Format() const { return Diagnostic{Severity::kWarning, where, message}.Format(); }

std::vector<CheckWarning> CheckWorld(const scenario::Scenario& sc, std::span<const sim::RobotModel> models,
                                     Diagnostics& diags) {
  std::vector<CheckWarning> out;
  if (!sc.formation.enabled) return out;
  const bool had_errors = diags.HasErrors();
  CheckCycles(sc, diags);
  CheckEventFormations(sc, diags);
  if (models.size() == sc.robots.size() && sc.formation.base)
    for (std::size_t i = 0; i < sc.robots.size(); ++i) CheckRobot(sc, i, models[i], out);
  CheckPathEnd(sc, out);
  if (sc.controller.enabled && !had_errors && !diags.HasErrors()) CheckClosedLoop(sc, out);
  return out;
}

}  // namespace formsim::runner
