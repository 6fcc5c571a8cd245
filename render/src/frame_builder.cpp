#include "formsim/render/frame_builder.hpp"

#include "formsim/core/geometry.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "formsim/core/diagnostics.hpp"

namespace formsim::render {
namespace {

// Times closer than this are the same instant [s] (trace times are tick * dt printed with 17 digits).
constexpr double kTimeEpsS = 1e-9;
// A cylinder whose axis is within this of vertical is drawn as a circle [rad, as 1 - cos].
constexpr double kVerticalAxisTol = 1e-6;
constexpr int kCylinderSegments = 32;
constexpr std::size_t kMaxLabelledEdges = 12;
constexpr std::size_t kMaxLabelledRobots = 24;  // beyond this, names would hide the robots
constexpr std::size_t kHudEvents = 3;           // the latest events the HUD lists

using Mat3 = std::array<std::array<double, 3>, 3>;
struct Vec3 {
  double x, y, z;
};

// URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll).
Mat3 RotationRpy(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll), sr = std::sin(roll), cp = std::cos(pitch), sp = std::sin(pitch),
               cy = std::cos(yaw), sy = std::sin(yaw);
  return {{{cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr},
           {sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr},
           {-sp, cp * sr, cp * cr}}};
}

Vec3 Apply(const Mat3& r, const std::array<double, 6>& pose, Vec3 p) {
  return {r[0][0] * p.x + r[0][1] * p.y + r[0][2] * p.z + pose[0],
          r[1][0] * p.x + r[1][1] * p.y + r[1][2] * p.z + pose[1],
          r[2][0] * p.x + r[2][1] * p.y + r[2][2] * p.z + pose[2]};
}

double SignedArea(const std::vector<Vec2>& p) {
  double a = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec2& u = p[i];
    const Vec2& v = p[(i + 1) % p.size()];
    a += u.x * v.y - v.x * u.y;
  }
  return 0.5 * a;
}

ShapeRole RoleOf(const std::string& role) {
  if (role == "chassis") return ShapeRole::kChassis;
  if (role == "wheel") return ShapeRole::kWheel;
  if (role == "caster") return ShapeRole::kCaster;
  return ShapeRole::kOther;
}

Footprint FootprintOf(const SceneVisual& v) {
  Footprint f;
  f.role = RoleOf(v.role);
  const Mat3 r = RotationRpy(v.pose[3], v.pose[4], v.pose[5]);
  std::vector<Vec3> pts;
  switch (v.type) {
    case SceneVisual::Type::kSphere:
      f.is_circle = true;
      f.center = {v.pose[0], v.pose[1]};
      f.radius = v.radius;
      f.z_top = v.pose[2] + v.radius;
      return f;
    case SceneVisual::Type::kCylinder: {
      const double axis_z = std::abs(r[2][2]);  // the local z axis' world z component
      if (axis_z > 1.0 - kVerticalAxisTol) {
        f.is_circle = true;
        f.center = {v.pose[0], v.pose[1]};
        f.radius = v.radius;
        f.z_top = v.pose[2] + 0.5 * v.length;
        return f;
      }
      for (int end = -1; end <= 1; end += 2)
        for (int k = 0; k < kCylinderSegments; ++k) {
          const double a = 2.0 * std::numbers::pi * k / kCylinderSegments;
          pts.push_back({v.radius * std::cos(a), v.radius * std::sin(a), 0.5 * end * v.length});
        }
      break;
    }
    case SceneVisual::Type::kBox:
      for (int i = 0; i < 8; ++i)
        pts.push_back({(i & 1 ? 0.5 : -0.5) * v.size[0], (i & 2 ? 0.5 : -0.5) * v.size[1],
                       (i & 4 ? 0.5 : -0.5) * v.size[2]});
      break;
    case SceneVisual::Type::kPolygon: {
      const bool flat = std::abs(r[2][2]) > 1.0 - kVerticalAxisTol;
      if (flat) {  // keep the (possibly concave) footprint as it is
        for (const auto& p : v.points) {
          const Vec3 w = Apply(r, v.pose, {p[0], p[1], v.z_max});
          f.polygon.push_back({w.x, w.y});
          f.z_top = w.z;
        }
        if (SignedArea(f.polygon) < 0) std::reverse(f.polygon.begin(), f.polygon.end());
        return f;
      }
      for (const auto& p : v.points) {
        pts.push_back({p[0], p[1], v.z_min});
        pts.push_back({p[0], p[1], v.z_max});
      }
      break;
    }
  }
  std::vector<Vec2> flat;
  f.z_top = -1e300;
  for (const Vec3& p : pts) {
    const Vec3 w = Apply(r, v.pose, p);
    flat.push_back({w.x, w.y});
    f.z_top = std::max(f.z_top, w.z);
  }
  f.polygon = ConvexHull2D(std::move(flat));
  return f;
}

