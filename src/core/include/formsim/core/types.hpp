// Plain value types shared by every module. SI units, REP-103 (x forward, y left, z up), radians.
#pragma once
#include <cmath>
#include <cstdint>
#include <numbers>

namespace formsim {

using RobotId = int;  // index of a robot in its Scenario, 0-based, stable for a run

// Planar pose in the world frame: position [m], heading yaw [rad] (counter-clockwise from +x).
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
};

// Planar body twist: forward speed v [m/s], yaw rate omega [rad/s].
struct Twist2 {
  double v = 0.0;
  double omega = 0.0;
};

// Wraps an angle [rad] into (-pi, pi].
inline double WrapAngle(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  if (a <= -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

// Returns the angle [rad] equal to `a` modulo 2 pi that lies closest to `reference` (for unwrapping).
inline double UnwrapNear(double a, double reference) { return reference + WrapAngle(a - reference); }

}  // namespace formsim
