// The pre-run checks of a world (formsim/runner/world_checks.hpp) through runner::Prepare: the shipped
// worlds raise no false alarm, and each check fires on the world written to trigger it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "formsim/control/local_problem.hpp"
#include "formsim/control/stability.hpp"
#include "formsim/runner/runner.hpp"

namespace formsim::runner {
namespace {

namespace fs = std::filesystem;
const fs::path kSource(FORMSIM_SOURCE_DIR);
const fs::path kChecks = kSource / "tests" / "data" / "check_worlds";

std::vector<CheckWarning> Of(const std::vector<CheckWarning>& all, const std::string& check) {
  std::vector<CheckWarning> out;
  std::copy_if(all.begin(), all.end(), std::back_inserter(out), [&](const CheckWarning& w) { return w.check == check; });
  return out;
}

// ValidateParams refuses a world whose local Hessians G_i are numerically singular (rcond below
// kMinHessianRcond); every shipped world's are far from that limit.
TEST(WorldChecks, ShippedWorldsLocalHessiansAreWellConditioned) {
  // Measured (2026-12-16): 3.88e-4 in turtlebot3_team.yaml, the least; 0.638 in the paper's worlds. Required:
  // a factor 1e6 above the limit (1e-6), so that a shipped world nearing it fails here first.
  constexpr double kShippedMarginOverLimit = 1e6;
  int n = 0;
  for (const auto& f : fs::directory_iterator(kSource / "worlds")) {
    if (f.path().extension() != ".yaml") continue;
    SCOPED_TRACE(f.path().string());
    const PreparedWorld w = Prepare(f.path().string());
    if (!w.scenario.controller.enabled) continue;
    const control::DmpcParams p = ControllerParams(w.scenario);
    const control::CouplingsByRobot own(p);
    double worst = 1.0;
    for (RobotId i = 0; i < p.N; ++i) worst = std::min(worst, control::LocalProblem(p, i, own.of(i)).hessian_rcond());
    std::printf("[measured] %s: smallest local Hessian rcond %.3g\n", f.path().filename().c_str(), worst);
    EXPECT_GE(worst, control::kMinHessianRcond * kShippedMarginOverLimit);
    ++n;
  }
  EXPECT_GE(n, 8);
}

// Every shipped world but low_grip.yaml (which is there to slide) and paper_constrained.yaml (motors just
// above the outer wheels' need, so that the limits bind), the swarm worlds (chains of 100 and 1000 robots,
// whose slowest modes are barely stable by nature) and lane_wedge*.yaml, obstacle_gate.yaml and
// obstacle_wall_start.yaml (which outlast their lanes on purpose, to rest at the end) passes every check
// without a warning.
TEST(WorldChecks, ShippedWorldsRaiseNoFalseAlarm) {
  int n = 0;
  for (const auto& f : fs::directory_iterator(kSource / "worlds")) {
    if (f.path().extension() != ".yaml") continue;
    SCOPED_TRACE(f.path().string());
    const PreparedWorld w = Prepare(f.path().string());
    for (const auto& x : w.warnings) std::printf("[warning] %s\n", x.Format().c_str());
    if (w.scenario.controller.enabled) {
      const auto def = w.scenario.formation.virtual_vehicle == scenario::VirtualVehicle::kTrajectory ? control::ErrorDefinition::kTrajectory
                                                                          : control::ErrorDefinition::kPathFollowing;
      std::printf("[measured] %s: closed-loop spectral radius %.10f per step\n", f.path().filename().c_str(),
                  control::CheckClosedLoop(ControllerParams(w.scenario), def).spectral_radius);
    }
    if (f.path().stem() == "low_grip") {
      EXPECT_EQ(w.warnings.size(), 2u);
      EXPECT_EQ(Of(w.warnings, "grip").size(), 2u);
    } else if (f.path().stem().string().rfind("swarm_", 0) == 0) {  // long chains: slow modes, warned as barely stable
      EXPECT_EQ(w.warnings.size(), Of(w.warnings, "closed_loop").size());
      for (const auto& x : Of(w.warnings, "closed_loop")) {  // within 1e-5 of 1 the distance from 1 is printed, not "1"
        if (std::abs(x.value - 1.0) < 1e-5) {
          EXPECT_NE(x.message.find("spectral radius 1 - "), std::string::npos) << x.message;
        }
      }
    } else if (f.path().stem().string().rfind("lane_wedge", 0) == 0 || f.path().stem() == "obstacle_gate" ||
               f.path().stem() == "obstacle_wall_start") {  // the run goes on after the lane ends
      EXPECT_EQ(w.warnings.size(), 1u);
      EXPECT_EQ(Of(w.warnings, "path_end").size(), 1u);
    } else if (f.path().stem() == "paper_constrained") {  // its motors are set just above the outer wheels' need
      EXPECT_EQ(w.warnings.size(), 2u);
      EXPECT_EQ(Of(w.warnings, "wheel_speed").size(), 2u);
    } else {
      EXPECT_TRUE(w.warnings.empty());
    }
    ++n;
  }
  EXPECT_GE(n, 8);
}

// The paper's 3 m/s on a 2 m circle on a mu = 0.3 floor: 4.5 m/s^2 needed, 2.94 available.
TEST(WorldChecks, GripWarningOnLowGripFloor) {
  const PreparedWorld w = Prepare((kSource / "worlds" / "low_grip.yaml").string());
  const auto grip = Of(w.warnings, "grip");
  ASSERT_EQ(grip.size(), 2u);  // r1 and r3 on the 2 m circle; r2 on 1 m needs 2.25 m/s^2 (77 %): no warning
  for (const auto& g : grip) {
    EXPECT_NEAR(g.value, 4.5, 1e-9);            // (1.5 * 2)^2 / 2
    EXPECT_NEAR(g.limit, 0.3 * 9.81, 1e-9);     // wheel 1.0 x ground 0.3, g = 9.81
    EXPECT_GT(g.where.line, 0);
    EXPECT_NE(g.Format().find("low_grip.yaml:"), std::string::npos);
    EXPECT_NE(g.message.find("mu = 0.3"), std::string::npos);
  }
  EXPECT_EQ(grip[0].where.key, "robots[0].path_radius");
  EXPECT_EQ(grip[1].where.key, "robots[2].path_radius");
}

TEST(WorldChecks, UnstableClosedLoopWarnsAndSuggestsSpeed) {
  const PreparedWorld w = Prepare((kChecks / "rovers_omega.yaml").string());
  const auto cl = Of(w.warnings, "closed_loop");
  ASSERT_EQ(cl.size(), 1u);
  EXPECT_GT(cl[0].value, 1.0);  // measured 1.05605
  EXPECT_NE(cl[0].message.find("unstable"), std::string::npos);
  EXPECT_NE(cl[0].message.find("use 'arc_progress: speed'"), std::string::npos);
  EXPECT_EQ(cl[0].where.key, "controller.arc_progress");
  EXPECT_GT(cl[0].where.line, 0);
  // The same team with arc_progress: speed is stable and gets no warning.
  EXPECT_TRUE(Prepare((kChecks / "rovers_speed.yaml").string()).warnings.empty());
}

TEST(WorldChecks, UnicycleBeyondTheRobotsLimitsAndInnerWheelReversing) {
  const PreparedWorld w = Prepare((kChecks / "unicycle_too_fast.yaml").string());
  const auto speed = Of(w.warnings, "wheel_speed");
  ASSERT_EQ(speed.size(), 1u);
  EXPECT_NEAR(speed[0].value, (6.0 + 3.0 * 0.15) / 0.05, 1e-9);  // 129 rad/s on the outer wheel
  EXPECT_NEAR(speed[0].limit, 100.0, 1e-12);
  EXPECT_NE(speed[0].message.find("unicycle plant has no limits"), std::string::npos);
  const auto inner = Of(w.warnings, "inner_wheel");
  ASSERT_EQ(inner.size(), 1u);
  EXPECT_EQ(inner[0].where.key, "robots[1].path_radius");
  EXPECT_NEAR(inner[0].limit, 0.15, 1e-12);
}

// On a path the demands peak where its curvature does: a 1 m corner at 1.9 m/s with a robot 0.6 m to the outside
// needs v_i^2 / R_i = (1.9 x 1.6)^2 / 1.6 of grip, and one 0.9 m to the inside has its inner wheel reversing.
TEST(WorldChecks, PathChecksFindTheTightestPlace) {
  const PreparedWorld w = Prepare((kChecks / "tight_corner.yaml").string());
  const auto grip = Of(w.warnings, "grip");
  ASSERT_EQ(grip.size(), 1u);
  EXPECT_EQ(grip[0].where.key, "robots[1].offset");
  EXPECT_NEAR(grip[0].value, 1.9 * 1.9 * 1.6, 1e-9);  // v_r^2 |k| (1 - k d) with k = 1, d = -0.6
  EXPECT_NE(grip[0].message.find("on its path at sigma ="), std::string::npos) << grip[0].message;
  const auto inner = Of(w.warnings, "inner_wheel");
  ASSERT_EQ(inner.size(), 1u);
  EXPECT_EQ(inner[0].where.key, "robots[2].offset");
  EXPECT_NEAR(inner[0].value, 0.1, 1e-9);  // the parallel's radius 1 - 0.9 m
  const auto end = Of(w.warnings, "path_end");
  ASSERT_EQ(end.size(), 1u);
  EXPECT_NE(end[0].message.find("rest there for the last"), std::string::npos) << end[0].message;
}

TEST(WorldChecks, InconsistentRingIsRefused) {
  try {
    Prepare((kSource / "tests" / "data" / "bad_worlds" / "inconsistent_ring.yaml").string());
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u);
    const Diagnostic& d = e.diagnostics()[0];
    EXPECT_EQ(d.where.key, "formation.edges[4].separation");
    EXPECT_NE(d.message.find("r5 -> r1 -> r2 -> r3 -> r4 -> r5"), std::string::npos);
  }
}

}  // namespace
}  // namespace formsim::runner
