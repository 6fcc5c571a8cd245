// Path coordinates on a path and the Micaelli-Samson path-following yaw rate (path_following.hpp).
#include "formsim/control/path_following.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "formsim/core/diagnostics.hpp"

namespace formsim::control {
namespace {
// sin(x) / x, 1 at 0.
double Sinc(double x) { return std::abs(x) < 1e-9 ? 1.0 : std::sin(x) / x; }
}  // namespace

PathCoordinates ToPathCoordinates(const Pose2& pose, const path::ParallelPath& path, double hint) {
  const path::Foot f = path.Project({pose.x, pose.y}, hint);
  PathCoordinates pc;
  pc.sigma = f.sigma;
  pc.hint = f.param;
  pc.lateral = f.lateral;
  pc.heading_error = WrapAngle(pose.yaw - f.heading);
  pc.turn_radius = f.turn_radius;
  pc.radius = f.radius;
  return pc;
}

PathFollowingGains GainsFromBandwidth(double omega_n, double zeta, double v_ref) {
  return {(omega_n / v_ref) * (omega_n / v_ref), 2.0 * zeta * omega_n};
}

double PathFollowingYawRate(const PathCoordinates& pc, double v, const PathFollowingGains& g, double min_turn_radius) {
  const double rho = pc.turn_radius >= 0.0 ? std::max(pc.turn_radius, min_turn_radius)
                                           : std::min(pc.turn_radius, -min_turn_radius);
  const double th = pc.heading_error;
  return v * std::cos(th) / rho - g.k_lateral * v * pc.lateral * Sinc(th) - g.k_heading * th;
}

void PackArc(double xi, double t, Message& out) {
  out.scalar = xi;
  out.values[0] = t;
  out.size = 1;
}

double HeardArc(const Heard& h, double t, const path::ReferenceMotion& ref, bool extrapolate) {
  FORMSIM_ASSERT(h.heard && h.msg != nullptr, "HeardArc: nothing heard from this neighbour");
  if (!extrapolate || h.msg->size < 1) return h.msg->scalar;
  const double sent = h.msg->values[0];
  // While the reference cruises this is speed x age, as the circles' omega_r R (t - t_sent) always was.
  const double travel = t <= ref.BrakeTime() ? ref.speed * (t - sent) : ref.DistanceAt(t) - ref.DistanceAt(sent);
  return h.msg->scalar + travel;
}

double SpeedCorrection(double e, double k, double c_max, bool* saturated) {
  const double c = -k * e;
  const double clamped = std::clamp(c, -c_max, c_max);
  if (saturated) *saturated = clamped != c;
  return clamped;
}

// Below this fraction of the path's radius of curvature the curvature term of the path-following law is capped.
constexpr double kMinDistanceFraction = 0.05;

Command CoordinatedPathCommand(const PathCoordinates& pc, double v_ref, double correction, const PathFollowingGains& g) {
  const double v = v_ref * (1.0 + correction);
  Command c;
  c.kind = Command::Kind::kTwist;
  c.twist = {v, PathFollowingYawRate(pc, v, g, kMinDistanceFraction * pc.radius)};
  return c;
}

}  // namespace formsim::control
