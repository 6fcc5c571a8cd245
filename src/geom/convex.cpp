#include "formsim/geom/convex.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace formsim::geom {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Below this length [m] a direction is not used as a separating axis (coincident points).
constexpr double kTinyM = 1e-12;

// The closest point to x on the segment [p, q].
Vec2 OnSegment(Vec2 x, Vec2 p, Vec2 q) {
  const Vec2 d = q - p;
  const double l2 = Dot(d, d);
  if (l2 <= 0.0) return p;
  const double t = std::clamp(Dot(x - p, d) / l2, 0.0, 1.0);
  return p + t * d;
}

// The segments of a region's core: its edges (n >= 3), its one segment (n = 2), or its point (n = 1).
std::size_t SegmentCount(const Convex2& c) { return c.vertices.size() >= 3 ? c.vertices.size() : 1; }
std::pair<Vec2, Vec2> SegmentOf(const Convex2& c, std::size_t k) {
  const std::size_t n = c.vertices.size();
  if (n == 1) return {c.vertices[0], c.vertices[0]};
  return {c.vertices[k], c.vertices[(k + 1) % n]};
}

// The gap between the projections of a's and b's cores on the unit axis `n`, with the sign that puts b on
// the positive side when that gap is the larger one.
double Gap(const Convex2& a, const Convex2& b, Vec2 n, Vec2& towards_b) {
  double amin = kInf, amax = -kInf, bmin = kInf, bmax = -kInf;
  for (const Vec2& v : a.vertices) {
    const double s = Dot(n, v);
    amin = std::min(amin, s);
    amax = std::max(amax, s);
  }
  for (const Vec2& v : b.vertices) {
    const double s = Dot(n, v);
    bmin = std::min(bmin, s);
    bmax = std::max(bmax, s);
  }
  const double forward = bmin - amax, backward = amin - bmax;
  towards_b = forward >= backward ? n : Vec2{-n.x, -n.y};
  return std::max(forward, backward);
}

// The largest gap over a complete set of separating axes of the two cores (edge normals of polygons; a
// segment's normal and direction; the line between two points): > 0 iff the cores are apart.
double LargestGap(const Convex2& a, const Convex2& b, Vec2& axis) {
  double best = -kInf;
  auto consider = [&](Vec2 d, bool normal_of) {
    const double len = Norm(d);
    if (len < kTinyM) return;
    const Vec2 n = normal_of ? Vec2{d.y / len, -d.x / len} : Vec2{d.x / len, d.y / len};
    Vec2 oriented;
    const double g = Gap(a, b, n, oriented);
    if (g > best) {
      best = g;
      axis = oriented;
    }
  };
  for (const Convex2* c : {&a, &b}) {
    const std::size_t n = c->vertices.size();
    if (n >= 3) {
      for (std::size_t k = 0; k < n; ++k) consider(c->vertices[(k + 1) % n] - c->vertices[k], true);
    } else if (n == 2) {
      consider(c->vertices[1] - c->vertices[0], true);
      consider(c->vertices[1] - c->vertices[0], false);
    }
  }
  if (a.vertices.size() == 1 && b.vertices.size() == 1) consider(b.vertices[0] - a.vertices[0], false);
  if (best == -kInf) {  // two coincident points
    axis = {1.0, 0.0};
    best = 0.0;
  }
  return best;
}

}  // namespace

void TransformInto(const Convex2& local, const Pose2& pose, Convex2& out) {
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  out.vertices.resize(local.vertices.size());
  for (std::size_t k = 0; k < local.vertices.size(); ++k) {
    const Vec2 v = local.vertices[k];
    out.vertices[k] = {pose.x + c * v.x - s * v.y, pose.y + s * v.x + c * v.y};
  }
  out.radius = local.radius;
}

Convex2 Transformed(const Convex2& local, const Pose2& pose) {
  Convex2 out;
  TransformInto(local, pose, out);
  return out;
}

Aabb2 Bounds(const Convex2& c) {
  Aabb2 b{kInf, kInf, -kInf, -kInf};
  for (const Vec2& v : c.vertices) {
    b.min_x = std::min(b.min_x, v.x);
    b.min_y = std::min(b.min_y, v.y);
    b.max_x = std::max(b.max_x, v.x);
    b.max_y = std::max(b.max_y, v.y);
  }
  return {b.min_x - c.radius, b.min_y - c.radius, b.max_x + c.radius, b.max_y + c.radius};
}

