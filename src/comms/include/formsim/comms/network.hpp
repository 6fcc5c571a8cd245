// Simulated wireless links between robots, in simulation time on the integer tick. No threads, no sleeps.
//
// What travels: PlanMessage, what Algorithm 1 needs from a neighbour: sender id, its arc position s_i [m],
// its current plan u~_i (up to kMaxPlan doubles, 2M used), the control step and Nash round it was computed
// in, and the send time.
//
// Timing model (one directed link i -> j, physics step dt):
//   * A message sent at tick k over a link of latency L [s] is delivered at the first tick >= k + L/dt,
//     i.e. tick k + ceil(L/dt) (latency 0 = delivered on the same tick k, at the next Deliver(k) call).
//   * Deliver(now) may be called several times within one tick: every call moves all queued messages
//     whose delivery tick is <= now into their receivers' inboxes. This is how several Nash rounds run
//     inside one tick over ideal links: send -> Deliver(k) -> read -> send -> Deliver(k) -> ...
//   * Loss: each message draws one Bernoulli(loss) from the link's own stream
//     RngStream(seed, "<streams>/<i>-><j>") ("link" for the controllers' radio, "beacon" for the safety
//     layer's beacons: two networks on one seed draw independent losses), always (also when out of range), so geometry never shifts the
//     loss sequence. Range: a message whose sender-receiver distance at send time exceeds the link's range
//     is dropped (counted as dropped_range; range drop wins over loss in the counters).
//   * Per link FIFO: latency is constant per link, so delivery order = send order. Inboxes are filled in
//     sender-id order, then send order: deterministic.
//   * A link that is down (world events: link_down) loses every message sent over it (dropped_down; the loss
//     draw is still made). Events may also change every link's loss and latency mid-run: a message keeps
//     the delivery tick it was given when sent, and a link stays FIFO (a message never overtakes an earlier one).
//   * "Late" is the receiver's verdict (the network cannot know the consumer's deadline): ReportLate(i, j)
//     counts a delivered message that arrived after the round it was meant for (Mailbox does this).
// See docs/comms.md for running the Nash rounds of Algorithm 1 within a control period.
#pragma once
#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "formsim/core/clock.hpp"
#include "formsim/core/rng.hpp"
#include "formsim/core/types.hpp"

namespace formsim::comms {

inline constexpr int kMaxPlan = 16;  // capacity of a plan in doubles (2M for M <= 8)

struct PlanMessage {
  RobotId sender = -1;
  double s = 0.0;                       // sender's arc position s_i [m]
  std::array<double, kMaxPlan> plan{};  // u~_i, plan_size entries used
  int plan_size = 0;
  std::int64_t step = 0;                // control step (period index) the plan belongs to
  int round = 0;                        // Nash round p (1-based) the plan was computed in
  bool last_of_step = false;            // true: the sender's last round of this step (its command)
  Tick sent_tick = 0;                   // set by Network::Send
  double timestamp = 0.0;               // send time [s], set by Network::Send
  Tick delivered_tick = 0;              // set on delivery
};

struct LinkDef {
  double latency = 0.0;                                    // [s], >= 0
  double loss = 0.0;                                       // drop probability per message [-], in [0, 1]
  double range = std::numeric_limits<double>::infinity();  // [m]; farther receivers do not hear it
};

struct LinkCounters {
  long long sent = 0;           // Send calls on the link
  long long delivered = 0;      // put into the receiver's inbox
  long long dropped_loss = 0;   // lost by the loss draw
  long long dropped_range = 0;  // receiver out of range at send time
  long long late = 0;           // delivered but reported too late by the receiver
  long long dropped_down = 0;   // sent while the link was down (events)
  long long in_flight() const { return sent - delivered - dropped_loss - dropped_range - dropped_down; }
};

enum class SendOutcome { kQueued, kDroppedLoss, kDroppedRange, kDroppedDown };

class Network {
 public:
  // n robots, every directed link i != j with `default_link`; dt the physics step [s]; `streams` names the
  // links' loss streams (RngStream(master_seed, streams + "/i->j")). Throws InputError for a bad LinkDef.
  // Allocates.
  Network(int n_robots, const LinkDef& default_link, std::uint64_t master_seed, double dt, std::string_view streams = "link");

  // Overrides one directed link (setup only, before the first Send).
  void SetLink(RobotId from, RobotId to, const LinkDef& def);
  const LinkDef& Link(RobotId from, RobotId to) const;
  // World events, any time: one directed link goes down (every message over it is lost) or up again; every
  // link's loss [0, 1] or latency [s] changes from now on.
  void SetLinkUp(RobotId from, RobotId to, bool up);
  // The links between robots a and b in both directions (b = -1: every link of a) go down or up.
  void SetLinksUp(RobotId a, RobotId b, bool up);
  bool LinkUp(RobotId from, RobotId to) const { return Ch(from, to).up; }
  void SetLoss(double loss);
  void SetLatency(double latency);
  Tick LatencyTicks(RobotId from, RobotId to) const;  // ceil(latency / dt)
  // Largest latency in ticks over all links (for the round schedule).
  Tick MaxLatencyTicks() const;

  // Sends `msg` (sender = msg.sender) to `to` at tick `now`; `distance` is the sender-receiver distance at
  // send time [m] (ground truth: radio physics, not a robot's belief). Stamps sent_tick and timestamp.
  SendOutcome Send(Tick now, RobotId to, PlanMessage msg, double distance);
  // Sends to each of `to`, with distances from the true positions `positions` (indexed by robot id).
  void Broadcast(Tick now, std::span<const RobotId> to, const PlanMessage& msg, std::span<const Pose2> positions);

  // Moves every queued message due at or before `now` into its receiver's inbox.
  void Deliver(Tick now);
  // Messages delivered to `robot` and not yet taken (in delivery order).
  std::span<const PlanMessage> Inbox(RobotId robot) const;
  void ClearInbox(RobotId robot);

  // The receiver's verdict that a delivered message from `from` came too late for its round.
  void ReportLate(RobotId from, RobotId to);

  const LinkCounters& Counters(RobotId from, RobotId to) const;
  LinkCounters Totals() const;
  int size() const { return n_; }
  double dt() const { return clock_.dt; }

 private:
  struct Queued {
    Tick due = 0;
    PlanMessage msg;
  };
  struct Channel {
    LinkDef def;
    Tick latency_ticks = 0;
    bool up = true;
    std::vector<Queued> ring;  // FIFO ring, grows by doubling (amortised; no allocation in steady state)
    std::size_t head = 0, count = 0;
    LinkCounters counters;
  };
  Channel& Ch(RobotId from, RobotId to);
  const Channel& Ch(RobotId from, RobotId to) const;
  Tick TicksFor(double latency) const;

  int n_;
  Clock clock_;
  std::uint64_t seed_;
  std::vector<Channel> channels_;  // n * n, [from * n + to]; diagonal unused
  std::vector<RngStream> rngs_;    // n * n, one stream per directed link
  std::vector<std::vector<PlanMessage>> inbox_;
};

}  // namespace formsim::comms
