// geom: distances between convex regions against closed forms (discs, boxes, a disc and a box, a point
// inside), footprints of each obstacle kind, convexity checks, and the grid broadphase's nearest region
// against a loop over every region.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "formsim/geom/convex.hpp"
#include "formsim/geom/nearest.hpp"
#include "formsim/geom/obstacle.hpp"

namespace formsim::geom {
namespace {

// Rounding in the distance computations [m]: a few ulps of the metre-sized coordinates used here.
constexpr double kTolM = 1e-12;

Convex2 Disc(double x, double y, double r) { return {{{x, y}}, r}; }
Convex2 Box(double x0, double y0, double x1, double y1) { return {{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, 0.0}; }

TEST(Distance, TwoDiscsAreCentreDistanceLessRadii) {
  EXPECT_NEAR(Distance(Disc(0, 0, 0.5), Disc(3, 4, 1.0)), 3.5, kTolM);
  const Closest c = ClosestPoints(Disc(0, 0, 0.5), Disc(3, 4, 1.0));
  EXPECT_NEAR(c.normal.x, 0.6, kTolM);
  EXPECT_NEAR(c.normal.y, 0.8, kTolM);
  EXPECT_NEAR(c.on_a.x, 0.3, kTolM);
  EXPECT_NEAR(c.on_b.y, 4.0 - 0.8, kTolM);
  // overlapping: minus the depth
  EXPECT_NEAR(Distance(Disc(0, 0, 1.0), Disc(1.5, 0, 1.0)), -0.5, kTolM);
}

TEST(Distance, BoxesAlongAnAxisAndAtACorner) {
  EXPECT_NEAR(Distance(Box(0, 0, 1, 1), Box(3, 0.5, 4, 2)), 2.0, kTolM);      // faces apart by 2 m
  EXPECT_NEAR(Distance(Box(0, 0, 1, 1), Box(4, 5, 5, 6)), 5.0, kTolM);        // corners (1,1)-(4,5): 3-4-5
  EXPECT_NEAR(Distance(Box(0, 0, 2, 2), Box(1.5, 0.5, 3, 1.5)), -0.5, kTolM); // 0.5 m deep
}

TEST(Distance, DiscAndBoxAndAPointInside) {
  EXPECT_NEAR(Distance(Disc(3, 0.5, 0.5), Box(0, 0, 1, 1)), 1.5, kTolM);
  EXPECT_NEAR(Distance(Disc(2, 2, 0.5), Box(0, 0, 1, 1)), std::sqrt(2.0) - 0.5, kTolM);
  const Closest in = ClosestToPoint(Box(0, 0, 2, 2), {1.5, 1.0});
  EXPECT_NEAR(in.distance, -0.5, kTolM);
  EXPECT_NEAR(in.normal.x, 1.0, kTolM);
}

TEST(Distance, IsSymmetricOnRandomRegions) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0), r(0.0, 0.5);
  for (int k = 0; k < 200; ++k) {
    const Convex2 a = Transformed(Box(-0.3, -0.2, 0.3, 0.2), {u(rng), u(rng), u(rng)});
    const Convex2 b = Disc(u(rng), u(rng), r(rng));
    EXPECT_NEAR(Distance(a, b), Distance(b, a), 1e-9);
  }
}

// A random convex region: a point, a segment, or the hull of 3-12 random points (a robot footprint has
// about 10), each possibly grown by a radius, somewhere in a 6 m square.
Convex2 RandomRegion(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-3.0, 3.0), s(-0.5, 0.5), r(0.0, 0.3);
  std::uniform_int_distribution<int> count(1, 12);
  const double cx = u(rng), cy = u(rng);
  const int n = count(rng);
  std::vector<Vec2> pts;
  for (int k = 0; k < n; ++k) pts.push_back({cx + s(rng), cy + s(rng)});
  Convex2 c;
  c.radius = rng() % 2 ? r(rng) : 0.0;
  if (n <= 2) {
    c.vertices = pts;
    return c;
  }
  // Monotone chain hull, counter-clockwise.
  std::sort(pts.begin(), pts.end(), [](Vec2 a, Vec2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  std::vector<Vec2> h(2 * pts.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && Cross(h[k - 1] - h[k - 2], pts[i] - h[k - 2]) <= 0) --k;
    h[k++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && Cross(h[k - 1] - h[k - 2], pts[i - 1] - h[k - 2]) <= 0) --k;
    h[k++] = pts[i - 1];
  }
  h.resize(k - 1);
  c.vertices = h;
  return c;
}

// Distance is ClosestPoints' distance to the last bit (the proximity stage's figures depend on it), apart and
// overlapping; DistanceLowerBound is never above it, on the line between the regions or any other axis.
TEST(Distance, IsClosestPointsDistanceBitForBitAndTheAxisBoundIsBelowIt) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-3.2, 3.2);
  int overlapping = 0, apart = 0, tight = 0;
  for (int k = 0; k < 20000; ++k) {
    const Convex2 a = RandomRegion(rng), b = RandomRegion(rng);
    const double d = Distance(a, b);
    ASSERT_EQ(d, ClosestPoints(a, b).distance) << "case " << k;  // exact equality on purpose
    (d > 0.0 ? apart : overlapping)++;
    const Vec2 ca = a.vertices[0], cb = b.vertices[0];
    const double len = Norm(cb - ca);
    if (len > 0.0) {
      const double lb = DistanceLowerBound(a, b, (1.0 / len) * (cb - ca));
      EXPECT_LE(lb, d) << "case " << k;
      if (d > 0.0 && lb > 0.9 * d) ++tight;
    }
    const double t = angle(rng);
    EXPECT_LE(DistanceLowerBound(a, b, {std::cos(t), std::sin(t)}), d) << "case " << k;
  }
  // Both branches are exercised, and the bound is often close to the distance (seed 11: 923 overlapping,
  // 19077 apart, 17260 of those with the bound above 0.9 d; asserted with about half of that as margin).
  EXPECT_GT(overlapping, 500);
  EXPECT_GT(apart, 10000);
  EXPECT_GT(tight, 8000);
}

