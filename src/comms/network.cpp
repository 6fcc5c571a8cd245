#include "formsim/comms/network.hpp"

#include <algorithm>
#include <cmath>

#include "formsim/core/diagnostics.hpp"

namespace formsim::comms {

namespace {
void ValidateLink(const LinkDef& d, const std::string& key, Diagnostics& diag) {
  if (!(d.latency >= 0.0) || !std::isfinite(d.latency)) diag.Error({"", 0, 0, key + ".latency"}, "must be >= 0 [s]");
  if (!(d.loss >= 0.0 && d.loss <= 1.0)) diag.Error({"", 0, 0, key + ".loss"}, "must be in [0, 1]");
  if (!(d.range >= 0.0)) diag.Error({"", 0, 0, key + ".range"}, "must be >= 0 [m] (inf = unlimited)");
}
}  // namespace

Network::Network(int n, const LinkDef& def, std::uint64_t seed, double dt, std::string_view streams)
    : n_(n), clock_{dt}, seed_(seed) {
  Diagnostics diag;
  if (n < 1) diag.Error({"", 0, 0, "comms.robots"}, "need at least one robot");
  if (!(dt > 0.0)) diag.Error({"", 0, 0, "comms.dt"}, "must be > 0 [s]");
  ValidateLink(def, "comms.link", diag);
  diag.ThrowIfErrors();
  const std::size_t nn = static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
  channels_.resize(nn);
  rngs_.reserve(nn);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      rngs_.emplace_back(seed, std::string(streams) + "/" + std::to_string(i) + "->" + std::to_string(j));
      Channel& c = Ch(i, j);
      c.def = def;
      c.latency_ticks = TicksFor(def.latency);
      c.ring.resize(8);
    }
  inbox_.resize(static_cast<std::size_t>(n));
  for (auto& b : inbox_) b.reserve(static_cast<std::size_t>(4 * n));
}

Tick Network::TicksFor(double latency) const {
  const Tick t = static_cast<Tick>(std::ceil(latency / clock_.dt - 1e-9));
  return t < 0 ? 0 : t;
}

Network::Channel& Network::Ch(RobotId from, RobotId to) {
  FORMSIM_ASSERT(from >= 0 && from < n_ && to >= 0 && to < n_, "robot id out of range");
  return channels_[static_cast<std::size_t>(from) * static_cast<std::size_t>(n_) + static_cast<std::size_t>(to)];
}
const Network::Channel& Network::Ch(RobotId from, RobotId to) const { return const_cast<Network*>(this)->Ch(from, to); }

void Network::SetLink(RobotId from, RobotId to, const LinkDef& def) {
  Diagnostics diag;
  ValidateLink(def, "comms.links[" + std::to_string(from) + "->" + std::to_string(to) + "]", diag);
  diag.ThrowIfErrors();
  Channel& c = Ch(from, to);
  FORMSIM_ASSERT(c.counters.sent == 0, "SetLink is setup only");
  c.def = def;
  c.latency_ticks = TicksFor(def.latency);
}

const LinkDef& Network::Link(RobotId from, RobotId to) const { return Ch(from, to).def; }

void Network::SetLinkUp(RobotId from, RobotId to, bool up) { Ch(from, to).up = up; }

void Network::SetLinksUp(RobotId a, RobotId b, bool up) {
  for (RobotId j = 0; j < size(); ++j) {
    if (j == a || (b >= 0 && j != b)) continue;
    SetLinkUp(a, j, up);
    SetLinkUp(j, a, up);
  }
}

void Network::SetLoss(double loss) {
  FORMSIM_ASSERT(loss >= 0.0 && loss <= 1.0, "Network::SetLoss: a probability");
  for (Channel& c : channels_) c.def.loss = loss;
}

void Network::SetLatency(double latency) {
  FORMSIM_ASSERT(latency >= 0.0 && std::isfinite(latency), "Network::SetLatency: >= 0 [s]");
  for (Channel& c : channels_) {
    c.def.latency = latency;
    c.latency_ticks = TicksFor(latency);
  }
}
Tick Network::LatencyTicks(RobotId from, RobotId to) const { return Ch(from, to).latency_ticks; }

