// The safety layer's position beacons (safety_layer.hpp): the perfect broadcast, and the radio with the
// world's link model. Two robots on the x axis; robot 0 drives at robot 1.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <vector>

#include "formsim/runner/safety_layer.hpp"

namespace formsim::runner {
namespace {

constexpr double kDt = 1.0 / 240.0;  // [s]
constexpr double kRadius = 0.2;      // both robots' footprint radius [m]
// 0.05 m wheels at 100 rad/s: the top speed a stale position is inflated by is 5 m/s.
const control::DriveLimits kDrive{0.05, 0.3, 100.0, 0.0};
constexpr double kTopSpeed = 5.0;  // [m/s]

// Robot 1 closes in on robot 0 at 2.4 m/s (0.01 m a tick) from 2 m; robot 0 drives at it at 0.5 m/s.
std::vector<Pose2> Poses(Tick k) { return {{0.0, 0.0, 0.0}, {2.0 - 0.01 * static_cast<double>(k), 0.0, M_PI}}; }

SafetyLayer Make(Tick control_ticks, std::optional<comms::LinkDef> link, scenario::SafetySpec spec = {},
                 const std::vector<Pose2>& starts = Poses(0)) {
  spec.enabled = true;
  std::optional<BeaconRadio> radio;
  if (link) radio = BeaconRadio{*link, 7, kDt};
  return SafetyLayer(spec, {kRadius, kRadius}, {kDrive, kDrive}, {}, kDt, control_ticks, starts, radio);
}

control::Command Forward(double v) {
  control::Command c;
  c.kind = control::Command::Kind::kTwist;
  c.twist = {v, 0.0};
  return c;
}

bool Same(const control::Command& a, const control::Command& b) {
  return a.kind == b.kind && a.twist.v == b.twist.v && a.twist.omega == b.twist.omega && a.left == b.left && a.right == b.right;
}

// Over ideal links (loss 0, latency 0, unlimited range) every beacon is heard on the tick it is sent: the same
// positions, the same commands, bit for bit, as the perfect broadcast.
TEST(SafetyBeacons, AnIdealRadioGivesThePerfectBroadcastsCommands) {
  SafetyLayer perfect = Make(4, std::nullopt), radio = Make(4, comms::LinkDef{});
  ASSERT_EQ(perfect.radio(), nullptr);
  ASSERT_NE(radio.radio(), nullptr);
  long long active = 0;
  for (Tick k = 0; k < 150; ++k) {
    const std::vector<Pose2> p = Poses(k);
    perfect.Beacons(k, p, p);
    radio.Beacons(k, p, p);
    for (std::size_t i = 0; i < 2; ++i) {
      const control::Command a = perfect.Filter(i, k, p[i], Forward(0.5)), b = radio.Filter(i, k, p[i], Forward(0.5));
      EXPECT_TRUE(Same(a, b)) << "tick " << k << " robot " << i;
      active += Same(a, Forward(0.5)) ? 0 : 1;
      EXPECT_EQ(perfect.heard(i, 1 - i).sent, radio.heard(i, 1 - i).sent);
      EXPECT_EQ(perfect.heard(i, 1 - i).x, radio.heard(i, 1 - i).x);
    }
  }
  EXPECT_GT(active, 10);  // the filter acted: the comparison is not of nominal commands only
  EXPECT_EQ(perfect.robots()[0].active_ticks, radio.robots()[0].active_ticks);
  EXPECT_EQ(perfect.robots()[0].age_sum, radio.robots()[0].age_sum);
  // one beacon per directed pair every 4 ticks: 38 beacon ticks in 0..149
  EXPECT_EQ(perfect.BeaconTotals().sent, 2 * 38);
  EXPECT_EQ(radio.BeaconTotals().sent, 2 * 38);
  EXPECT_EQ(radio.BeaconTotals().delivered, 2 * 38);
  // ages 0..3 ticks, never stale (max_age = 3 beacon periods)
  EXPECT_DOUBLE_EQ(perfect.robots()[0].age_max, 3 * kDt);
  EXPECT_EQ(perfect.robots()[0].stale_ticks, 0);
  EXPECT_EQ(perfect.robots()[0].unheard_ticks, 0);
}

// With a latency of 3 ticks the position used at tick k is the one sent at k - 3; before the first beacon
// arrives the other robot's start position stands for it (sent at tick 0, as it were).
TEST(SafetyBeacons, WithLatencyThePositionsUsedAreThatOld) {
  SafetyLayer layer = Make(1, comms::LinkDef{3 * kDt, 0.0});
  for (Tick k = 0; k < 40; ++k) {
    const std::vector<Pose2> p = Poses(k);
    layer.Beacons(k, p, p);
    const SafetyLayer::Heard& h = layer.heard(0, 1);
    if (k < 3) {
      EXPECT_FALSE(h.heard) << k;
      EXPECT_EQ(h.sent, 0);
      EXPECT_EQ(h.x, Poses(0)[1].x);
    } else {
      ASSERT_TRUE(h.heard) << k;
      EXPECT_EQ(h.sent, k - 3);
      EXPECT_EQ(h.x, Poses(k - 3)[1].x);
    }
    layer.Filter(0, k, p[0], Forward(0.5));
  }
  const RobotSafety& r = layer.robots()[0];
  EXPECT_EQ(r.unheard_ticks, 3);
  EXPECT_EQ(r.positions_used, 40);
  EXPECT_DOUBLE_EQ(r.age_max, 3 * kDt);
  EXPECT_NEAR(r.age_sum, (0 + 1 + 2 + 37 * 3) * kDt, 1e-12);  // the start position at ages 0, 1, 2 ticks
  EXPECT_EQ(r.stale_ticks, 0);  // max_age = 3 beacon periods = 3 ticks: an age of 3 ticks is not older
}

// Beacons every 4 ticks over 3 ticks of latency: ages 3, 4, 5, 6 ticks in turn (after the start position's
// 0, 1, 2).
TEST(SafetyBeacons, AgesCycleBetweenBeacons) {
  SafetyLayer layer = Make(4, comms::LinkDef{3 * kDt, 0.0});
  for (Tick k = 0; k < 3 + 4 * 25; ++k) {
    const std::vector<Pose2> p = Poses(0);
    layer.Beacons(k, p, p);
    layer.Filter(0, k, p[0], Forward(0.0));
  }
  const RobotSafety& r = layer.robots()[0];
  EXPECT_EQ(r.positions_used, 103);
  EXPECT_DOUBLE_EQ(r.age_max, 6 * kDt);
  EXPECT_NEAR(r.age_sum, (0 + 1 + 2 + 25 * (3 + 4 + 5 + 6)) * kDt, 1e-12);
}

// A position older than max_age: `inflate` grows the robot's disc by its top speed x the age (the command is
// exactly that of a filter given the grown disc), `keep` uses it as it is, `drop` leaves it out.
TEST(SafetyBeacons, StalePositionsAreInflatedKeptOrDropped) {
  const std::vector<Pose2> p = {{0.0, 0.0, 0.0}, {3.0, 0.0, M_PI}};
  const Tick latency = 120;  // 0.5 s
  const Tick at = 130;       // the tick filtered: the position used was sent at tick 10
  auto run = [&](scenario::StalePosition stale) {
    scenario::SafetySpec spec;
    spec.max_age = 2 * kDt;
    spec.stale = stale;
    SafetyLayer layer = Make(1, comms::LinkDef{static_cast<double>(latency) * kDt, 0.0}, spec, p);
    control::Command out;
    for (Tick k = 0; k <= at; ++k) {
      layer.Beacons(k, p, p);
      out = layer.Filter(0, k, p[0], Forward(0.5));
    }
    EXPECT_EQ(layer.heard(0, 1).sent, at - latency);
    EXPECT_EQ(layer.robots()[0].stale_ticks, at - 2);  // the start position is stale from tick 3 on
    return std::pair{out, layer.robots()[0]};
  };
  const auto [inflated, ri] = run(scenario::StalePosition::kInflate);
  const auto [kept, rk] = run(scenario::StalePosition::kKeep);
  const auto [dropped, rd] = run(scenario::StalePosition::kDrop);
  // 3 m apart the filter leaves 0.5 m/s alone (the barrier allows 8.4 / 5.9 = 1.42 m/s)...
  EXPECT_TRUE(Same(kept, Forward(0.5)));
  EXPECT_TRUE(Same(dropped, Forward(0.5)));
  EXPECT_EQ(rd.positions_used, 3);  // the start position on ticks 0, 1, 2
  EXPECT_EQ(rk.positions_used, at + 1);
  // ...but robot 1 may have driven 5 m/s x 0.5 s = 2.5 m towards robot 0 since: inside the grown disc robot 0
  // must back away (u_x <= -0.6 / 5.9 = -0.10 m/s).
  const double age = static_cast<double>(latency) * kDt;
  control::SafetyFilter direct({}, kRadius, kDrive, 2);
  const control::SafetyNeighbour grown{3.0, 0.0, kRadius + kTopSpeed * age};
  const control::SafetyOutcome o = direct.Filter(p[0], {0.5, 0.0}, {&grown, 1}, {});
  ASSERT_TRUE(o.active);
  EXPECT_EQ(inflated.kind, control::Command::Kind::kTwist);
  EXPECT_EQ(inflated.twist.v, o.command.v);
  EXPECT_EQ(inflated.twist.omega, o.command.omega);
  EXPECT_LT(inflated.twist.v, 0.0);
  EXPECT_GT(ri.active_ticks, 0);
  EXPECT_EQ(rk.active_ticks, 0);
}

// Every beacon lost (or out of range): the other robot is never heard, its start position stands for it;
// the counters say so.
TEST(SafetyBeacons, LostAndOutOfRangeBeaconsAreCounted) {
  SafetyLayer lost = Make(1, comms::LinkDef{0.0, 1.0});
  comms::LinkDef short_range;
  short_range.range = 1.0;  // the robots are 2 m apart
  SafetyLayer far = Make(1, short_range);
  const std::vector<Pose2> p = Poses(0);
  for (Tick k = 0; k < 10; ++k) {
    lost.Beacons(k, p, p);
    far.Beacons(k, p, p);
    EXPECT_TRUE(Same(lost.Filter(0, k, p[0], Forward(0.5)), Forward(0.5)));
    far.Filter(0, k, p[0], Forward(0.5));
  }
  EXPECT_FALSE(lost.heard(0, 1).heard);
  EXPECT_EQ(lost.robots()[0].unheard_ticks, 10);
  EXPECT_EQ(lost.robots()[0].positions_used, 10);
  EXPECT_DOUBLE_EQ(lost.robots()[0].age_max, 9 * kDt);
  EXPECT_EQ(lost.BeaconTotals().sent, 20);
  EXPECT_EQ(lost.BeaconTotals().dropped_loss, 20);
  EXPECT_EQ(lost.BeaconTotals().delivered, 0);
  EXPECT_EQ(far.BeaconTotals().dropped_range, 20);
  EXPECT_EQ(far.robots()[0].unheard_ticks, 10);
  EXPECT_FALSE(far.heard(1, 0).heard);
}

}  // namespace
}  // namespace formsim::runner
