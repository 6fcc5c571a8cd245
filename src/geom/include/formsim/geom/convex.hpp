// Convex regions of the ground plane and the distances between them. A region is a convex polygon (its
// vertices counter-clockwise; one vertex is a point, two a segment) grown by a radius (a disc swept over
// it): a cylinder's footprint is one vertex and its radius, a box's its four corners and radius 0, a wall a
// rectangle. Units: metres; poses REP-103 (yaw counter-clockwise from +x).
#pragma once
#include <cstddef>
#include <vector>

#include "formsim/core/types.hpp"

namespace formsim::geom {

struct Vec2 {
  double x = 0.0, y = 0.0;
};
inline Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
inline Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
inline Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
inline double Dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
inline double Cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
inline double Norm(Vec2 a) { return std::hypot(a.x, a.y); }

// An axis-aligned box [m].
struct Aabb2 {
  double min_x = 0.0, min_y = 0.0, max_x = 0.0, max_y = 0.0;
};

struct Convex2 {
  std::vector<Vec2> vertices;  // counter-clockwise, at least one
  double radius = 0.0;         // [m] >= 0
};

// `local` placed at `pose` (rotated by yaw, then moved): `out` reuses its storage (no allocation once warm).
void TransformInto(const Convex2& local, const Pose2& pose, Convex2& out);
Convex2 Transformed(const Convex2& local, const Pose2& pose);
Aabb2 Bounds(const Convex2& c);
// The smallest radius about `centre` that holds the whole region [m].
double BoundingRadius(const Convex2& c, Vec2 centre);

// The closest points of two regions and their signed distance [m]: > 0 apart (exact); <= 0 overlapping,
// then minus the depth along the axis that separates them least (the exact penetration depth for two
// polygons, an estimate when a radius is involved). `normal` is the unit direction from a towards b (for
// overlapping regions: the direction b would move to separate). on_a, on_b: the closest points (apart).
struct Closest {
  double distance = 0.0;
  Vec2 normal{1.0, 0.0};
  Vec2 on_a, on_b;
};
Closest ClosestPoints(const Convex2& a, const Convex2& b);
double Distance(const Convex2& a, const Convex2& b);  // ClosestPoints(a, b).distance, bit for bit, cheaper
// A lower bound of Distance(a, b) as computed (its rounding included) from the regions' projections on the
// unit axis `u` pointing from a towards b: the separating-axis gap, O(vertices), for skipping Distance.
double DistanceLowerBound(const Convex2& a, const Convex2& b, Vec2 u);
// From the region to the point p: distance (negative inside) and the unit normal pointing towards p.
Closest ClosestToPoint(const Convex2& a, Vec2 p);

// Whether `points` is a simple convex polygon with its vertices counter-clockwise and no three in a line;
// when not, `bad` is the index of the first vertex where it turns the wrong way (or repeats).
bool IsConvexCcw(const std::vector<Vec2>& points, std::size_t* bad = nullptr);
// Signed area [m^2] (counter-clockwise positive).
double SignedArea(const std::vector<Vec2>& points);

}  // namespace formsim::geom
