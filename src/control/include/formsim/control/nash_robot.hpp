// The paper's Nash-optimization DMPC (Liu et al. 2016, Algorithm 1) as one RobotController per robot.
// Inputs per step: the robot's belief -> its error state x_i (eq. 3) and progress sigma_i on the base path; per
// round the newest (sigma_j, u~_j) heard from each neighbour. On a path whose curvature changes, its local
// problem is relinearized each step about the reference over the horizon (docs/controller.md, "Paths"). Output: its plan u~_i (eq. 16, solved against the heard
// plans) sent every round; the command v = v_r cos(alpha_e) - u1, omega = omega_r - u2 from the first input.
// Round 0 sends (s_i, the warm start u~_i^0(k) = u~_i*(k-1)); round p+1 solves against round p's plans;
// a robot is converged when ||u~_i^{p+1} - u~_i^p|| <= eps (S4: the step ends when every robot is). A
// neighbour never heard from exerts no pull (its s_j is taken where the edge is satisfied).
// Run over the in-process exchange this is exactly NashSolver (block Jacobi); over the radio it is the
// message-based iteration of docs/comms.md.
#pragma once
#include <memory>
#include <vector>

#include "formsim/control/centralized.hpp"
#include "formsim/control/nash.hpp"
#include "formsim/control/robot_controller.hpp"

namespace formsim::control {

class NashRobotController final : public RobotController {
 public:
  // `problem` is the team's (shared by its robots; built once); `task.id` picks the local problem.
  // With input limits (controller.constraints), the problem's local QP of this robot keeps its own
  // workspace and the previous command, so each robot's controller must be the only one to step it.
  NashRobotController(std::shared_ptr<DmpcProblem> problem, const RobotTask& task);

  int MaxRounds() const override { return problem_->params().max_iter; }
  bool Begin(const ControlInput& in, Message& out) override;
  RoundOutput Round(int r, std::span<const Heard> heard, Message& out) override;
  Command Decide() override;
  // With input limits: steps whose final plan has an active limit, local solves that were not kSolved
  // (max iterations, infeasible; the relaxed re-solve of an infeasible one is counted too).
  Figures Report() const override;
  // A formation change: its local problem is set up again with the new couplings (neighbours, separations,
  // weights) in the team's problem, and the neighbour maps rebuilt; its plan, warm start and path state are
  // kept. The caller (the simulation) recomputes rho(G^{-1} T) once every robot has been told.
  bool OnTaskChange(const RobotTask& task, const TaskChange& change) override;

  const ErrorState& error() const { return err_; }      // of the current step
  const Eigen::VectorXd& plan() const { return plan_; }  // u~_i after the last round (2M)

 private:
  void Pack(Message& out) const;
  void MapNeighbours();  // heard_index_, nbr_ from local_'s neighbours and the task's edges

  std::shared_ptr<DmpcProblem> problem_;
  const LocalProblem& local_;
  Twist2 last_command_;
  bool have_last_ = false;
  LocalSolveInfo last_solve_;
  long long steps_active_ = 0, solves_not_solved_ = 0, solves_relaxed_ = 0;
  RobotTask task_;
  ErrorState err_;
  Eigen::VectorXd plan_, next_;
  double t_ = 0.0;                   // of the current step [s]
  std::vector<StepReference> steps_; // the reference over the horizon (P)
  std::vector<NeighbourPlan> nbr_;   // in local_.neighbours() order
  std::vector<int> heard_index_;     // local neighbour k -> its entry in the task's edge order
  std::vector<double> neutral_u_;
};

// The team's DMPC problem from its parameters (validated; rho(G^{-1} T) computed once), and one
// controller per task (tasks in robot id order).
std::vector<std::unique_ptr<RobotController>> MakeNashTeam(std::shared_ptr<DmpcProblem> problem,
                                                           const std::vector<RobotTask>& tasks);

}  // namespace formsim::control

namespace formsim::control {

// The Nash gap of a team of NashRobotControllers: after each control step, the team's cost sum_i J_i
// (eq. 14) at the Nash plans against the centralized optimum of the same cost at the same error states
// (CentralizedSolver; with input limits, ConstrainedCentralizedSolver under the same rows and previous
// commands as the robots' local problems had). sum J at the Nash point >= the optimum; the gap is how much cooperation the
// non-cooperative equilibrium leaves on the table. Allocates per step (a diagnostic, not the control path).
class NashGapMonitor {
 public:
  // `team` must hold NashRobotControllers of `problem` and outlive the monitor.
  NashGapMonitor(std::shared_ptr<const DmpcProblem> problem, std::span<const std::unique_ptr<RobotController>> team);
  void AfterStep();
  // nash_gap_rel_mean, nash_gap_rel_max [-], nash_cost_mean, central_cost_mean [cost]; with limits also
  // nash_gap_constrained_steps (steps whose optimum was the joint QP's: 0 when the problem has more than
  // kMaxJointQpInputs inputs and the unconstrained optimum broke a limit - then that optimum is used).
  Figures Report() const;

 private:
  std::shared_ptr<const DmpcProblem> problem_;
  std::vector<const NashRobotController*> team_;
  ConstrainedCentralizedSolver central_;
  std::vector<Eigen::Vector3d> x_;
  std::vector<double> s_;
  Eigen::VectorXd U_, U_central_;
  long long steps_ = 0, steps_too_large_ = 0;
  double rel_sum_ = 0.0, rel_max_ = 0.0, nash_sum_ = 0.0, central_sum_ = 0.0;
};

}  // namespace formsim::control
