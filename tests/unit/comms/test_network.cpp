// Simulated links: ideal delivery, latency on the tick, loss statistics, range, counters, late, determinism;
// the round schedule; Nash-style rounds through mailboxes equal the in-process iteration exactly.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "formsim/comms/mailbox.hpp"
#include "formsim/comms/network.hpp"
#include "formsim/core/diagnostics.hpp"

namespace formsim::comms {
namespace {

constexpr double kDt = 1.0 / 240.0;  // physics step [s]

PlanMessage Msg(RobotId from, std::int64_t step, int round, double s = 0.0, bool last = false) {
  PlanMessage m;
  m.sender = from;
  m.s = s;
  m.plan_size = 2;
  m.plan[0] = s;
  m.plan[1] = -s;
  m.step = step;
  m.round = round;
  m.last_of_step = last;
  return m;
}

TEST(Network, IdealLinksDeliverOnTheSameTick) {
  Network net(3, LinkDef{}, 1, kDt);
  const std::vector<Pose2> pos = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  const std::vector<RobotId> to = {0, 2};
  net.Broadcast(5, to, Msg(1, 0, 1, 0.5), pos);
  net.Deliver(5);
  ASSERT_EQ(net.Inbox(0).size(), 1u);
  ASSERT_EQ(net.Inbox(2).size(), 1u);
  EXPECT_EQ(net.Inbox(0)[0].s, 0.5);
  EXPECT_EQ(net.Inbox(0)[0].sent_tick, 5);
  EXPECT_EQ(net.Inbox(0)[0].delivered_tick, 5);
  EXPECT_DOUBLE_EQ(net.Inbox(0)[0].timestamp, 5 * kDt);
  EXPECT_EQ(net.Counters(1, 0).sent, 1);
  EXPECT_EQ(net.Counters(1, 0).delivered, 1);
  EXPECT_EQ(net.Counters(1, 0).in_flight(), 0);
  EXPECT_EQ(net.Counters(0, 1).sent, 0);
}

// The loss streams are named: the default ("link", the controllers' radio) draws what it always drew, and
// a second network on the same seed with other streams ("beacon", the safety layer's) draws independently.
TEST(Network, NamedStreamsDrawIndependentLosses) {
  auto pattern = [](Network& net) {
    std::vector<bool> queued;
    for (Tick k = 0; k < 200; ++k) queued.push_back(net.Send(k, 1, Msg(0, k, 1), 1.0) == SendOutcome::kQueued);
    return queued;
  };
  Network plain(2, LinkDef{0.0, 0.5}, 3, kDt), link(2, LinkDef{0.0, 0.5}, 3, kDt, "link"), beacon(2, LinkDef{0.0, 0.5}, 3, kDt, "beacon");
  const std::vector<bool> a = pattern(plain), b = pattern(link), c = pattern(beacon);
  EXPECT_EQ(a, b);
  int differ = 0, lost_c = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    differ += a[k] != c[k] ? 1 : 0;
    lost_c += c[k] ? 0 : 1;
  }
  // two independent Bernoulli(0.5) sequences differ in half the draws: 100 of 200, 5 sigma = 35
  EXPECT_GT(differ, 65);
  EXPECT_LT(differ, 135);
  EXPECT_GT(lost_c, 65);
  EXPECT_LT(lost_c, 135);
}

TEST(Network, LatencyDeliversOnTheFirstTickAtOrAfterSendPlusLatency) {
  Network net(2, LinkDef{0.01, 0.0}, 1, kDt);  // 2.4 ticks -> 3
  EXPECT_EQ(net.LatencyTicks(0, 1), 3);
  net.Send(10, 1, Msg(0, 0, 1), 1.0);
  for (Tick k = 10; k < 13; ++k) {
    net.Deliver(k);
    EXPECT_TRUE(net.Inbox(1).empty()) << k;
  }
  net.Deliver(13);
  ASSERT_EQ(net.Inbox(1).size(), 1u);
  EXPECT_EQ(net.Inbox(1)[0].delivered_tick, 13);
  // Exactly two ticks of latency stays two ticks (no floating-point round-up).
  Network net2(2, LinkDef{2.0 * kDt, 0.0}, 1, kDt);
  EXPECT_EQ(net2.LatencyTicks(0, 1), 2);
  // Per-link override.
  net2.SetLink(1, 0, LinkDef{0.1, 0.0});
  EXPECT_EQ(net2.LatencyTicks(1, 0), 24);
  EXPECT_EQ(net2.LatencyTicks(0, 1), 2);
  EXPECT_EQ(net2.MaxLatencyTicks(), 24);
}

TEST(Network, LossRateAsConfigured) {
  constexpr double kLoss = 0.2;
  constexpr int kN = 20000;
  Network net(2, LinkDef{0.0, kLoss}, 7, kDt);
  for (int k = 0; k < kN; ++k) net.Send(k, 1, Msg(0, k, 1), 1.0);
  net.Deliver(kN);
  const LinkCounters& c = net.Counters(0, 1);
  // Binomial(kN, kLoss): mean 4000, std 56.6; accept +-5 std.
  const double sd = std::sqrt(kN * kLoss * (1.0 - kLoss));
  EXPECT_NEAR(static_cast<double>(c.dropped_loss), kN * kLoss, 5.0 * sd);
  EXPECT_EQ(c.delivered + c.dropped_loss, kN);
  EXPECT_EQ(static_cast<long long>(net.Inbox(1).size()), c.delivered);
  // Deterministic: the same seed loses the same messages; another seed, others.
  Network again(2, LinkDef{0.0, kLoss}, 7, kDt), other(2, LinkDef{0.0, kLoss}, 8, kDt);
  int same = 0, differ = 0;
  for (int k = 0; k < 2000; ++k) {
    const auto a = again.Send(k, 1, Msg(0, k, 1), 1.0);
    const auto b = other.Send(k, 1, Msg(0, k, 1), 1.0);
    differ += a != b ? 1 : 0;
    same += a == SendOutcome::kQueued ? 1 : 0;
  }
  EXPECT_GT(differ, 100);
  EXPECT_GT(same, 0);
}

TEST(Network, RangeDropsFarReceiversAndDoesNotShiftTheLossSequence) {
  LinkDef def{0.0, 0.3, 3.0};  // 3 m range
  Network a(3, def, 11, kDt), b(3, def, 11, kDt);
  const std::vector<Pose2> near = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  const std::vector<Pose2> far = {{0, 0, 0}, {1, 0, 0}, {5, 0, 0}};  // robot 2 out of robot 0's range
  const std::vector<RobotId> to = {1, 2};
  std::vector<SendOutcome> out_a, out_b;
  for (Tick k = 0; k < 200; ++k) {
    a.Broadcast(k, to, Msg(0, k, 1), near);
    b.Broadcast(k, to, Msg(0, k, 1), k % 2 == 0 ? far : near);
  }
  EXPECT_EQ(b.Counters(0, 2).dropped_range, 100);
  EXPECT_EQ(a.Counters(0, 2).dropped_range, 0);
  // Link 0->1 is untouched by robot 2's geometry, and on link 0->2 the odd ticks lose the same messages.
  EXPECT_EQ(a.Counters(0, 1).dropped_loss, b.Counters(0, 1).dropped_loss);
  a.Deliver(200);
  b.Deliver(200);
  std::vector<std::int64_t> steps_a, steps_b;
  for (const auto& m : a.Inbox(2)) if (m.step % 2 == 1) steps_a.push_back(m.step);
  for (const auto& m : b.Inbox(2)) steps_b.push_back(m.step);
  EXPECT_EQ(steps_a, steps_b);
  EXPECT_EQ(b.Totals().sent, 400);
}

TEST(Network, DeterministicAndLinksIndependent) {
  auto run = [](double loss_01) {
    Network net(3, LinkDef{0.0, 0.5}, 99, kDt);
    net.SetLink(0, 1, LinkDef{0.0, loss_01});
    std::vector<int> outcomes;
    for (Tick k = 0; k < 500; ++k) {
      outcomes.push_back(static_cast<int>(net.Send(k, 1, Msg(0, k, 1), 1.0)));
      outcomes.push_back(static_cast<int>(net.Send(k, 0, Msg(1, k, 1), 1.0)));
      outcomes.push_back(static_cast<int>(net.Send(k, 2, Msg(1, k, 1), 1.0)));
    }
    return outcomes;
  };
  const auto a = run(0.5), b = run(0.5), c = run(0.1);
  EXPECT_EQ(a, b);
  int diff_01 = 0, diff_other = 0;
  for (std::size_t i = 0; i < a.size(); ++i) (i % 3 == 0 ? diff_01 : diff_other) += a[i] != c[i] ? 1 : 0;
  EXPECT_GT(diff_01, 50);       // changing link 0->1 changes its outcomes ...
  EXPECT_EQ(diff_other, 0);     // ... and nobody else's
}

TEST(Network, BadLinkDefinitionListsEveryProblem) {
  try {
    Network net(2, LinkDef{-1.0, 1.5, -2.0}, 1, kDt);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.diagnostics().size(), 3u) << e.what();
  }
}

