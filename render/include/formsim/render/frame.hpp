// The plain snapshot the renderer draws: geometry in world metres, colours, text. No simulator types.
// A Frame is made by FrameBuilder (frame_builder.hpp) and drawn by Renderer (renderer.hpp).
#pragma once
#include <string>
#include <vector>

#include "formsim/core/types.hpp"

namespace formsim::render {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

// Planar pose in the world frame: position [m], heading yaw [rad] counter-clockwise from +x.
using Pose = ::formsim::Pose2;

// Colour, components in [0, 1].
struct Rgba {
  float r = 0.0F;
  float g = 0.0F;
  float b = 0.0F;
  float a = 1.0F;
};

// A robot with a fault in force (world events) is drawn in this grey, ringed in kFaultRing.
inline constexpr Rgba kFaultedBody{0.62F, 0.62F, 0.64F, 1.0F};
inline constexpr Rgba kFaultRing{0.85F, 0.12F, 0.12F, 1.0F};

enum class ShapeRole { kChassis, kWheel, kCaster, kOther };

// One top-view footprint of a robot part in the robot frame [m]: a circle or a simple polygon
// (counter-clockwise, not necessarily convex). Shapes are drawn in ascending z_top [m].
struct Footprint {
  ShapeRole role = ShapeRole::kOther;
  bool is_circle = false;
  Vec2 center;                // circle centre [m] (robot frame)
  double radius = 0.0;        // circle radius [m]
  std::vector<Vec2> polygon;  // polygon vertices [m] (robot frame)
  double z_top = 0.0;         // height of the part's top [m], for draw order
};

struct RobotView {
  int id = 0;
  std::string label;                // drawn next to the robot
  Rgba color;                       // the robot's own colour
  std::vector<Footprint> shapes;    // robot frame
  Pose pose;                        // ground truth
  bool has_ghost = false;
  Pose ghost;                       // estimated pose, drawn as an outline
  std::vector<Vec2> trail;          // past positions [m], oldest first, ending at the current position
  bool faulted = false;             // a fault of the world's events is in force on it: drawn greyed, ringed in red
};

// A reference path: a circle, or a polyline (world metres); the team's base path is drawn thinner and dashed.
struct PathView {
  bool is_circle = true;
  Vec2 center;                // circle [m]
  double radius = 0.0;        // circle [m]
  std::vector<Vec2> points;   // polyline [m]
  bool closed = false;
  bool base = false;          // the team's base path (not a robot's)
  Rgba color;
  bool operator==(const PathView& o) const {
    auto same = [](const Rgba& a, const Rgba& b) { return a.r == b.r && a.g == b.g && a.b == b.b && a.a == b.a; };
    if (is_circle != o.is_circle || closed != o.closed || base != o.base || !same(color, o.color)) return false;
    if (is_circle) return center.x == o.center.x && center.y == o.center.y && radius == o.radius;
    if (points.size() != o.points.size()) return false;
    for (std::size_t k = 0; k < points.size(); ++k)
      if (points[k].x != o.points[k].x || points[k].y != o.points[k].y) return false;
    return true;
  }
};

// A static obstacle's footprint (world metres): a circle (a cylinder) or a convex polygon.
struct ObstacleView {
  bool is_circle = false;
  Vec2 center;                // circle [m]
  double radius = 0.0;        // circle [m]
  std::vector<Vec2> polygon;  // counter-clockwise [m]
  bool operator==(const ObstacleView& o) const {
    if (is_circle != o.is_circle || center.x != o.center.x || center.y != o.center.y || radius != o.radius ||
        polygon.size() != o.polygon.size())
      return false;
    for (std::size_t k = 0; k < polygon.size(); ++k)
      if (polygon[k].x != o.polygon[k].x || polygon[k].y != o.polygon[k].y) return false;
    return true;
  }
};

struct EdgeView {
  Vec2 a;                // world position of robot i [m]
  Vec2 b;                // world position of robot j [m]
  double error_m = 0.0;  // current separation error s_ij - s^R_ij [m]
  std::string label;     // drawn at the edge's midpoint; empty for none
};

struct TextLine {
  std::string text;  // UTF-8
  Rgba color{0.1F, 0.1F, 0.12F, 1.0F};
  bool bold = false;
};

enum class LegendSymbol { kRobot, kGhost, kTrail, kPath, kEdgeScale };

struct LegendItem {
  LegendSymbol symbol = LegendSymbol::kRobot;
  Rgba color;
  std::string text;
};

// What part of the world the image shows: centre [m] and the width (and height) of the region [m].
// The renderer shows at least this region (centred, as large as it fits beside the panels).
struct Camera {
  Vec2 center;
  double width_m = 10.0;
  double height_m = 0.0;  // [m]; 0: width_m divided by the image's aspect
};

// Colour of a separation error: green at 0, amber at half of the scale, red at or beyond it.
// u = |error| / scale, clamped to [0, 1].
inline Rgba ErrorColor(double u) {
  u = u < 0.0 ? 0.0 : (u > 1.0 ? 1.0 : u);
  const Rgba g{0.16F, 0.63F, 0.30F, 1.0F}, y{0.96F, 0.68F, 0.10F, 1.0F}, r{0.85F, 0.16F, 0.16F, 1.0F};
  const Rgba& lo = u < 0.5 ? g : y;
  const Rgba& hi = u < 0.5 ? y : r;
  const float w = static_cast<float>(u < 0.5 ? u * 2.0 : (u - 0.5) * 2.0);
  return {lo.r + (hi.r - lo.r) * w, lo.g + (hi.g - lo.g) * w, lo.b + (hi.b - lo.b) * w, 1.0F};
}

struct Frame {
  Camera camera;
  double time_s = 0.0;
  std::vector<PathView> paths;
  std::vector<ObstacleView> obstacles;  // drawn over the paths, under the robots
  std::vector<EdgeView> edges;
  std::vector<RobotView> robots;
  std::vector<TextLine> hud;        // top-left panel
  std::vector<LegendItem> legend;   // top-right panel
  double edge_error_scale_m = 0.1;  // |error| at which an edge is drawn fully red [m]
  double trail_seconds = 5.0;       // for the legend text only [s]
  bool grid = true;
  bool scale_bar = true;
};

}  // namespace formsim::render
