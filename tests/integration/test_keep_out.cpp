// Keep-out constraints in the Nash DMPC (controller.keep_out; docs/controller.md, "Keep-out") on
// tests/data/worlds/keep_out_pillars.yaml: the paper's formation with a pillar touching r2's circle. Without
// keep-out r2 grazes the pillar (Bullet contact manifolds); with it r2 plans round it every lap and nothing
// touches. The figures of the keep-out QP are in the controller's summary.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "formsim/runner/run_summary.hpp"
#include "formsim/runner/runner.hpp"
#include "formsim/runner/simulation.hpp"
#include "formsim/scenario/scenario.hpp"

namespace formsim::runner {
namespace {

const std::string kWorld = std::string(FORMSIM_SOURCE_DIR) + "/tests/data/worlds/keep_out_pillars.yaml";

// Seed 1 (the world's). Without keep-out: 2 contact events with the pillar, smallest clearance -1.0 mm. With
// keep-out (margin 0.1 m): no event, smallest clearance 0.129 m; 111 robot-steps with an active keep-out row,
// none softened. The clearance bound is half the margin: the rows hold the robot's disc (its footprint's
// circumscribed circle about the axle) margin away at the predicted positions of the linear model, and the
// plant's footprint keeps more than that; half the margin leaves room for the linearization's error.
constexpr double kMinClearanceWithKeepOutM = 0.05;  // measured 0.129 m

RunSummary RunIt(const std::vector<scenario::Override>& set) {
  const PreparedWorld w = Prepare(kWorld, set);
  Simulation sim(w);
  sim.Run();
  return Summarize(sim, "complete", {}, {});
}

double Figure(const RunSummary& s, const std::string& name) {
  for (const control::Figure& f : s.controller->figures)
    if (f.name == name) return f.value;
  ADD_FAILURE() << "no figure " << name;
  return -1.0;
}

bool HasFigure(const RunSummary& s, const std::string& name) {
  for (const control::Figure& f : s.controller->figures)
    if (f.name == name) return true;
  return false;
}

TEST(KeepOut, WithoutItTheRobotGrazesThePillar) {
  const RunSummary s = RunIt({});
  EXPECT_GE(s.proximity.robot_obstacle.events, 1);
  ASSERT_TRUE(s.proximity.min_clearance.has_value());
  EXPECT_LT(*s.proximity.min_clearance, 0.0);
  EXPECT_EQ(s.proximity.min_clearance_robot, "r2");
  ASSERT_TRUE(s.controller.has_value());
  EXPECT_FALSE(HasFigure(s, "keep_out_steps_active"));  // off: no keep-out figures at all
}

TEST(KeepOut, WithItTheRobotPlansRoundThePillarWithoutContact) {
  const RunSummary s = RunIt({scenario::ParseOverride("controller.keep_out=true", {"--set", 0, 0, ""})});
  EXPECT_EQ(s.proximity.robot_obstacle.events, 0);
  EXPECT_EQ(s.proximity.robot_robot.events, 0);
  ASSERT_TRUE(s.proximity.min_clearance.has_value());
  EXPECT_GE(*s.proximity.min_clearance, kMinClearanceWithKeepOutM);
  ASSERT_TRUE(s.controller.has_value());
  EXPECT_GT(Figure(s, "keep_out_steps_active"), 0.0);
  EXPECT_GE(Figure(s, "keep_out_steps_near"), Figure(s, "keep_out_steps_active"));
  EXPECT_EQ(Figure(s, "keep_out_steps_softened"), 0.0);
  EXPECT_EQ(Figure(s, "keep_out_steps_dropped"), 0.0);
  EXPECT_GT(Figure(s, "keep_out_qp_solves"), 0.0);
  EXPECT_EQ(s.controller->not_converged_steps, 0);
}

}  // namespace
}  // namespace formsim::runner
