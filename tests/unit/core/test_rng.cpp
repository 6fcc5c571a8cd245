#include <gtest/gtest.h>

#include <cmath>

#include "formsim/core/rng.hpp"
#include "formsim/core/types.hpp"

namespace formsim {
namespace {

TEST(RngStream, SameSeedAndNameGiveSameSequence) {
  RngStream a(42, "robot0/gyro"), b(42, "robot0/gyro");
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.NextU64(), b.NextU64());
}

TEST(RngStream, DifferentNamesAreIndependentStreams) {
  RngStream a(42, "robot0/gyro"), b(42, "robot1/gyro");
  int equal = 0;
  for (int i = 0; i < 1000; ++i) equal += a.NextU64() == b.NextU64();
  EXPECT_EQ(equal, 0);
}

TEST(RngStream, GaussianMomentsMatch) {
  // 200k samples: standard error of the mean 0.0022, of the variance ~0.0032; 5-sigma bounds.
  constexpr int kSamples = 200000;
  constexpr double kMeanTol = 0.012, kVarTol = 0.016;
  RngStream r(7, "test");
  double sum = 0, sum2 = 0;
  for (int i = 0; i < kSamples; ++i) {
    const double g = r.Gaussian(0.0, 1.0);
    sum += g;
    sum2 += g * g;
  }
  const double mean = sum / kSamples, var = sum2 / kSamples - mean * mean;
  EXPECT_NEAR(mean, 0.0, kMeanTol);
  EXPECT_NEAR(var, 1.0, kVarTol);
}

TEST(Angles, WrapIntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(WrapAngle(3 * std::numbers::pi), std::numbers::pi);
  EXPECT_NEAR(WrapAngle(-std::numbers::pi / 2 - 4 * std::numbers::pi), -std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(UnwrapNear(0.1, 6.2), 0.1 + 2 * std::numbers::pi, 1e-12);
}

}  // namespace
}  // namespace formsim
