// The CBF-QP safety filter (safety_filter.hpp) against closed forms: nothing near leaves the command alone;
// a wall ahead caps the steered point's forward speed at gamma h; a neighbour ahead at gamma h / (4 |d|);
// an obstacle beside a straight drive is inactive; a diagonal one projects the nominal velocity onto the
// barrier's half-plane; boxed in between two obstacles closer than the minimum distance the QP is
// infeasible and the command is stop, reported as such.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "formsim/control/safety_filter.hpp"

namespace formsim::control {
namespace {

// The QP's answers agree with the closed forms to round-off [m/s, rad/s].
constexpr double kTol = 1e-9;

geom::Convex2 Box(double x0, double y0, double x1, double y1) { return {{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, 0.0}; }

SafetyParams Params() {
  SafetyParams p;
  p.min_distance = 0.1;
  p.gamma = 2.0;
  p.offset = 0.05;
  p.horizon = 10.0;
  return p;
}
constexpr double kRadius = 0.2;  // the robot's footprint about its axle [m]
DriveLimits Unlimited() { return {0.05, 0.3}; }

TEST(SafetyFilter, NothingNearLeavesTheCommandAlone) {
  SafetyFilter f(Params(), kRadius, Unlimited());
  const SafetyOutcome o = f.Filter({0, 0, 0.3}, {1.0, 0.5}, {}, {});
  EXPECT_EQ(o.command.v, 1.0);
  EXPECT_EQ(o.command.omega, 0.5);
  EXPECT_FALSE(o.active);
  EXPECT_FALSE(o.infeasible);
  EXPECT_EQ(o.rows, 0);
}

TEST(SafetyFilter, AWallAheadCapsTheSpeedAtGammaH) {
  SafetyFilter f(Params(), kRadius, Unlimited());
  const std::vector<geom::Convex2> wall = {Box(1.0, -1.0, 1.2, 1.0)};
  // p = (0.05, 0); h = (1 - 0.05) - (0.1 + 0.2 + 0.05) = 0.6 m; u_x <= gamma h = 1.2 m/s
  const SafetyOutcome slow = f.Filter({0, 0, 0}, {1.0, 0.0}, {}, wall);
  EXPECT_FALSE(slow.active);  // 1 m/s is within the cap
  EXPECT_EQ(slow.command.v, 1.0);
  const SafetyOutcome fast = f.Filter({0, 0, 0}, {2.0, 0.0}, {}, wall);
  EXPECT_TRUE(fast.active);
  EXPECT_NEAR(fast.command.v, 1.2, kTol);
  EXPECT_NEAR(fast.command.omega, 0.0, kTol);
  EXPECT_NEAR(fast.change, 0.8, kTol);
  EXPECT_EQ(fast.rows, 1);
}

TEST(SafetyFilter, ANeighbourAheadTakesHalfTheBarrier) {
  SafetyFilter f(Params(), kRadius, Unlimited());
  const std::vector<SafetyNeighbour> nb = {{2.0, 0.0, 0.25}};
  // d = p - p_j = (-1.95, 0); reach = 0.1 + 0.25 + 0.25 = 0.6; h = 1.95^2 - 0.36;
  // -2 d_x u_x <= gamma/2 h  ->  u_x <= gamma h / (4 * 1.95)
  const double h = 1.95 * 1.95 - 0.36, cap = 2.0 * h / (4.0 * 1.95);
  const SafetyOutcome o = f.Filter({0, 0, 0}, {3.0, 0.0}, nb, {});
  EXPECT_TRUE(o.active);
  EXPECT_NEAR(o.command.v, cap, kTol);
  EXPECT_NEAR(o.command.omega, 0.0, kTol);
}

TEST(SafetyFilter, AnObstacleBesideAStraightDriveIsInactive) {
  SafetyFilter f(Params(), kRadius, Unlimited());
  const std::vector<geom::Convex2> side = {Box(-5.0, 0.5, 5.0, 0.7)};
  const SafetyOutcome o = f.Filter({0, 0, 0}, {1.5, 0.0}, {}, side);
  EXPECT_FALSE(o.active);
  EXPECT_EQ(o.command.v, 1.5);
  EXPECT_EQ(o.rows, 1);
}

// A pillar ahead-left: the barrier's row is a^T u <= b with a = -n; the answer is the projection of u_nom
// onto the half-plane, u = u_nom - (a^T u_nom - b) a (|a| = 1), mapped back to (v, omega).
TEST(SafetyFilter, ADiagonalObstacleProjectsOntoTheHalfPlane) {
  SafetyParams p = Params();
  SafetyFilter f(p, kRadius, Unlimited());
  const geom::Convex2 pillar{{{1.0, 1.0}}, 0.2};
  const std::vector<geom::Convex2> obs = {pillar};
  const double l = p.offset;
  const double px = l, py = 0.0;
  const double dx = px - 1.0, dy = py - 1.0, dist = std::hypot(dx, dy);
  const double nx = dx / dist, ny = dy / dist;  // from the pillar towards p
  const double h = dist - 0.2 - (p.min_distance + kRadius + l);
  const double ux = 3.0, uy = 0.0;  // v = 3 m/s straight ahead
  const double viol = -nx * ux - ny * uy - p.gamma * h;
  ASSERT_GT(viol, 0.0);  // the nominal command breaks the barrier
  const double qx = ux - viol * (-nx), qy = uy - viol * (-ny);
  const SafetyOutcome o = f.Filter({0, 0, 0}, {3.0, 0.0}, {}, obs);
  EXPECT_TRUE(o.active);
  EXPECT_NEAR(o.command.v, qx, kTol);
  EXPECT_NEAR(o.command.omega, qy / l, kTol);
  EXPECT_NEAR(o.change, viol, kTol);
}

// Two obstacles on either side nearer than the minimum distance: one barrier asks to move left at gamma |h|,
// the other right: no command satisfies both. The filter stops the robot and reports it.
TEST(SafetyFilter, BoxedInTheQpIsInfeasibleAndTheCommandIsStop) {
  SafetyFilter f(Params(), kRadius, Unlimited());
  const std::vector<geom::Convex2> walls = {Box(-2.0, 0.3, 2.0, 0.5), Box(-2.0, -0.5, 2.0, -0.3)};
  const SafetyOutcome o = f.Filter({0, 0, 0}, {1.0, 0.2}, {}, walls);
  EXPECT_TRUE(o.infeasible);
  EXPECT_TRUE(o.active);
  EXPECT_EQ(o.command.v, 0.0);
  EXPECT_EQ(o.command.omega, 0.0);
}

// With wheel limits the barrier's change stays within them; a nominal command already beyond them is not
// clipped for its own sake.
TEST(SafetyFilter, WheelLimitsBoundTheChangeNotTheNominal) {
  DriveLimits d{0.05, 0.3, 40.0};  // 2 m/s at the wheel
  SafetyFilter f(Params(), kRadius, d);
  const std::vector<geom::Convex2> far = {Box(50.0, -1.0, 51.0, 1.0)};  // within the horizon? no: h ~ 49.6 m
  const SafetyOutcome free = f.Filter({0, 0, 0}, {3.0, 0.0}, {}, far);
  EXPECT_EQ(free.command.v, 3.0);
  const std::vector<geom::Convex2> wall = {Box(1.0, -1.0, 1.2, 1.0)};
  const SafetyOutcome o = f.Filter({0, 0, 0}, {3.0, 0.0}, {}, wall);
  EXPECT_NEAR(o.command.v, 1.2, kTol);
  EXPECT_LE(std::abs(o.command.v) + std::abs(o.command.omega) * 0.15, 2.0 + kTol);
}

}  // namespace
}  // namespace formsim::control
