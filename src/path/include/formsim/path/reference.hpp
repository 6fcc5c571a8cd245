// The formation's reference motion along its base path: how far the reference point has travelled at time
// t, and how fast it goes (docs/paths.md, "Speed and the end of an open path").
//
// The reference moves at `speed` v_r from t = 0. When it must stop - at the end of an open path - it brakes
// at a constant `deceleration` so that it comes to rest exactly `stop_distance` from where it started
// (sooner and more gently when the distance is shorter than its braking distance). Pure functions of t.
#pragma once
#include <limits>

namespace formsim::path {

struct ReferenceMotion {
  double speed = 0.0;                                            // v_r [m/s], >= 0
  double stop_distance = std::numeric_limits<double>::infinity();  // [m] from its place at t = 0; +inf: never stops
  double deceleration = 0.25;                                    // [m/s^2], > 0, used when it stops
  // On a circle given by a yaw rate (the paper's omega_r, the world key formation.omega_r): that rate [rad/s],
  // with speed = |omega_r| R; the robots' reference speeds are then |omega_r| R_i as the paper writes them.
  // 0: the reference was given as a speed.
  double yaw_rate = 0.0;

  // Distance travelled at time t [s] since t = 0 [m]: speed x t while cruising, then braking, then constant.
  double DistanceAt(double t) const;
  // Speed at time t [m/s] (constant while cruising, linear to 0 while braking).
  double SpeedAt(double t) const;
  // When braking begins and when it ends [s] (+inf: never).
  double BrakeTime() const;
  double StopTime() const;
  // The constant deceleration actually used [m/s^2]: `deceleration`, or less when stop_distance is shorter
  // than the braking distance speed^2 / (2 deceleration).
  double Braking() const;
};

}  // namespace formsim::path
