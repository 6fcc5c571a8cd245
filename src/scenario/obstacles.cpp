#include "obstacles.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

namespace formsim::scenario::detail {
namespace {

// Default height of a prism [m]: above the chassis of the shipped robots (0.1-0.2 m tall).
constexpr double kDefaultHeightM = 0.5;
// Default wall thickness [m].
constexpr double kDefaultThicknessM = 0.1;
// Footprints farther than this from the origin are an input error [m] (worlds/README.md, "Ranges").
constexpr double kMaxPositionM = 10000.0;

std::string Fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::optional<geom::Vec2> Point(YamlMap& m, const std::string& key, bool required) {
  if (!m.Has(key)) {
    if (required) m.Error(key, "missing required key '" + key + "' ([x, y] in metres)");
    return std::nullopt;
  }
  const auto l = m.NumberList(key, 2, Range{}, "m");
  if (!l) return std::nullopt;
  return geom::Vec2{(*l)[0], (*l)[1]};
}

// `points`: three or more [x, y] making a convex polygon, either way round (stored counter-clockwise).
std::vector<geom::Vec2> Polygon(YamlMap& m) {
  std::vector<geom::Vec2> pts;
  const YAML::Node node = m.Child("points");
  if (!node.IsDefined() || !node.IsSequence() || node.size() < 3) {
    m.Error("points", "a 'polygon' needs 'points': a list of three or more [x, y] [m]");
    return pts;
  }
  for (std::size_t k = 0; k < node.size(); ++k) {
    double x, y;
    if (!node[k].IsSequence() || node[k].size() != 2 || !ParseNumber(node[k][0], x) || !ParseNumber(node[k][1], y)) {
      m.diags().Error(NodeLocation(node[k], m.file(), m.Path("points") + "[" + std::to_string(k) + "]"),
                      "expected a point [x, y] of finite numbers [m]");
      return {};
    }
    pts.push_back({x, y});
  }
  const bool reversed = geom::SignedArea(pts) < 0;
  if (reversed) std::reverse(pts.begin(), pts.end());
  std::size_t bad = 0;
  if (!geom::IsConvexCcw(pts, &bad)) {
    const std::size_t given = reversed ? pts.size() - 1 - bad : bad;  // as the file lists them
    m.diags().Error(NodeLocation(node[given], m.file(), m.Path("points") + "[" + std::to_string(given) + "]"),
                    "the polygon is not convex (or repeats a point, or has three in a line) at this point: give a "
                    "convex outline, and build a concave obstacle from several polygons");
    return {};
  }
  return pts;
}

ObstacleSpec ReadObstacle(const YAML::Node& node, std::size_t index, const std::string& file, Diagnostics& diags) {
  YamlMap m(node, "obstacles[" + std::to_string(index) + "]", file, diags);
  ObstacleSpec o;
  o.location = m.MapLocation();
  geom::StaticBodyDef& b = o.body;
  b.name = m.String("name", "obstacle" + std::to_string(index + 1));
  geom::ShapeDef s;
  if (!m.Has("kind")) {
    m.Error("kind", "missing required key 'kind' (one of: box, cylinder, wall, polygon)");
    return o;  // its other keys depend on the kind: not checked
  }
  const std::size_t before = diags.All().size();
  s.kind = m.Enum("kind", geom::ShapeKind::kBox, kObstacleKindNames);
  if (diags.All().size() > before) return o;  // an unknown kind: its other keys are not checked
  {
    if (s.kind == geom::ShapeKind::kBox) {
      if (const auto size = m.NumberList("size", 3, Range::Positive(), "m")) {
        s.size = {(*size)[0], (*size)[1]};
        s.height = (*size)[2];
      } else if (!m.Has("size")) {
        m.Error("size", "a 'box' needs 'size': [x, y, z] [m], each > 0");
      }
      if (m.Has("pose")) {
        YamlMap p(m.Child("pose"), m.Path("pose"), file, diags);
        b.pose = {p.Number("x", 0.0, {}, "m"), p.Number("y", 0.0, {}, "m"), p.Number("yaw", 0.0, {}, "rad")};
        p.Finish();
      }
    } else if (s.kind == geom::ShapeKind::kCylinder) {
      s.radius = m.RequiredNumber("radius", Range::Positive(), "m");
      s.height = m.Number("height", kDefaultHeightM, Range::Positive(), "m");
      if (const auto p = Point(m, "position", true)) b.pose = {p->x, p->y, 0.0};
    } else if (s.kind == geom::ShapeKind::kWall) {
      const auto from = Point(m, "from", true), to = Point(m, "to", true);
      const double thickness = m.Number("thickness", kDefaultThicknessM, Range::Positive(), "m");
      s.height = m.Number("height", kDefaultHeightM, Range::Positive(), "m");
      if (from && to) {
        const geom::Vec2 d = *to - *from;
        if (geom::Norm(d) <= 0.0) m.Error("to", "a wall's 'from' and 'to' must differ");
        b.pose = {0.5 * (from->x + to->x), 0.5 * (from->y + to->y), std::atan2(d.y, d.x)};
        s.size = {geom::Norm(d), thickness};
      }
    } else {
      s.points = Polygon(m);
      s.height = m.Number("height", kDefaultHeightM, Range::Positive(), "m");
    }
  }
  b.material.friction = m.Number("friction", b.material.friction, Range::NonNegative(), "");
  b.material.restitution = m.Number("restitution", b.material.restitution, Range::Closed(0, 1), "");
  m.Finish();
  b.shapes.push_back(std::move(s));
  return o;
}

}  // namespace

void ReadObstacles(YamlMap& top, Scenario& sc, Diagnostics& diags) {
  const YAML::Node list = top.Child("obstacles");
  if (!list.IsDefined() || list.IsNull()) return;
  if (!list.IsSequence()) {
    diags.Error(top.Location("obstacles"), "'obstacles' must be a list of {kind, ...}");
    return;
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < list.size(); ++i) {
    ObstacleSpec o = ReadObstacle(list[i], i, top.file(), diags);
    if (!names.insert(o.body.name).second) diags.Error(o.location, "duplicate obstacle name '" + o.body.name + "'");
    for (const geom::Convex2& f : o.body.Footprints()) {
      const geom::Aabb2 box = geom::Bounds(f);
      const double far = std::max({std::abs(box.min_x), std::abs(box.max_x), std::abs(box.min_y), std::abs(box.max_y)});
      if (f.vertices.empty()) continue;  // its shape was refused above
      if (!(far <= kMaxPositionM))
        diags.Error(o.location, "obstacle '" + o.body.name + "' reaches " + Fmt(far) + " m from the origin, beyond the " +
                                    Fmt(kMaxPositionM) + " m where single-precision Bullet is meaningful");
    }
    sc.obstacles.push_back(std::move(o));
  }
}

void ReadSafety(YamlMap& top, Scenario& sc, Diagnostics& diags) {
  const YAML::Node node = top.Child("safety");
  if (!node.IsDefined() || node.IsNull()) return;
  SafetySpec& s = sc.safety;
  s.location = top.Location("safety");
  if (node.IsScalar()) {
    s.enabled = top.Bool("safety", false);
    return;
  }
  YamlMap m(node, "safety", top.file(), diags);
  s.enabled = m.Bool("enabled", true);
  s.min_distance = m.Number("min_distance", s.min_distance, Range::NonNegative(), "m");
  s.gamma = m.Number("gamma", s.gamma, Range::Positive(), "1/s");
  s.offset = m.Number("offset", s.offset, Range::Positive(), "m");
  s.horizon = m.Number("horizon", s.horizon, Range::Positive(), "m");
  s.beacon_period = m.OptionalNumber("beacon_period", Range::Positive(), "s");
  if (s.beacon_period) {
    const double steps = *s.beacon_period / sc.physics.dt;
    if (std::abs(steps - std::round(steps)) > 1e-6 || steps < 1.0)
      m.Error("beacon_period", "'beacon_period' = " + Fmt(*s.beacon_period) + " s must be a whole number of physics steps (dt = " +
                                   Fmt(sc.physics.dt) + " s)");
  }
  s.max_age = m.OptionalNumber("max_age", Range::NonNegative(), "s");
  s.stale = m.Enum("stale", s.stale, kStalePositionNames);
  m.Finish();
}

void CheckObstacles(const Scenario& sc, Diagnostics& diags) {
  if (sc.obstacles.empty() || sc.robots.empty()) return;
  geom::Aabb2 scene{sc.robots[0].start.x, sc.robots[0].start.y, sc.robots[0].start.x, sc.robots[0].start.y};
  auto grow = [&](double x, double y) {
    scene = {std::min(scene.min_x, x), std::min(scene.min_y, y), std::max(scene.max_x, x), std::max(scene.max_y, y)};
  };
  for (const RobotSpec& r : sc.robots) grow(r.start.x, r.start.y);
  if (sc.formation.enabled && sc.formation.base)
    for (const RobotSpec& r : sc.robots)
      for (const path::Point& p : sc.formation.base->Polyline(r.offset)) grow(p.x, p.y);
  const double diagonal = std::hypot(scene.max_x - scene.min_x, scene.max_y - scene.min_y);
  const double far = std::max(kFarObstacleM, diagonal);
  for (const ObstacleSpec& o : sc.obstacles) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const geom::Convex2& f : o.body.Footprints()) {
      const geom::Aabb2 b = geom::Bounds(f);
      const double dx = std::max({0.0, b.min_x - scene.max_x, scene.min_x - b.max_x});
      const double dy = std::max({0.0, b.min_y - scene.max_y, scene.min_y - b.max_y});
      nearest = std::min(nearest, std::hypot(dx, dy));
    }
    if (nearest > far)
      diags.Warning(o.location, "obstacle '" + o.body.name + "' is " + Fmt(nearest) + " m outside the scene (the box of the robots' starts and paths, [" +
                                    Fmt(scene.min_x) + ", " + Fmt(scene.max_x) + "] x [" + Fmt(scene.min_y) + ", " + Fmt(scene.max_y) +
                                    "] m): no robot will come near it; is a coordinate mistyped?");
  }
}

}  // namespace formsim::scenario::detail
