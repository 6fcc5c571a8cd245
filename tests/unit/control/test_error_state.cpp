// Eq. 3 error state (both virtual-vehicle definitions), unwrapping, the command mapping, and the plant.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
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

// The circle of radius R about (cx, cy) as a robot's path (a base path at offset 0), counter-clockwise unless cw.
path::ParallelPath Circle(double cx, double cy, double R, bool cw = false) {
  return path::ParallelPath(std::make_shared<const path::Path>(path::Path::Circle({cx, cy}, R, cw)), 0.0);
}
// The pose on `p` at polar angle `angle` about its centre, heading the tangent of travel.
Pose2 OnCircle(const path::ParallelPath& p, double angle) {
  const double s = p.base().clockwise() ? -p.base().radius() * angle : p.base().radius() * angle;
  const path::Frame f = p.At(s);
  return {f.x, f.y, WrapAngle(f.heading)};
}
// A start at polar angle `angle` and distance `dist` from the centre, heading = tangent of travel - alpha_e.
Pose2 PolarStart(const path::ParallelPath& p, double angle, double dist, double alpha_e) {
  const double dir = p.base().clockwise() ? -1.0 : 1.0;
  return {p.base().center().x + dist * std::cos(angle), p.base().center().y + dist * std::sin(angle),
          WrapAngle(angle + dir * 0.5 * pi - alpha_e)};
}

TEST(ErrorState, OnThePathWithTangentHeadingIsZero) {
  const auto path = Circle(1.0, -2.0, 2.0);
  const Pose2 q = OnCircle(path, 0.7);
  const ErrorState e = PathFollowingError(q, path, 0.7);
  EXPECT_LT(e.x.norm(), kGeomTolM);
  EXPECT_NEAR(e.sigma, 2.0 * 0.7, kGeomTolM);
  EXPECT_NEAR(e.arc, 2.0 * 0.7, kGeomTolM);
}

TEST(ErrorState, Eq3SignsForARobotOutsideTheCircle) {
  // Robot at distance r > R on the +x axis, heading the ccw tangent (+y) minus alpha_e.
  const auto path = Circle(0.0, 0.0, 2.0);
  const double r = 2.4, a = -0.35;
  const Pose2 q = PolarStart(path, 0.0, r, a);
  EXPECT_NEAR(q.yaw, pi / 2 - a, kAngleTolRad);
  const ErrorState e = PathFollowingError(q, path, 0.0);
  // p - q = (R - r, 0); rotated by the robot's yaw: x_e = (R - r) sin(alpha_e), y_e = (r - R) cos(alpha_e).
  EXPECT_NEAR(e.x(0), (2.0 - r) * std::sin(a), kGeomTolM);
  EXPECT_NEAR(e.x(1), (r - 2.0) * std::cos(a), kGeomTolM);
  EXPECT_NEAR(e.x(2), a, kAngleTolRad);
}

TEST(ErrorState, ClockwiseFlipsTheCrossTrackSign) {
  const auto path = Circle(0.0, 0.0, 2.0, true);
  const Pose2 q = PolarStart(path, 0.0, 2.5, 0.0);
  EXPECT_NEAR(q.yaw, -pi / 2, kAngleTolRad);
  const ErrorState e = PathFollowingError(q, path, 0.0);
  EXPECT_NEAR(e.x(1), 2.0 - 2.5, kGeomTolM);  // y_e = R - r for clockwise travel
}

TEST(ErrorState, ProgressIsUnwrapped) {
  const auto path = Circle(0.0, 0.0, 1.0);
  double hint = PathFollowingError(OnCircle(path, 3.0), path, std::nan("")).hint;
  for (int k = 0; k < 20; ++k) {  // two full turns in steps of 0.7 rad
    const double ang = 3.0 + 0.7 * (k + 1);
    const ErrorState e = PathFollowingError(OnCircle(path, ang), path, hint);
    EXPECT_NEAR(e.hint, ang, kUnwrapTolRad);
    EXPECT_NEAR(e.sigma, ang, kUnwrapTolRad);
    hint = e.hint;
  }
}

TEST(ErrorState, ProgressRunsInTheDirectionOfTravel) {
  const auto cw = Circle(0.0, 0.0, 2.0, true);
  const ErrorState a = PathFollowingError(OnCircle(cw, 0.0), cw, std::nan(""));
  const ErrorState b = PathFollowingError(OnCircle(cw, -0.5), cw, a.hint);  // half a radian on, clockwise
  EXPECT_NEAR(b.sigma - a.sigma, 1.0, kGeomTolM);
}

TEST(ErrorState, TrajectoryVirtualVehicleMovesWithTheReference) {
  const auto path = Circle(0.0, 0.0, 2.0);
  const path::ReferenceMotion ref{3.0};  // 3 m/s on R = 2 m: omega_r = 1.5 rad/s
  const double phase0 = 0.2, t = 0.4;
  const double sigma_ref = TrajectoryProgress(ref, 2.0 * phase0, t);
  const Pose2 p = OnCircle(path, phase0 + 1.5 * t);
  const ErrorState on = TrajectoryError(p, path, sigma_ref, 0.8);
  EXPECT_LT(on.x.norm(), kGeomTolM);
  // A robot on the circle but behind its virtual vehicle by 0.1 rad: along-track error ~ +R sin(0.1) ahead.
  const Pose2 behind = OnCircle(path, phase0 + 1.5 * t - 0.1);
  const ErrorState e = TrajectoryError(behind, path, sigma_ref, 0.7);
  EXPECT_NEAR(e.x(0), 2.0 * std::sin(0.1), kGeomTolM);
  EXPECT_NEAR(e.x(1), 2.0 * (1 - std::cos(0.1)), kGeomTolM);  // p is to the robot's left (inside)
  EXPECT_NEAR(e.x(2), 0.1, kAngleTolRad);
}

TEST(ErrorState, TrajectoryOnALineStopsAtTheEnd) {
  const path::ParallelPath line(std::make_shared<const path::Path>(path::Path::Line({0, 0}, 0.0, 10.0)), 0.5);
  const path::ReferenceMotion ref{1.0, 8.0, 0.5};  // stops 8 m on
  const double s = TrajectoryProgress(ref, 1.0, 100.0);
  EXPECT_NEAR(s, 9.0, kGeomTolM);
  const ErrorState e = TrajectoryError({9.0, 0.5, 0.0}, line, s, std::nan(""));
  EXPECT_LT(e.x.norm(), kGeomTolM);  // at rest on its virtual vehicle, 0.5 m left of the base line
}

TEST(ErrorState, CommandMapping) {
  const Twist2 c = CommandFromInput(Eigen::Vector2d(0.3, -0.2), 0.1, StepReference{3.0, 1.5});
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
  const auto path = Circle(0.0, 0.0, 2.0);
  sim::UnicyclePlant plant({OnCircle(path, 0.0)}, 20);
  const Twist2 u{3.0, 1.5};
  for (int k = 0; k < 300; ++k) plant.Step(std::span<const Twist2>(&u, 1), 0.15);  // 45 s, ~10.7 turns
  const Pose2 q = plant.poses()[0];
  EXPECT_NEAR(std::hypot(q.x, q.y), 2.0, kPlantDriftTolM);
  EXPECT_NEAR(WrapAngle(std::atan2(q.y, q.x) - WrapAngle(1.5 * 45.0)), 0.0, kPlantDriftTolM);
}

}  // namespace
}  // namespace formsim::control
