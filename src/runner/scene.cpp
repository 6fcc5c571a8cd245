#include "formsim/runner/scene.hpp"

#include <nlohmann/json.hpp>

#include "formsim/core/geometry.hpp"
#include "formsim/runner/events.hpp"
#include "formsim/runner/formation_geometry.hpp"

#include <algorithm>
#include <cmath>

namespace formsim::runner {
namespace {

using Json = nlohmann::ordered_json;

Json PoseJson(const Eigen::Isometry3d& t) {
  const Eigen::Matrix3d r = t.linear();
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  const double roll = std::atan2(r(2, 1), r(2, 2));
  const double yaw = std::atan2(r(1, 0), r(0, 0));
  return {t.translation().x(), t.translation().y(), t.translation().z(), roll, pitch, yaw};
}

struct Point2 {
  double x, y;
};

Json VisualJson(const sim::VisualShape& v, const Eigen::Isometry3d& robot_from_root) {
  const sim::Shape& s = v.placed.shape;
  const Eigen::Isometry3d pose = robot_from_root * v.placed.pose;
  Json j;
  j["role"] = sim::RoleName(v.role);
  j["link"] = v.placed.link;
  switch (s.type) {
    case sim::ShapeType::kBox:
      j["type"] = "box";
      j["size"] = {s.box_size.x(), s.box_size.y(), s.box_size.z()};
      break;
    case sim::ShapeType::kCylinder:
      j["type"] = "cylinder";
      j["radius"] = s.radius;
      j["length"] = s.length;
      break;
    case sim::ShapeType::kSphere:
      j["type"] = "sphere";
      j["radius"] = s.radius;
      break;
    case sim::ShapeType::kConvexHull: {
      // A footprint: the hull's vertices in the robot frame, projected on the ground plane.
      std::vector<Point2> pts;
      double zmin = 1e300, zmax = -1e300;
      for (const auto& p : s.points) {
        const Eigen::Vector3d q = pose * p;
        pts.push_back({q.x(), q.y()});
        zmin = std::min(zmin, q.z());
        zmax = std::max(zmax, q.z());
      }
      Json poly = Json::array();
      for (const auto& p : ConvexHull2D(pts)) poly.push_back({p.x, p.y});
      j["type"] = "polygon";
      j["points"] = poly;
      j["z_min"] = zmin;
      j["z_max"] = zmax;
      j["pose"] = {0, 0, 0, 0, 0, 0};
      j["rgba"] = {v.rgba[0], v.rgba[1], v.rgba[2], v.rgba[3]};
      return j;
    }
  }
  j["pose"] = PoseJson(pose);
  j["rgba"] = {v.rgba[0], v.rgba[1], v.rgba[2], v.rgba[3]};
  return j;
}

}  // namespace

std::array<double, 3> DefaultRobotColor(std::size_t index) {
  // Okabe-Ito palette without black and yellow (poor on a light ground).
  static constexpr std::array<std::array<double, 3>, 6> kPalette{{{0.835, 0.369, 0.000},
                                                                  {0.000, 0.447, 0.698},
                                                                  {0.000, 0.620, 0.451},
                                                                  {0.800, 0.475, 0.655},
                                                                  {0.337, 0.706, 0.914},
                                                                  {0.902, 0.624, 0.000}}};
  return kPalette[index % kPalette.size()];
}

std::string SceneJson(const PreparedWorld& world) {
  const auto& sc = world.scenario;
  Json scene;
  scene["format_version"] = 1;
  Json robots = Json::array();
  double xmin = 1e300, ymin = 1e300, xmax = -1e300, ymax = -1e300;
  for (std::size_t i = 0; i < sc.robots.size(); ++i) {
    const auto& r = sc.robots[i];
    const sim::RobotModel& m = world.models[i];
    const auto color = r.color.value_or(DefaultRobotColor(i));
    Json visuals = Json::array();
    const Eigen::Isometry3d robot_from_root = m.drive.root_to_robot.inverse();
    for (const auto& v : m.visuals) visuals.push_back(VisualJson(v, robot_from_root));
    robots.push_back({{"id", i},
                      {"name", r.name},
                      {"color", {color[0], color[1], color[2]}},
                      {"wheel_radius_m", m.drive.wheel_radius},
                      {"track_m", m.drive.track},
                      {"visuals", visuals}});
    xmin = std::min(xmin, r.start.x);
    xmax = std::max(xmax, r.start.x);
    ymin = std::min(ymin, r.start.y);
    ymax = std::max(ymax, r.start.y);
  }
  scene["robots"] = robots;
  Json paths = Json::array(), edges = Json::array();
  if (sc.formation.enabled && sc.formation.base) {
    const auto& f = sc.formation;
    const FormationGeometry g = MakeFormationGeometry(sc);
    const path::Path& base = *f.base;
    // Each robot's path (robot i) and the base path (robot -1): circles as circles, any other path as a
    // polyline within 2 mm of the curve.
    auto add = [&](int robot, const path::ParallelPath& p) {
      Json j{{"robot", robot}};
      if (base.kind() == path::Kind::kCircle) {
        const double r = robot < 0 ? base.radius() : p.circle_radius();
        j["type"] = "circle";
        j["center"] = {base.center().x, base.center().y};
        j["radius"] = r;
        xmin = std::min(xmin, base.center().x - r);
        xmax = std::max(xmax, base.center().x + r);
        ymin = std::min(ymin, base.center().y - r);
        ymax = std::max(ymax, base.center().y + r);
      } else {
        Json pts = Json::array();
        for (const path::Point& q : base.Polyline(p.offset())) {
          pts.push_back({q.x, q.y});
          xmin = std::min(xmin, q.x);
          xmax = std::max(xmax, q.x);
          ymin = std::min(ymin, q.y);
          ymax = std::max(ymax, q.y);
        }
        j["type"] = "polyline";
        j["closed"] = base.closed();
        j["points"] = pts;
      }
      paths.push_back(j);
    };
    for (std::size_t i = 0; i < sc.robots.size(); ++i) add(static_cast<int>(i), g.paths[i]);
    add(-1, path::ParallelPath(f.base, 0.0));
    for (const auto& e : f.edges) edges.push_back({{"i", e.i}, {"j", e.j}, {"desired_m", e.separation}});
    // Edges that formation changes add (ids after the world's; formation.csv's `edge` is the id).
    for (std::size_t k = f.edges.size(); k < sc.formation_edges.size(); ++k) {
      const auto& e = sc.formation_edges[k];
      edges.push_back({{"i", e.i}, {"j", e.j}, {"desired_m", e.separation}, {"added_by_event", true}});
    }
    Json fj{{"path", {{"kind", path::ToString(base.kind())}, {"length_m", base.length()}, {"closed", base.closed()},
                      {"description", base.Describe()}}},
            {"speed_mps", f.speed}};
    if (f.paper_circle) {
      fj["center"] = {f.center[0], f.center[1]};
      fj["omega_r"] = f.omega_r;
      fj["base_radius"] = f.base_radius;
    }
    Json offsets = Json::array();
    for (const auto& p : g.paths) offsets.push_back(p.offset());
    fj["offsets_m"] = offsets;
    if (!base.closed()) fj["reference_stops_at_s"] = g.reference.StopTime();
    scene["formation"] = fj;
  }
  // Obstacles: each static body with its shapes as given and their footprints in the world frame (a polygon
  // counter-clockwise, or a cylinder's centre and radius), what the renderer and plots draw.
  Json obstacles = Json::array();
  for (const scenario::ObstacleSpec& o : sc.obstacles) {
    const geom::StaticBodyDef& b = o.body;
    const std::vector<geom::Convex2> feet = b.Footprints();
    Json shapes = Json::array();
    for (std::size_t k = 0; k < b.shapes.size(); ++k) {
      const geom::ShapeDef& sh = b.shapes[k];
      const geom::Convex2& f = feet[k];
      Json j{{"kind", geom::ToString(sh.kind)}, {"height_m", sh.height}};
      if (sh.kind == geom::ShapeKind::kCylinder) {
        j["center"] = {f.vertices[0].x, f.vertices[0].y};
        j["radius_m"] = sh.radius;
      } else {
        Json pts = Json::array();
        for (const geom::Vec2& v : f.vertices) pts.push_back({v.x, v.y});
        j["points"] = pts;
      }
      const geom::Aabb2 box = geom::Bounds(f);
      xmin = std::min(xmin, box.min_x);
      xmax = std::max(xmax, box.max_x);
      ymin = std::min(ymin, box.min_y);
      ymax = std::max(ymax, box.max_y);
      shapes.push_back(j);
    }
    obstacles.push_back({{"name", b.name},
                         {"pose", {b.pose.x, b.pose.y, b.pose.yaw}},
                         {"friction", b.material.friction},
                         {"shapes", shapes}});
  }
  scene["paths"] = paths;
  scene["edges"] = edges;
  scene["obstacles"] = obstacles;
  if (!sc.events.empty()) {  // what the plots, the video and the viewer mark (docs/run-directory.md)
    Json events = Json::array();
    const long long total = std::llround(sc.duration / sc.physics.dt);
    for (const ScheduledEvent& e : ScheduleEvents(sc, total)) {
      const scenario::Event& ev = sc.events[e.index];
      const int r = scenario::ActionRobot(ev.action);
      events.push_back({{"index", e.index}, {"label", scenario::EventLabel(sc, e.index)}, {"action", scenario::ActionKey(ev.action)},
                        {"robot", r}, {"fault", scenario::IsFault(ev.action)}, {"tick", e.tick},
                        {"t", static_cast<double>(e.tick) * sc.physics.dt}});
    }
    scene["events"] = events;
  }
  scene["bounds"] = {{"min", {xmin, ymin}}, {"max", {xmax, ymax}}};
  return scene.dump(1);
}

}  // namespace formsim::runner
