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
  aged_u_.assign(ids.size(), {});
  heard_index_.clear();
  for (RobotId j : ids) {
    const auto it = std::find_if(task_.edges.begin(), task_.edges.end(), [j](const EdgeTask& e) { return e.j == j; });
    FORMSIM_ASSERT(it != task_.edges.end(), "NashRobotController: a coupling neighbour is not a task edge");
    heard_index_.push_back(static_cast<int>(it - task_.edges.begin()));
  }
  if (local_.keep_out()) {
    radius_ = task_.footprint.vertices.empty() ? 0.0 : geom::BoundingRadius(task_.footprint, {0.0, 0.0});
    vv_.resize(steps_.size());
    xbar_.resize(static_cast<Eigen::Index>(3 * steps_.size()));
    ko_rows_.reserve(steps_.size() * static_cast<std::size_t>(problem_->params().keep_out.max_per_step));
  }
}

// The rows of this step about the trajectory the previous plan (the warm start) predicts from the current error
// state, with the virtual vehicle advanced along the path by the reference's motion over each step (the
// frame the model's error states are relative to).
void NashRobotController::BuildKeepOut() {
  const Prediction& pr = local_.prediction();
  xbar_.noalias() = pr.A_tilde * err_.x;
  xbar_.noalias() += pr.B_tilde * plan_;
  const double T = problem_->params().T;
  const double at = task_.trajectory ? TrajectoryProgress(task_.reference, task_.reference_sigma0, t_) : err_.sigma;
  const double d0 = task_.reference.DistanceAt(t_);
  for (std::size_t k = 0; k < vv_.size(); ++k) {
    const path::Frame f = task_.path.At(at + (task_.reference.DistanceAt(t_ + static_cast<double>(k + 1) * T) - d0));
    vv_[k] = {f.x, f.y, f.heading};
  }
  BuildKeepOutRows(problem_->params().keep_out, xbar_, vv_, task_.obstacles, radius_, ko_rows_);
  problem_->SetKeepOut(task_.id, ko_rows_);
  if (!ko_rows_.empty()) ++ko_steps_near_;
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
  step_ = in.step;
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
  if (local_.keep_out()) BuildKeepOut();
  Pack(out);  // S1/S2: s_i(k) and the warm start u~_i^0(k) = u~_i*(k-1)
  return true;
}

RoundOutput NashRobotController::Round(int r, std::span<const Heard> heard, Message& out) {
  const auto ids = local_.neighbours();
  const double T = problem_->params().T;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const auto e = static_cast<std::size_t>(heard_index_[k]);
    const Heard& h = heard[e];
    // How many control steps old the message is: 0 for one of this step (fresh, or an earlier round's
    // kept after a loss); more when the radio lost every newer one or the neighbour fell silent.
    const std::int64_t age = h.heard ? std::max<std::int64_t>(0, step_ - h.step) : 0;
    if (h.heard && age <= problem_->params().P) {
      const std::span<const double> u(h.msg->values.data(), static_cast<std::size_t>(h.msg->size));
      double sigma = h.msg->scalar;
      if (age == 0) {
        nbr_[k] = {ids[k], sigma, u};
      } else {
        // An older plan, as the neighbour would carry it out: its progress advanced with the formation's
        // reference since it was sent, its planned inputs shifted by `age` steps (past its control horizon it
        // keeps to the reference: u~ = 0).
        const double sent = t_ - static_cast<double>(age) * task_.period;
        sigma += TrajectoryProgress(task_.reference, 0.0, t_) - TrajectoryProgress(task_.reference, 0.0, sent);
        std::vector<double>& shifted = aged_u_[k];
        shifted.assign(u.size(), 0.0);
        const std::size_t skip = std::min(u.size(), 2 * static_cast<std::size_t>(age));
        std::copy(u.begin() + static_cast<std::ptrdiff_t>(skip), u.end(), shifted.begin());
        nbr_[k] = {ids[k], sigma, shifted};
        ++neighbour_steps_aged_;
      }
      // Its coupling row at its place (a no-op on the circles, where it never changes).
      problem_->SetNeighbourGains(task_.id, static_cast<int>(k), Gains(task_.edges[e].path_j, task_.reference, sigma, t_, T));
    } else {
      // Never heard, or nothing newer than the prediction horizon: place j where the edge is satisfied, so it
      // pulls neither way (a neighbour whose radio stays silent does not drag the robot to its last place).
      nbr_[k] = {ids[k], err_.sigma - local_.terms()[k].s_ref, neutral_u_};
      if (h.heard) ++neighbour_steps_lost_;
    }
  }
  last_solve_ = local_.Solve(err_.x, err_.sigma, nbr_, next_);
  if (last_solve_.constrained && last_solve_.status != QpStatus::kSolved) ++solves_not_solved_;
  if (last_solve_.relaxed) ++solves_relaxed_;
  if (last_solve_.keep_out_rows > 0 && (last_solve_.iterations > 0 || last_solve_.keep_out_dropped)) {
    ++ko_qp_solves_;
    ko_qp_iterations_ += last_solve_.iterations;
  }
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
  if (last_solve_.keep_out_active > 0) ++ko_steps_active_;
  if (last_solve_.slack > kKeepOutSoftenedM) ++ko_steps_softened_;
  if (last_solve_.keep_out_dropped) ++ko_steps_dropped_;
  ko_slack_max_ = std::max(ko_slack_max_, last_solve_.slack);
  return c;
}

Figures NashRobotController::Report() const {
  Figures f;
  // Steps of this robot: the team's figure is the most any robot had (summed, it counted robot-steps).
  if (local_.constrained())
    f = {{"constrained_steps_active", static_cast<double>(steps_active_), Aggregate::kMax},
         {"qp_not_solved", static_cast<double>(solves_not_solved_)},
         {"qp_relaxed", static_cast<double>(solves_relaxed_)}};
  if (local_.keep_out()) {
    // Robot-steps (summed over the team), the worst slack, and the keep-out QP's work over every round.
    f.push_back({"keep_out_steps_near", ko_steps_near_});
    f.push_back({"keep_out_steps_active", ko_steps_active_});
    f.push_back({"keep_out_steps_softened", ko_steps_softened_});
    f.push_back({"keep_out_steps_dropped", ko_steps_dropped_});
    f.push_back({"keep_out_slack_max_m", ko_slack_max_, Aggregate::kMax});
    f.push_back({"keep_out_qp_solves", ko_qp_solves_});
    f.push_back({"keep_out_qp_iterations", ko_qp_iterations_});
  }
  // Only in runs where a neighbour's newest message was ever from an earlier control step (lossy or silent radios).
  if (neighbour_steps_aged_ > 0 || neighbour_steps_lost_ > 0) {
    f.push_back({"neighbour_rounds_aged", static_cast<double>(neighbour_steps_aged_)});
    f.push_back({"neighbour_rounds_uncoupled", static_cast<double>(neighbour_steps_lost_)});
  }
  return f;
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