TEST(RoundSchedule, RoundsPerPeriodFromLatency) {
  // T = 0.15 s at 240 Hz = 36 ticks.
  const RoundSchedule ideal = MakeRoundSchedule(36, 0, 50, 0);
  EXPECT_EQ(ideal.rounds, 50);
  EXPECT_EQ(ideal.apply_offset, 0);
  EXPECT_TRUE(ideal.next_period_fresh);
  // 10 ms latency = 3 ticks per exchange; command may take effect up to 30 ticks (125 ms) into the period.
  const RoundSchedule lat = MakeRoundSchedule(36, 3, 50, 30);
  EXPECT_EQ(lat.rounds, 11);  // rounds at offsets 0, 3, ..., 30
  EXPECT_EQ(lat.apply_offset, 30);
  EXPECT_EQ(lat.RoundOffset(11), 30);
  EXPECT_EQ(lat.RoundAt(6), 3);
  EXPECT_EQ(lat.RoundAt(7), 0);
  EXPECT_TRUE(lat.next_period_fresh);  // round 11's plans arrive at 33 <= 36
  const RoundSchedule one = MakeRoundSchedule(36, 3, 50, 0);  // no decision delay: one round per period
  EXPECT_EQ(one.rounds, 1);
  EXPECT_EQ(one.apply_offset, 0);
  const RoundSchedule slow = MakeRoundSchedule(36, 48, 50, 35);  // 200 ms latency > T
  EXPECT_EQ(slow.rounds, 1);
  EXPECT_FALSE(slow.next_period_fresh);
  EXPECT_THROW(MakeRoundSchedule(36, 3, 50, 36), InputError);
}

