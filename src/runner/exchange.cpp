#include "formsim/runner/exchange.hpp"

#include <algorithm>
#include <chrono>

#include "formsim/core/diagnostics.hpp"
#include "formsim/runner/controller_guard.hpp"
#include "formsim/runner/parallel.hpp"

namespace formsim::runner {

static_assert(control::kMaxMessageValues == comms::kMaxPlan, "a controller message must fit a radio message");

Exchange::Exchange(std::span<const std::unique_ptr<control::RobotController>> team,
                   const std::vector<control::RobotTask>& tasks, Tick period_ticks, std::optional<RadioSettings> radio,
                   const Parallel* parallel)
    : team_(team), parallel_(parallel), period_ticks_(period_ticks) {
  const std::size_t n = team.size();
  FORMSIM_ASSERT(tasks.size() == n, "Exchange: one task per controller");
  faults_.resize(n);
  for (std::size_t i = 0; i < n; ++i)  // the contract: at least one round (a refusal ends the run before step 0)
    max_rounds_ = std::max(max_rounds_, GuardedMaxRounds(i));
  Faulted();
  for (const auto& t : tasks) {
    std::vector<RobotId> ids;
    for (const auto& e : t.edges) ids.push_back(e.j);
    nbr_ids_.push_back(std::move(ids));
  }
  if (radio) {
    net_.emplace(static_cast<int>(n), radio->link, radio->seed, radio->dt);
    deadline_ticks_ = radio->deadline_ticks;
    for (std::size_t i = 0; i < n; ++i) mail_.emplace_back(static_cast<RobotId>(i), nbr_ids_[i]);
  }
  MakeSchedule();
  silent_.assign(n, 0);
  sent_.resize(n);
  next_.resize(n);
  sends_.assign(n, false);
  outs_.resize(n);
  begun_.assign(n, 0);
  sent_round_.assign(n, -1);
  sent_step_.assign(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    heard_.emplace_back(nbr_ids_[i].size());
    heard_msgs_.emplace_back(nbr_ids_[i].size());
  }
}

bool Exchange::Faulted() {
  if (fault_) return true;
  for (auto& f : faults_)  // the lowest-numbered robot's, whatever the threads did
    if (f) {
      fault_ = std::move(f);
      return true;
    }
  return false;
}

int Exchange::GuardedMaxRounds(std::size_t i) {
  int rounds = 1;
  GuardCall(faults_[i], i, std::max<std::int64_t>(step_, 0), now_, "MaxRounds", 0, [&]() -> std::optional<std::string> {
    const int r = team_[i]->MaxRounds();
    if (r < 1) return "it returned " + std::to_string(r) + "; a controller runs at least 1 round per step";
    rounds = r;
    return std::nullopt;
  });
  return rounds;
}

void Exchange::MakeSchedule() {
  schedule_ = net_ ? comms::MakeRoundSchedule(period_ticks_, net_->MaxLatencyTicks(), max_rounds_,
                                              std::min(deadline_ticks_, period_ticks_ - 1))
                   : comms::MakeRoundSchedule(period_ticks_, 0, max_rounds_, 0);
  schedule_dirty_ = false;
}

bool Exchange::SetTasks(const std::vector<control::RobotTask>& tasks) {
  FORMSIM_ASSERT(tasks.size() == team_.size() && round_ == 0, "Exchange::SetTasks: one task per robot, between steps");
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    nbr_ids_[i].clear();
    for (const auto& e : tasks[i].edges) nbr_ids_[i].push_back(e.j);
    heard_[i].assign(nbr_ids_[i].size(), control::Heard{});
    heard_msgs_[i].assign(nbr_ids_[i].size(), control::Message{});
    if (net_) mail_[i].SetNeighbours(nbr_ids_[i]);
  }
  int rounds = 1;  // a controller made anew for its task may want other rounds
  for (std::size_t i = 0; i < team_.size(); ++i) rounds = std::max(rounds, GuardedMaxRounds(i));
  if (Faulted()) return false;
  if (rounds != max_rounds_) {
    max_rounds_ = rounds;
    schedule_dirty_ = true;
  }
  return true;
}

void Exchange::SetSilent(std::size_t i) { silent_[i] = 1; }

void Exchange::SetLinks(RobotId a, RobotId b, bool up) {
  if (net_) net_->SetLinksUp(a, b, up);
}

void Exchange::ChangeLinks(std::optional<double> loss, std::optional<double> latency) {
  if (!net_) return;
  if (loss) net_->SetLoss(*loss);
  if (latency) {
    net_->SetLatency(*latency);
    schedule_dirty_ = true;
  }
}

void Exchange::Send(Tick tick, int round, bool last, std::span<const Pose2> positions) {
  for (std::size_t i = 0; i < team_.size(); ++i) {
    if (!sends_[i]) continue;
    sent_round_[i] = round;
    sent_step_[i] = step_;
    if (!net_) continue;  // in process: sent_ is what the neighbours hear next round
    const control::Message& c = sent_[i];
    comms::PlanMessage m;
    m.sender = static_cast<RobotId>(i);
    m.s = c.scalar;
    m.plan_size = c.size;
    std::copy_n(c.values.begin(), c.size, m.plan.begin());
    m.step = step_;
    m.round = round;
    m.last_of_step = last;
    net_->Broadcast(tick, nbr_ids_[i], m, positions);
  }
}