int DrawGroup(ShapeRole role) {
  // Body parts by height; wheels and casters on top ("X-ray"), so a caster under the chassis shows.
  return role == ShapeRole::kWheel || role == ShapeRole::kCaster ? 1 : 0;
}

double Extent(const std::vector<Footprint>& shapes) {
  double r = 0.0;
  for (const Footprint& f : shapes) {
    if (f.is_circle) r = std::max(r, std::hypot(f.center.x, f.center.y) + f.radius);
    for (const Vec2& p : f.polygon) r = std::max(r, std::hypot(p.x, p.y));
  }
  return r;
}

// "₁₂"-style subscript of a 1-based robot number.
std::string Subscript(int n) {
  static constexpr const char* kDigits[] = {"₀", "₁", "₂", "₃", "₄", "₅", "₆", "₇", "₈", "₉"};
  std::string s = std::to_string(n), out;
  for (char c : s) out += kDigits[c - '0'];
  return out;
}

std::string EdgeName(const SceneEdge& e) {
  if (e.i < 9 && e.j < 9) return "s" + Subscript(e.i + 1) + Subscript(e.j + 1);
  return "s" + Subscript(e.i + 1) + "," + Subscript(e.j + 1);
}

std::string Format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

// "−0.012" with a real minus sign, so signed figures line up.
std::string Signed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, std::abs(v));
  const bool zero = std::string(buf).find_first_not_of("0.") == std::string::npos;
  return std::string(zero ? " " : (v < 0 ? "−" : "+")) + buf;
}

Rgba Darker(Rgba c, float f) { return {c.r * f, c.g * f, c.b * f, c.a}; }

}  // namespace

std::vector<Footprint> FootprintsOf(const SceneRobot& robot) {
  std::vector<Footprint> out;
  for (const SceneVisual& v : robot.visuals) out.push_back(FootprintOf(v));
  std::stable_sort(out.begin(), out.end(), [](const Footprint& a, const Footprint& b) {
    const int ga = DrawGroup(a.role), gb = DrawGroup(b.role);
    return ga != gb ? ga < gb : a.z_top < b.z_top;
  });
  if (out.empty()) {  // a robot without visuals: a 0.2 m disc, so it is still seen
    Footprint f;
    f.role = ShapeRole::kChassis;
    f.is_circle = true;
    f.radius = 0.1;
    out.push_back(f);
  }
  return out;
}

Camera FitCamera(const Scene& scene, double margin) {
  double lo_x = scene.bounds_min[0], lo_y = scene.bounds_min[1];
  double hi_x = scene.bounds_max[0], hi_y = scene.bounds_max[1];
  for (const ScenePath& p : scene.paths) {
    if (p.kind == ScenePath::Kind::kCircle) {
      lo_x = std::min(lo_x, p.center[0] - p.radius);
      hi_x = std::max(hi_x, p.center[0] + p.radius);
      lo_y = std::min(lo_y, p.center[1] - p.radius);
      hi_y = std::max(hi_y, p.center[1] + p.radius);
    }
    for (const auto& q : p.points) {
      lo_x = std::min(lo_x, q[0]);
      hi_x = std::max(hi_x, q[0]);
      lo_y = std::min(lo_y, q[1]);
      hi_y = std::max(hi_y, q[1]);
    }
  }
  double size = 0.0;
  for (const SceneRobot& r : scene.robots) size = std::max(size, Extent(FootprintsOf(r)));
  lo_x -= size, lo_y -= size, hi_x += size, hi_y += size;
  const double w = std::max(hi_x - lo_x, 1e-3), h = std::max(hi_y - lo_y, 1e-3);
  Camera c;
  c.center = {0.5 * (lo_x + hi_x), 0.5 * (lo_y + hi_y)};
  // The scene's box with the margin: the renderer fits it beside its panels at the image's aspect.
  c.width_m = w / (1.0 - 2.0 * margin);
  c.height_m = h / (1.0 - 2.0 * margin);
  return c;
}

FrameBuilder::FrameBuilder(Scene scene, FrameBuilderOptions options)
    : scene_(std::move(scene)), options_(std::move(options)) {
  camera_ = options_.camera ? *options_.camera : FitCamera(scene_, options_.fit_margin);
  if (!(camera_.width_m > 0.0)) throw InputError(SourceLocation{}, "camera width must be positive");
  follow_ = !options_.camera && (options_.camera_mode == CameraMode::kFollow ||
                                 (options_.camera_mode == CameraMode::kAuto &&
                                  std::max(camera_.width_m, camera_.height_m) > kAutoFollowSceneM));
  for (const SceneRobot& r : scene_.robots) footprints_.push_back(FootprintsOf(r));
  trails_.resize(scene_.robots.size());
}

