// The static parts of a world as definitions (Box2D's b2BodyDef + b2ShapeDef): a static body is a pose, a
// material and one or more shapes in the body's frame, each a prism standing on the ground (z from 0 to its
// height). The scenario parses `obstacles:` into these; the physics plant adds them as Bullet static
// bodies, the scene writer and renderer draw them, controllers read them from their task, and the runner
// measures clearances to their footprints. Units: metres, radians; the world frame is REP-103.
#pragma once
#include <string>
#include <vector>

#include "formsim/core/types.hpp"
#include "formsim/geom/convex.hpp"

namespace formsim::geom {

enum class ShapeKind {
  kBox,       // `size` x, y in the body frame, centred on its origin
  kCylinder,  // `radius` about the body's origin (vertical axis)
  kWall,      // a box `size` = (length, thickness) along the body's x axis (from its `from` to its `to`)
  kPolygon,   // a convex prism over `points` (body frame, counter-clockwise)
};
const char* ToString(ShapeKind k);

struct ShapeDef {
  ShapeKind kind = ShapeKind::kBox;
  Vec2 size;                // box: extents along x, y; wall: length, thickness [m]
  double radius = 0.0;      // cylinder [m]
  std::vector<Vec2> points; // polygon [m]
  double height = 0.5;      // above the ground [m]
  // Its footprint in the body frame.
  Convex2 LocalFootprint() const;
};

// How a static body's surface meets a robot's (combined by multiplication, as Bullet combines the ground's).
struct MaterialDef {
  double friction = 0.5;     // Coulomb coefficient [-]
  double restitution = 0.0;  // [-]
};

struct StaticBodyDef {
  std::string name;
  Pose2 pose;  // of the body frame in the world
  std::vector<ShapeDef> shapes;
  MaterialDef material;
  // Each shape's footprint in the world frame, in shape order.
  std::vector<Convex2> Footprints() const;
};

}  // namespace formsim::geom
