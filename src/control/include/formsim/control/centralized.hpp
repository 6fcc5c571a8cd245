// Centralized MPC (the baseline the Nash equilibrium is compared with): the same cost as the Nash DMPC,
// sum_i J_i of eq. 11/14 over all robots, minimized jointly over every robot's plan in each control step
// (CentralizedSolver: one sparse LDL^T of the joint Hessian, factored at setup). It needs every robot's
// belief at once, so it is a TeamController and is labelled centralized.
// With input limits (controller.constraints, issue 11) the joint problem takes every robot's own rows
// (LocalProblem::constraint_matrix, the same rows its Nash local problem has) and becomes one dense QP over
// all N 2M inputs (ConstrainedCentralizedSolver, DenseQp), so the Nash gap is measured under the limits too.
// Inputs: beliefs (N) -> error states (eq. 3) and progress on the base path. Outputs: commands (N) from each
// plan's first input, as the Nash DMPC's. On a path whose curvature changes the robots' local problems are
// relinearized each step and the joint Hessian rebuilt (docs/controller.md, "Paths").
#pragma once
#include <Eigen/Core>

#include <memory>
#include <vector>

#include "formsim/control/nash.hpp"
#include "formsim/control/qp.hpp"
#include "formsim/control/robot_controller.hpp"

namespace formsim::control {

// The joint QP is dense: its setup costs O((N 2M)^3) and each solve O((N 2M)^2) per active row. Above this
// many joint inputs [-] it is refused (kTooLarge); 600 = N = 600 at M = 1, N = 60 at M = 5 (setup ~0.1 s).
inline constexpr int kMaxJointQpInputs = 600;

// What one joint solve did. Without limits: constrained = false.
struct CentralSolveInfo {
  bool constrained = false;
  QpStatus status = QpStatus::kSolved;
  int iterations = 0;    // QP add/drop steps (0: the unconstrained optimum met every row)
  int active = 0;        // active rows at the solution
  bool relaxed = false;  // infeasible: solved again without the acceleration rows (status stays kInfeasible)
  bool too_large = false;  // limits present but N 2M > kMaxJointQpInputs: the unconstrained optimum is returned
};

// min sum_i J_i over U subject to every robot's rows A_i u~_i <= b_i(alpha_e,i, previous command of i). The
// right-hand sides come from the problem's local problems (LocalProblem::ConstraintRhs), so the previous
// commands set on the problem (DmpcProblem::SetPreviousCommand) feed the rate rows, as in the Nash DMPC.
// The unconstrained optimum is returned as it is when it meets every row; otherwise the dense QP (set up on
// first need) runs, warm-started from the previous solve's active set. The problem must outlive it.
class ConstrainedCentralizedSolver {
 public:
  explicit ConstrainedCentralizedSolver(const DmpcProblem& problem);
  // U: out (N 2M). Allocation-free after the first constrained solve (unless the local problems were
  // relinearized, which rebuilds the joint Hessian: Refresh).
  CentralSolveInfo Solve(std::span<const Eigen::Vector3d> x, std::span<const double> sigma, Eigen::Ref<Eigen::VectorXd> U);
  // Rebuilds the joint Hessian (and refactors the joint QP) when a local problem changed. True if it did.
  bool Refresh();
  bool constrained() const { return rows_ > 0; }
  const CentralizedSolver& central() const { return central_; }  // the unconstrained joint solve
  int rows() const { return rows_; }
  // Tests: run the QP even when the unconstrained optimum is feasible (its answer must be the same).
  void set_always_qp(bool on) { always_qp_ = on; }
  // The stacked rows (rows() x N 2M) and the right-hand side of the last solve, and the QP (its active set
  // and multipliers) - for checks.
  const Eigen::MatrixXd& A() const { return A_; }
  const Eigen::VectorXd& b() const { return b_; }
  const DenseQp& qp() const { return qp_; }
  const Eigen::VectorXd& g() const { return g_; }  // the linear term of the last solve (CentralizedSolver::LinearTerm)

 private:
  bool Feasible(const Eigen::VectorXd& U) const;
  const DmpcProblem* problem_;
  CentralizedSolver central_;
  int rows_ = 0;
  std::vector<int> row0_;  // per robot: its first row in A_
  Eigen::MatrixXd A_;      // block diagonal: robot i's rows on its own inputs
  Eigen::VectorXd b_, g_, U0_;
  DenseQp qp_;
  bool qp_ready_ = false, always_qp_ = false;
};

class CentralizedMpcController final : public TeamController {
 public:
  // With limits, the problem's local problems hold the previous commands (each robot's last command, for
  // the rate rows): this controller must be the only one to step `problem`.
  CentralizedMpcController(std::shared_ptr<DmpcProblem> problem, std::vector<RobotTask> tasks);
  void Step(std::span<const ControlInput> in, std::span<Command> out) override;
  // joint_variables; with limits also constrained_steps_active, qp_not_solved, qp_relaxed (as nash_dmpc).
  Figures Report() const override;
  // A formation change: every robot's couplings in the problem from its new task (the joint Hessian is
  // rebuilt at the next step).
  bool OnTaskChange(std::span<const RobotTask> tasks, const TaskChange& change) override;

 private:
  std::shared_ptr<DmpcProblem> problem_;
  std::vector<RobotTask> tasks_;
  ConstrainedCentralizedSolver limited_;
  std::vector<ErrorState> err_;
  std::vector<StepReference> steps_ref_;  // one robot's reference over the horizon (scratch)
  std::vector<Eigen::Vector3d> x_;
  std::vector<double> s_;
  Eigen::VectorXd U_;
  long long steps_ = 0, steps_active_ = 0, not_solved_ = 0, relaxed_ = 0;
};

}  // namespace formsim::control