void FrameBuilder::Push(const TickSample& sample) {
  if (sample.robots.size() != scene_.robots.size() || sample.edges.size() != scene_.edges.size())
    throw InputError(SourceLocation{}, "sample at tick " + std::to_string(sample.tick) + " has " +
                                           std::to_string(sample.robots.size()) + " robots and " +
                                           std::to_string(sample.edges.size()) + " edges; the scene has " +
                                           std::to_string(scene_.robots.size()) + " and " +
                                           std::to_string(scene_.edges.size()));
  for (std::size_t k = 0; k < trails_.size(); ++k) {
    auto& trail = trails_[k];
    // Decimated by time, so the trail does not depend on how often the trace was recorded.
    if (trail.empty() || sample.t - trail.back().t >= options_.trail_point_interval_s - kTimeEpsS)
      trail.push_back({pushed_, sample.t, {sample.robots[k].x, sample.robots[k].y}});
    while (!trail.empty() && trail.front().t < sample.t - options_.trail_seconds - kTimeEpsS) trail.pop_front();
  }
  if (follow_ && !latest_) {  // the view's width from the team's extent at its first sample
    double lo_x = 1e300, lo_y = 1e300, hi_x = -1e300, hi_y = -1e300;
    for (const RobotSample& r : sample.robots) {
      lo_x = std::min(lo_x, r.x), hi_x = std::max(hi_x, r.x);
      lo_y = std::min(lo_y, r.y), hi_y = std::max(hi_y, r.y);
    }
    const double extent = sample.robots.empty() ? 0.0 : std::max(hi_x - lo_x, hi_y - lo_y);
    const double w = options_.follow_width_m > 0.0 ? options_.follow_width_m
                                                   : std::max(kMinFollowWidthM, kFollowTeamFactor * extent + kFollowMarginM);
    camera_.width_m = std::min(w, camera_.width_m);
    camera_.height_m = 0.0;  // the image's aspect
  }
  ++pushed_;
  latest_ = sample;
}

