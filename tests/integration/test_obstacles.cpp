// Obstacles, contacts and distances (issue 21) on tests/data/worlds/collisions.yaml: r1 drives into a wall,
// r2 and r3 into each other, r4 passes a pillar, r5 stands alone. On Bullet the contacts come from the
// contact manifolds (one event per pair, when it started); on the unicycle (robots pass through) from
// footprint overlaps. summary.json and run.json carry them and the expect: metrics judge them.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "formsim/runner/run_summary.hpp"
#include "formsim/runner/runner.hpp"
#include "formsim/runner/simulation.hpp"
#include "formsim/scenario/scenario.hpp"

namespace formsim::runner {
namespace {

const std::string kWorld = std::string(FORMSIM_SOURCE_DIR) + "/tests/data/worlds/collisions.yaml";

RunSummary RunIt(const std::vector<scenario::Override>& set = {}) {
  const PreparedWorld w = Prepare(kWorld, set);
  Simulation sim(w);
  sim.Run();
  return Summarize(sim, "complete", {}, {});
}

const PairSummary* FindPair(const RunSummary& s, const std::string& a, const std::string& b) {
  for (const PairSummary& p : s.proximity.pairs)
    if (p.a == a && p.b == b) return &p;
  return nullptr;
}

TEST(Obstacles, BulletManifoldsCountEachContactOnceWithItsPair) {
  const RunSummary s = RunIt();
  EXPECT_EQ(s.proximity.source, "bullet_manifolds");
  EXPECT_EQ(s.proximity.obstacles, 4u);
  EXPECT_EQ(s.proximity.robot_robot.events, 1);
  EXPECT_EQ(s.proximity.robot_obstacle.events, 1);
  const PairSummary* head_on = FindPair(s, "r2", "r3");
  ASSERT_NE(head_on, nullptr);
  EXPECT_EQ(head_on->events, 1);
  ASSERT_TRUE(head_on->first_contact.has_value());
  // Closing at 1 m/s from 3 m apart (centres), footprints about 0.4 m long: they meet near t = 2.7 s, and stay
  // pushed together (contact time about the rest of the run).
  EXPECT_GT(*head_on->first_contact, 2.0);
  EXPECT_LT(*head_on->first_contact, 3.2);
  EXPECT_GT(head_on->contact_time, 0.5);
  EXPECT_GT(head_on->max_impulse, 0.0);
  const PairSummary* wall = FindPair(s, "r1", "wall");
  ASSERT_NE(wall, nullptr);
  EXPECT_EQ(wall->kind, "robot_obstacle");
  EXPECT_EQ(wall->events, 1);
  // r4 passes the pillar without touching it: a near pair with its clearance, no event.
  const PairSummary* pillar = FindPair(s, "r4", "pillar");
  ASSERT_NE(pillar, nullptr);
  EXPECT_EQ(pillar->events, 0);
  ASSERT_TRUE(pillar->min_distance.has_value());
  // centre line 0.5 m from the pillar's axis, its radius 0.2 m, the robot's half width about 0.2 m
  EXPECT_NEAR(*pillar->min_distance, 0.1, 0.03);
  // r5 is alone: its nearest robot is far, and nothing is near it
  EXPECT_GT(*s.robots[4].min_separation, 5.0);
  EXPECT_EQ(s.robots[4].contact_events, 0);
  EXPECT_EQ(s.robots[1].contact_events, 1);
  EXPECT_EQ(s.robots[2].contact_events, 1);
  // the minima over the run: touching pairs are at (about) zero or below
  ASSERT_TRUE(s.proximity.min_separation && s.proximity.min_clearance);
  EXPECT_LT(*s.proximity.min_separation, 0.005);
  EXPECT_EQ(s.proximity.min_separation_pair, "r2-r3");
  EXPECT_LT(*s.proximity.min_clearance, 0.005);
  EXPECT_EQ(s.proximity.min_clearance_obstacle, "wall");
}

TEST(Obstacles, TheUnicycleCountsFootprintOverlaps) {
  const RunSummary s = RunIt({scenario::ParseOverride("plant=unicycle", {"--set plant", 0, 0, ""})});
  EXPECT_EQ(s.proximity.source, "footprint_overlap");
  // r2 and r3 pass through each other (one overlap event); r1 through the wall
  EXPECT_EQ(s.proximity.robot_robot.events, 1);
  EXPECT_EQ(s.proximity.robot_obstacle.events, 1);
  EXPECT_LT(*s.proximity.min_separation, -0.1);  // deep overlap, not a touch
}

TEST(Obstacles, ExpectationsOnContactsAndDistancesFailTheRun) {
  const RunSummary s = RunIt();
  const auto at = [](const std::string& metric, double limit) {
    scenario::Expectation e;
    e.metric = metric;
    e.limit = limit;
    e.location = {"w.yaml", 1, 1, "expect." + metric};
    return e;
  };
  const std::vector<scenario::Expectation> expect = {at("collisions_max", 0), at("collisions_max", 2), at("min_clearance_m", 0.05),
                                                     at("min_separation_m", -1.0)};
  const RunJudgement j = Judge(s, expect);
  ASSERT_EQ(j.expectations.size(), 4u);
  EXPECT_FALSE(j.expectations[0].passed);
  EXPECT_EQ(j.expectations[0].worst, "robots r2-r3 (first)");
  EXPECT_TRUE(j.expectations[1].passed);
  EXPECT_FALSE(j.expectations[2].passed);
  EXPECT_TRUE(j.expectations[2].lower_bound);
  EXPECT_NE(j.expectations[2].message.find("expect: min_clearance_m >= 0.05 m: robot r1 measured"), std::string::npos)
      << j.expectations[2].message;
  EXPECT_TRUE(j.expectations[3].passed);
}

// With the safety layer (safety: true) the same drives end without a contact: each robot stops or turns
// short of the wall, the pillar and the robot coming at it, keeping at least its min_distance (0.1 m; the
// layer's disc about each robot covers its footprint, so footprints keep more: measured 0.26 m).
TEST(Safety, TheSameDrivesUnderTheSafetyLayerTouchNothing) {
  const RunSummary s = RunIt({scenario::ParseOverride("safety=true", {"--set safety", 0, 0, ""})});
  EXPECT_EQ(s.proximity.robot_robot.events + s.proximity.robot_obstacle.events, 0);
  ASSERT_TRUE(s.proximity.min_separation && s.proximity.min_clearance);
  EXPECT_GE(*s.proximity.min_separation, 0.1);
  EXPECT_GE(*s.proximity.min_clearance, 0.1);
  ASSERT_TRUE(s.safety.has_value());
  EXPECT_GT(s.safety->active_ticks, 0);
  EXPECT_LT(s.safety->active_ticks, s.safety->ticks);
  EXPECT_EQ(s.safety->infeasible_ticks, 0);
  EXPECT_GT(s.safety->mean_change, 0.0);
}

// Boxed in between two walls nearer than the minimum distance the filter's QP is infeasible: the robot is
// stopped every tick (it does not move) and every such tick is counted, naming the robot.
TEST(Safety, AnInfeasibleFilterStopsTheRobotAndIsCounted) {
  const PreparedWorld w = Prepare(std::string(FORMSIM_SOURCE_DIR) + "/tests/data/worlds/boxed_in.yaml");
  Simulation sim(w);
  sim.Run();
  const RunSummary s = Summarize(sim, "complete", {}, {});
  ASSERT_TRUE(s.safety.has_value());
  EXPECT_EQ(s.safety->infeasible_ticks, s.safety->ticks);
  EXPECT_EQ(s.safety->stopped_robots, std::vector<std::string>{"r1"});
  EXPECT_LT(std::abs(sim.state().robots[0].truth.pose.x), 1e-3);  // scripted 0.5 m/s for 1 s: it stayed
  EXPECT_EQ(s.proximity.robot_obstacle.events, 0);
}

// An obstacle far outside the scene is a warning naming it, not an error.
TEST(Obstacles, FarOutsideTheSceneIsAWarning) {
  const PreparedWorld w = Prepare(kWorld, {scenario::ParseOverride("obstacles[2].pose.x=500", {"--set x", 0, 0, ""})});
  bool warned = false;
  for (const std::string& m : w.scenario.warnings) warned = warned || m.find("obstacle 'crate' is ") != std::string::npos;
  EXPECT_TRUE(warned);
}

// The safety layer's beacons over the radio (comms:, docs/obstacles.md "The position beacons and the
// radio"), on the same head-on drives.
scenario::Override Set(const std::string& text) { return scenario::ParseOverride(text, {"--set", 0, 0, ""}); }

struct Outcome {
  RunSummary summary;
  std::vector<Pose2> poses;  // the true poses at the end
};
Outcome RunSafe(const std::vector<std::string>& set, int threads = 1) {
  std::vector<scenario::Override> o = {Set("safety.enabled=true")};
  for (const std::string& s : set) o.push_back(Set(s));
  const PreparedWorld w = Prepare(kWorld, o);
  Simulation sim(w);
  sim.SetThreads(threads);
  sim.Run();
  Outcome out{Summarize(sim, "complete", {}, {}), {}};
  for (const RobotSimState& r : sim.state().robots) out.poses.push_back(r.truth.pose);
  return out;
}
long long Contacts(const RunSummary& s) { return s.proximity.robot_robot.events + s.proximity.robot_obstacle.events; }

// Loss 0, latency 0, no range: every beacon is delivered on the tick it is sent, before the filters run, so the
// run is the perfect broadcast's bit for bit (scripted robots: a beacon every physics step).
TEST(SafetyRadio, AnIdealRadioRunsAsThePerfectBroadcast) {
  const Outcome perfect = RunSafe({}), radio = RunSafe({"comms.loss=0"});
  ASSERT_TRUE(perfect.summary.safety && radio.summary.safety);
  EXPECT_FALSE(perfect.summary.safety->radio);
  EXPECT_TRUE(radio.summary.safety->radio);
  for (std::size_t i = 0; i < perfect.poses.size(); ++i) {
    EXPECT_EQ(perfect.poses[i].x, radio.poses[i].x) << i;
    EXPECT_EQ(perfect.poses[i].y, radio.poses[i].y) << i;
    EXPECT_EQ(perfect.poses[i].yaw, radio.poses[i].yaw) << i;
  }
  EXPECT_EQ(perfect.summary.safety->active_ticks, radio.summary.safety->active_ticks);
  EXPECT_EQ(perfect.summary.safety->mean_change, radio.summary.safety->mean_change);
  EXPECT_EQ(perfect.summary.safety->beacons.sent, radio.summary.safety->beacons.sent);
  EXPECT_EQ(radio.summary.safety->beacons.delivered, radio.summary.safety->beacons.sent);
  EXPECT_EQ(perfect.summary.safety->age_max, 0.0);  // a beacon every step, heard at once
  EXPECT_EQ(radio.summary.safety->stale_ticks, 0);
}

// With 0.25 s of latency every position used is at least 0.25 s old (60 steps), so older than max_age
// (3 steps): every one is inflated by 5 m/s (the diffbot's top speed) x its age, and the run stays without
// a contact.
TEST(SafetyRadio, WithLatencyThePositionsUsedAreThatOld) {
  const Outcome o = RunSafe({"comms.latency=0.25"});
  const SafetySummary& f = *o.summary.safety;
  EXPECT_NEAR(f.age_max, 0.25, 1e-12);
  EXPECT_EQ(f.unheard_ticks, 5 * 60);  // 5 robots, the first 60 steps: the start positions stand for them
  EXPECT_EQ(f.stale_ticks, f.ticks - 5 * 4);  // ages above 3 steps: all but steps 0-3 (the start positions)
  // every other robot's disc grown by 5 m/s x 0.25 s = 1.25 m: the head-on pair stops far apart (measured
  // 1.34 m; as heard, stale: keep, 0.26 m)
  ASSERT_TRUE(o.summary.proximity.min_separation);
  EXPECT_GT(*o.summary.proximity.min_separation, 1.0);
  EXPECT_EQ(Contacts(o.summary), 0);
}

// Heavy loss (90 %) of 5 Hz beacons: a robot often goes seconds without hearing the one coming at it (the
// largest age used: 4.0 s). The inflated positions keep every robot clear; used as heard (stale: keep) or
// left out (stale: drop) the head-on pair collides - the radio matters, and the inflation is what keeps the
// layer safe. Measured over seeds 1-6: inflate 0 contacts on all (smallest separation 2.04 m: 5 m/s, the
// diffbot's top speed, makes the discs large); keep collides on 5 of 6 (seed 1, the world's: 1 contact),
// drop on all 6.
TEST(SafetyRadio, HeavyLossStaysClearOnlyWithInflatedPositions) {
  const std::vector<std::string> lossy = {"comms.loss=0.9", "safety.beacon_period=0.2"};
  auto with = [&](const std::string& stale) {
    std::vector<std::string> s = lossy;
    s.push_back("safety.stale=" + stale);
    return RunSafe(s);
  };
  const Outcome inflate = with("inflate"), keep = with("keep"), drop = with("drop");
  const SafetySummary& f = *inflate.summary.safety;
  EXPECT_EQ(Contacts(inflate.summary), 0);
  EXPECT_GT(f.beacons.dropped_loss, f.beacons.delivered);
  EXPECT_GT(f.stale_ticks, 0);
  EXPECT_GT(f.age_max, 1.0);
  ASSERT_TRUE(inflate.summary.proximity.min_separation);
  EXPECT_GT(*inflate.summary.proximity.min_separation, 0.1);  // min_distance
  EXPECT_GT(Contacts(keep.summary), 0);
  EXPECT_GT(Contacts(drop.summary), 0);
}

// A link_down event on r3's radio (world events, events.md) loses its beacons too: from 1 s on the others use
// r3's last position, older every tick (up to the 3 s left of the run), inflated, and nobody touches.
TEST(SafetyRadio, ALinkDownLosesTheBeaconsToo) {
  const Outcome o = RunSafe({"comms.loss=0", "events=[{at: 1.0, link_down: {robot: r3}}]"});
  const SafetySummary& f = *o.summary.safety;
  EXPECT_GT(f.beacons.dropped_down, 0);
  EXPECT_EQ(f.beacons.dropped_loss, 0);
  EXPECT_GT(f.age_max, 2.9);
  EXPECT_LT(f.age_max, 3.0 + 1e-9);
  EXPECT_GT(f.stale_ticks, 0);
  EXPECT_EQ(Contacts(o.summary), 0);
}

// The beacons' radio on one and two threads: the same run, bit for bit.
TEST(SafetyRadio, OneAndTwoThreadsGiveTheSameRun) {
  const std::vector<std::string> set = {"comms.loss=0.5", "comms.latency=0.02", "safety.beacon_period=0.05"};
  const Outcome one = RunSafe(set, 1), two = RunSafe(set, 2);
  for (std::size_t i = 0; i < one.poses.size(); ++i) {
    EXPECT_EQ(one.poses[i].x, two.poses[i].x) << i;
    EXPECT_EQ(one.poses[i].y, two.poses[i].y) << i;
  }
  EXPECT_EQ(one.summary.safety->beacons.delivered, two.summary.safety->beacons.delivered);
  EXPECT_EQ(one.summary.safety->age_mean, two.summary.safety->age_mean);
  EXPECT_EQ(one.summary.safety->active_ticks, two.summary.safety->active_ticks);
}

}  // namespace
}  // namespace formsim::runner