double BoundingRadius(const Convex2& c, Vec2 centre) {
  double r = 0.0;
  for (const Vec2& v : c.vertices) r = std::max(r, Norm(v - centre));
  return r + c.radius;
}

Closest ClosestPoints(const Convex2& a, const Convex2& b) {
  Closest out;
  Vec2 axis;
  const double gap = LargestGap(a, b, axis);
  if (gap <= 0.0) {  // the cores overlap (or touch)
    out.distance = gap - a.radius - b.radius;
    out.normal = axis;
    return out;
  }
  // Apart: the closest pair is a vertex of one and a segment of the other.
  double best = kInf;
  for (std::size_t k = 0; k < SegmentCount(b); ++k) {
    const auto [p, q] = SegmentOf(b, k);
    for (const Vec2& v : a.vertices) {
      const Vec2 w = OnSegment(v, p, q);
      const double d = Norm(w - v);
      if (d < best) {
        best = d;
        out.on_a = v;
        out.on_b = w;
      }
    }
  }
  for (std::size_t k = 0; k < SegmentCount(a); ++k) {
    const auto [p, q] = SegmentOf(a, k);
    for (const Vec2& v : b.vertices) {
      const Vec2 w = OnSegment(v, p, q);
      const double d = Norm(w - v);
      if (d < best) {
        best = d;
        out.on_a = w;
        out.on_b = v;
      }
    }
  }
  out.normal = best > kTinyM ? (1.0 / best) * (out.on_b - out.on_a) : axis;
  out.on_a = out.on_a + a.radius * out.normal;
  out.on_b = out.on_b - b.radius * out.normal;
  out.distance = best - a.radius - b.radius;
  return out;
}

// ClosestPoints(a, b).distance, bit for bit, at a fraction of its cost (the proximity stage calls it for
// every pair of robots that may be near, every physics step):
//   - whether the cores overlap needs only one positive gap: the axes stop at the first (ClosestPoints
//     takes the largest, which is positive then too); when none is, every gap was computed and their
//     largest is the same number;
//   - apart, the distance is the smallest hypot over the vertex-segment pairs. hypot is evaluated only for
//     the pairs whose squared distance (a few ulps from the true square) is within kCandidateRel of the
//     smallest squared distance so far: any other pair is at least 4.9e-13 relatively farther (true
//     distances), far beyond hypot's 1-ulp error, so its hypot cannot be the smallest. kCandidateAbsM2 keeps
//     every pair within 1e-100 m when the squares underflow.
double Distance(const Convex2& a, const Convex2& b) {
  constexpr double kCandidateRel = 1e-12;
  constexpr double kCandidateAbsM2 = 1e-200;
  bool apart = false;
  double gap = -kInf;
  auto consider = [&](Vec2 d, bool normal_of) {
    const double len = Norm(d);
    if (len < kTinyM) return;
    const Vec2 n = normal_of ? Vec2{d.y / len, -d.x / len} : Vec2{d.x / len, d.y / len};
    Vec2 oriented;
    gap = std::max(gap, Gap(a, b, n, oriented));
    apart = gap > 0.0;
  };
  for (const Convex2* c : {&a, &b}) {
    const std::size_t n = c->vertices.size();
    if (n >= 3) {
      for (std::size_t k = 0; k < n && !apart; ++k) consider(c->vertices[(k + 1) % n] - c->vertices[k], true);
    } else if (n == 2) {
      consider(c->vertices[1] - c->vertices[0], true);
      if (!apart) consider(c->vertices[1] - c->vertices[0], false);
    }
    if (apart) break;
  }
  if (!apart && a.vertices.size() == 1 && b.vertices.size() == 1) consider(b.vertices[0] - a.vertices[0], false);
  if (!apart) return (gap == -kInf ? 0.0 : gap) - a.radius - b.radius;  // as ClosestPoints: the cores overlap
  double best = kInf, best_sq = kInf;
  auto pairs = [&](const Convex2& segs, const Convex2& verts) {
    for (std::size_t k = 0; k < SegmentCount(segs); ++k) {
      const auto [p, q] = SegmentOf(segs, k);
      for (const Vec2& v : verts.vertices) {
        const Vec2 e = OnSegment(v, p, q) - v;  // ClosestPoints' w - v
        const double sq = e.x * e.x + e.y * e.y;
        if (!(sq <= best_sq * (1.0 + kCandidateRel) + kCandidateAbsM2)) continue;
        best_sq = std::min(best_sq, sq);
        best = std::min(best, Norm(e));
      }
    }
  };
  pairs(b, a);
  pairs(a, b);
  return best - a.radius - b.radius;
}

