// Per-robot mailbox for the Nash rounds of Algorithm 1 over the simulated network, and the round schedule
// inside one control period. See docs/comms.md for the timing model.
//
// A robot i computing round p of control step c needs each neighbour's plan from round p - 1 of step c
// (for p = 1: the neighbour's last plan of step c - 1, its warm start). A message (c', p') is therefore
// "meant for" (c', p' + 1), or (c' + 1, 1) when it was the sender's last round of c' (last_of_step).
// Before computing (c, p) the robot calls Collect(net, c, p):
//   - it takes every delivered message from its inbox;
//   - keeps, per neighbour, the newest plan heard (lexicographic (step, round)); a lost or late message
//     therefore leaves the last plan heard from that neighbour in place (the fallback of docs/comms.md);
//   - reports a message whose meant-for round is before (c, p) as late (Network::ReportLate).
// Fresh(j, c, p) says whether neighbour j's kept plan is exactly the one meant for (c, p).
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "formsim/comms/network.hpp"

namespace formsim::comms {

// The rounds of one control period of `period_ticks` physics ticks when one message exchange takes
// `hop_ticks` ticks (Network::MaxLatencyTicks over the links used).
//   round p (1-based) is computed at offset (p - 1) * hop_ticks from the control tick k0 and its plan sent
//   then; the last round's plan is the command, applied at k0 + apply_offset = k0 + (rounds - 1) * hop_ticks
//   and held (zero-order hold) until the next command.
struct RoundSchedule {
  Tick period_ticks = 1;
  Tick hop_ticks = 0;
  int rounds = 1;                // R
  Tick apply_offset = 0;         // (R - 1) * hop_ticks
  bool next_period_fresh = true; // the last round's plans arrive by the next control tick (R * hop <= period)
  Tick RoundOffset(int round) const { return static_cast<Tick>(round - 1) * hop_ticks; }
  // Round computed at offset `offset` ticks into the period, or 0 if none.
  int RoundAt(Tick offset) const;
};

// R = max_rounds when hop_ticks == 0 (all rounds on the control tick, as the paper assumes); otherwise
// R = min(max_rounds, budget_ticks / hop_ticks + 1) with budget_ticks the latest offset at which the command
// may take effect (0 <= budget_ticks < period_ticks; 0 = one round per period, neighbours' plans from the
// previous period). Throws InputError for bad arguments.
RoundSchedule MakeRoundSchedule(Tick period_ticks, Tick hop_ticks, int max_rounds, Tick budget_ticks);

struct HeardPlan {
  bool heard = false;       // false until the first message from this neighbour
  PlanMessage msg;          // the newest plan heard
  long long messages = 0;   // messages taken from this neighbour
  long long late = 0;       // of which reported late
};

class Mailbox {
 public:
  // `neighbours`: ids robot `self` listens to (messages from others are counted as foreign and ignored).
  Mailbox(RobotId self, std::span<const RobotId> neighbours);

  // Takes robot self's inbox from `net` before computing round `round` of step `step`; returns the number of
  // messages taken. Allocation-free.
  int Collect(Network& net, std::int64_t step, int round);

  // The last plan heard from neighbour j (FORMSIM_ASSERT j is a neighbour).
  const HeardPlan& Heard(RobotId j) const;
  // Neighbour j's kept plan is the one meant for (step, round).
  bool Fresh(RobotId j, std::int64_t step, int round) const;
  // Number of neighbours with a fresh plan for (step, round).
  int CountFresh(std::int64_t step, int round) const;

  // A formation change: the robot listens to `neighbours` from now on; what it heard from those it kept stays.
  void SetNeighbours(std::span<const RobotId> neighbours);

  RobotId self() const { return self_; }
  std::span<const RobotId> neighbours() const { return {neighbours_.data(), neighbours_.size()}; }
  long long foreign() const { return foreign_; }

  // (step, round) a message is meant for (see above).
  static void MeantFor(const PlanMessage& m, std::int64_t& step, int& round);

 private:
  int Index(RobotId j) const;
  RobotId self_;
  std::vector<RobotId> neighbours_;
  std::vector<HeardPlan> heard_;
  long long foreign_ = 0;
};

}  // namespace formsim::comms
