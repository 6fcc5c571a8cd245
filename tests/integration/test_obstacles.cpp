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

}  // namespace
}  // namespace formsim::runner
