// Waypoints smoothed into paths: corner geometry against closed forms and an independent integration,
// continuity, and every way of getting the definition wrong.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "formsim/path/path.hpp"

namespace formsim::path {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kExactM = 1e-9;  // a chain of ~20 pieces, each placed from the last one's end [m]

// A rectangle a x b, counter-clockwise from the origin.
WaypointsSpec Rectangle(double a, double b, double radius, double transition) {
  WaypointsSpec s;
  s.points = {{0, 0}, {a, 0}, {a, b}, {0, b}};
  s.closed = true;
  s.corner_radius = {radius};
  s.transition = transition;
  return s;
}

// sum over pieces of |end of piece k - start of piece k+1| and the heading/curvature jumps at the joins.
struct Joins {
  double gap = 0.0, heading_jump = 0.0, curvature_jump = 0.0;
};
Joins MeasureJoins(const Path& p) {
  Joins j;
  const auto pieces = p.pieces();
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    const Piece& a = pieces[k];
    const Frame end = p.At(a.s0 + a.length - 1e-12);
    const double next_s = k + 1 < pieces.size() ? pieces[k + 1].s0 : (p.closed() ? p.length() : -1.0);
    if (next_s < 0) continue;
    const Frame start = p.At(next_s);
    j.gap = std::max(j.gap, std::hypot(end.x - start.x, end.y - start.y));
    j.heading_jump = std::max(j.heading_jump, std::abs(std::remainder(end.heading - start.heading, 2 * kPi)));
    j.curvature_jump = std::max(j.curvature_jump, std::abs(end.curvature - start.curvature));
  }
  return j;
}

TEST(Waypoints, ArcCornersGiveTheClosedFormLength) {
  const double a = 6.0, b = 4.0, r = 1.0;
  const Path p = Path::Waypoints(Rectangle(a, b, r, 0.0));
  EXPECT_TRUE(p.closed());
  // Each 90-degree corner replaces 2 r of straight by a quarter circle.
  EXPECT_NEAR(p.length(), 2.0 * (a + b) - 8.0 * r + 2.0 * kPi * r, kExactM);
  EXPECT_NEAR(p.turning(), 2.0 * kPi, kExactM);
  // sigma = 0 leaves the first corner: on the first leg, r along it.
  const Frame f0 = p.At(0.0);
  EXPECT_NEAR(f0.x, r, kExactM);
  EXPECT_NEAR(f0.y, 0.0, kExactM);
  const Joins j = MeasureJoins(p);
  EXPECT_LT(j.gap, kExactM);
  EXPECT_LT(j.heading_jump, 1e-9);
  EXPECT_NEAR(j.curvature_jump, 1.0 / r, 1e-9);  // tangent continuous only: the curvature jumps
  EXPECT_DOUBLE_EQ(p.MaxCurvature().value, 1.0 / r);
}

TEST(Waypoints, ClothoidCornersAreCurvatureContinuousAndMatchAnIndependentIntegration) {
  const Path p = Path::Waypoints(Rectangle(8.0, 5.0, 1.0, 0.5));
  const Joins j = MeasureJoins(p);
  EXPECT_LT(j.gap, kExactM);
  EXPECT_LT(j.heading_jump, 1e-9);
  EXPECT_LT(j.curvature_jump, 1e-9);
  // The first corner's clothoid, integrated here by composite Simpson at 1e-4 m steps from its start.
  const auto pieces = p.pieces();
  const Piece* cl = nullptr;
  for (const Piece& q : pieces)
    if (q.type == Piece::Type::kClothoid) { cl = &q; break; }
  ASSERT_NE(cl, nullptr);
  EXPECT_NEAR(cl->length, 2.0 * 1.0 * (0.5 * 0.5 * 0.5 * kPi), 1e-12);  // Ls = 2 R ts, ts = f D / 2
  double x = cl->x0, y = cl->y0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const double u0 = cl->length * k / n, u1 = cl->length * (k + 1) / n, um = 0.5 * (u0 + u1);
    x += (u1 - u0) / 6 * (std::cos(cl->HeadingAt(u0)) + 4 * std::cos(cl->HeadingAt(um)) + std::cos(cl->HeadingAt(u1)));
    y += (u1 - u0) / 6 * (std::sin(cl->HeadingAt(u0)) + 4 * std::sin(cl->HeadingAt(um)) + std::sin(cl->HeadingAt(u1)));
  }
  const Frame e = p.At(cl->s0 + cl->length);
  EXPECT_NEAR(e.x, x, 1e-11);
  EXPECT_NEAR(e.y, y, 1e-11);
  // Every corner's blend starts and ends on its legs: the path touches y = 0 on the first leg and x = 8 on the second.
  for (double s = 0.0; s < p.length(); s += 0.01) {
    const Frame f = p.At(s);
    EXPECT_GE(f.x, -kExactM);
    EXPECT_LE(f.x, 8.0 + kExactM);
    EXPECT_GE(f.y, -kExactM);
    EXPECT_LE(f.y, 5.0 + kExactM);
  }
}

