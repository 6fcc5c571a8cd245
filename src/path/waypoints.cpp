// Waypoints smoothed into a path: straight legs joined by clothoid-arc-clothoid corner blends (path.hpp).
//
// A corner of deflection D (the signed angle from the incoming leg to the outgoing one) with smallest radius
// R and transition share f is, in the frame of its start (heading 0 along the incoming leg):
//   a clothoid of length Ls = 2 R ts from curvature 0 to s/R (it turns ts = f |D| / 2),
//   an arc of length R (1 - f) |D| at curvature s/R,
//   the mirror clothoid back to curvature 0 (s = sign D).
// By symmetry it starts and ends at the same distance T (its setback) from the corner vertex; its end E lies
// on the outgoing leg, so T = E_y / sin D. Two corners fit on a leg of length L when T_a + T_b <= L.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "formsim/core/diagnostics.hpp"
#include "formsim/path/path.hpp"

namespace formsim::path {
namespace {

constexpr double kPi = std::numbers::pi;
// A corner whose deflection is below this is straight (no blend) [rad].
constexpr double kStraightCornerRad = 1e-9;
// A corner that turns back within this of a half turn cannot be rounded [rad].
constexpr double kHairpinMarginRad = 1e-3;
// Two consecutive waypoints closer than this are the same point [m].
constexpr double kSamePointM = 1e-9;
// Setbacks may exceed a leg by this much (rounding) [m].
constexpr double kFitSlackM = 1e-9;

struct Corner {
  double deflection = 0.0;  // [rad]
  double radius = 0.0;      // [m]
  double setback = 0.0;     // [m]
  std::vector<Piece> blend;  // in the frame of the corner's start (origin, heading 0)
};

std::string Fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

// The blend's pieces in its start frame, and its setback.
Corner MakeCorner(double deflection, double radius, double transition) {
  Corner c;
  c.deflection = deflection;
  c.radius = radius;
  if (std::abs(deflection) < kStraightCornerRad) return c;
  const double s = deflection > 0.0 ? 1.0 : -1.0;
  const double k = s / radius;
  const double ts = 0.5 * transition * std::abs(deflection);
  const double ls = 2.0 * radius * ts, la = radius * (1.0 - transition) * std::abs(deflection);
  if (ls > 0.0) c.blend.push_back({Piece::Type::kClothoid, 0.0, ls, 0.0, 0.0, 0.0, 0.0, k});
  if (la > 0.0) c.blend.push_back({Piece::Type::kArc, 0.0, la, 0.0, 0.0, 0.0, k, k});
  if (ls > 0.0) c.blend.push_back({Piece::Type::kClothoid, 0.0, ls, 0.0, 0.0, 0.0, k, 0.0});
  // Chain the pieces (start points and headings), each one's end evaluated as the path will evaluate it.
  double x = 0.0, y = 0.0, h = 0.0;
  for (Piece& p : c.blend) {
    p.x0 = x;
    p.y0 = y;
    p.heading0 = h;
    const Frame end = Path::FromPieces({p}, false).At(p.length);
    x = end.x;
    y = end.y;
    h = end.heading;
  }
  c.setback = y / std::sin(deflection);
  return c;
}

struct Geometry {
  std::vector<Corner> corners;  // per waypoint (straight corners at the ends of an open path)
  std::vector<double> legs;     // leg k from point k to point k+1 (mod n) [m]
  std::vector<double> dirs;     // its direction [rad]
};

Geometry Measure(const WaypointsSpec& spec) {
  Geometry g;
  const std::size_t n = spec.points.size();
  const std::size_t legs = spec.closed ? n : n - 1;
  for (std::size_t k = 0; k < legs; ++k) {
    const Point& a = spec.points[k];
    const Point& b = spec.points[(k + 1) % n];
    g.legs.push_back(std::hypot(b.x - a.x, b.y - a.y));
    g.dirs.push_back(std::atan2(b.y - a.y, b.x - a.x));
  }
  g.corners.resize(n);
  std::size_t corner = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const bool interior = spec.closed || (k > 0 && k + 1 < n);
    if (!interior) continue;
    const double in = g.dirs[(k + legs - 1) % legs], out = g.dirs[k % legs];
    const double d = std::remainder(out - in, 2.0 * kPi);
    const double r = spec.corner_radius.size() == 1 ? spec.corner_radius[0]
                     : corner < spec.corner_radius.size() ? spec.corner_radius[corner]
                                                           : 0.0;
    ++corner;
    g.corners[k].deflection = d;
    g.corners[k].radius = r;
    if (r > 0.0 && std::abs(d) < kPi - kHairpinMarginRad) g.corners[k] = MakeCorner(d, r, spec.transition);
  }
  return g;
}

std::size_t CornerCount(const WaypointsSpec& spec) {
  const std::size_t n = spec.points.size();
  return spec.closed ? n : (n >= 2 ? n - 2 : 0);
}

}  // namespace

