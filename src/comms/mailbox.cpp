#include "formsim/comms/mailbox.hpp"

#include <algorithm>
#include <string>

#include "formsim/core/diagnostics.hpp"

namespace formsim::comms {

namespace {
// (a_step, a_round) < (b_step, b_round), lexicographic.
bool Before(std::int64_t as, int ar, std::int64_t bs, int br) { return as < bs || (as == bs && ar < br); }
}  // namespace

int RoundSchedule::RoundAt(Tick offset) const {
  if (hop_ticks == 0) return offset == 0 ? 1 : 0;  // all rounds at offset 0; the caller loops over them
  if (offset < 0 || offset % hop_ticks != 0) return 0;
  const Tick p = offset / hop_ticks + 1;
  return p <= rounds ? static_cast<int>(p) : 0;
}

RoundSchedule MakeRoundSchedule(Tick period_ticks, Tick hop_ticks, int max_rounds, Tick budget_ticks) {
  Diagnostics d;
  if (period_ticks < 1) d.Error({"", 0, 0, "control.period"}, "must be at least one physics tick");
  if (hop_ticks < 0) d.Error({"", 0, 0, "comms.latency"}, "must be >= 0 ticks");
  if (max_rounds < 1) d.Error({"", 0, 0, "control.max_iter"}, "must be >= 1");
  if (budget_ticks < 0 || budget_ticks >= period_ticks)
    d.Error({"", 0, 0, "comms.decision_budget"}, "must lie in [0, period) ticks");
  d.ThrowIfErrors();
  RoundSchedule s;
  s.period_ticks = period_ticks;
  s.hop_ticks = hop_ticks;
  if (hop_ticks == 0) {
    s.rounds = max_rounds;
  } else {
    const Tick fit = budget_ticks / hop_ticks + 1;
    s.rounds = static_cast<int>(std::min<Tick>(max_rounds, fit));
  }
  s.apply_offset = static_cast<Tick>(s.rounds - 1) * hop_ticks;
  s.next_period_fresh = static_cast<Tick>(s.rounds) * hop_ticks <= period_ticks;
  return s;
}

Mailbox::Mailbox(RobotId self, std::span<const RobotId> neighbours)
    : self_(self), neighbours_(neighbours.begin(), neighbours.end()), heard_(neighbours.size()) {
  for (RobotId j : neighbours_) FORMSIM_ASSERT(j != self, "a robot is not its own neighbour");
}

void Mailbox::SetNeighbours(std::span<const RobotId> neighbours) {
  std::vector<HeardPlan> heard(neighbours.size());
  for (std::size_t k = 0; k < neighbours.size(); ++k) {
    FORMSIM_ASSERT(neighbours[k] != self_, "a robot is not its own neighbour");
    if (const int old = Index(neighbours[k]); old >= 0) heard[k] = heard_[static_cast<std::size_t>(old)];
  }
  neighbours_.assign(neighbours.begin(), neighbours.end());
  heard_ = std::move(heard);
}

int Mailbox::Index(RobotId j) const {
  for (std::size_t k = 0; k < neighbours_.size(); ++k)
    if (neighbours_[k] == j) return static_cast<int>(k);
  return -1;
}

void Mailbox::MeantFor(const PlanMessage& m, std::int64_t& step, int& round) {
  if (m.last_of_step) {
    step = m.step + 1;
    round = 1;
  } else {
    step = m.step;
    round = m.round + 1;
  }
}

int Mailbox::Collect(Network& net, std::int64_t step, int round) {
  const auto inbox = net.Inbox(self_);
  for (const PlanMessage& m : inbox) {
    const int k = Index(m.sender);
    if (k < 0) {
      ++foreign_;
      continue;
    }
    HeardPlan& h = heard_[static_cast<std::size_t>(k)];
    ++h.messages;
    std::int64_t ms;
    int mr;
    MeantFor(m, ms, mr);
    if (Before(ms, mr, step, round)) {
      ++h.late;
      net.ReportLate(m.sender, self_);
    }
    if (!h.heard || Before(h.msg.step, h.msg.round, m.step, m.round)) {
      h.msg = m;
      h.heard = true;
    }
  }
  const int n = static_cast<int>(inbox.size());
  net.ClearInbox(self_);
  return n;
}

const HeardPlan& Mailbox::Heard(RobotId j) const {
  const int k = Index(j);
  FORMSIM_ASSERT(k >= 0, "robot " + std::to_string(j) + " is not a neighbour of " + std::to_string(self_));
  return heard_[static_cast<std::size_t>(k)];
}

bool Mailbox::Fresh(RobotId j, std::int64_t step, int round) const {
  const HeardPlan& h = Heard(j);
  if (!h.heard) return false;
  std::int64_t ms;
  int mr;
  MeantFor(h.msg, ms, mr);
  return ms == step && mr == round;
}

int Mailbox::CountFresh(std::int64_t step, int round) const {
  int c = 0;
  for (RobotId j : neighbours_) c += Fresh(j, step, round) ? 1 : 0;
  return c;
}

}  // namespace formsim::comms
