// The shipped obstacle worlds (docs/obstacles.md, "The shipped obstacle worlds"): with the safety layer as each
// world sets it the run has no contact, meets the world's own expect: and gets where the world is about (the
// robots through the gate, round the pillars, over the crossing); without it (safety.enabled: false) the
// obstacle or the other team really is in the way - at least one contact of the kind the world is about, which
// a world's expect: cannot say (its bounds on collisions are upper bounds). The 20-seed figures the worlds'
// thresholds come from are sweeps/world_seeds.yaml's; these runs are each world's own seed.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "formsim/runner/run_summary.hpp"
#include "formsim/runner/runner.hpp"
#include "formsim/runner/simulation.hpp"
#include "formsim/scenario/scenario.hpp"

namespace formsim::runner {
namespace {

const std::string kWorlds = std::string(FORMSIM_SOURCE_DIR) + "/worlds/";

struct Outcome {
  RunSummary summary;
  RunJudgement judgement;
  SimState end;  // the state at the end of the run
};

Outcome RunWorld(const std::string& world, const std::vector<std::string>& sets = {}) {
  std::vector<scenario::Override> overrides;
  for (const std::string& s : sets) overrides.push_back(scenario::ParseOverride(s, {"--set " + s, 0, 0, ""}));
  const PreparedWorld w = Prepare(kWorlds + world + ".yaml", overrides);
  Simulation sim(w);
  sim.Run();
  Outcome o{Summarize(sim, "complete", {}, {}), {}, sim.state()};
  o.judgement = Judge(o.summary, w.scenario.expect);
  return o;
}

// Without the layer: each world up to shortly after its first contact. The durations [s] are the latest first
// contact over seeds 1-20 of the world without the layer (sweeps/world_seeds.yaml's worlds with
// --set safety.enabled=false), plus 2 s: so the check stays short and still fails if the obstacle stops being
// in the way.
struct WithoutLayer {
  const char* world;
  const char* duration;  // [s], as --set text
  bool robot_robot;      // the contact the world is about: between robots (else with an obstacle)
};

void ExpectAContactWithoutTheLayer(const WithoutLayer& c) {
  const Outcome o = RunWorld(c.world, {"safety.enabled=false", std::string("duration=") + c.duration});
  ASSERT_EQ(o.summary.status, "complete");
  EXPECT_FALSE(o.summary.safety.has_value());
  const ContactTotals& kind = c.robot_robot ? o.summary.proximity.robot_robot : o.summary.proximity.robot_obstacle;
  EXPECT_GE(kind.events, 1) << c.world << ": without the safety layer nothing is in the way";
}

// With the layer: no contact, the world's own expect: holds (collisions_max 0 and its distance bounds among
// them), and no robot-tick was stopped on an infeasible QP.
Outcome ExpectSafeWithTheLayer(const std::string& world) {
  Outcome o = RunWorld(world);
  EXPECT_EQ(o.summary.status, "complete");
  EXPECT_EQ(o.summary.proximity.robot_robot.events + o.summary.proximity.robot_obstacle.events, 0) << world;
  EXPECT_TRUE(o.judgement.Passed()) << world << ": " << (o.judgement.Failures().empty() ? "" : o.judgement.Failures()[0]);
  EXPECT_FALSE(o.judgement.expectations.empty());
  bool bounds_collisions = false;
  for (const ExpectationResult& e : o.judgement.expectations) bounds_collisions |= e.metric == "collisions_max" && e.limit == 0.0;
  EXPECT_TRUE(bounds_collisions) << world << ": its expect: must hold collisions_max: 0";
  EXPECT_TRUE(o.summary.safety.has_value());
  if (o.summary.safety) {
    EXPECT_GT(o.summary.safety->active_ticks, 0) << world << ": the layer never acted";
    EXPECT_EQ(o.summary.safety->infeasible_ticks, 0) << world;
  }
  return o;
}

// obstacle_gate: the walls end at x = 7 m; every robot ends well beyond them: it squeezed through rather than
// stopping in front of the gate.
constexpr double kGateEndX = 7.0;        // [m], the walls' ends (worlds/obstacle_gate.yaml)
constexpr double kBeyondTheGateM = 5.0;  // [m] past them (measured: the last robot rests 9.4 m past, seed 1)

TEST(ObstacleWorlds, GateTheRobotsSqueezeThroughWithTheLayer) {
  const Outcome o = ExpectSafeWithTheLayer("obstacle_gate");
  for (const RobotSimState& r : o.end.robots) EXPECT_GT(r.truth.pose.x, kGateEndX + kBeyondTheGateM);
}

TEST(ObstacleWorlds, GateWithoutTheLayerTheWallsAreHit) { ExpectAContactWithoutTheLayer({"obstacle_gate", "8", false}); }

// obstacle_pillars: every robot keeps going round its circle (no robot stuck at a pillar): its progress on
// the base path (R = 1 m) at the end is at least one and a half laps (measured: 13.4 m and more of the
// reference's 15 m, 0.5 rad/s over 30 s, seed 1; a robot held at a pillar for 7 s would fall short).
constexpr double kLapsM = 1.5 * 2.0 * 3.141592653589793;  // [m] of base-path progress

TEST(ObstacleWorlds, PillarsTheRobotsGoRoundWithTheLayer) {
  const Outcome o = ExpectSafeWithTheLayer("obstacle_pillars");
  for (const RobotSimState& r : o.end.robots) EXPECT_GT(r.truth_error.sigma, kLapsM);
}

TEST(ObstacleWorlds, PillarsWithoutTheLayerArePassedThrough) { ExpectAContactWithoutTheLayer({"obstacle_pillars", "3", false}); }

// obstacle_crossing: both teams get over the crossing (the origin, at base progress 5.657 m for team a and
// 27.552 m for team b, half a lap further) and beyond: every robot's progress at the end is past its
// crossing by more than this [m] (measured: 9.4 m and more, seed 1).
constexpr double kCrossingA = 5.657, kCrossingB = 5.657 + 43.79016386975801 / 2;  // [m] of base progress
constexpr double kPastTheCrossingM = 5.0;

TEST(ObstacleWorlds, CrossingBothTeamsGetAcrossWithTheLayer) {
  const Outcome o = ExpectSafeWithTheLayer("obstacle_crossing");
  ASSERT_EQ(o.end.robots.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i)
    EXPECT_GT(o.end.robots[i].truth_error.sigma, (i < 2 ? kCrossingA : kCrossingB) + kPastTheCrossingM) << i;
}

TEST(ObstacleWorlds, CrossingWithoutTheLayerTheTeamsCollide) { ExpectAContactWithoutTheLayer({"obstacle_crossing", "6", true}); }

TEST(ObstacleWorlds, WallStartTheRobotTurnsAwayWithTheLayer) { ExpectSafeWithTheLayer("obstacle_wall_start"); }

TEST(ObstacleWorlds, WallStartWithoutTheLayerTheRobotHitsTheWall) {
  ExpectAContactWithoutTheLayer({"obstacle_wall_start", "2.5", false});
}

}  // namespace
}  // namespace formsim::runner
