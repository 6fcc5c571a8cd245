#include "formsim/control/controller.hpp"

#include <cmath>
#include <memory>
#include <string>

namespace formsim::control {

DmpcController::DmpcController(ControllerConfig config, std::span<const Pose2> initial_poses)
    : config_(std::move(config)), problem_(config_.params), nash_(problem_) {
  const int n = problem_.N();
  if (initial_poses.size() != static_cast<std::size_t>(n))
    throw InputError({"", 0, 0, "poses"}, "initial poses: " + std::to_string(initial_poses.size()) +
                                              " given for N = " + std::to_string(n));
  if (config_.definition == ErrorDefinition::kTrajectory && config_.phase0.size() != static_cast<std::size_t>(n))
    throw InputError({"", 0, 0, "phase0"}, "trajectory error definition needs one phase0 per robot");
  const DmpcParams& p = config_.params;
  const auto base = std::make_shared<const path::Path>(path::Path::Circle({config_.cx, config_.cy}, p.R_base, p.omega_r < 0.0));
  reference_.speed = std::abs(p.omega_r) * p.R_base;
  reference_.yaw_rate = p.omega_r;
  for (int i = 0; i < n; ++i) {
    paths_.push_back(path::ParallelPath::Concentric(base, p.radii[static_cast<std::size_t>(i)]));
    ErrorState e;
    const Pose2& q = initial_poses[static_cast<std::size_t>(i)];
    e.hint = paths_.back().Project({q.x, q.y}, std::nan("")).param;
    errors_.push_back(e);
  }
  x_.resize(static_cast<std::size_t>(n));
  s_.resize(static_cast<std::size_t>(n));
  U_ = Eigen::VectorXd::Zero(problem_.size());
  last_.resize(static_cast<std::size_t>(n));
}

NashResult DmpcController::Step(std::span<const Pose2> poses, double t, std::span<Twist2> commands) {
  const int n = problem_.N();
  FORMSIM_ASSERT(poses.size() == static_cast<std::size_t>(n) && commands.size() == poses.size(),
                 "DmpcController::Step: poses and commands must have N entries");
  const double dir = config_.params.omega_r >= 0.0 ? 1.0 : -1.0;  // progress runs in the direction of travel
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
    const double hint = errors_[i].hint;
    errors_[i] = config_.definition == ErrorDefinition::kPathFollowing
                     ? PathFollowingError(poses[i], paths_[i], hint)
                     : TrajectoryError(poses[i], paths_[i],
                                       TrajectoryProgress(reference_, dir * config_.params.R_base * config_.phase0[i], t), hint);
    x_[i] = errors_[i].x;
    s_[i] = errors_[i].sigma;
  }
  if (have_last_)  // input limits: the acceleration rows of step 0 start from the last commands
    for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i)
      problem_.SetPreviousCommand(static_cast<RobotId>(i), last_[i]);
  const NashResult r = nash_.Solve(x_, s_, U_);  // warm start: U^0(k+1) = U*(k)
  const int nu = problem_.nu();
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
    const Eigen::Vector2d u = U_.segment<2>(static_cast<Eigen::Index>(i) * nu);
    commands[i] = CommandFromInput(u, x_[i](2), problem_.local(static_cast<RobotId>(i)).step_reference(0));
    last_[i] = commands[i];
  }
  have_last_ = true;
  return r;
}

}  // namespace formsim::control
