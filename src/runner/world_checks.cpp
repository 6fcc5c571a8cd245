// Pre-run checks of a loaded world: cycle consistency of the separations (error), grip, wheel speeds, inner
// wheel and closed-loop stability (warnings). See formsim/runner/world_checks.hpp.
#include "formsim/runner/world_checks.hpp"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <cmath>

#include "formsim/control/stability.hpp"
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
                                   "not 0 (arc positions are unwrapped, so s^R_ij = phi_i - phi_j and every cycle "
                                   "sums to 0); with the other edges as given, this edge ({} - {}) must be {:.17g} m",
                                   cycle, c.sum, Name(sc, e.i), Name(sc, e.j), c.consistent_value));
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

void CheckRobot(const scenario::Scenario& sc, std::size_t i, const sim::RobotModel& m, std::vector<CheckWarning>& out) {
  const scenario::RobotSpec& r = sc.robots[i];
  const double w = std::abs(sc.formation.omega_r), radius = r.path_radius;
  const double v_r = w * radius;
  const bool physical = sc.plant == "bullet";
  if (physical) {
    const double g = std::hypot(sc.physics.gravity[0], sc.physics.gravity[1], sc.physics.gravity[2]);
    const double mu = WheelGroundMu(sc, r, m);
    const double need = v_r * v_r / radius, have = mu * g;
    if (need > kGripUsableFraction * have)
      out.push_back({"grip", RobotKey(r, i, "path_radius"),
                     fmt::format("robot '{}' on its {:.3g} m circle at omega_r = {:.3g} rad/s needs {:.3g} m/s^2 of "
                                 "lateral grip (v_r^2/R_i, v_r = {:.3g} m/s); the wheel-ground friction mu = {:.3g} "
                                 "gives {:.3g} m/s^2 ({:.0f} %, more than {:.0f} %): expect the wheels to slide",
                                 r.name, radius, w, need, v_r, mu, have, 100.0 * need / have, 100.0 * kGripUsableFraction),
                     need, have});
  }
  const sim::DriveModel& d = m.drive;
  if (radius < 0.5 * d.track)
    out.push_back({"inner_wheel", RobotKey(r, i, "path_radius"),
                   fmt::format("robot '{}': path radius {:.3g} m is below half its track ({:.3g} m): the inner wheel "
                               "must turn backwards", r.name, radius, 0.5 * d.track),
                   radius, 0.5 * d.track});
  const double outer = (v_r + w * 0.5 * d.track) / d.wheel_radius;
  if (d.max_speed > 0.0 && outer > kWheelSpeedUsableFraction * d.max_speed) {
    const std::string consequence =
        physical ? (outer > d.max_speed ? "commands are scaled down at the limit and the robot falls behind its reference"
                                        : "little is left for the controller to catch up an error")
                 : "the unicycle plant has no limits, so this run asks more than the robot can do";
    out.push_back({"wheel_speed", RobotKey(r, i, "path_radius"),
                   fmt::format("robot '{}' on its {:.3g} m circle needs {:.3g} m/s and {:.3g} rad/s on its outer wheel "
                               "((v_r + |omega_r| track/2)/r), {:.0f} % of the motor limit {:.3g} rad/s ({:.3g} m/s at "
                               "the rim): {}", r.name, radius, v_r, outer, 100.0 * outer / d.max_speed, d.max_speed,
                               d.max_speed * d.wheel_radius, consequence),
                   outer, d.max_speed});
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

void CheckClosedLoop(const scenario::Scenario& sc, std::vector<CheckWarning>& out) {
  // The linearization is of the Nash DMPC's feedback (and the centralized MPC shares its cost); other
  // controller types have their own dynamics.
  if (sc.controller.type != "nash_dmpc" && sc.controller.type != "centralized_mpc") return;
  control::DmpcParams p = ControllerParams(sc);
  const auto def = sc.formation.virtual_vehicle == "trajectory" ? control::ErrorDefinition::kTrajectory
                                                                 : control::ErrorDefinition::kPathFollowing;
  const control::ClosedLoopReport r = control::CheckClosedLoop(p, def);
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
                 fmt::format("the DMPC closed loop linearized about the formation has spectral radius {} per "
                             "control step (>= {}), {}{}", FormatRho(r.spectral_radius), control::kBarelyStableRho, what, advice),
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
  if (models.size() == sc.robots.size())
    for (std::size_t i = 0; i < sc.robots.size(); ++i) CheckRobot(sc, i, models[i], out);
  if (sc.controller.enabled && !had_errors && !diags.HasErrors()) CheckClosedLoop(sc, out);
  return out;
}

}  // namespace formsim::runner
