// The whole team's controller in one process, for closed-loop runs with ground-truth poses: per control
// step, error states (eq. 3) -> Nash iteration (Algorithm 1, warm-started from the previous plans) ->
// commands (v, omega). Inputs: poses (N) at time t. Outputs: commands (N), the Nash outcome, error states.
// A distributed run (one controller per robot, plans exchanged as messages) uses LocalProblem directly.
#pragma once
#include <span>
#include <vector>

#include "formsim/control/error_state.hpp"
#include "formsim/control/nash.hpp"

namespace formsim::control {

enum class ErrorDefinition { kPathFollowing, kTrajectory };

struct ControllerConfig {
  DmpcParams params;
  double cx = 0.0;  // common centre of the concentric circles [m]
  double cy = 0.0;
  ErrorDefinition definition = ErrorDefinition::kPathFollowing;
  std::vector<double> phase0;  // kTrajectory: each virtual vehicle's polar angle at t = 0 [rad] (N), ahead in the direction of travel
};

class DmpcController {
 public:
  // Validates (InputError), builds the problem and sets the unwrapping state from `initial_poses` (N).
  DmpcController(ControllerConfig config, std::span<const Pose2> initial_poses);
  DmpcController(const DmpcController&) = delete;  // nash_ refers to problem_
  DmpcController& operator=(const DmpcController&) = delete;

  // One control step at time t [s]: writes commands (N). Allocation-free.
  NashResult Step(std::span<const Pose2> poses, double t, std::span<Twist2> commands);

  const DmpcProblem& problem() const { return problem_; }
  const std::vector<ErrorState>& errors() const { return errors_; }  // of the last Step
  const Eigen::VectorXd& plans() const { return U_; }                // U of the last Step (N 2M)
  const std::vector<path::ParallelPath>& paths() const { return paths_; }  // the concentric circles

 private:
  ControllerConfig config_;
  DmpcProblem problem_;
  NashSolver nash_;
  std::vector<path::ParallelPath> paths_;
  path::ReferenceMotion reference_;
  std::vector<ErrorState> errors_;
  std::vector<Eigen::Vector3d> x_;
  std::vector<double> s_;
  Eigen::VectorXd U_;
  std::vector<Twist2> last_;  // commands of the last Step (the previous command of input limits)
  bool have_last_ = false;
};

}  // namespace formsim::control