std::vector<WaypointsProblem> CheckWaypoints(const WaypointsSpec& spec) {
  std::vector<WaypointsProblem> out;
  const std::size_t n = spec.points.size();
  const std::size_t need = spec.closed ? 3 : 2;
  if (n < need) {
    out.push_back({-1, "a " + std::string(spec.closed ? "closed" : "open") + " waypoints path needs at least " +
                           std::to_string(need) + " points, got " + std::to_string(n)});
    return out;
  }
  for (std::size_t k = 0; k < n; ++k)
    if (!std::isfinite(spec.points[k].x) || !std::isfinite(spec.points[k].y))
      out.push_back({static_cast<int>(k), "point " + std::to_string(k) + " is not finite"});
  if (!out.empty()) return out;
  const std::size_t legs = spec.closed ? n : n - 1;
  for (std::size_t k = 0; k < legs; ++k) {
    const Point& a = spec.points[k];
    const Point& b = spec.points[(k + 1) % n];
    if (std::hypot(b.x - a.x, b.y - a.y) < kSamePointM)
      out.push_back({static_cast<int>((k + 1) % n), "point " + std::to_string((k + 1) % n) + " repeats point " +
                                                        std::to_string(k) + " (a leg of zero length)"});
  }
  if (!(spec.transition >= 0.0 && spec.transition <= 1.0))
    out.push_back({-1, "'transition' = " + Fmt(spec.transition) + " must be in [0, 1]"});
  const std::size_t corners = CornerCount(spec);
  if (corners > 0 && spec.corner_radius.size() != 1 && spec.corner_radius.size() != corners)
    out.push_back({-1, "'corner_radius' needs one radius for every corner (" + std::to_string(corners) +
                           ") or one for all, got " + std::to_string(spec.corner_radius.size())});
  for (double r : spec.corner_radius)
    if (!(r > 0.0 && std::isfinite(r))) out.push_back({-1, "'corner_radius' = " + Fmt(r) + " must be positive"});
  if (!out.empty()) return out;
  const Geometry g = Measure(spec);
  for (std::size_t k = 0; k < n; ++k) {
    const Corner& c = g.corners[k];
    const bool interior = spec.closed || (k > 0 && k + 1 < n);
    if (interior && std::abs(c.deflection) >= kPi - kHairpinMarginRad)
      out.push_back({static_cast<int>(k), "the path turns back on itself at point " + std::to_string(k) +
                                              " (it turns by " + Fmt(c.deflection * 180.0 / kPi) +
                                              " deg): a corner cannot be rounded there"});
  }
  if (!out.empty()) return out;
  for (std::size_t k = 0; k < legs; ++k) {
    const Corner& a = g.corners[k];
    const Corner& b = g.corners[(k + 1) % n];
    const double need_m = a.setback + b.setback;
    if (need_m > g.legs[k] + kFitSlackM) {
      const double scale = g.legs[k] / need_m;
      std::string which = a.setback > 0 && b.setback > 0
                              ? "the corners at points " + std::to_string(k) + " and " + std::to_string((k + 1) % n) + " need " +
                                    Fmt(a.setback) + " + " + Fmt(b.setback) + " m"
                              : "the corner at point " + std::to_string(a.setback > 0 ? k : (k + 1) % n) + " needs " +
                                    Fmt(need_m) + " m";
      out.push_back({static_cast<int>(a.setback >= b.setback ? k : (k + 1) % n),
                     "corner radius does not fit: " + which + " of the " + Fmt(g.legs[k]) + " m leg from point " +
                         std::to_string(k) + " to point " + std::to_string((k + 1) % n) +
                         "; radii up to " + Fmt(scale) + " times the given ones fit (e.g. corner_radius " +
                         Fmt(scale * (a.setback >= b.setback ? a.radius : b.radius)) + " m)"});
    }
  }
  return out;
}

Path Path::Waypoints(const WaypointsSpec& spec) {
  FORMSIM_ASSERT(CheckWaypoints(spec).empty(), "Path::Waypoints: invalid waypoints (CheckWaypoints)");
  const Geometry g = Measure(spec);
  const std::size_t n = spec.points.size();
  const std::size_t legs = spec.closed ? n : n - 1;
  Path p;
  p.kind_ = Kind::kWaypoints;
  p.closed_ = spec.closed;
  double heading = g.dirs[0];  // continuous: each corner adds its deflection
  auto add_corner = [&](const Corner& c, Point at) {
    const double ch = std::cos(heading), sh = std::sin(heading);
    for (const Piece& b : c.blend) {
      Piece q = b;
      q.x0 = at.x + ch * b.x0 - sh * b.y0;
      q.y0 = at.y + sh * b.x0 + ch * b.y0;
      q.heading0 = heading + b.heading0;
      p.pieces_.push_back(q);
    }
    heading += c.deflection;
  };
  for (std::size_t k = 0; k < legs; ++k) {
    const Point& a = spec.points[k];
    const Point& b = spec.points[(k + 1) % n];
    const double dx = std::cos(g.dirs[k]), dy = std::sin(g.dirs[k]);
    const double t0 = g.corners[k].setback, t1 = g.corners[(k + 1) % n].setback;
    const double len = g.legs[k] - t0 - t1;
    if (len > kFitSlackM)
      p.pieces_.push_back({Piece::Type::kLine, 0.0, len, a.x + t0 * dx, a.y + t0 * dy, heading, 0.0, 0.0});
    const bool has_end_corner = spec.closed || k + 1 < legs;
    if (has_end_corner) add_corner(g.corners[(k + 1) % n], {b.x - t1 * dx, b.y - t1 * dy});
  }
  p.Finish();
  return p;
}

Path Path::FromPieces(std::vector<Piece> pieces, bool closed) {
  FORMSIM_ASSERT(!pieces.empty(), "Path::FromPieces: no pieces");
  for (const Piece& q : pieces) FORMSIM_ASSERT(q.length > 0.0 && std::isfinite(q.length), "Path::FromPieces: a piece's length must be positive");
  Path p;
  p.kind_ = Kind::kWaypoints;
  p.closed_ = closed;
  p.pieces_ = std::move(pieces);
  p.Finish();
  return p;
}

}  // namespace formsim::path
