#include <gtest/gtest.h>

#include "formsim/sim/diff_drive.hpp"

namespace formsim::sim {
namespace {

constexpr double kExact = 1e-12;

DriveModel TwoWheels() {
  DriveModel d;
  d.wheel_radius = 0.05;
  d.track = 0.3;
  d.max_speed = 100.0;
  d.wheels = {{0, "l", WheelSide::kLeft, 0.05, 1.0}, {1, "r", WheelSide::kRight, 0.05, -1.0}};
  return d;
}

TEST(DiffDrive, InverseAndForwardKinematicsAgree) {
  const DriveModel d = TwoWheels();
  double l, r;
  TwistToSideSpeeds(d, {3.0, 1.5}, l, r);
  EXPECT_NEAR(l, (3.0 - 1.5 * 0.15) / 0.05, kExact);
  EXPECT_NEAR(r, (3.0 + 1.5 * 0.15) / 0.05, kExact);
  const Twist2 t = SideSpeedsToTwist(d, l, r);
  EXPECT_NEAR(t.v, 3.0, kExact);
  EXPECT_NEAR(t.omega, 1.5, kExact);
}

TEST(DiffDrive, AxisSignIsApplied) {
  const WheelTargets w = TwistToWheelTargets(TwoWheels(), {1.0, 0.0});
  EXPECT_NEAR(w.speeds[0], 20.0, kExact);
  EXPECT_NEAR(w.speeds[1], -20.0, kExact);
  EXPECT_FALSE(w.saturated);
}

TEST(DiffDrive, SaturationKeepsCurvature) {
  const DriveModel d = TwoWheels();
  const WheelTargets w = TwistToWheelTargets(d, {6.0, 3.0});  // outer wheel (6 + 0.45) / 0.05 = 129 rad/s
  EXPECT_TRUE(w.saturated);
  EXPECT_NEAR(std::abs(w.speeds[1]), 100.0, kExact);
  const Twist2 t = SideSpeedsToTwist(d, w.speeds[0], -w.speeds[1]);
  EXPECT_NEAR(t.v / t.omega, 2.0, 1e-9) << "the path radius v / omega must be kept";
}

}  // namespace
}  // namespace formsim::sim
