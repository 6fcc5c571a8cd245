// Differential-drive kinematics (pure functions; no Bullet).
//   left wheel  omega_L = (v - omega * track / 2) / r,   right wheel omega_R = (v + omega * track / 2) / r
// Several wheels per side (skid steer) all turn at their side's speed. Saturation scales both sides by the
// same factor, so the commanded path curvature is kept and only the speed drops.
#pragma once
#include <vector>

#include "formsim/core/types.hpp"
#include "formsim/sim/robot_model.hpp"

namespace formsim::sim {

struct WheelTargets {
  std::vector<double> speeds;  // per wheel of DriveModel::wheels, joint speed [rad/s] (axis sign applied)
  bool saturated = false;      // a side exceeded max_speed and the command was scaled down
  double scale = 1.0;          // the factor applied (1 when not saturated)
};

// Side speeds [rad/s of an ideal wheel of radius drive.wheel_radius] for a body twist.
void TwistToSideSpeeds(const DriveModel& drive, const Twist2& twist, double& left, double& right);
// Body twist for side speeds [rad/s]: the forward kinematics.
Twist2 SideSpeedsToTwist(const DriveModel& drive, double left, double right);
// Joint speed targets for a twist, saturated at drive.max_speed.
WheelTargets TwistToWheelTargets(const DriveModel& drive, const Twist2& twist);
// Joint speed targets from side speeds [rad/s], saturated at drive.max_speed.
WheelTargets SideSpeedsToWheelTargets(const DriveModel& drive, double left, double right);
// The same into `out`, reusing its speeds' storage (no allocation once it has held this drive's wheels).
void SideSpeedsToWheelTargets(const DriveModel& drive, double left, double right, WheelTargets& out);
void TwistToWheelTargets(const DriveModel& drive, const Twist2& twist, WheelTargets& out);

}  // namespace formsim::sim