Frame FrameBuilder::Build() const {
  FORMSIM_ASSERT(latest_.has_value(), "FrameBuilder::Build before any sample");
  const TickSample& s = *latest_;
  Frame f;
  f.camera = camera_;
  if (follow_ && !s.robots.empty()) {  // centred on the team's bounding box now
    double lo_x = 1e300, lo_y = 1e300, hi_x = -1e300, hi_y = -1e300;
    for (const RobotSample& r : s.robots) {
      lo_x = std::min(lo_x, r.x), hi_x = std::max(hi_x, r.x);
      lo_y = std::min(lo_y, r.y), hi_y = std::max(hi_y, r.y);
    }
    f.camera.center = {0.5 * (lo_x + hi_x), 0.5 * (lo_y + hi_y)};
  }
  f.time_s = s.t;
  f.edge_error_scale_m = options_.edge_error_scale_m;
  f.trail_seconds = options_.trail_seconds;
  f.grid = options_.grid;
  f.scale_bar = options_.scale_bar;

  for (const ScenePath& p : scene_.paths) {
    PathView v;
    v.color = {0.45F, 0.47F, 0.52F, 1.0F};
    v.base = p.robot < 0;
    if (p.robot >= 0 && p.robot < static_cast<int>(scene_.robots.size())) {
      const auto& rc = scene_.robots[static_cast<std::size_t>(p.robot)].color;
      v.color = {static_cast<float>(rc[0]), static_cast<float>(rc[1]), static_cast<float>(rc[2]), 1.0F};
    }
    v.is_circle = p.kind == ScenePath::Kind::kCircle;
    v.center = {p.center[0], p.center[1]};
    v.radius = p.radius;
    v.closed = p.closed;
    for (const auto& q : p.points) v.points.push_back({q[0], q[1]});
    f.paths.push_back(std::move(v));
  }
  for (const SceneObstacle& o : scene_.obstacles)
    for (const SceneObstacleShape& sh : o.shapes) {
      ObstacleView v;
      v.is_circle = sh.is_circle;
      v.center = {sh.center[0], sh.center[1]};
      v.radius = sh.radius;
      for (const auto& q : sh.points) v.polygon.push_back({q[0], q[1]});
      f.obstacles.push_back(std::move(v));
    }

  bool any_ghost = false;
  for (std::size_t k = 0; k < scene_.robots.size(); ++k) {
    const SceneRobot& sr = scene_.robots[k];
    const RobotSample& rs = s.robots[k];
    RobotView rv;
    rv.id = sr.id;
    rv.label = scene_.robots.size() <= kMaxLabelledRobots ? sr.name : std::string();
    rv.color = {static_cast<float>(sr.color[0]), static_cast<float>(sr.color[1]), static_cast<float>(sr.color[2]), 1.0F};
    rv.shapes = footprints_[k];
    rv.pose = {rs.x, rs.y, rs.yaw};
    rv.faulted = rs.faults != 0;
    if (!std::isnan(rs.est_x) && !std::isnan(rs.est_y) && !std::isnan(rs.est_yaw)) {
      rv.has_ghost = true;
      rv.ghost = {rs.est_x, rs.est_y, rs.est_yaw};
      any_ghost = true;
    }
    const auto& trail = trails_[k];
    if (options_.trail_seconds > 0.0 && !trail.empty()) {
      for (const TrailPoint& tp : trail) rv.trail.push_back(tp.p);
      if (trail.back().t < s.t) rv.trail.push_back({rs.x, rs.y});  // the trail ends at the robot
    }
    f.robots.push_back(std::move(rv));
  }

  // Edges and the formation part of the HUD.
  struct EdgeErr {
    std::size_t k;
    double e;
  };
  std::vector<EdgeErr> errs;
  for (std::size_t k = 0; k < scene_.edges.size(); ++k) {
    const SceneEdge& e = scene_.edges[k];
    const EdgeSample& es = s.edges[k];
    // A run with events: an edge without a sample is not in the formation now (removed, or not yet added).
    if (!scene_.events.empty() && std::isnan(es.error)) continue;
    const RobotSample& a = s.robots[static_cast<std::size_t>(e.i)];
    const RobotSample& b = s.robots[static_cast<std::size_t>(e.j)];
    EdgeView ev;
    ev.a = {a.x, a.y};
    ev.b = {b.x, b.y};
    ev.error_m = std::isnan(es.error) ? 0.0 : es.error;
    if (options_.edge_labels && scene_.edges.size() <= kMaxLabelledEdges && !std::isnan(es.error))
      ev.label = Signed(es.error, 3) + " m";
    f.edges.push_back(std::move(ev));
    if (!std::isnan(es.error)) errs.push_back({k, es.error});
  }

  const Rgba ink{0.10F, 0.11F, 0.13F, 1.0F}, muted{0.38F, 0.40F, 0.44F, 1.0F};
  f.hud.push_back({"t = " + Format("%.2f", s.t) + " s", ink, true});
  // The world's events so far: the latest few, each with its time (a fault in red, a formation change in blue).
  if (!scene_.events.empty()) {
    std::vector<const SceneEvent*> past;
    for (const SceneEvent& e : scene_.events)
      if (e.t <= s.t + kTimeEpsS) past.push_back(&e);
    f.hud.push_back({"Events", ink, true});
    if (past.empty()) f.hud.push_back({"  none yet (next at " + Format("%.2f", scene_.events.front().t) + " s)", muted, false});
    const std::size_t first = past.size() > kHudEvents ? past.size() - kHudEvents : 0;
    for (std::size_t k = first; k < past.size(); ++k) {
      const Rgba c = past[k]->fault ? Rgba{0.75F, 0.12F, 0.12F, 1.0F} : Rgba{0.12F, 0.32F, 0.70F, 1.0F};
      f.hud.push_back({"  " + Format("%.2f", past[k]->t) + " s  " + past[k]->label, c, false});
    }
  }
  if (!scene_.edges.empty()) {
    std::vector<EdgeErr> shown = errs;
    std::string header = "Formation error  s − sᴿ";
    if (static_cast<int>(shown.size()) > options_.max_hud_edges) {
      std::stable_sort(shown.begin(), shown.end(),
                       [](const EdgeErr& x, const EdgeErr& y) { return std::abs(x.e) > std::abs(y.e); });
      shown.resize(static_cast<std::size_t>(options_.max_hud_edges));
      header += "  (worst " + std::to_string(options_.max_hud_edges) + " of " + std::to_string(errs.size()) + ")";
    }
    f.hud.push_back({header, ink, true});
    if (errs.empty()) f.hud.push_back({"  not recorded", muted, false});
    for (const EdgeErr& x : shown) {
      const Rgba c = Darker(ErrorColor(std::abs(x.e) / options_.edge_error_scale_m), 0.8F);
      f.hud.push_back({"  " + EdgeName(scene_.edges[x.k]) + "   " + Signed(x.e, 4) + " m", c, false});
    }
    if (!errs.empty()) {
      double max_abs = 0.0, sum_sq = 0.0;
      for (const EdgeErr& x : errs) max_abs = std::max(max_abs, std::abs(x.e)), sum_sq += x.e * x.e;
      f.hud.push_back({"  max |e| " + Format("%.4f", max_abs) + " m   RMS " +
                           Format("%.4f", std::sqrt(sum_sq / static_cast<double>(errs.size()))) + " m",
                       muted, false});
    }
  }
  int nash_max = -1;
  std::string nash_each;
  for (std::size_t k = 0; k < s.robots.size(); ++k) {
    const int it = s.robots[k].ctrl_iter;
    nash_max = std::max(nash_max, it);
    if (s.robots.size() <= 4 && it >= 0)
      nash_each += (nash_each.empty() ? "" : " · ") + scene_.robots[k].name + " " + std::to_string(it);
  }
  f.hud.push_back({"Controller iterations", ink, true});
  if (nash_max < 0) {
    f.hud.push_back({"  not recorded", muted, false});
  } else {
    f.hud.push_back({"  " + (nash_each.empty() ? "max " + std::to_string(nash_max) : nash_each), ink, false});
  }
  if (any_ghost) {
    double worst = 0.0;
    for (const RobotSample& rs : s.robots)
      if (!std::isnan(rs.est_x)) worst = std::max(worst, std::hypot(rs.est_x - rs.x, rs.est_y - rs.y));
    f.hud.push_back({"Estimation error", ink, true});
    f.hud.push_back({"  max |p̂ − p| " + Format("%.4f", worst) + " m", ink, false});
  }

  // Legend.
  const int shown_robots = std::min<int>(static_cast<int>(f.robots.size()), options_.max_legend_robots);
  for (int k = 0; k < shown_robots; ++k)
    f.legend.push_back({LegendSymbol::kRobot, f.robots[static_cast<std::size_t>(k)].color,
                        scene_.robots[static_cast<std::size_t>(k)].name});
  if (static_cast<int>(f.robots.size()) > shown_robots)
    f.legend.push_back({LegendSymbol::kRobot, Rgba{0.6F, 0.6F, 0.6F, 1.0F},
                        "… " + std::to_string(f.robots.size() - static_cast<std::size_t>(shown_robots)) + " more"});
  if (any_ghost) f.legend.push_back({LegendSymbol::kGhost, muted, "estimated pose"});
  if (options_.trail_seconds > 0.0)
    f.legend.push_back({LegendSymbol::kTrail, muted, "trail, last " + Format("%g", options_.trail_seconds) + " s"});
  if (!f.paths.empty()) f.legend.push_back({LegendSymbol::kPath, muted, "reference path"});
  if (!f.edges.empty()) f.legend.push_back({LegendSymbol::kEdgeScale, muted, "edge |s − sᴿ|"});
  if (std::any_of(f.robots.begin(), f.robots.end(), [](const RobotView& r) { return r.faulted; }))
    f.legend.push_back({LegendSymbol::kRobot, kFaultedBody, "robot with a fault"});
  return f;
}