Tick Network::MaxLatencyTicks() const {
  Tick m = 0;
  for (int i = 0; i < n_; ++i)
    for (int j = 0; j < n_; ++j)
      if (i != j) m = std::max(m, Ch(i, j).latency_ticks);
  return m;
}

SendOutcome Network::Send(Tick now, RobotId to, PlanMessage msg, double distance) {
  FORMSIM_ASSERT(msg.sender != to, "a robot does not send to itself");
  FORMSIM_ASSERT(msg.plan_size >= 0 && msg.plan_size <= kMaxPlan, "plan_size within kMaxPlan");
  Channel& c = Ch(msg.sender, to);
  RngStream& rng = rngs_[static_cast<std::size_t>(msg.sender) * static_cast<std::size_t>(n_) + static_cast<std::size_t>(to)];
  ++c.counters.sent;
  const bool lost = rng.Bernoulli(c.def.loss);  // always drawn: geometry never shifts the loss sequence
  if (!c.up) {
    ++c.counters.dropped_down;
    return SendOutcome::kDroppedDown;
  }
  if (!(distance <= c.def.range)) {
    ++c.counters.dropped_range;
    return SendOutcome::kDroppedRange;
  }
  if (lost) {
    ++c.counters.dropped_loss;
    return SendOutcome::kDroppedLoss;
  }
  msg.sent_tick = now;
  msg.timestamp = clock_.TimeAt(now);
  if (c.count == c.ring.size()) {  // grow: unroll the ring into a vector twice the size
    std::vector<Queued> bigger(c.ring.size() * 2);
    for (std::size_t k = 0; k < c.count; ++k) bigger[k] = c.ring[(c.head + k) % c.ring.size()];
    c.ring.swap(bigger);
    c.head = 0;
  }
  c.ring[(c.head + c.count) % c.ring.size()] = Queued{now + c.latency_ticks, msg};
  ++c.count;
  return SendOutcome::kQueued;
}

void Network::Broadcast(Tick now, std::span<const RobotId> to, const PlanMessage& msg, std::span<const Pose2> positions) {
  const Pose2& a = positions[static_cast<std::size_t>(msg.sender)];
  for (RobotId j : to) {
    const Pose2& b = positions[static_cast<std::size_t>(j)];
    Send(now, j, msg, std::hypot(b.x - a.x, b.y - a.y));
  }
}

void Network::Deliver(Tick now) {
  for (int j = 0; j < n_; ++j) {
    auto& box = inbox_[static_cast<std::size_t>(j)];
    for (int i = 0; i < n_; ++i) {
      if (i == j) continue;
      Channel& c = Ch(i, j);
      while (c.count > 0 && c.ring[c.head].due <= now) {
        PlanMessage m = c.ring[c.head].msg;
        m.delivered_tick = now;
        box.push_back(m);
        c.head = (c.head + 1) % c.ring.size();
        --c.count;
        ++c.counters.delivered;
      }
    }
  }
}

std::span<const PlanMessage> Network::Inbox(RobotId robot) const {
  const auto& b = inbox_[static_cast<std::size_t>(robot)];
  return {b.data(), b.size()};
}
void Network::ClearInbox(RobotId robot) { inbox_[static_cast<std::size_t>(robot)].clear(); }

void Network::ReportLate(RobotId from, RobotId to) { ++Ch(from, to).counters.late; }

const LinkCounters& Network::Counters(RobotId from, RobotId to) const { return Ch(from, to).counters; }

LinkCounters Network::Totals() const {
  LinkCounters t;
  for (const auto& c : channels_) {
    t.sent += c.counters.sent;
    t.delivered += c.counters.delivered;
    t.dropped_loss += c.counters.dropped_loss;
    t.dropped_range += c.counters.dropped_range;
    t.late += c.counters.late;
    t.dropped_down += c.counters.dropped_down;
  }
  return t;
}

}  // namespace formsim::comms
