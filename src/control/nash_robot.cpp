#include "formsim/control/nash_robot.hpp"

#include <algorithm>
#include <cmath>

namespace formsim::control {

NashRobotController::NashRobotController(std::shared_ptr<DmpcProblem> problem, const RobotTask& task)
    : problem_(std::move(problem)), local_(problem_->local(task.id)), task_(task) {
  const int nu = local_.num_inputs();
  err_.hint = task_.path.Project({task_.initial_belief.x, task_.initial_belief.y}, std::nan("")).param;
  steps_.resize(static_cast<std::size_t>(problem_->params().P));
  plan_ = Eigen::VectorXd::Zero(nu);
  next_ = Eigen::VectorXd::Zero(nu);
  neutral_u_.assign(static_cast<std::size_t>(nu), 0.0);
  MapNeighbours();
}

void NashRobotController::MapNeighbours() {
  const auto ids = local_.neighbours();
  nbr_.assign(ids.size(), NeighbourPlan{});
  heard_index_.clear();
  for (RobotId j : ids) {
    const auto it = std::find_if(task_.edges.begin(), task_.edges.end(), [j](const EdgeTask& e) { return e.j == j; });
    FORMSIM_ASSERT(it != task_.edges.end(), "NashRobotController: a coupling neighbour is not a task edge");
    heard_index_.push_back(static_cast<int>(it - task_.edges.begin()));
  }
}

bool NashRobotController::OnTaskChange(const RobotTask& task, const TaskChange&) {
  FORMSIM_ASSERT(task.id == task_.id, "NashRobotController::OnTaskChange: another robot's task");
  const Pose2 initial = task_.initial_belief;
  task_ = task;
  task_.initial_belief = initial;
  std::vector<Coupling> own;
  for (const EdgeTask& e : task_.edges) own.push_back({task_.id, e.j, e.weight, e.separation});
  problem_->SetCouplings(task_.id, own);
  MapNeighbours();
  return true;
}

void NashRobotController::Pack(Message& out) const {
  out.scalar = err_.sigma;
  out.size = static_cast<int>(plan_.size());
  for (int k = 0; k < out.size; ++k) out.values[static_cast<std::size_t>(k)] = plan_(k);
}

bool NashRobotController::Begin(const ControlInput& in, Message& out) {
  t_ = in.t;
  const double hint = err_.hint;
  const double sigma_ref = TrajectoryProgress(task_.reference, task_.reference_sigma0, in.t);
  err_ = task_.trajectory ? TrajectoryError(in.belief, task_.path, sigma_ref, hint)
                          : PathFollowingError(in.belief, task_.path, hint);
  // The model over the horizon about the reference ahead of the virtual vehicle (a no-op on the circles).
  const double T = problem_->params().T;
  const double at = task_.trajectory ? sigma_ref : err_.sigma;
  ReferenceSchedule(task_.path, task_.reference, at, in.t, T, steps_);
  problem_->Relinearize(task_.id, steps_, Gains(task_.path, task_.reference, at, in.t, T));
  // Input limits: the acceleration rows of step 0 start from the last command (as DmpcController does).
  if (have_last_) problem_->SetPreviousCommand(task_.id, last_command_);
  Pack(out);  // S1/S2: s_i(k) and the warm start u~_i^0(k) = u~_i*(k-1)
  return true;
}

RoundOutput NashRobotController::Round(int r, std::span<const Heard> heard, Message& out) {
  const auto ids = local_.neighbours();
  const double T = problem_->params().T;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const auto e = static_cast<std::size_t>(heard_index_[k]);
    const Heard& h = heard[e];
    if (h.heard) {
      nbr_[k] = {ids[k], h.msg->scalar, std::span<const double>(h.msg->values.data(), static_cast<std::size_t>(h.msg->size))};
      // Its coupling row at its place (a no-op on the circles, where it never changes).
      problem_->SetNeighbourGains(task_.id, static_cast<int>(k), Gains(task_.edges[e].path_j, task_.reference, h.msg->scalar, t_, T));
    } else {
      // Never heard: place j where the edge is satisfied, so it pulls neither way.
      nbr_[k] = {ids[k], err_.sigma - local_.terms()[k].s_ref, neutral_u_};
    }
  }
  last_solve_ = local_.Solve(err_.x, err_.sigma, nbr_, next_);
  if (last_solve_.constrained && last_solve_.status != QpStatus::kSolved) ++solves_not_solved_;
  if (last_solve_.relaxed) ++solves_relaxed_;
  RoundOutput o;
  o.change = (next_ - plan_).norm();
  o.converged = o.change <= problem_->params().eps;
  plan_.swap(next_);
  Pack(out);
  return o;
}