void Exchange::GatherIdeal(std::size_t i) {
  const auto& ids = nbr_ids_[i];
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const auto j = static_cast<std::size_t>(ids[k]);
    const bool heard = sent_round_[j] >= 0;
    heard_[i][k] = {ids[k], heard, heard && !silent_[j] && sent_round_[j] == round_ - 1, silent_[j] ? sent_step_[j] : step_,
                    static_cast<int>(sent_round_[j]), heard ? &sent_[j] : nullptr};
  }
}

void Exchange::GatherRadio(std::size_t i) {
  comms::Mailbox& mb = mail_[i];
  mb.Collect(*net_, step_, round_);
  const auto& ids = nbr_ids_[i];
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const comms::HeardPlan& h = mb.Heard(ids[k]);
    control::Message& copy = heard_msgs_[i][k];
    if (h.heard) {
      copy.scalar = h.msg.s;
      copy.size = h.msg.plan_size;
      std::copy_n(h.msg.plan.begin(), h.msg.plan_size, copy.values.begin());
    }
    heard_[i][k] = {ids[k], h.heard, h.heard && mb.Fresh(ids[k], step_, round_), h.msg.step, h.msg.round,
                    h.heard ? &copy : nullptr};
  }
}

void Exchange::ForEachRobot(const std::function<void(std::size_t)>& f, double& work_s) const {
  const auto t0 = std::chrono::steady_clock::now();
  if (!parallel_ || parallel_->threads() == 1 || work_s < kMinParallelWorkS) {
    for (std::size_t i = 0; i < team_.size(); ++i) f(i);
  } else {
    parallel_->For(team_.size(), [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) f(i);
    });
  }
  work_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void Exchange::Round(Tick tick, std::span<const Pose2> positions) {
  if (net_) {
    net_->Deliver(tick);
    for (std::size_t i = 0; i < team_.size(); ++i) GatherRadio(i);  // the mailboxes update the shared network
  }
  ForEachRobot([&](std::size_t i) {  // each robot reads what it heard and writes only its own slots
    if (!net_) GatherIdeal(i);
    if (silent_[i]) {
      outs_[i] = control::RoundOutput{true, 0.0, false};
      return;
    }
    GuardCall(faults_[i], i, step_, now_, "Round", round_, [&] {
      outs_[i] = team_[i]->Round(round_, heard_[i], next_[i]);
      return outs_[i].send ? CheckMessage(next_[i]) : std::nullopt;
    });
  }, round_s_);
  if (Faulted()) return;
  double change = 0.0;
  bool converged = true;
  for (std::size_t i = 0; i < team_.size(); ++i) {
    sends_[i] = outs_[i].send;
    change = std::max(change, outs_[i].change);
    converged = converged && outs_[i].converged;
  }
  for (std::size_t i = 0; i < team_.size(); ++i)
    if (sends_[i]) std::swap(sent_[i], next_[i]);
  last_ = {round_, converged, change};
  const bool last = converged || round_ >= schedule_.rounds;
  Send(tick, round_, last, positions);
  round_ = last ? 0 : round_ + 1;
}

bool Exchange::Advance(Tick tick, std::span<const control::ControlInput> inputs, std::span<const Pose2> positions,
                       std::span<control::Command> commands) {
  if (fault_) return false;
  now_ = inputs.empty() ? 0.0 : inputs.front().t;
  if (tick % period_ticks_ == 0) {
    if (schedule_dirty_) MakeSchedule();
    ++step_;
    step_start_ = tick;
    ForEachRobot([&](std::size_t i) {
      begun_[i] = 0;
      if (silent_[i]) return;  // a robot whose radio an event silenced sends nothing
      // Into the scratch slot: a message Begin wrote but does not send must not replace the one its
      // neighbours still hold (in process they read sent_; found by fuzz_exchange).
      // It starts from the last message sent, as Begin always has (a controller may write only some fields).
      next_[i] = sent_[i];
      GuardCall(faults_[i], i, step_, now_, "Begin", 0, [&] {
        begun_[i] = team_[i]->Begin(inputs[i], next_[i]);
        return begun_[i] ? CheckMessage(next_[i]) : std::nullopt;
      });
    }, begin_s_);
    if (Faulted()) return false;
    for (std::size_t i = 0; i < team_.size(); ++i)
      if (begun_[i]) std::swap(sent_[i], next_[i]);
    for (std::size_t i = 0; i < team_.size(); ++i) sends_[i] = begun_[i] != 0;
    Send(tick, 0, false, positions);
    round_ = 1;
  }
  bool finished = false;
  // Without latency every round runs now; otherwise the round whose offset is due.
  while (round_ > 0 && tick - step_start_ == schedule_.RoundOffset(round_)) {
    Round(tick, positions);
    if (fault_) return false;
    if (round_ == 0) finished = true;
  }
  if (!finished) return false;
  ForEachRobot([&](std::size_t i) {
    if (silent_[i]) return;
    GuardCall(faults_[i], i, step_, now_, "Decide", 0, [&] {
      commands[i] = team_[i]->Decide();
      return CheckCommand(commands[i]);
    });
  }, decide_s_);
  return !Faulted();
}

}  // namespace formsim::runner
