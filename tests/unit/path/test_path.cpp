// Path kinds against their closed forms: circles, lines, arcs (frames, laps, extensions, projections).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "formsim/path/path.hpp"

namespace formsim::path {
namespace {

constexpr double kPi = std::numbers::pi;
// Closed-form values are computed with a few operations more or less than the path does [m, rad].
constexpr double kExactM = 1e-12;

TEST(PathCircle, FramesFollowTheCircleCounterClockwise) {
  const Path c = Path::Circle({1.0, -2.0}, 2.0);
  EXPECT_EQ(c.kind(), Kind::kCircle);
  EXPECT_TRUE(c.closed());
  EXPECT_NEAR(c.length(), 4.0 * kPi, kExactM);
  EXPECT_NEAR(c.turning(), 2.0 * kPi, kExactM);
  for (double s : {0.0, 1.0, 7.5, -3.0, 30.0}) {
    const Frame f = c.At(s);
    const double phi = s / 2.0;
    EXPECT_NEAR(f.x, 1.0 + 2.0 * std::cos(phi), kExactM) << s;
    EXPECT_NEAR(f.y, -2.0 + 2.0 * std::sin(phi), kExactM) << s;
    EXPECT_NEAR(f.heading, phi + 0.5 * kPi, kExactM) << s;  // continuous, not wrapped
    EXPECT_DOUBLE_EQ(f.curvature, 0.5);
  }
  EXPECT_TRUE(c.ConstantCurvature());
}

TEST(PathCircle, ClockwiseTurnsRight) {
  const Path c = Path::Circle({0.0, 0.0}, 1.0, true);
  const Frame f = c.At(0.5 * kPi);  // a quarter turn clockwise from (1, 0)
  EXPECT_NEAR(f.x, 0.0, kExactM);
  EXPECT_NEAR(f.y, -1.0, kExactM);
  EXPECT_NEAR(f.heading, -kPi, kExactM);
  EXPECT_DOUBLE_EQ(f.curvature, -1.0);
  EXPECT_NEAR(c.turning(), -2.0 * kPi, kExactM);
}

TEST(PathCircle, ProjectionIsThePolarArcUnwrappedNearTheHint) {
  const Path c = Path::Circle({0.0, 0.0}, 2.0);
  EXPECT_NEAR(c.Project({3.0, 3.0}, std::nan("")), 2.0 * 0.25 * kPi, kExactM);
  // Two laps on: the same point projects next to the hint.
  const double hint = 2.0 * (4.0 * kPi + 0.2);
  EXPECT_NEAR(c.Project({3.0, 3.0}, hint), 2.0 * (4.0 * kPi + 0.25 * kPi), kExactM);
}

TEST(PathLine, FramesAndTheStraightExtensionsBeyondItsEnds) {
  const Path l = Path::Line({1.0, 2.0}, 0.5 * kPi, 10.0);
  EXPECT_FALSE(l.closed());
  EXPECT_NEAR(l.length(), 10.0, kExactM);
  const Frame mid = l.At(4.0);
  EXPECT_NEAR(mid.x, 1.0, kExactM);
  EXPECT_NEAR(mid.y, 6.0, kExactM);
  EXPECT_DOUBLE_EQ(mid.curvature, 0.0);
  EXPECT_NEAR(l.At(-2.0).y, 0.0, kExactM);   // before the start, along the start tangent
  EXPECT_NEAR(l.At(13.0).y, 15.0, kExactM);  // after the end
  EXPECT_NEAR(l.Project({-4.0, 7.0}, 4.0), 5.0, kExactM);
  EXPECT_NEAR(l.Project({0.0, -3.0}, std::nan("")), -5.0, kExactM);  // the extension behind the start
  EXPECT_TRUE(l.ConstantCurvature());
}

TEST(PathArc, EndsWhereItsSweepSays) {
  const double a0 = 0.3, sweep = -1.2, r = 3.0;
  const Path a = Path::Arc({-1.0, 1.0}, r, a0, sweep);
  EXPECT_NEAR(a.length(), r * 1.2, kExactM);
  const Frame e = a.At(a.length());
  EXPECT_NEAR(e.x, -1.0 + r * std::cos(a0 + sweep), kExactM);
  EXPECT_NEAR(e.y, 1.0 + r * std::sin(a0 + sweep), kExactM);
  EXPECT_NEAR(e.heading, a0 + sweep - 0.5 * kPi, kExactM);  // clockwise: the tangent is the radius minus pi/2
  EXPECT_DOUBLE_EQ(e.curvature, -1.0 / r);
  // A point outside projects radially.
  const double s = a.Project({-1.0 + 5.0 * std::cos(-0.5), 1.0 + 5.0 * std::sin(-0.5)}, 1.0);
  EXPECT_NEAR(s, r * (a0 + 0.5), 1e-9);
}

TEST(PathPolyline, PointsLieOnTheParallelWithinTheChordError) {
  const Path c = Path::Circle({0.0, 0.0}, 2.0);
  constexpr double kChordM = 0.002;
  const auto pts = c.Polyline(0.5, kChordM);
  ASSERT_GT(pts.size(), 20u);
  for (const Point& p : pts) EXPECT_NEAR(std::hypot(p.x, p.y), 1.5, kExactM);
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {  // the sagitta of each chord within the bound
    const double chord = std::hypot(pts[k + 1].x - pts[k].x, pts[k + 1].y - pts[k].y);
    EXPECT_LE(1.5 - std::sqrt(1.5 * 1.5 - 0.25 * chord * chord), kChordM);
  }
  const auto [lo, hi] = c.Bounds(0.0);
  EXPECT_NEAR(lo.x, -2.0, 1e-3);
  EXPECT_NEAR(hi.y, 2.0, 1e-3);
}

// On the outside of a turn the parallel bends less than the path: the parallel 1 m outside a circle of 1 m
// (the paper's 2 m circle about its 1 m base path) is a 2 m circle, drawn with the points that needs, not
// with the millions a cusp would (the size of the offset mistaken for the inside's).
TEST(PathPolyline, TheOutsideOfATurnTakesThePointsItsOwnCurvatureNeeds) {
  const Path c = Path::Circle({0.0, 0.0}, 1.0);
  constexpr double kChordM = 0.002;
  const auto outside = c.Polyline(-1.0, kChordM);
  const auto same_circle = Path::Circle({0.0, 0.0}, 2.0).Polyline(0.0, kChordM);
  EXPECT_LE(outside.size(), same_circle.size() + 1);
  ASSERT_GT(outside.size(), 20u);
  for (const Point& p : outside) EXPECT_NEAR(std::hypot(p.x, p.y), 2.0, kExactM);
  for (std::size_t k = 0; k + 1 < outside.size(); ++k) {
    const double chord = std::hypot(outside[k + 1].x - outside[k].x, outside[k + 1].y - outside[k].y);
    EXPECT_LE(2.0 - std::sqrt(4.0 - 0.25 * chord * chord), kChordM);
  }
  const Path cw = Path::Circle({0.0, 0.0}, 1.0, /*clockwise=*/true);  // its outside is to the left
  EXPECT_LE(cw.Polyline(1.0, kChordM).size(), same_circle.size() + 1);
}

}  // namespace
}  // namespace formsim::path
