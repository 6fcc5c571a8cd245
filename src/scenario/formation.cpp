// The formation's base path, reference speed and the robots' places on it (formation.hpp).
#include "formation.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

#include "formsim/scenario/ranges.hpp"

namespace formsim::scenario::detail {
namespace {

constexpr double kPi = std::numbers::pi;
// A waypoints path may have at most this many points: a guard against generated files gone wrong.
constexpr std::size_t kMaxWaypoints = 100000;
// Lengths and radii of a path at most this [m]: twice the farthest coordinate a world may use.
constexpr double kMaxPathLengthM = 2.0 * kMaxCoordinateM;

std::string Fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// A point [x, y] within the coordinates a world may use.
std::optional<std::array<double, 2>> ReadPoint(YamlMap& m, const std::string& key, std::array<double, 2> def) {
  const auto p = m.NumberList(key, 2, Range::Closed(-kMaxCoordinateM, kMaxCoordinateM), "m");
  if (!m.Has(key)) return def;
  if (!p) return std::nullopt;
  return std::array<double, 2>{(*p)[0], (*p)[1]};
}

// The `points` list of a waypoints path: [[x, y], ...]. Records errors and returns false when malformed.
bool ReadPoints(YamlMap& m, path::WaypointsSpec& w) {
  const YAML::Node list = m.Child("points");
  if (!list.IsDefined() || !list.IsSequence()) {
    m.Error("points", "expected 'points': a list of [x, y] points [m]");
    return false;
  }
  if (list.size() > kMaxWaypoints) {
    m.Error("points", "'points' has " + std::to_string(list.size()) + " points, more than the " +
                          std::to_string(kMaxWaypoints) + " a path may have");
    return false;
  }
  bool ok = true;
  for (std::size_t k = 0; k < list.size(); ++k) {
    double x = 0, y = 0;
    const YAML::Node& n = list[k];
    const bool good = n.IsSequence() && n.size() == 2 && ParseNumber(n[0], x) && ParseNumber(n[1], y) &&
                      std::abs(x) <= kMaxCoordinateM && std::abs(y) <= kMaxCoordinateM;
    if (!good) {
      m.diags().Error(NodeLocation(n, m.file(), m.Path("points") + "[" + std::to_string(k) + "]"),
                      "expected a point [x, y] in metres, each within " + Fmt(kMaxCoordinateM) + " m of the origin");
      ok = false;
      continue;
    }
    w.points.push_back({x, y});
  }
  return ok;
}

// `formation.path`: one of the kinds, built when valid.
void ReadPath(YamlMap& f, FormationSpec& fs) {
  YamlMap m(f.Child("path"), f.Path("path"), f.file(), f.diags());
  PathSpec& p = fs.path;
  p.location = m.MapLocation();
  if (!m.Has("kind")) {  // no Finish(): without a kind the other keys cannot be judged
    m.Error("kind", "missing 'kind' of the path (circle | line | arc | waypoints)");
    return;
  }
  const std::string kind = m.String("kind", "", {"circle", "line", "arc", "waypoints"});
  if (kind.empty()) return;  // reported; the other keys cannot be judged without a kind
  bool ok = true;
  const Range length_range{0.0, kMaxPathLengthM, true};
  if (kind == "circle") {
    p.kind = path::Kind::kCircle;
    const auto c = ReadPoint(m, "center", {0.0, 0.0});
    p.radius = m.RequiredNumber("radius", length_range, "m");
    p.clockwise = m.String("direction", "counter_clockwise", {"counter_clockwise", "clockwise"}) == "clockwise";
    ok = ok && c && m.Has("radius") && p.radius > 0.0;
    if (c) p.center = *c;
    if (ok) fs.base = std::make_shared<const path::Path>(path::Path::Circle({p.center[0], p.center[1]}, p.radius, p.clockwise));
  } else if (kind == "line") {
    p.kind = path::Kind::kLine;
    const auto s = ReadPoint(m, "start", {0.0, 0.0});
    p.heading = m.Number("heading", 0.0, Range::Closed(-1e3, 1e3), "rad");
    p.length = m.RequiredNumber("length", length_range, "m");
    ok = ok && s && m.Has("length") && p.length > 0.0;
    if (s) p.start = *s;
    if (ok) fs.base = std::make_shared<const path::Path>(path::Path::Line({p.start[0], p.start[1]}, p.heading, p.length));
  } else if (kind == "arc") {
    p.kind = path::Kind::kArc;
    const auto c = ReadPoint(m, "center", {0.0, 0.0});
    p.radius = m.RequiredNumber("radius", length_range, "m");
    p.start_angle = m.Number("start_angle", 0.0, Range::Closed(-1e3, 1e3), "rad");
    p.sweep = m.RequiredNumber("sweep", Range::Closed(-2.0 * kPi, 2.0 * kPi), "rad");
    if (m.Has("sweep") && (p.sweep == 0.0 || std::abs(p.sweep) >= 2.0 * kPi))
      m.Error("sweep", "'sweep' = " + Fmt(p.sweep) + " rad must be nonzero and less than a full turn (2 pi) in size; "
                       "positive turns counter-clockwise (a full circle is kind: circle)");
    ok = ok && c && m.Has("radius") && p.radius > 0.0 && p.sweep != 0.0 && std::abs(p.sweep) < 2.0 * kPi;
    if (c) p.center = *c;
    if (ok) fs.base = std::make_shared<const path::Path>(path::Path::Arc({p.center[0], p.center[1]}, p.radius, p.start_angle, p.sweep));
  } else if (kind == "waypoints") {
    p.kind = path::Kind::kWaypoints;
    path::WaypointsSpec& w = p.waypoints;
    ok = ReadPoints(m, w) && ok;
    w.closed = m.Bool("closed", false);
    w.transition = m.Number("transition", 0.5, Range::Closed(0.0, 1.0), "");
    const YAML::Node cr = m.Child("corner_radius");
    const std::size_t corners = w.closed ? w.points.size() : (w.points.size() >= 2 ? w.points.size() - 2 : 0);
    if (cr.IsDefined() && !cr.IsNull()) {
      double v = 0;
      if (ParseNumber(cr, v)) {
        w.corner_radius = {v};
      } else if (cr.IsSequence()) {
        for (std::size_t k = 0; k < cr.size(); ++k) {
          if (!ParseNumber(cr[k], v)) {
            m.Error("corner_radius", "expected 'corner_radius': a radius [m] or a list of one per corner");
            ok = false;
            break;
          }
          w.corner_radius.push_back(v);
        }
      } else {
        m.Error("corner_radius", "expected 'corner_radius': a radius [m] or a list of one per corner");
        ok = false;
      }
      for (double r : w.corner_radius)
        if (!(r >= kMinLengthM && r <= kMaxPathLengthM)) {
          m.Error("corner_radius", "'corner_radius' = " + Fmt(r) + " m must be within [" + Fmt(kMinLengthM) + ", " +
                                       Fmt(kMaxPathLengthM) + "] m");
          ok = false;
        }
    } else if (corners > 0) {
      m.Error("corner_radius", "missing 'corner_radius': the smallest radius [m] each corner is rounded to (a number, "
                               "or a list of one per corner)");
      ok = false;
    }
    if (ok) {
      for (const path::WaypointsProblem& pr : path::CheckWaypoints(w)) {
        const YAML::Node list = m.Child("points");
        if (pr.point >= 0 && list.IsSequence() && static_cast<std::size_t>(pr.point) < list.size())
          m.diags().Error(NodeLocation(list[static_cast<std::size_t>(pr.point)], m.file(),
                                       m.Path("points") + "[" + std::to_string(pr.point) + "]"),
                          pr.message);
        else
          m.Error(pr.message.find("corner_radius") != std::string::npos ? "corner_radius"
                  : pr.message.find("transition") != std::string::npos ? "transition"
                                                                         : "points",
                  pr.message);
        ok = false;
      }
    }
    if (ok) fs.base = std::make_shared<const path::Path>(path::Path::Waypoints(w));
  }
  m.Finish();
}

}  // namespace

void ReadFormationPath(YamlMap& f, FormationSpec& fs) {
  const bool has_path = f.Has("path");
  if (has_path) {
    for (const char* key : {"center", "base_radius", "omega_r"})
      if (f.Has(key))
        f.Error(key, std::string("'") + key + "' belongs to the paper's circle form of a formation; with a 'path', "
                                             "give the circle as path: {kind: circle, center, radius} and the speed as 'speed'");
    ReadPath(f, fs);
    fs.speed_location = f.Location("speed");
    fs.speed = f.RequiredNumber("speed", Range::Positive(), "m/s");
  } else {
    // The paper's circle: centre, base radius R and the reference yaw rate omega_r (its sign the direction).
    fs.paper_circle = true;
    if (auto c = f.NumberList("center", 2, {}, "m")) fs.center = {(*c)[0], (*c)[1]};
    fs.speed_location = f.Location("omega_r");
    fs.omega_r = f.RequiredNumber("omega_r", {}, "rad/s");
    if (f.Has("omega_r") && fs.omega_r == 0.0) f.Error("omega_r", "'omega_r' must not be 0 (its sign is the direction of travel)");
    fs.base_radius = f.RequiredNumber("base_radius", Range::Positive(), "m");
    if (f.Has("speed"))
      f.Error("speed", "'speed' goes with a 'path'; the paper's circle (center, base_radius) takes 'omega_r' [rad/s]");
    PathSpec& p = fs.path;
    p.kind = path::Kind::kCircle;
    p.center = fs.center;
    p.radius = fs.base_radius;
    p.clockwise = fs.omega_r < 0.0;
    p.location = f.MapLocation();
    fs.speed = std::abs(fs.omega_r) * fs.base_radius;
    const bool ok = fs.base_radius > 0.0 && std::isfinite(fs.base_radius) && fs.omega_r != 0.0 && std::isfinite(fs.omega_r) &&
                    std::abs(fs.center[0]) <= kMaxCoordinateM && std::abs(fs.center[1]) <= kMaxCoordinateM &&
                    fs.base_radius <= kMaxPathLengthM;
    if (ok) fs.base = std::make_shared<const path::Path>(path::Path::Circle({fs.center[0], fs.center[1]}, fs.base_radius, p.clockwise));
  }
  fs.deceleration = f.Number("deceleration", fs.deceleration, Range::Positive(), "m/s^2");
}

void ReadRobotPlace(YamlMap& m, RobotSpec& r, const FormationSpec& f) {
  const bool circle = f.path.kind == path::Kind::kCircle;
  if (m.Has("path_radius")) {
    r.offset_location = m.Location("path_radius");
    if (!circle) m.Error("path_radius", "'path_radius' is the radius of a robot's circle: the base path is a " +
                                            std::string(path::ToString(f.path.kind)) + ", so give the robot's 'offset' from it [m]");
    if (m.Has("offset")) m.Error("offset", "give either 'path_radius' (its circle's radius) or 'offset' (from the base path), not both");
    r.path_radius = m.RequiredNumber("path_radius", Range::Positive(), "m");
    // Its offset from the base circle, left of the direction of travel (inside when counter-clockwise).
    if (circle) r.offset = f.path.clockwise ? r.path_radius - f.path.radius : f.path.radius - r.path_radius;
  } else {
    // The paper's circle form names each robot's circle; a path form defaults to the base path itself.
    if (f.paper_circle && !m.Has("offset"))
      m.Error("path_radius", "missing required key 'path_radius' (the radius of the robot's circle [m]; or its 'offset' "
                             "from the base circle)");
    r.offset_location = m.Has("offset") ? m.Location("offset") : m.MapLocation();
    r.offset = m.Number("offset", 0.0, Range::Closed(-kMaxPathLengthM, kMaxPathLengthM), "m");
  }
  if (m.Has("phase") && !circle) m.Error("phase", "'phase' is a polar angle on a circle; on this path give 'reference_along' [m]");
  r.phase = m.Number("phase", 0.0, {}, "rad");
  r.reference_along = m.OptionalNumber("reference_along", Range::Closed(-kMaxPathLengthM, kMaxPathLengthM), "m");
}

void ReadStart(YamlMap& robot, RobotSpec& r, const FormationSpec& formation, Diagnostics& diags) {
  YamlMap start(robot.Child("start"), robot.Path("start"), robot.file(), diags);
  const bool polar = start.Has("angle") || start.Has("distance");
  const bool along = start.Has("along") || start.Has("lateral");
  const bool xy = start.Has("x") || start.Has("y") || start.Has("yaw");
  if ((polar && along) || (polar && xy) || (along && xy))
    diags.Error(start.MapLocation(), "give the start as one of {x, y, yaw}, {along, lateral, heading_error} (on the base "
                                     "path) or {angle, distance, heading_error} (about a circle's centre)");
  if (polar) {
    // Relative to a circle: polar angle and distance about its centre, heading = tangent - alpha_e.
    if (!formation.enabled || formation.path.kind != path::Kind::kCircle)
      diags.Error(start.MapLocation(), "a start given as {angle, distance, heading_error} needs a formation on a circle "
                                       "(its centre and direction); on other paths give {along, lateral, heading_error}");
    const double angle = start.Number("angle", 0.0, {}, "rad");
    const double dist = start.RequiredNumber("distance", Range::NonNegative(), "m");
    const double alpha_e = start.Number("heading_error", 0.0, {}, "rad");
    const double dir = formation.path.clockwise ? -1.0 : 1.0;
    r.start.x = formation.path.center[0] + dist * std::cos(angle);
    r.start.y = formation.path.center[1] + dist * std::sin(angle);
    r.start.yaw = angle + dir * 0.5 * std::numbers::pi - alpha_e;
  } else if (along) {
    // On the base path: `along` its arc coordinate, `lateral` to its left (default: the robot's own offset).
    if (!formation.enabled)
      diags.Error(start.MapLocation(), "a start given as {along, lateral, heading_error} needs a 'formation' (its path)");
    const double s = start.RequiredNumber("along", Range::Closed(-kMaxPathLengthM, kMaxPathLengthM), "m");
    const double lateral = start.Number("lateral", r.offset, Range::Closed(-kMaxPathLengthM, kMaxPathLengthM), "m");
    const double alpha_e = start.Number("heading_error", 0.0, {}, "rad");
    if (formation.base) {
      const path::Frame fr = formation.base->At(s);
      r.start.x = fr.x - lateral * std::sin(fr.heading);
      r.start.y = fr.y + lateral * std::cos(fr.heading);
      r.start.yaw = WrapAngle(fr.heading - alpha_e);
    }
  } else {
    r.start.x = start.Number("x", 0.0, {}, "m");
    r.start.y = start.Number("y", 0.0, {}, "m");
    r.start.yaw = start.Number("yaw", 0.0, {}, "rad");
  }
  start.Finish();
}

void CheckFormation(Scenario& sc, Diagnostics& diags) {
  FormationSpec& f = sc.formation;
  if (!f.enabled || !f.base) return;
  const path::Path& base = *f.base;
  // The paper's clockwise circles wrote separations as counter-clockwise arcs R (phi_i - phi_j); formsim
  // measures progress in the direction of travel, so they are negated here (the same formation as before).
  if (f.paper_circle && f.omega_r < 0.0)
    for (FormationEdge& e : f.edges) e.separation = -e.separation;
  for (std::size_t i = 0; i < sc.robots.size(); ++i) {
    RobotSpec& r = sc.robots[i];
    if (r.path_radius > 0.0 && base.kind() == path::Kind::kCircle)  // generated teams give their rings' radii
      r.offset = base.clockwise() ? r.path_radius - base.radius() : base.radius() - r.path_radius;
    const path::ParallelPath own = r.path_radius > 0.0 && base.kind() == path::Kind::kCircle
                                       ? path::ParallelPath::Concentric(f.base, r.path_radius)
                                       : path::ParallelPath(f.base, r.offset);
    const path::ValueAt worst = own.MinSpeedRatio();
    if (!(worst.value > 0.0)) {
      const path::Frame at = base.At(worst.sigma);
      diags.Error(r.offset_location,
                  "robot '" + r.name + "': its offset " + Fmt(r.offset) + " m from the base path is beyond the path's radius of "
                  "curvature on that side, " + Fmt(1.0 / std::abs(at.curvature)) + " m at sigma = " + Fmt(worst.sigma) +
                  " m (" + Fmt(at.x) + ", " + Fmt(at.y) + "): its path, the parallel at that offset, would form a cusp there");
      continue;
    }
    const path::Foot foot = own.Project({r.start.x, r.start.y}, std::nan(""));
    if (std::abs(foot.lateral) >= kFarStartM) {
      SourceLocation where = r.location;
      where.key = "robots[" + std::to_string(i) + "].start";
      diags.Warning(where, "robot '" + r.name + "' starts " + Fmt(std::abs(foot.lateral)) + " m from its path (nearest at "
                           "sigma = " + Fmt(foot.sigma) + " m, (" + Fmt(foot.x) + ", " + Fmt(foot.y) + ")): it first has to "
                           "drive there, and its projection on the path may not be the place you meant");
    }
  }
}

}  // namespace formsim::scenario::detail
