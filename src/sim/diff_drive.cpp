#include "formsim/sim/diff_drive.hpp"

#include <algorithm>
#include <cmath>

namespace formsim::sim {

void TwistToSideSpeeds(const DriveModel& d, const Twist2& t, double& left, double& right) {
  left = (t.v - 0.5 * t.omega * d.track) / d.wheel_radius;
  right = (t.v + 0.5 * t.omega * d.track) / d.wheel_radius;
}

Twist2 SideSpeedsToTwist(const DriveModel& d, double left, double right) {
  return {0.5 * d.wheel_radius * (left + right), d.wheel_radius * (right - left) / d.track};
}

void SideSpeedsToWheelTargets(const DriveModel& d, double left, double right, WheelTargets& out) {
  out.saturated = false;
  out.scale = 1.0;
  const double peak = std::max(std::abs(left), std::abs(right));
  if (peak > d.max_speed) {
    out.saturated = true;
    out.scale = d.max_speed / peak;
  }
  out.speeds.clear();
  for (const auto& w : d.wheels) out.speeds.push_back(w.axis_sign * (w.side == WheelSide::kLeft ? left : right) * out.scale);
}

WheelTargets SideSpeedsToWheelTargets(const DriveModel& d, double left, double right) {
  WheelTargets out;
  out.speeds.reserve(d.wheels.size());
  SideSpeedsToWheelTargets(d, left, right, out);
  return out;
}

void TwistToWheelTargets(const DriveModel& d, const Twist2& t, WheelTargets& out) {
  double l, r;
  TwistToSideSpeeds(d, t, l, r);
  if (std::isfinite(t.v) && std::isfinite(t.omega) && !(std::isfinite(l) && std::isfinite(r))) {
    // A finite twist so large that its wheel speeds overflow (v = 1e308): saturate it by its direction,
    // computed on the twist scaled down, instead of letting inf * 0 make NaN targets.
    const double m = std::max(std::abs(t.v), std::abs(t.omega));
    TwistToSideSpeeds(d, {t.v / m, t.omega / m}, l, r);
    const double peak = std::max(std::abs(l), std::abs(r));
    if (peak > 0.0) {
      SideSpeedsToWheelTargets(d, l / peak * d.max_speed, r / peak * d.max_speed, out);
      out.saturated = true;
      out.scale = d.max_speed / peak / m;
      return;
    }
  }
  SideSpeedsToWheelTargets(d, l, r, out);
}

WheelTargets TwistToWheelTargets(const DriveModel& d, const Twist2& t) {
  WheelTargets out;
  TwistToWheelTargets(d, t, out);
  return out;
}

}  // namespace formsim::sim