FrameSchedule::FrameSchedule(double fps) : fps_(fps) {
  if (!(fps > 0.0)) throw InputError(SourceLocation{}, "frame rate must be positive");
}

double FrameSchedule::TimeOf(std::int64_t index) const {
  return t0_.value_or(0.0) + static_cast<double>(index) / fps_;
}

int FrameSchedule::DueAt(double t) {
  if (!t0_) t0_ = t;
  int due = 0;
  while (TimeOf(next_) <= t + kTimeEpsS) ++next_, ++due;
  return due;
}

std::int64_t FrameSchedule::FrameCount(double t_first, double t_last, double fps) {
  return static_cast<std::int64_t>(std::floor((t_last - t_first + kTimeEpsS) * fps)) + 1;
}

Frame BuildFrameAt(const RunData& run, const FrameBuilderOptions& options, double t) {
  FORMSIM_ASSERT(!run.samples.empty(), "a loaded run has samples");
  const double first = run.samples.front().t, last = run.samples.back().t;
  if (t < first - kTimeEpsS || t > last + kTimeEpsS)
    throw InputError(SourceLocation{run.dir, 0, 0, {}},
                     "time " + Format("%g", t) + " s is outside the run (" + Format("%g", first) + " .. " +
                         Format("%g", last) + " s)");
  FrameBuilder builder(run.scene, options);
  for (const TickSample& s : run.samples) {
    builder.Push(s);
    if (s.t >= t - kTimeEpsS) break;
  }
  return builder.Build();
}

}  // namespace formsim::render