TEST(Mailbox, KeepsTheNewestPlanPerNeighbourAndReportsLateMessages) {
  Network net(3, LinkDef{}, 1, kDt);
  net.SetLink(2, 0, LinkDef{3.0 * kDt, 0.0});  // slow link 2 -> 0
  const std::vector<RobotId> nb = {1, 2};
  Mailbox box(0, nb);
  // Step 0, round 1: both neighbours send; 1's arrives at once, 2's three ticks later.
  net.Send(0, 0, Msg(1, 0, 1, 1.0), 1.0);
  net.Send(0, 0, Msg(2, 0, 1, 2.0), 1.0);
  net.Deliver(0);
  EXPECT_EQ(box.Collect(net, 0, 2), 1);
  EXPECT_TRUE(box.Fresh(1, 0, 2));
  EXPECT_FALSE(box.Fresh(2, 0, 2));
  EXPECT_FALSE(box.Heard(2).heard);
  EXPECT_EQ(box.CountFresh(0, 2), 1);
  // Robot 0 went on with round 2 (and 3) without 2's plan; it arrives at tick 3, during round 3: late.
  net.Deliver(3);
  EXPECT_EQ(box.Collect(net, 0, 3), 1);
  EXPECT_EQ(net.Counters(2, 0).late, 1);
  EXPECT_EQ(net.Counters(1, 0).late, 0);
  EXPECT_TRUE(box.Heard(2).heard);  // still the newest plan heard from 2: kept
  EXPECT_EQ(box.Heard(2).msg.s, 2.0);
  // An older message than the kept one does not replace it.
  net.Send(4, 0, Msg(1, 0, 2, 1.5), 1.0);
  net.Send(4, 0, Msg(1, 0, 1, 9.9), 1.0);
  net.Deliver(4);
  box.Collect(net, 0, 3);
  EXPECT_EQ(box.Heard(1).msg.s, 1.5);
  // The last round of a step is meant for round 1 of the next step: not late there.
  net.Send(5, 0, Msg(1, 0, 3, 1.7, true), 1.0);
  net.Deliver(5);
  box.Collect(net, 1, 1);
  EXPECT_TRUE(box.Fresh(1, 1, 1));
  EXPECT_EQ(net.Counters(1, 0).late, 1);  // the (0, 1) duplicate above was late for round 3; this one is not
  EXPECT_EQ(net.Totals().late, 2);
}

