// Kinematic unicycle plant (eq. 1): xdot = v cos(yaw), ydot = v sin(yaw), yawdot = omega, integrated
// with RK4 substeps under a zero-order hold of (v, omega) over each control period. No Bullet.
// Inputs: commands (v [m/s], omega [rad/s]) per robot. Output: poses (x [m], y [m], yaw [rad], yaw unwrapped).
#pragma once
#include <span>
#include <vector>

#include "formsim/core/types.hpp"

namespace formsim::sim {

// Time derivative of the pose under eq. 1: (v cos yaw [m/s], v sin yaw [m/s], omega [rad/s]).
Pose2 UnicycleRate(const Pose2& q, const Twist2& u);

// Integrates eq. 1 over `duration` [s] with `substeps` RK4 steps, (v, omega) held constant.
Pose2 StepUnicycle(const Pose2& q, const Twist2& u, double duration, int substeps);

// The exact solution of eq. 1 under constant (v, omega) over `duration` [s] (an arc), for checks.
Pose2 ExactUnicycle(const Pose2& q, const Twist2& u, double duration);

class UnicyclePlant {
 public:
  // `substeps` RK4 steps per Step call (>= 1).
  explicit UnicyclePlant(std::vector<Pose2> initial, int substeps = 20);
  // Applies commands (one per robot) for `duration` [s] with zero-order hold.
  void Step(std::span<const Twist2> commands, double duration);
  const std::vector<Pose2>& poses() const { return poses_; }

 private:
  std::vector<Pose2> poses_;
  int substeps_;
};

}  // namespace formsim::sim
