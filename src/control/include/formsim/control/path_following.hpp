// The Lyapunov-based kinematic path-following law of a unicycle on a path (Micaelli & Samson 1993;
// Samson 1995), shared by the non-MPC baselines (consensus, leader_follower). docs/controllers.md has the
// equations. Inputs: a pose (the robot's belief), its path, the forward speed it will drive at, the
// gains. Outputs: the path coordinates of the pose (progress, lateral offset d, heading error) and the
// yaw rate that makes V = k_d d^2 / 2 + theta~^2 / 2 non-increasing. Pure functions; no state.
#pragma once
#include "formsim/control/error_state.hpp"
#include "formsim/control/robot_controller.hpp"

namespace formsim::control {

// A pose in its path's coordinates (Serret-Frenet frame of the orthogonal projection).
struct PathCoordinates {
  double sigma = 0.0;          // progress on the base path of the projection [m]
  double hint = 0.0;           // the projection's hint for the next call (path::Foot::param)
  double lateral = 0.0;        // d: signed distance to the path, positive left of the direction of travel [m]
  double heading_error = 0.0;  // theta~ = wrap(yaw - tangent heading) in (-pi, pi] [rad] (= -alpha_e)
  double turn_radius = 0.0;    // signed radius of curvature of the parallel through the pose [m] (+inf: straight)
  double radius = 0.0;         // the path's radius of curvature at the projection [m] (+inf: straight)
};

// Path coordinates of `pose` on `path`, projected next to `hint` (the previous call's; NaN: anywhere).
PathCoordinates ToPathCoordinates(const Pose2& pose, const path::ParallelPath& path, double hint);

// Gains of the path-following law, per robot.
struct PathFollowingGains {
  double k_lateral = 1.0;  // k_d [1/m^2]
  double k_heading = 2.0;  // k_theta [1/s]
};

// Gains from a closed-loop bandwidth: linearized about the path at speed v_ref the lateral error obeys
// d'' + k_theta d' + k_d v_ref^2 d = 0, so k_d = (omega_n / v_ref)^2 and k_theta = 2 zeta omega_n.
// omega_n [rad/s] > 0, zeta > 0, v_ref [m/s] > 0.
PathFollowingGains GainsFromBandwidth(double omega_n, double zeta, double v_ref);

// The yaw rate [rad/s] at forward speed v [m/s]:
//   omega = v cos(theta~) / rho  -  k_d v d sinc(theta~)  -  k_theta theta~
// (the first term is the path's curvature times the projection's arc rate, c s' with s' = v cos(theta~) /
// (1 - c d): the curvature 1/rho of the parallel through the pose; on a circle rho is the distance from the
// centre). |rho| is kept at least `min_turn_radius` [m] > 0.
double PathFollowingYawRate(const PathCoordinates& pc, double v, const PathFollowingGains& g, double min_turn_radius);

// --- Coordination on the base path, shared by the baselines -------------------------------------------
// A robot's coordination state is its progress xi_i = sigma_i on the base path (on the circles R phi_i), so
// that the formation graph's s^R_ij = xi_i - xi_j. On the reference motion every xi advances alike.

// The message the baselines send: xi in `scalar`, the time of the belief it was computed from in values[0].
void PackArc(double xi, double t, Message& out);

// A neighbour's xi as heard, at time t [s]: the value sent, advanced by the reference's travel over the
// message's age when `extrapolate` (dead reckoning at the reference's rate), else as sent.
// FORMSIM_ASSERT h.heard.
double HeardArc(const Heard& h, double t, const path::ReferenceMotion& ref, bool extrapolate);

// The relative speed correction c of v = v_r (1 + c) for an arc error e [m] (positive: ahead of where the
// formation wants it): c = clamp(-k e, -c_max, c_max). `saturated` is set when the clamp acts.
double SpeedCorrection(double e, double k, double c_max, bool* saturated);

// The baselines' command: v = v_ref (1 + correction) along the path, the path-following yaw rate for that
// v (its curvature term capped at 20 times the path's own curvature, 5 % of R_i on a circle).
Command CoordinatedPathCommand(const PathCoordinates& pc, double v_ref, double correction, const PathFollowingGains& g);

}  // namespace formsim::control
