#include "formsim/control/error_state.hpp"

#include <cmath>

namespace formsim::control {

Eigen::Vector3d ErrorFromPoses(const Pose2& q, const Pose2& p) {
  const double c = std::cos(q.yaw), s = std::sin(q.yaw);
  const double dx = p.x - q.x, dy = p.y - q.y;
  return {c * dx + s * dy, -s * dx + c * dy, WrapAngle(p.yaw - q.yaw)};
}

ErrorState PathFollowingError(const Pose2& robot, const path::ParallelPath& path, double hint) {
  const path::Foot f = path.Project({robot.x, robot.y}, hint);
  ErrorState e;
  e.sigma = f.sigma;
  e.arc = f.arc;
  e.hint = f.param;
  e.x = ErrorFromPoses(robot, {f.x, f.y, WrapAngle(f.heading)});
  return e;
}

ErrorState TrajectoryError(const Pose2& robot, const path::ParallelPath& path, double sigma_ref, double hint) {
  const path::Foot f = path.Project({robot.x, robot.y}, hint);
  ErrorState e;
  e.sigma = f.sigma;
  e.arc = f.arc;
  e.hint = f.param;
  const path::Frame v = path.At(sigma_ref);
  e.x = ErrorFromPoses(robot, {v.x, v.y, WrapAngle(v.heading)});
  return e;
}

Twist2 CommandFromInput(const Eigen::Vector2d& u, double alpha_e, const StepReference& ref) {
  return {ref.v * std::cos(alpha_e) - u(0), ref.omega - u(1)};
}

double TrajectoryProgress(const path::ReferenceMotion& ref, double sigma0, double t) {
  return sigma0 + ref.DistanceAt(t);
}

}  // namespace formsim::control