// A toy block-Jacobi iteration, the structure of Algorithm 1: robot i's new plan is a function of its own data
// and its neighbours' previous-round plans (here u_i = b_i - 0.3 * sum_j u_j, elementwise, chain graph).
constexpr int kRobots = 4;
constexpr int kRounds = 8;
using Plan = std::array<double, 2>;
std::vector<std::vector<RobotId>> Chain() { return {{1}, {0, 2}, {1, 3}, {2}}; }
Plan Local(RobotId i, const std::vector<Plan>& neighbour_plans) {
  Plan u = {1.0 + i, 0.5 * i - 1.0};
  for (const Plan& p : neighbour_plans)
    for (int k = 0; k < 2; ++k) u[static_cast<std::size_t>(k)] -= 0.3 * p[static_cast<std::size_t>(k)];
  return u;
}

std::vector<Plan> InProcess(int steps) {
  const auto g = Chain();
  std::vector<Plan> u(kRobots, Plan{0.0, 0.0});
  for (int st = 0; st < steps; ++st)
    for (int p = 1; p <= kRounds; ++p) {
      std::vector<Plan> next(kRobots);
      for (RobotId i = 0; i < kRobots; ++i) {
        std::vector<Plan> nbp;
        for (RobotId j : g[static_cast<std::size_t>(i)]) nbp.push_back(u[static_cast<std::size_t>(j)]);
        next[static_cast<std::size_t>(i)] = Local(i, nbp);
      }
      u = next;
    }
  return u;
}

