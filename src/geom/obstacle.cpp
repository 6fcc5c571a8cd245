#include "formsim/geom/obstacle.hpp"

namespace formsim::geom {

const char* ToString(ShapeKind k) {
  switch (k) {
    case ShapeKind::kBox: return "box";
    case ShapeKind::kCylinder: return "cylinder";
    case ShapeKind::kWall: return "wall";
    case ShapeKind::kPolygon: return "polygon";
  }
  return "?";
}

Convex2 ShapeDef::LocalFootprint() const {
  Convex2 c;
  switch (kind) {
    case ShapeKind::kBox:
    case ShapeKind::kWall: {
      const double hx = 0.5 * size.x, hy = 0.5 * size.y;
      c.vertices = {{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}};
      break;
    }
    case ShapeKind::kCylinder:
      c.vertices = {{0.0, 0.0}};
      c.radius = radius;
      break;
    case ShapeKind::kPolygon:
      c.vertices = points;
      break;
  }
  return c;
}

std::vector<Convex2> StaticBodyDef::Footprints() const {
  std::vector<Convex2> out;
  for (const ShapeDef& s : shapes) out.push_back(Transformed(s.LocalFootprint(), pose));
  return out;
}

}  // namespace formsim::geom
