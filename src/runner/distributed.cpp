#include "formsim/runner/distributed.hpp"

#include <algorithm>

namespace formsim::runner {

DistributedNash::DistributedNash(const control::DmpcProblem& problem, std::vector<control::CirclePath> paths,
                                 const comms::LinkDef& link, std::uint64_t seed, double dt, Tick period_ticks,
                                 Tick deadline_ticks, std::span<const Pose2> initial)
    : problem_(problem), paths_(std::move(paths)), net_(problem.N(), link, seed, dt), period_ticks_(period_ticks) {
  const int n = problem.N();
  const int nu = problem.nu();
  schedule_ = comms::MakeRoundSchedule(period_ticks, net_.MaxLatencyTicks(), problem.params().max_iter,
                                       std::min(deadline_ticks, period_ticks - 1));
  for (int i = 0; i < n; ++i) {
    const auto& lp = problem.local(i);
    mail_.emplace_back(i, lp.neighbours());
    control::ErrorState e;
    e.polar_angle = control::PolarAngle(initial[static_cast<std::size_t>(i)], paths_[static_cast<std::size_t>(i)]);
    err_.push_back(e);
    plan_.push_back(Eigen::VectorXd::Zero(nu));
    next_.push_back(Eigen::VectorXd::Zero(nu));
    nbr_.emplace_back(lp.neighbours().size());
    neutral_u_.emplace_back(static_cast<std::size_t>(nu), 0.0);
  }
  x_.resize(static_cast<std::size_t>(n));
  s_.resize(static_cast<std::size_t>(n));
}

void DistributedNash::Send(Tick tick, int round, bool last, std::span<const Pose2> truth) {
  for (int i = 0; i < problem_.N(); ++i) {
    comms::PlanMessage m;
    m.sender = i;
    m.s = s_[static_cast<std::size_t>(i)];
    m.plan_size = problem_.nu();
    const Eigen::VectorXd& u = plan_[static_cast<std::size_t>(i)];
    for (int k = 0; k < m.plan_size; ++k) m.plan[static_cast<std::size_t>(k)] = u(k);
    m.step = step_;
    m.round = round;
    m.last_of_step = last;
    net_.Broadcast(tick, problem_.local(i).neighbours(), m, truth);
  }
}

void DistributedNash::Round(Tick tick, std::span<const Pose2> truth) {
  const int n = problem_.N();
  net_.Deliver(tick);
  double change = 0.0;
  for (int i = 0; i < n; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    const auto& lp = problem_.local(i);
    comms::Mailbox& mb = mail_[ii];
    mb.Collect(net_, step_, round_);
    const auto ids = lp.neighbours();
    for (std::size_t k = 0; k < ids.size(); ++k) {
      const comms::HeardPlan& h = mb.Heard(ids[k]);
      if (h.heard) {
        nbr_[ii][k] = {ids[k], h.msg.s, std::span<const double>(h.msg.plan.data(), static_cast<std::size_t>(h.msg.plan_size))};
      } else {
        // Never heard: place j where the edge is satisfied, so it pulls neither way.
        const auto& term = lp.terms()[k];
        nbr_[ii][k] = {ids[k], (lp.scale() * s_[ii] - term.s_ref) / term.scale_j, neutral_u_[ii]};
      }
    }
    lp.Solve(x_[ii], s_[ii], nbr_[ii], next_[ii]);
    change = std::max(change, (next_[ii] - plan_[ii]).norm());
  }
  for (int i = 0; i < n; ++i) plan_[static_cast<std::size_t>(i)].swap(next_[static_cast<std::size_t>(i)]);
  last_.iterations = round_;
  last_.last_change = change;
  const bool converged = change <= problem_.params().eps;
  const bool out_of_rounds = round_ >= schedule_.rounds;
  last_.status = converged ? control::NashStatus::kConverged : control::NashStatus::kMaxIter;
  Send(tick, round_, converged || out_of_rounds, truth);
  round_ = converged || out_of_rounds ? 0 : round_ + 1;
}

bool DistributedNash::Tick_(Tick tick, std::span<const Pose2> belief, std::span<const Pose2> truth,
                            std::span<Twist2> commands) {
  const int n = problem_.N();
  if (tick % period_ticks_ == 0) {
    ++step_;
    step_start_ = tick;
    for (int i = 0; i < n; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      err_[ii] = control::PathFollowingError(belief[ii], paths_[ii], err_[ii].polar_angle);
      x_[ii] = err_[ii].x;
      s_[ii] = err_[ii].s;
    }
    Send(tick, 0, false, truth);  // S1/S2: s_i(k) and the warm start u_i^0(k) = u_i*(k-1)
    round_ = 1;
  }
  bool finished = false;
  // With hop 0 every round runs now; otherwise the round whose offset is due.
  while (round_ > 0 && tick - step_start_ == schedule_.RoundOffset(round_)) {
    Round(tick, truth);
    if (round_ == 0) finished = true;
  }
  if (finished) {
    for (int i = 0; i < n; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      commands[ii] = control::CommandFromInput(plan_[ii].head<2>(), x_[ii](2), paths_[ii]);
    }
  }
  return finished;
}

}  // namespace formsim::runner
