// Eq. 3 error state (both virtual-vehicle definitions), unwrapping, the command mapping, and the plant.
#include <gtest/gtest.h>

#include <numbers>

#include "formsim/control/error_state.hpp"
#include "formsim/sim/unicycle_plant.hpp"

namespace formsim::control {
namespace {

constexpr double kGeomTolM = 1e-12;     // closed-form geometry [m]
constexpr double kAngleTolRad = 1e-12;  // closed-form angles [rad]
// RK4 with 20 substeps over 0.15 s vs the exact arc [m]; the RK4 error is O(h^4) ~ 1e-11 at these speeds.
constexpr double kPlantTolM = 1e-9;
// Unwrapped angle after 20 steps of 0.7 rad (atan2 and sums of rounding) [rad].
constexpr double kUnwrapTolRad = 1e-9;
// Radius and phase drift of RK4 (20 substeps per 0.15 s) over 300 steps [m, rad].
constexpr double kPlantDriftTolM = 1e-6;
constexpr double pi = std::numbers::pi;

TEST(ErrorState, OnThePathWithTangentHeadingIsZero) {
  const CirclePath path{1.0, -2.0, 2.0, 1.5};
  const Pose2 q = PointOnCircle(path, 0.7);
  const ErrorState e = PathFollowingError(q, path, 0.7);
  EXPECT_LT(e.x.norm(), kGeomTolM);
  EXPECT_NEAR(e.s, 2.0 * 0.7, kGeomTolM);
}

TEST(ErrorState, Eq3SignsForARobotOutsideTheCircle) {
  // Robot at distance r > R on the +x axis, heading the ccw tangent (+y) minus alpha_e.
  const CirclePath path{0.0, 0.0, 2.0, 1.5};
  const double r = 2.4, a = -0.35;
  const Pose2 q = PoseFromPolarStart(path, 0.0, r, a);
  EXPECT_NEAR(q.yaw, pi / 2 - a, kAngleTolRad);
  const ErrorState e = PathFollowingError(q, path, 0.0);
  // p - q = (R - r, 0); rotated by the robot's yaw: x_e = (R - r) sin(alpha_e), y_e = (r - R) cos(alpha_e).
  EXPECT_NEAR(e.x(0), (2.0 - r) * std::sin(a), kGeomTolM);
  EXPECT_NEAR(e.x(1), (r - 2.0) * std::cos(a), kGeomTolM);
  EXPECT_NEAR(e.x(2), a, kAngleTolRad);
}

TEST(ErrorState, ClockwiseFlipsTheCrossTrackSign) {
  const CirclePath path{0.0, 0.0, 2.0, -1.5};
  const Pose2 q = PoseFromPolarStart(path, 0.0, 2.5, 0.0);
  EXPECT_NEAR(q.yaw, -pi / 2, kAngleTolRad);
  const ErrorState e = PathFollowingError(q, path, 0.0);
  EXPECT_NEAR(e.x(1), 2.0 - 2.5, kGeomTolM);  // y_e = R - r for clockwise travel
}

TEST(ErrorState, ArcPositionIsUnwrapped) {
  const CirclePath path{0.0, 0.0, 1.0, 1.5};
  double prev = PolarAngle(PointOnCircle(path, 3.0), path);
  for (int k = 0; k < 20; ++k) {  // two full turns in steps of 0.7 rad
    const double ang = 3.0 + 0.7 * (k + 1);
    const ErrorState e = PathFollowingError(PointOnCircle(path, ang), path, prev);
    EXPECT_NEAR(e.polar_angle, ang, kUnwrapTolRad);
    EXPECT_NEAR(e.s, ang, kUnwrapTolRad);
    prev = e.polar_angle;
  }
}

TEST(ErrorState, TrajectoryVirtualVehicleMovesAtOmegaR) {
  const CirclePath path{0.0, 0.0, 2.0, 1.5};
  const double phase0 = 0.2, t = 0.4;
  const Pose2 p = PointOnCircle(path, phase0 + 1.5 * t);
  const ErrorState on = TrajectoryError(p, path, t, phase0, 0.8);
  EXPECT_LT(on.x.norm(), kGeomTolM);
  // A robot on the circle but behind its virtual vehicle by 0.1 rad: along-track error ~ +R sin(0.1) ahead.
  const Pose2 behind = PointOnCircle(path, phase0 + 1.5 * t - 0.1);
  const ErrorState e = TrajectoryError(behind, path, t, phase0, 0.7);
  EXPECT_NEAR(e.x(0), 2.0 * std::sin(0.1), kGeomTolM);
  EXPECT_NEAR(e.x(1), 2.0 * (1 - std::cos(0.1)), kGeomTolM);  // p is to the robot's left (inside)
  EXPECT_NEAR(e.x(2), 0.1, kAngleTolRad);
}

TEST(ErrorState, CommandMapping) {
  const CirclePath path{0.0, 0.0, 2.0, 1.5};
  const Twist2 c = CommandFromInput(Eigen::Vector2d(0.3, -0.2), 0.1, path);
  EXPECT_NEAR(c.v, 3.0 * std::cos(0.1) - 0.3, kGeomTolM);
  EXPECT_NEAR(c.omega, 1.5 + 0.2, kAngleTolRad);
}

TEST(UnicyclePlant, Rk4MatchesExactArc) {
  const Pose2 q{0.3, -0.2, 0.4};
  for (const Twist2 u : {Twist2{3.0, 1.5}, Twist2{1.0, -2.0}, Twist2{2.0, 0.0}}) {
    const Pose2 a = sim::StepUnicycle(q, u, 0.15, 20), b = sim::ExactUnicycle(q, u, 0.15);
    EXPECT_NEAR(a.x, b.x, kPlantTolM);
    EXPECT_NEAR(a.y, b.y, kPlantTolM);
    EXPECT_NEAR(a.yaw, b.yaw, kPlantTolM);
  }
}

TEST(UnicyclePlant, ReferenceCommandStaysOnTheCircle) {
  const CirclePath path{0.0, 0.0, 2.0, 1.5};
  sim::UnicyclePlant plant({PointOnCircle(path, 0.0)}, 20);
  const Twist2 u{3.0, 1.5};
  for (int k = 0; k < 300; ++k) plant.Step(std::span<const Twist2>(&u, 1), 0.15);  // 45 s, ~10.7 turns
  const Pose2 q = plant.poses()[0];
  EXPECT_NEAR(std::hypot(q.x, q.y), 2.0, kPlantDriftTolM);
  EXPECT_NEAR(WrapAngle(std::atan2(q.y, q.x) - WrapAngle(1.5 * 45.0)), 0.0, kPlantDriftTolM);
}

}  // namespace
}  // namespace formsim::control
