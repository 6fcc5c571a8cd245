// Parallel paths (a robot's path at an offset from the base path): points, arc length, curvature and
// projections against closed forms and finite differences; the paper's concentric circles operation for
// operation as formsim computed them before paths were general.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>

#include "formsim/core/types.hpp"
#include "formsim/path/path.hpp"

namespace formsim::path {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kExactM = 1e-9;

std::shared_ptr<const Path> Track() {
  WaypointsSpec s;
  s.points = {{0, 0}, {10, 0}, {10, 6}, {0, 6}};
  s.closed = true;
  s.corner_radius = {1.5};
  s.transition = 0.6;
  return std::make_shared<const Path>(Path::Waypoints(s));
}

TEST(ParallelPath, PointsAreTheBaseShiftedAlongItsNormal) {
  const auto base = Track();
  const ParallelPath inner(base, 0.5);  // left of a counter-clockwise track: inside
  for (double s = 0.0; s < base->length(); s += 0.9) {
    const Frame b = base->At(s), f = inner.At(s);
    EXPECT_NEAR(f.x, b.x - 0.5 * std::sin(b.heading), 1e-12);
    EXPECT_NEAR(f.y, b.y + 0.5 * std::cos(b.heading), 1e-12);
    EXPECT_NEAR(f.curvature, b.curvature / (1.0 - 0.5 * b.curvature), 1e-12);
    EXPECT_NEAR(inner.SpeedRatio(s), 1.0 - 0.5 * b.curvature, 1e-12);
  }
}

TEST(ParallelPath, ArcLengthIsTheIntegralOfItsSpeedRatio) {
  const auto base = Track();
  for (double d : {-0.8, 0.0, 0.7}) {
    const ParallelPath p(base, d);
    // Sum the chords of the parallel curve at 1 mm steps over one lap.
    double len = 0.0;
    Frame prev = p.At(0.0);
    const int n = 40000;
    for (int k = 1; k <= n; ++k) {
      const Frame f = p.At(base->length() * k / n);
      len += std::hypot(f.x - prev.x, f.y - prev.y);
      prev = f;
    }
    EXPECT_NEAR(p.Arc(base->length()) - p.Arc(0.0), len, 1e-5) << "offset " << d;
    EXPECT_NEAR(p.Arc(base->length()), base->length() - d * 2.0 * kPi, 1e-9);  // sigma - d x total turning
  }
}

TEST(ParallelPath, ProjectionGivesProgressLateralOffsetAndTurnRadius) {
  const auto base = Track();
  const ParallelPath p(base, 0.5);
  for (double s = 0.1; s < base->length(); s += 0.61) {
    const Frame b = base->At(s);
    const double lat_base = 0.8;  // the point is 0.8 m left of the base, so 0.3 m left of this path
    const Point q{b.x - lat_base * std::sin(b.heading), b.y + lat_base * std::cos(b.heading)};
    const Foot f = p.Project(q, s - 0.3);
    EXPECT_NEAR(f.sigma, s, 1e-7);
    EXPECT_NEAR(f.lateral, 0.3, 1e-7);
    EXPECT_NEAR(f.arc, p.Arc(s), 1e-7);
    if (b.curvature != 0.0) EXPECT_NEAR(f.turn_radius, (1.0 - b.curvature * lat_base) / b.curvature, 1e-6);
    else EXPECT_TRUE(std::isinf(f.turn_radius));
    EXPECT_DOUBLE_EQ(f.param, f.sigma);
  }
}

TEST(ParallelPath, ACuspIsWhereTheSpeedRatioReachesZero) {
  const auto base = Track();  // corners of radius 1.5 m
  EXPECT_GT(ParallelPath(base, 1.4).MinSpeedRatio().value, 0.0);
  const ValueAt cusp = ParallelPath(base, 1.6).MinSpeedRatio();
  EXPECT_NEAR(cusp.value, 1.0 - 1.6 / 1.5, 1e-12);
  EXPECT_NEAR(base->CurvatureAt(cusp.sigma), 1.0 / 1.5, 1e-9);  // in a corner
  EXPECT_GT(ParallelPath(base, -5.0).MinSpeedRatio().value, 0.0);  // outside: never
}

// The formulas formsim used for the paper's circles before paths were general (control/error_state.cpp
// and path_following.cpp at 930f463), written out here, and the concentric path's projection must give
// the same bits: results on circles do not move.
TEST(ParallelPath, ConcentricCirclesReproduceThePaperFormulasBitForBit) {
  const auto base = std::make_shared<const Path>(Path::Circle({0.3, -0.2}, 1.0));
  for (double radius : {2.0, 1.0, 3.0, 0.7}) {
    const ParallelPath p = ParallelPath::Concentric(base, radius);
    double prev = 0.4;
    for (int k = 0; k < 50; ++k) {
      const Pose2 q{0.3 + 1.7 * std::cos(0.37 * k), -0.2 + 1.7 * std::sin(0.37 * k), 0.1 * k};
      const Foot f = p.Project({q.x, q.y}, prev);
      const double dx = q.x - 0.3, dy = q.y + 0.2;
      const double phi = UnwrapNear(std::atan2(dy, dx), prev);
      EXPECT_EQ(f.param, phi);
      EXPECT_EQ(f.arc, radius * phi);                      // s_i = R_i phi
      EXPECT_EQ(f.sigma, (1.0 / radius) * (radius * phi));  // (R / R_i) s_i, the Nash DMPC's coupling
      EXPECT_EQ(f.x, 0.3 + radius * std::cos(phi));
      EXPECT_EQ(f.y, -0.2 + radius * std::sin(phi));
      EXPECT_EQ(WrapAngle(f.heading), WrapAngle(phi + 0.5 * kPi));
      EXPECT_EQ(f.lateral, 1.0 * (radius - std::hypot(dx, dy)));
      EXPECT_EQ(f.turn_radius, std::hypot(dx, dy));
      EXPECT_EQ(f.radius, radius);
      prev = f.param;
    }
    EXPECT_EQ(p.circle_radius(), radius);
    EXPECT_EQ(p.offset(), 1.0 - radius);
  }
}

TEST(ParallelPath, ClockwiseCirclesMeasureProgressInTheirDirection) {
  const auto base = std::make_shared<const Path>(Path::Circle({0, 0}, 2.0, true));
  const ParallelPath outer(base, 0.5);  // left of clockwise travel: outside
  EXPECT_DOUBLE_EQ(outer.circle_radius(), 2.5);
  const Foot a = outer.Project({2.5, 0.0}, std::nan(""));
  const Foot b = outer.Project({0.0, -2.5}, a.param);  // a quarter turn clockwise
  EXPECT_NEAR(b.sigma - a.sigma, 2.0 * 0.5 * kPi, kExactM);  // base arc R x quarter turn
  EXPECT_NEAR(b.arc - a.arc, 2.5 * 0.5 * kPi, kExactM);
  EXPECT_NEAR(outer.Project({0.0, -3.0}, b.param).lateral, 0.5, kExactM);  // outside = left
}

}  // namespace
}  // namespace formsim::path