TEST(Waypoints, OpenPathsStartAtTheFirstPointAndEndAtTheLast) {
  WaypointsSpec s;
  s.points = {{0, 0}, {10, 0}, {10, 10}};
  s.corner_radius = {2.0};
  s.transition = 1.0;
  const Path p = Path::Waypoints(s);
  EXPECT_FALSE(p.closed());
  EXPECT_NEAR(p.At(0).x, 0.0, kExactM);
  const Frame e = p.At(p.length());
  EXPECT_NEAR(e.x, 10.0, kExactM);
  EXPECT_NEAR(e.y, 10.0, kExactM);
  EXPECT_NEAR(e.heading, 0.5 * kPi, 1e-12);
  EXPECT_NEAR(p.MaxCurvature().value, 0.5, 1e-12);  // two clothoids meeting at 1 / corner radius
}

TEST(Waypoints, AFigureEightTurnsBothWaysAndNotAtAll) {
  WaypointsSpec s;
  s.points = {{-4, -2}, {4, 2}, {4, -2}, {-4, 2}};
  s.closed = true;
  s.corner_radius = {0.8};
  const Path p = Path::Waypoints(s);
  EXPECT_NEAR(p.turning(), 0.0, 1e-9);
  EXPECT_GT(p.MaxCurvature().value, 0.0);
  EXPECT_LT(p.MinCurvature().value, 0.0);
}

TEST(Waypoints, ProjectionFindsTheFootOfThePerpendicularNearTheHint) {
  const Path p = Path::Waypoints(Rectangle(8.0, 5.0, 1.5, 0.5));
  for (double s = 0.05; s < p.length(); s += 0.37) {
    const Frame f = p.At(s);
    const Point q{f.x - 0.3 * std::sin(f.heading), f.y + 0.3 * std::cos(f.heading)};  // 0.3 m to the left
    const double got = p.Project(q, s + 0.4);
    EXPECT_NEAR(got, s, 1e-7) << "at sigma " << s;
  }
  // Laps: a hint one lap on gives the same point one lap on.
  const Frame f = p.At(3.0);
  EXPECT_NEAR(p.Project({f.x, f.y}, 3.0 + p.length()), 3.0 + p.length(), 1e-9);
}

TEST(Waypoints, EveryWayOfGettingItWrongIsNamed) {
  auto problems = [](WaypointsSpec s) { return CheckWaypoints(s); };
  WaypointsSpec one;
  one.points = {{0, 0}};
  one.corner_radius = {1};
  ASSERT_EQ(problems(one).size(), 1u);
  EXPECT_NE(problems(one)[0].message.find("at least 2 points"), std::string::npos);

  WaypointsSpec repeat;
  repeat.points = {{0, 0}, {5, 0}, {5, 0}, {5, 5}};
  repeat.corner_radius = {1};
  const auto r = problems(repeat);
  ASSERT_FALSE(r.empty());
  EXPECT_EQ(r[0].point, 2);
  EXPECT_NE(r[0].message.find("repeats point 1"), std::string::npos);

  WaypointsSpec hairpin;
  hairpin.points = {{0, 0}, {5, 0}, {0, 0.0000001}};
  hairpin.corner_radius = {1};
  const auto h = problems(hairpin);
  ASSERT_FALSE(h.empty());
  EXPECT_NE(h[0].message.find("turns back on itself at point 1"), std::string::npos);

  WaypointsSpec tight = Rectangle(3.0, 3.0, 2.0, 0.0);  // setbacks 2 + 2 on a 3 m leg
  const auto t = problems(tight);
  ASSERT_FALSE(t.empty());
  EXPECT_NE(t[0].message.find("does not fit"), std::string::npos) << t[0].message;
  EXPECT_NE(t[0].message.find("corner_radius 1.5 m"), std::string::npos) << t[0].message;

  WaypointsSpec count = Rectangle(6, 4, 1, 0.5);
  count.corner_radius = {1, 1};
  EXPECT_NE(problems(count)[0].message.find("one radius for every corner (4)"), std::string::npos);

  WaypointsSpec transition = Rectangle(6, 4, 1, 1.5);
  EXPECT_NE(problems(transition)[0].message.find("[0, 1]"), std::string::npos);
}

}  // namespace
}  // namespace formsim::path