double DistanceLowerBound(const Convex2& a, const Convex2& b, Vec2 u) {
  // Rounding: the projections here and Distance's own arithmetic each err by a few ulps of the largest
  // coordinate (|x| + |y|) and radius involved; kBoundRel is ~4500 ulps of that, kBoundAbsM an absolute floor.
  constexpr double kBoundRel = 1e-12;
  constexpr double kBoundAbsM = 1e-12;
  double amax = -kInf, bmin = kInf, size = a.radius + b.radius;
  for (const Vec2& v : a.vertices) {
    amax = std::max(amax, Dot(u, v));
    size = std::max(size, std::abs(v.x) + std::abs(v.y));
  }
  for (const Vec2& v : b.vertices) {
    bmin = std::min(bmin, Dot(u, v));
    size = std::max(size, std::abs(v.x) + std::abs(v.y));
  }
  return bmin - amax - a.radius - b.radius - (kBoundRel * size + kBoundAbsM);
}

Closest ClosestToPoint(const Convex2& a, Vec2 p) {
  Closest out;
  out.on_b = p;
  const std::size_t n = a.vertices.size();
  if (n >= 3) {  // inside the core: the least deep edge
    double depth = -kInf;
    Vec2 normal;
    for (std::size_t k = 0; k < n; ++k) {
      const Vec2 e = a.vertices[(k + 1) % n] - a.vertices[k];
      const double len = Norm(e);
      if (len < kTinyM) continue;
      const Vec2 nn{e.y / len, -e.x / len};
      const double s = Dot(nn, p - a.vertices[k]);
      if (s > depth) {
        depth = s;
        normal = nn;
      }
    }
    if (depth <= 0.0) {
      out.distance = depth - a.radius;
      out.normal = normal;
      out.on_a = p - (depth - a.radius) * normal;
      return out;
    }
  }
  double best = kInf;
  for (std::size_t k = 0; k < SegmentCount(a); ++k) {
    const auto [s, q] = SegmentOf(a, k);
    const Vec2 w = OnSegment(p, s, q);
    const double d = Norm(p - w);
    if (d < best) {
      best = d;
      out.on_a = w;
    }
  }
  out.normal = best > kTinyM ? (1.0 / best) * (p - out.on_a) : Vec2{1.0, 0.0};
  out.on_a = out.on_a + a.radius * out.normal;
  out.distance = best - a.radius;
  return out;
}

double SignedArea(const std::vector<Vec2>& points) {
  double a = 0.0;
  for (std::size_t k = 0; k < points.size(); ++k) a += Cross(points[k], points[(k + 1) % points.size()]);
  return 0.5 * a;
}

bool IsConvexCcw(const std::vector<Vec2>& points, std::size_t* bad) {
  const std::size_t n = points.size();
  if (n < 3) {
    if (bad) *bad = 0;
    return false;
  }
  double turning = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 e0 = points[(k + 1) % n] - points[k];
    const Vec2 e1 = points[(k + 2) % n] - points[(k + 1) % n];
    const double c = Cross(e0, e1);
    if (!(c > 0.0) || Norm(e0) < kTinyM) {
      if (bad) *bad = (k + 1) % n;
      return false;
    }
    turning += std::atan2(c, Dot(e0, e1));
  }
  // A convex polygon turns once around (a star of left turns would turn more than once).
  if (std::abs(turning - 2.0 * std::numbers::pi) > 1e-6) {
    if (bad) *bad = 0;
    return false;
  }
  return true;
}

}  // namespace formsim::geom