struct Distributed {
  std::vector<Plan> u;
  LinkCounters totals;
  int stale_uses = 0;
};
Distributed OverNetwork(int steps, const LinkDef& link, Tick period_ticks) {
  const auto g = Chain();
  Network net(kRobots, link, 5, kDt);
  const RoundSchedule sch = MakeRoundSchedule(period_ticks, net.MaxLatencyTicks(), kRounds, period_ticks - 1);
  std::vector<Mailbox> boxes;
  for (RobotId i = 0; i < kRobots; ++i) boxes.emplace_back(i, g[static_cast<std::size_t>(i)]);
  const std::vector<Pose2> pos(kRobots);
  Distributed d;
  d.u.assign(kRobots, Plan{0.0, 0.0});
  for (RobotId i = 0; i < kRobots; ++i) {  // the initial plans (zero), sent in "step -1" so they are there at tick 0
    PlanMessage m;
    m.sender = i;
    m.plan_size = 2;
    m.step = -1;
    m.round = 1;
    m.last_of_step = true;
    net.Broadcast(-net.MaxLatencyTicks(), g[static_cast<std::size_t>(i)], m, pos);
  }
  for (Tick k = 0; k < static_cast<Tick>(steps) * period_ticks; ++k) {
    net.Deliver(k);  // phase 1 of the tick: deliver due messages
    const std::int64_t step = k / period_ticks;
    const Tick offset = k % period_ticks;
    // Every round scheduled at this offset (with ideal links: all of them, on the control tick).
    for (int p = 1; p <= sch.rounds; ++p) {
      if (sch.RoundOffset(p) != offset) continue;
      net.Deliver(k);  // latency-0 messages of the previous round
      std::vector<Plan> next(kRobots);
      for (RobotId i = 0; i < kRobots; ++i) {
        Mailbox& box = boxes[static_cast<std::size_t>(i)];
        box.Collect(net, step, p);
        std::vector<Plan> nbp;
        for (RobotId j : box.neighbours()) {
          const HeardPlan& h = box.Heard(j);
          d.stale_uses += box.Fresh(j, step, p) ? 0 : 1;
          nbp.push_back(Plan{h.msg.plan[0], h.msg.plan[1]});  // last plan heard (fallback on loss)
        }
        next[static_cast<std::size_t>(i)] = Local(i, nbp);
      }
      for (RobotId i = 0; i < kRobots; ++i) {
        d.u[static_cast<std::size_t>(i)] = next[static_cast<std::size_t>(i)];
        PlanMessage m;
        m.sender = i;
        m.plan_size = 2;
        m.plan[0] = next[static_cast<std::size_t>(i)][0];
        m.plan[1] = next[static_cast<std::size_t>(i)][1];
        m.step = step;
        m.round = p;
        m.last_of_step = p == sch.rounds;
        net.Broadcast(k, g[static_cast<std::size_t>(i)], m, pos);
      }
    }
  }
  d.totals = net.Totals();
  return d;
}

TEST(NashExchange, IdealLinksEqualTheInProcessIterationExactly) {
  const auto ref = InProcess(3);
  const Distributed d = OverNetwork(3, LinkDef{}, 36);
  for (int i = 0; i < kRobots; ++i) {
    EXPECT_EQ(d.u[static_cast<std::size_t>(i)][0], ref[static_cast<std::size_t>(i)][0]);  // bit-identical
    EXPECT_EQ(d.u[static_cast<std::size_t>(i)][1], ref[static_cast<std::size_t>(i)][1]);
  }
  EXPECT_EQ(d.stale_uses, 0);
  EXPECT_EQ(d.totals.late, 0);
  EXPECT_EQ(d.totals.dropped_loss, 0);
}

TEST(NashExchange, LatencyLimitsRoundsAndLossFallsBackToTheLastPlanHeard) {
  // 3-tick latency in a 36-tick period: all 8 rounds fit (offsets 0..21), plans stay fresh.
  const Distributed lat = OverNetwork(3, LinkDef{3.0 * kDt, 0.0}, 36);
  const auto ref = InProcess(3);
  EXPECT_EQ(lat.stale_uses, 0);
  EXPECT_EQ(lat.u[1][0], ref[1][0]);
  // 30 % loss: stale plans are used (counted), nothing crashes, the iterate stays near the fixed point.
  const Distributed lossy = OverNetwork(20, LinkDef{0.0, 0.3}, 36);
  EXPECT_GT(lossy.stale_uses, 0);
  EXPECT_GT(lossy.totals.dropped_loss, 0);
  const auto ref20 = InProcess(20);
  constexpr double kLossyTol = 1e-3;  // contraction 0.6 per round: converges despite stale plans
  for (int i = 0; i < kRobots; ++i) EXPECT_NEAR(lossy.u[static_cast<std::size_t>(i)][0], ref20[static_cast<std::size_t>(i)][0], kLossyTol);
}

}  // namespace
}  // namespace formsim::comms