Command NashRobotController::Decide() {
  Command c;
  c.twist = CommandFromInput(plan_.head<2>(), err_.x(2), local_.step_reference(0));
  last_command_ = c.twist;
  have_last_ = true;
  if (last_solve_.constrained && last_solve_.active > 0) ++steps_active_;
  return c;
}

Figures NashRobotController::Report() const {
  if (!local_.constrained()) return {};
  // Steps of this robot: the team's figure is the most any robot had (summed, it counted robot-steps).
  return {{"constrained_steps_active", static_cast<double>(steps_active_), Aggregate::kMax},
          {"qp_not_solved", static_cast<double>(solves_not_solved_)},
          {"qp_relaxed", static_cast<double>(solves_relaxed_)}};
}

std::vector<std::unique_ptr<RobotController>> MakeNashTeam(std::shared_ptr<DmpcProblem> problem,
                                                           const std::vector<RobotTask>& tasks) {
  std::vector<std::unique_ptr<RobotController>> team;
  for (const RobotTask& t : tasks) team.push_back(std::make_unique<NashRobotController>(problem, t));
  return team;
}

}  // namespace formsim::control

namespace formsim::control {

// Relative gaps are taken against max(central cost, this floor), so that a formation at rest (both costs
// ~0) does not divide by zero [cost units].
constexpr double kGapCostFloor = 1e-12;

NashGapMonitor::NashGapMonitor(std::shared_ptr<const DmpcProblem> problem, std::span<const std::unique_ptr<RobotController>> team)
    : problem_(std::move(problem)), central_(*problem_) {
  for (const auto& c : team) {
    const auto* n = dynamic_cast<const NashRobotController*>(c.get());
    FORMSIM_ASSERT(n != nullptr, "NashGapMonitor: the team must be NashRobotControllers");
    team_.push_back(n);
  }
  x_.resize(team_.size());
  s_.resize(team_.size());
  U_ = Eigen::VectorXd::Zero(problem_->size());
  U_central_ = Eigen::VectorXd::Zero(problem_->size());
}

void NashGapMonitor::AfterStep() {
  const int nu = problem_->nu();
  for (std::size_t i = 0; i < team_.size(); ++i) {
    x_[i] = team_[i]->error().x;
    s_[i] = team_[i]->error().sigma;
    U_.segment(static_cast<Eigen::Index>(i) * nu, nu) = team_[i]->plan();
  }
  const double nash = problem_->TotalCost(x_, s_, U_);
  const CentralSolveInfo info = central_.Solve(x_, s_, U_central_);
  steps_too_large_ += info.too_large;
  const double central = problem_->TotalCost(x_, s_, U_central_);
  const double rel = (nash - central) / std::max(central, kGapCostFloor);
  ++steps_;
  rel_sum_ += rel;
  rel_max_ = std::max(rel_max_, rel);
  nash_sum_ += nash;
  central_sum_ += central;
}

Figures NashGapMonitor::Report() const {
  const double n = steps_ ? static_cast<double>(steps_) : 1.0;
  Figures f{{"nash_gap_rel_mean", rel_sum_ / n}, {"nash_gap_rel_max", rel_max_},
            {"nash_cost_mean", nash_sum_ / n}, {"central_cost_mean", central_sum_ / n}};
  if (central_.constrained())
    f.push_back({"nash_gap_constrained_steps", static_cast<double>(steps_ - steps_too_large_)});
  return f;
}

}  // namespace formsim::control
