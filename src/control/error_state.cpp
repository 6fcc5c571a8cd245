#include "formsim/control/error_state.hpp"

#include <cmath>
#include <numbers>

#include "formsim/control/model.hpp"

namespace formsim::control {
namespace {
double TangentOffset(const CirclePath& path) {
  return path.omega_r >= 0.0 ? 0.5 * std::numbers::pi : -0.5 * std::numbers::pi;
}
}  // namespace

double PolarAngle(const Pose2& pose, const CirclePath& path) {
  return std::atan2(pose.y - path.cy, pose.x - path.cx);
}

Pose2 PointOnCircle(const CirclePath& path, double angle) {
  return {path.cx + path.radius * std::cos(angle), path.cy + path.radius * std::sin(angle),
          WrapAngle(angle + TangentOffset(path))};
}

Eigen::Vector3d ErrorFromPoses(const Pose2& q, const Pose2& p) {
  const double c = std::cos(q.yaw), s = std::sin(q.yaw);
  const double dx = p.x - q.x, dy = p.y - q.y;
  return {c * dx + s * dy, -s * dx + c * dy, WrapAngle(p.yaw - q.yaw)};
}

static double UnwrappedPolar(const Pose2& robot, const CirclePath& path, double prev) {
  const double dx = robot.x - path.cx, dy = robot.y - path.cy;
  if (dx == 0.0 && dy == 0.0) return prev;
  return UnwrapNear(std::atan2(dy, dx), prev);
}

ErrorState PathFollowingError(const Pose2& robot, const CirclePath& path, double prev_polar_angle) {
  ErrorState e;
  e.polar_angle = UnwrappedPolar(robot, path, prev_polar_angle);
  e.s = path.radius * e.polar_angle;
  e.x = ErrorFromPoses(robot, PointOnCircle(path, e.polar_angle));
  return e;
}

ErrorState TrajectoryError(const Pose2& robot, const CirclePath& path, double t, double phase0,
                           double prev_polar_angle) {
  ErrorState e;
  e.polar_angle = UnwrappedPolar(robot, path, prev_polar_angle);
  e.s = path.radius * e.polar_angle;
  e.x = ErrorFromPoses(robot, PointOnCircle(path, phase0 + path.omega_r * t));
  return e;
}

Twist2 CommandFromInput(const Eigen::Vector2d& u, double alpha_e, const CirclePath& path) {
  return {ReferenceSpeed(path.radius, path.omega_r) * std::cos(alpha_e) - u(0), path.omega_r - u(1)};
}

Pose2 PoseFromPolarStart(const CirclePath& path, double polar_angle, double distance, double alpha_e) {
  return {path.cx + distance * std::cos(polar_angle), path.cy + distance * std::sin(polar_angle),
          WrapAngle(polar_angle + TangentOffset(path) - alpha_e)};
}

}  // namespace formsim::control
