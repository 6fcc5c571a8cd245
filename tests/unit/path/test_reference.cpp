// The reference motion: cruising, braking to rest exactly at the stop distance, a short stop.
#include <gtest/gtest.h>

#include <cmath>

#include "formsim/path/reference.hpp"

namespace formsim::path {
namespace {

constexpr double kExact = 1e-12;

TEST(ReferenceMotion, CruisesForeverWithoutAStop) {
  const ReferenceMotion r{0.5};
  EXPECT_DOUBLE_EQ(r.DistanceAt(10.0), 5.0);
  EXPECT_DOUBLE_EQ(r.SpeedAt(1e6), 0.5);
  EXPECT_TRUE(std::isinf(r.StopTime()));
}

TEST(ReferenceMotion, BrakesToRestExactlyAtTheStopDistance) {
  const ReferenceMotion r{1.0, 20.0, 0.5};  // braking distance 1 m, so it brakes from 19 m (19 s)
  EXPECT_NEAR(r.BrakeTime(), 19.0, kExact);
  EXPECT_NEAR(r.StopTime(), 21.0, kExact);
  EXPECT_NEAR(r.DistanceAt(19.0), 19.0, kExact);
  EXPECT_NEAR(r.SpeedAt(20.0), 0.5, kExact);
  EXPECT_NEAR(r.DistanceAt(20.0), 19.0 + 1.0 - 0.25, kExact);
  EXPECT_NEAR(r.DistanceAt(21.0), 20.0, kExact);
  EXPECT_NEAR(r.DistanceAt(100.0), 20.0, kExact);
  EXPECT_DOUBLE_EQ(r.SpeedAt(30.0), 0.0);
}

TEST(ReferenceMotion, AShortStopBrakesFromTheStartMoreGently) {
  const ReferenceMotion r{2.0, 1.0, 0.5};  // braking distance 4 m > 1 m
  EXPECT_NEAR(r.Braking(), 2.0, kExact);   // v^2 / (2 d)
  EXPECT_DOUBLE_EQ(r.BrakeTime(), 0.0);
  EXPECT_NEAR(r.StopTime(), 1.0, kExact);
  EXPECT_NEAR(r.DistanceAt(5.0), 1.0, kExact);
}

}  // namespace
}  // namespace formsim::path
