// Centralized MPC: the joint minimization of sum_i J_i, unconstrained (sparse LDL^T) or under every robot's
// input limits (one dense QP over all inputs). See centralized.hpp.
#include "formsim/control/centralized.hpp"

#include <cmath>
#include <limits>

#include "formsim/control/reference.hpp"

namespace formsim::control {

ConstrainedCentralizedSolver::ConstrainedCentralizedSolver(const DmpcProblem& problem)
    : problem_(&problem), central_(problem) {
  for (RobotId i = 0; i < problem.N(); ++i) {
    row0_.push_back(rows_);
    rows_ += static_cast<int>(problem.local(i).constraint_matrix().rows());
  }
  row0_.push_back(rows_);
  if (rows_ == 0) return;
  const int nu = problem.nu();
  A_ = Eigen::MatrixXd::Zero(rows_, problem.size());
  for (RobotId i = 0; i < problem.N(); ++i) {
    const Eigen::MatrixXd& Ai = problem.local(i).constraint_matrix();
    A_.block(row0_[static_cast<std::size_t>(i)], i * nu, Ai.rows(), nu) = Ai;
  }
  b_.resize(rows_);
  U0_.resize(problem.size());
}

// Every robot's rows at U, by blocks, with the QP's own violation test (as LocalProblem's pre-check).
bool ConstrainedCentralizedSolver::Feasible(const Eigen::VectorXd& U) const {
  const int nu = problem_->nu();
  for (RobotId i = 0; i < problem_->N(); ++i) {
    const Eigen::MatrixXd& Ai = problem_->local(i).constraint_matrix();
    if (Ai.rows() == 0) continue;
    const int r0 = row0_[static_cast<std::size_t>(i)];
    for (Eigen::Index r = 0; r < Ai.rows(); ++r) {
      const double b = b_(r0 + r);
      if (b - Ai.row(r).dot(U.segment(i * nu, nu)) < -kQpViolationTol * (1.0 + std::abs(b))) return false;
    }
  }
  return true;
}

bool ConstrainedCentralizedSolver::Refresh() {
  if (!central_.Refresh()) return false;
  if (qp_ready_) {  // the joint QP's Hessian changed with the local problems
    const Eigen::MatrixXd G(central_.hessian());
    FORMSIM_ASSERT(qp_.Refactor(G), "centralized Hessian is not positive definite");
  }
  return true;
}

CentralSolveInfo ConstrainedCentralizedSolver::Solve(std::span<const Eigen::Vector3d> x, std::span<const double> sigma,
                                                     Eigen::Ref<Eigen::VectorXd> U) {
  const DmpcProblem& pb = *problem_;
  FORMSIM_ASSERT(U.size() == pb.size(), "ConstrainedCentralizedSolver::Solve: U must have N 2M entries");
  Refresh();
  U0_ = central_.Solve(x, sigma);  // the unconstrained optimum, the same bits as CentralizedSolver gives
  U = U0_;
  CentralSolveInfo info;
  if (rows_ == 0) return info;
  info.constrained = true;
  for (RobotId i = 0; i < pb.N(); ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const Eigen::Index m = row0_[ui + 1] - row0_[ui];
    if (m > 0) pb.local(i).ConstraintRhs(x[ui](2), b_.segment(row0_[ui], m));
  }
  if (!always_qp_ && Feasible(U0_)) {
    qp_.ResetWarmStart();
    return info;
  }
  if (pb.size() > kMaxJointQpInputs) {
    info.too_large = true;
    return info;
  }
  g_ = central_.LinearTerm(x, sigma);
  if (!qp_ready_) {
    const Eigen::MatrixXd G(central_.hessian());
    FORMSIM_ASSERT(qp_.Setup(G, rows_), "centralized Hessian is not positive definite");
    qp_ready_ = true;
  }
  QpResult r = qp_.Solve(g_, A_, b_, U);
  if (r.status == QpStatus::kInfeasible) {
    // As LocalProblem::Solve: only the rate rows can make the problem infeasible; keep the per-step limits.
    for (RobotId i = 0; i < pb.N(); ++i) {
      const auto rows = pb.local(i).constraint_rows();
      for (std::size_t k = 0; k < rows.size(); ++k)
        if (rows[k].kind >= LimitKind::kAccelVUp)
          b_(row0_[static_cast<std::size_t>(i)] + static_cast<Eigen::Index>(k)) = std::numeric_limits<double>::infinity();
    }
    const QpResult r2 = qp_.Solve(g_, A_, b_, U);
    info.relaxed = true;
    r = {r2.status == QpStatus::kMaxIterations ? QpStatus::kMaxIterations : QpStatus::kInfeasible,
         r.iterations + r2.iterations, r2.active_count, r2.objective};
  }
  info.status = r.status;
  info.iterations = r.iterations;
  info.active = r.active_count;
  return info;
}

CentralizedMpcController::CentralizedMpcController(std::shared_ptr<DmpcProblem> problem, std::vector<RobotTask> tasks)
    : problem_(std::move(problem)), tasks_(std::move(tasks)), limited_(*problem_) {
  for (const RobotTask& t : tasks_) {
    ErrorState e;
    e.hint = t.path.Project({t.initial_belief.x, t.initial_belief.y}, std::nan("")).param;
    err_.push_back(e);
  }
  x_.resize(tasks_.size());
  s_.resize(tasks_.size());
  U_.resize(problem_->size());
  steps_ref_.resize(static_cast<std::size_t>(problem_->params().P));
}

void CentralizedMpcController::Step(std::span<const ControlInput> in, std::span<Command> out) {
  const double T = problem_->params().T;
  for (std::size_t i = 0; i < tasks_.size(); ++i) {
    const RobotTask& t = tasks_[i];
    const double hint = err_[i].hint;
    const double sigma_ref = TrajectoryProgress(t.reference, t.reference_sigma0, in[i].t);
    err_[i] = t.trajectory ? TrajectoryError(in[i].belief, t.path, sigma_ref, hint)
                           : PathFollowingError(in[i].belief, t.path, hint);
    x_[i] = err_[i].x;
    s_[i] = err_[i].sigma;
    // Each robot's model about its reference over the horizon (a no-op on the circles).
    const double at = t.trajectory ? sigma_ref : err_[i].sigma;
    ReferenceSchedule(t.path, t.reference, at, in[i].t, T, steps_ref_);
    const auto id = static_cast<RobotId>(i);
    problem_->Relinearize(id, steps_ref_, Gains(t.path, t.reference, at, in[i].t, T));
  }
  // Every robot's neighbours' coupling rows at their places, now that all are known.
  for (std::size_t i = 0; i < tasks_.size(); ++i) {
    const LocalProblem& lp = problem_->local(static_cast<RobotId>(i));
    for (std::size_t k = 0; k < lp.terms().size(); ++k) {
      const auto j = static_cast<std::size_t>(lp.terms()[k].j);
      problem_->SetNeighbourGains(static_cast<RobotId>(i), static_cast<int>(k),
                                  Gains(tasks_[j].path, tasks_[j].reference, s_[j], in[j].t, T));
    }
  }
  limited_.Refresh();
  if (limited_.constrained()) {
    const CentralSolveInfo info = limited_.Solve(x_, s_, U_);
    steps_active_ += info.active > 0;
    not_solved_ += info.status != QpStatus::kSolved;
    relaxed_ += info.relaxed;
  } else {
    U_ = limited_.central().Solve(x_, s_);  // the closed form, exactly as without limits
  }
  const int nu = problem_->nu();
  for (std::size_t i = 0; i < tasks_.size(); ++i) {
    out[i] = Command{};
    out[i].twist = CommandFromInput(U_.segment<2>(static_cast<Eigen::Index>(i) * nu), x_[i](2),
                                    problem_->local(static_cast<RobotId>(i)).step_reference(0));
    if (limited_.constrained()) problem_->SetPreviousCommand(static_cast<RobotId>(i), out[i].twist);
  }
  ++steps_;
}

bool CentralizedMpcController::OnTaskChange(std::span<const RobotTask> tasks, const TaskChange&) {
  FORMSIM_ASSERT(tasks.size() == tasks_.size(), "CentralizedMpcController::OnTaskChange: one task per robot");
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const Pose2 initial = tasks_[i].initial_belief;
    tasks_[i] = tasks[i];
    tasks_[i].initial_belief = initial;
    std::vector<Coupling> own;
    for (const EdgeTask& e : tasks[i].edges) own.push_back({tasks[i].id, e.j, e.weight, e.separation});
    problem_->SetCouplings(static_cast<RobotId>(i), own);
  }
  return true;
}

Figures CentralizedMpcController::Report() const {
  Figures f{{"joint_variables", problem_->size()}};
  if (!limited_.constrained()) return f;
  f.push_back({"constrained_steps_active", static_cast<double>(steps_active_)});
  f.push_back({"qp_not_solved", static_cast<double>(not_solved_)});
  f.push_back({"qp_relaxed", static_cast<double>(relaxed_)});
  return f;
}

}  // namespace formsim::control