TEST(Footprint, EachObstacleKind) {
  StaticBodyDef wall;
  wall.pose = {1.0, 1.0, std::atan2(1.0, 0.0)};  // along +y
  ShapeDef w;
  w.kind = ShapeKind::kWall;
  w.size = {4.0, 0.2};
  wall.shapes = {w};
  const Convex2 f = wall.Footprints()[0];
  const Aabb2 b = Bounds(f);
  EXPECT_NEAR(b.min_x, 0.9, kTolM);
  EXPECT_NEAR(b.max_x, 1.1, kTolM);
  EXPECT_NEAR(b.min_y, -1.0, kTolM);
  EXPECT_NEAR(b.max_y, 3.0, kTolM);
  ShapeDef c;
  c.kind = ShapeKind::kCylinder;
  c.radius = 0.3;
  StaticBodyDef pillar{"p", {2.0, -1.0, 0.0}, {c}, {}};
  const Convex2 pf = pillar.Footprints()[0];
  ASSERT_EQ(pf.vertices.size(), 1u);
  EXPECT_EQ(pf.vertices[0].x, 2.0);
  EXPECT_EQ(pf.radius, 0.3);
}

TEST(Convexity, NamesTheVertexThatTurnsTheWrongWay) {
  std::size_t bad = 99;
  EXPECT_TRUE(IsConvexCcw({{0, 0}, {1, 0}, {1, 1}, {0, 1}}));
  EXPECT_FALSE(IsConvexCcw({{0, 0}, {2, 0}, {1, 0.3}, {2, 2}, {0, 2}}, &bad));
  EXPECT_EQ(bad, 2u);
  EXPECT_LT(SignedArea({{0, 0}, {0, 1}, {1, 1}, {1, 0}}), 0.0);
}

// The grid's nearest region is the loop's, over random boxes and discs and random queries.
TEST(GridIndex, FindsTheNearestRegionAsALoopDoes) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-20.0, 20.0), s(0.05, 1.5);
  std::vector<Convex2> regions;
  std::vector<Aabb2> boxes;
  for (int k = 0; k < 300; ++k) {
    const double x = u(rng), y = u(rng);
    regions.push_back(k % 2 ? Disc(x, y, s(rng)) : Box(x, y, x + s(rng), y + s(rng)));
    boxes.push_back(Bounds(regions.back()));
  }
  GridIndex grid;
  grid.Build(boxes);
  GridQuery q;
  for (int k = 0; k < 200; ++k) {
    const Convex2 probe = Disc(1.5 * u(rng), 1.5 * u(rng), 0.2);
    double loop = std::numeric_limits<double>::infinity();
    for (const Convex2& r : regions) loop = std::min(loop, Distance(probe, r));
    double best = std::numeric_limits<double>::infinity();
    grid.Nearest(probe.vertices[0], probe.radius, q, [&](std::size_t id) {
      best = std::min(best, Distance(probe, regions[id]));
      return best;
    });
    EXPECT_EQ(best, loop) << "query " << k;
  }
}

}  // namespace
}  // namespace formsim::geom
