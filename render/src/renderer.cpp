// Top view with OSMesa: all geometry is built on the CPU as coloured triangles in pixel coordinates
// (x right, y down), drawn in painter's order into a multisampled framebuffer object, resolved into
// the OSMesa buffer; then text is blended on top with FreeType.
#define GL_GLEXT_PROTOTYPES 1
#include "formsim/render/renderer.hpp"

#include <GL/osmesa.h>
#include <malloc.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "formsim/core/diagnostics.hpp"
#include "text.hpp"

namespace formsim::render {
namespace {

constexpr double kPi = std::numbers::pi;
// Miter joins longer than this many half-widths are clipped (sharp trail corners).
constexpr double kMiterLimit = 3.0;
// Minor grid lines are drawn only when at least this far apart [px at 720 p].
constexpr double kMinorGridMinPx = 15.0;
// Trail points closer than this to the simplified trail are dropped [px]; for thin trails of small robots
// (the simplified look below) a coarser figure.
constexpr double kTrailSimplifyPx = 0.25, kCoarseTrailSimplifyPx = 1.0;
// Largest distance between a circle and the polygon drawn for it [px].
constexpr double kCircleSagittaPx = 0.05;

const Rgba kBackground{0.965F, 0.969F, 0.976F, 1.0F};
const Rgba kGridMinor{0.905F, 0.914F, 0.929F, 1.0F};
const Rgba kGridMajor{0.82F, 0.835F, 0.86F, 1.0F};
const Rgba kAxis{0.67F, 0.70F, 0.75F, 1.0F};
const Rgba kInk{0.10F, 0.11F, 0.13F, 1.0F};
const Rgba kMuted{0.38F, 0.40F, 0.44F, 1.0F};
const Rgba kPanel{1.0F, 1.0F, 1.0F, 0.90F};
const Rgba kPanelBorder{0.78F, 0.80F, 0.84F, 1.0F};
const Rgba kWheel{0.17F, 0.17F, 0.19F, 1.0F};
const Rgba kCaster{0.42F, 0.43F, 0.46F, 1.0F};
const Rgba kHeading{1.0F, 1.0F, 1.0F, 0.95F};

Rgba WithAlpha(Rgba c, float a) { return {c.r, c.g, c.b, a}; }
Rgba Mix(Rgba a, Rgba b, float w) {
  return {a.r + (b.r - a.r) * w, a.g + (b.g - a.g) * w, a.b + (b.b - a.b) * w, a.a + (b.a - a.a) * w};
}
Rgba Darker(Rgba c, float f) { return {c.r * f, c.g * f, c.b * f, c.a}; }

Vec2 Add(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
Vec2 Sub(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
Vec2 Scale(Vec2 a, double s) { return {a.x * s, a.y * s}; }
double Dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
double Len(Vec2 a) { return std::hypot(a.x, a.y); }
Vec2 Unit(Vec2 a) {
  const double l = Len(a);
  return l > 0 ? Scale(a, 1.0 / l) : Vec2{1, 0};
}
Vec2 Perp(Vec2 a) { return {-a.y, a.x}; }

// 1, 2 or 5 times a power of ten, the largest not above `x`.
double NiceBelow(double x) {
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  const double m = x / p;
  return (m >= 5 ? 5 : m >= 2 ? 2 : 1) * p;
}

std::string LengthLabel(double m) {
  char buf[32];
  if (m < 0.01) std::snprintf(buf, sizeof buf, "%g mm", m * 1000.0);
  else if (m < 1.0) std::snprintf(buf, sizeof buf, "%g cm", m * 100.0);
  else std::snprintf(buf, sizeof buf, "%g m", m);
  return buf;
}

// Triangles with a colour per vertex, in pixel coordinates.
class Batch {
 public:
  // aa: anti-alias edges with a 1-px alpha fringe (used when the framebuffer is not multisampled).
  void SetAntialias(bool aa) { aa_ = aa; }
  void Clear() {
    xy_.clear();
    rgba_.clear();
    idx_.clear();
  }
  // Adds a vertex; returns its index.
  std::uint32_t V(Vec2 p, Rgba c) {
    xy_.push_back(static_cast<float>(p.x));
    xy_.push_back(static_cast<float>(p.y));
    auto byte = [](float v) { return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0F, 1.0F) * 255.0F)); };
    rgba_.insert(rgba_.end(), {byte(c.r), byte(c.g), byte(c.b), byte(c.a)});
    return static_cast<std::uint32_t>(xy_.size() / 2 - 1);
  }
  void Tri(std::uint32_t a, std::uint32_t b, std::uint32_t c) { idx_.insert(idx_.end(), {a, b, c}); }
  void Triangle(Vec2 a, Vec2 b, Vec2 c, Rgba col) { Triangle(a, b, c, col, col, col); }
  void Triangle(Vec2 a, Vec2 b, Vec2 c, Rgba ca, Rgba cb, Rgba cc) { Tri(V(a, ca), V(b, cb), V(c, cc)); }
  void Quad(Vec2 a, Vec2 b, Vec2 c, Vec2 d, Rgba ca, Rgba cb, Rgba cc, Rgba cd) {  // a b c d around
    const std::uint32_t ia = V(a, ca), ib = V(b, cb), ic = V(c, cc), id = V(d, cd);
    Tri(ia, ib, ic);
    Tri(ia, ic, id);
  }
  void Rect(double x0, double y0, double x1, double y1, Rgba col) {
    FillPolygon({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, col);
  }

  // Fills a simple polygon (any orientation; concave allowed: ear clipping). With anti-aliasing the
  // fill is inset by half a pixel and a fringe fades from the inset to half a pixel outside.
  void FillPolygon(const std::vector<Vec2>& poly, Rgba col) {
    const std::size_t n = poly.size();
    if (n < 3) return;
    if (!aa_) {
      const std::uint32_t base = static_cast<std::uint32_t>(xy_.size() / 2);
      for (const Vec2& p : poly) V(p, col);
      Triangulate(poly, base);
      return;
    }
    const double sgn = SignedArea(poly) >= 0 ? 1.0 : -1.0;
    const std::vector<Vec2> m = Miters(poly, true);  // offsets along the left normal
    std::vector<Vec2> inner(n);
    // For a positive-area polygon the left normal points inward.
    for (std::size_t i = 0; i < n; ++i) inner[i] = Add(poly[i], Scale(m[i], 0.5 * sgn));
    const std::uint32_t base = static_cast<std::uint32_t>(xy_.size() / 2);
    for (const Vec2& p : inner) V(p, col);
    const Rgba clear = WithAlpha(col, 0.0F);
    for (std::size_t i = 0; i < n; ++i) V(Sub(poly[i], Scale(m[i], 0.5 * sgn)), clear);
    Triangulate(inner, base);
    const auto N = static_cast<std::uint32_t>(n);
    for (std::uint32_t i = 0; i < N; ++i) {
      const std::uint32_t j = (i + 1) % N;
      Tri(base + i, base + j, base + N + j);
      Tri(base + i, base + N + j, base + N + i);
    }
  }

  // A polyline of `width` [px] with miter joins and a colour per point (no overlaps, so alpha is even).
  // With anti-aliasing: a solid core and a 1-px fringe on each side; lines thinner than 1 px are
  // drawn 1 px wide with their alpha scaled down.
  void Stroke(const std::vector<Vec2>& pts, double width, const std::vector<Rgba>& cols_in, bool closed) {
    const std::size_t n = pts.size();
    if (n < 2) return;
    std::vector<Rgba> cols = cols_in;
    if (aa_ && width < 1.0) {
      for (Rgba& c : cols) c.a *= static_cast<float>(width);
      width = 1.0;
    }
    const std::vector<Vec2> m = Miters(pts, closed);
    const double core = aa_ ? 0.5 * width - 0.5 : 0.5 * width, outer = 0.5 * width + 0.5;
    auto col = [&](std::size_t i) { return cols.size() == 1 ? cols[0] : cols[i]; };
    // Per point: [outer left,] core left, core right[, outer right].
    const std::uint32_t per = aa_ ? 4 : 2;
    const std::uint32_t base = static_cast<std::uint32_t>(xy_.size() / 2);
    for (std::size_t i = 0; i < n; ++i) {
      const Rgba c = col(i), c0 = WithAlpha(c, 0.0F);
      if (aa_) V(Add(pts[i], Scale(m[i], outer)), c0);
      V(Add(pts[i], Scale(m[i], core)), c);
      V(Sub(pts[i], Scale(m[i], core)), c);
      if (aa_) V(Sub(pts[i], Scale(m[i], outer)), c0);
    }
    const std::size_t segs = closed ? n : n - 1;
    for (std::size_t i = 0; i < segs; ++i) {
      const std::uint32_t a = base + per * static_cast<std::uint32_t>(i);
      const std::uint32_t b = base + per * static_cast<std::uint32_t>((i + 1) % n);
      for (std::uint32_t k = 0; k + 1 < per; ++k) {
        if (aa_ && k == 1 && core <= 0.0) continue;  // no core for a 1-px line
        Tri(a + k, a + k + 1, b + k + 1);
        Tri(a + k, b + k + 1, b + k);
      }
    }
  }
  void Line(Vec2 a, Vec2 b, double width, Rgba col) { Stroke({a, b}, width, {col}, false); }

  // Dashes along a polyline: `dash` on, `gap` off [px].
  void Dashed(const std::vector<Vec2>& pts, bool closed, double width, double dash, double gap, Rgba col) {
    std::vector<Vec2> p = pts;
    if (closed && !pts.empty()) p.push_back(pts.front());
    std::vector<Vec2> cur;
    double phase = 0.0;  // position within the dash+gap period
    bool on = true;
    for (std::size_t i = 0; i + 1 < p.size(); ++i) {
      Vec2 a = p[i];
      const Vec2 b = p[i + 1];
      double remaining = Len(Sub(b, a));
      const Vec2 d = Unit(Sub(b, a));
      if (on && cur.empty()) cur.push_back(a);
      while (remaining > 0) {
        const double left = (on ? dash : gap) - phase;
        if (left > remaining) {
          phase += remaining;
          a = b;
          if (on) cur.push_back(b);
          break;
        }
        a = Add(a, Scale(d, left));
        remaining -= left;
        phase = 0;
        if (on) {
          cur.push_back(a);
          Stroke(cur, width, {col}, false);
          cur.clear();
        } else {
          cur.push_back(a);
        }
        on = !on;
      }
    }
    if (on && cur.size() > 1) Stroke(cur, width, {col}, false);
  }

  static std::vector<Vec2> CirclePoints(Vec2 c, double r, int min_segments = 16) {
    // Segments so that the polygon is within kCircleSagittaPx of the true circle.
    const double step = r > kCircleSagittaPx ? 2.0 * std::acos(1.0 - kCircleSagittaPx / r) : kPi / 4;
    const int n = std::clamp(static_cast<int>(std::ceil(2.0 * kPi / step)), min_segments, 720);
    std::vector<Vec2> pts(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * kPi * i / n;
      pts[static_cast<std::size_t>(i)] = {c.x + r * std::cos(a), c.y + r * std::sin(a)};
    }
    return pts;
  }
  static std::vector<Vec2> RoundedRect(double x0, double y0, double x1, double y1, double r) {
    std::vector<Vec2> pts;
    // Corners bottom-right, bottom-left, top-left, top-right (y down); angle a points (cos a, -sin a).
    const double cx[4] = {x1 - r, x0 + r, x0 + r, x1 - r}, cy[4] = {y1 - r, y1 - r, y0 + r, y0 + r};
    const double start[4] = {0.0, -0.5 * kPi, -kPi, -1.5 * kPi};
    constexpr int kCorner = 6;
    for (int c = 0; c < 4; ++c)
      for (int k = 0; k <= kCorner; ++k) {
        const double a = start[c] - 0.5 * kPi * k / kCorner;
        pts.push_back({cx[c] + r * std::cos(a), cy[c] - r * std::sin(a)});
      }
    return pts;
  }

  void Draw() const {
    if (idx_.empty()) return;
    glVertexPointer(2, GL_FLOAT, 0, xy_.data());
    glColorPointer(4, GL_UNSIGNED_BYTE, 0, rgba_.data());
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(idx_.size()), GL_UNSIGNED_INT, idx_.data());
  }

 private:
  static double SignedArea(const std::vector<Vec2>& p) {
    double area = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec2 &u = p[i], &v = p[(i + 1) % p.size()];
      area += u.x * v.y - v.x * u.y;
    }
    return 0.5 * area;
  }
  // Per point: the left normal scaled for a miter join, so p + k * m is k px from both segments.
  static std::vector<Vec2> Miters(const std::vector<Vec2>& pts, bool closed) {
    const std::size_t n = pts.size();
    std::vector<Vec2> out(n);
    for (std::size_t i = 0; i < n; ++i) {
      const bool has_prev = closed || i > 0, has_next = closed || i + 1 < n;
      const Vec2 prev = pts[(i + n - 1) % n], next = pts[(i + 1) % n];
      const Vec2 d_in = has_prev ? Unit(Sub(pts[i], prev)) : Unit(Sub(next, pts[i]));
      const Vec2 d_out = has_next ? Unit(Sub(next, pts[i])) : d_in;
      const Vec2 n_in = Perp(d_in), n_out = Perp(d_out);
      Vec2 m = Add(n_in, n_out);
      const double ml = Len(m);
      if (ml < 1e-9) {
        out[i] = n_out;
        continue;
      }
      m = Scale(m, 1.0 / ml);
      out[i] = Scale(m, 1.0 / std::max(Dot(m, n_out), 1.0 / kMiterLimit));
    }
    return out;
  }
  // Triangles over `p`, whose vertices are already stored from index `base` on.
  void Triangulate(const std::vector<Vec2>& p, std::uint32_t base) {
    const double sgn = SignedArea(p) >= 0 ? 1.0 : -1.0;
    auto cross = [&](Vec2 a, Vec2 b, Vec2 c) { return sgn * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x)); };
    const std::size_t n = p.size();
    bool convex = true;
    for (std::size_t i = 0; i < n && convex; ++i) convex = cross(p[i], p[(i + 1) % n], p[(i + 2) % n]) >= 0;
    if (convex) {
      for (std::uint32_t i = 1; i + 1 < n; ++i) Tri(base, base + i, base + i + 1);
      return;
    }
    std::vector<std::uint32_t> idx(n);
    for (std::uint32_t i = 0; i < n; ++i) idx[i] = i;
    while (idx.size() > 3) {
      bool clipped = false;
      for (std::size_t k = 0; k < idx.size(); ++k) {
        const std::uint32_t ia = idx[(k + idx.size() - 1) % idx.size()], ib = idx[k], ic = idx[(k + 1) % idx.size()];
        const Vec2 a = p[ia], b = p[ib], c = p[ic];
        if (cross(a, b, c) <= 0) continue;
        bool inside = false;
        for (std::uint32_t q_i : idx) {
          if (q_i == ia || q_i == ib || q_i == ic) continue;
          const Vec2 q = p[q_i];
          if (cross(a, b, q) >= 0 && cross(b, c, q) >= 0 && cross(c, a, q) >= 0) {
            inside = true;
            break;
          }
        }
        if (inside) continue;
        Tri(base + ia, base + ib, base + ic);
        idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(k));
        clipped = true;
        break;
      }
      if (!clipped) break;  // degenerate polygon: leave the rest
    }
    if (idx.size() == 3) Tri(base + idx[0], base + idx[1], base + idx[2]);
  }

  bool aa_ = false;
  std::vector<float> xy_;
  std::vector<std::uint8_t> rgba_;
  std::vector<std::uint32_t> idx_;
};

// Indices of the points of `p` to keep so that no dropped point is farther than `tol` [px] from the
// kept polyline (greedy: extend each kept segment while every skipped point stays within tol).
std::vector<std::size_t> SimplifyPolyline(const std::vector<Vec2>& p, double tol) {
  std::vector<std::size_t> keep;
  if (p.empty()) return keep;
  keep.push_back(0);
  std::size_t anchor = 0;
  for (std::size_t i = 2; i < p.size(); ++i) {
    const Vec2 d = Sub(p[i], p[anchor]);
    const double len = Len(d);
    bool ok = true;
    for (std::size_t k = anchor + 1; k < i && ok; ++k) {
      const Vec2 q = Sub(p[k], p[anchor]);
      const double dist = len > 1e-9 ? std::abs(q.x * d.y - q.y * d.x) / len : Len(q);
      ok = dist <= tol;
    }
    if (!ok) {
      anchor = i - 1;
      keep.push_back(anchor);
    }
  }
  if (p.size() > 1) keep.push_back(p.size() - 1);
  return keep;
}

struct TextItem {
  std::string text;
  Vec2 pos;  // baseline start [px]
  int px;
  bool bold;
  Rgba color;
};

}  // namespace

ViewTransform::ViewTransform(const Camera& cam, int w, int h) : ViewTransform(cam, w, h, Viewport{0, 0, double(w), double(h)}) {}

ViewTransform::ViewTransform(const Camera& cam, int w, int h, Viewport vp) : camera(cam), width(w), height(h) {
  // The camera's region: width_m by height_m, or by the image's aspect when height_m is not set.
  const double region_h = cam.height_m > 0.0 ? cam.height_m : cam.width_m * h / w;
  px_per_m = std::min((vp.x1 - vp.x0) / cam.width_m, (vp.y1 - vp.y0) / region_h);
  origin_px = {0.5 * (vp.x0 + vp.x1), 0.5 * (vp.y0 + vp.y1)};
}

Vec2 ViewTransform::ToPixel(Vec2 p) const {
  return {origin_px.x + (p.x - camera.center.x) * px_per_m, origin_px.y - (p.y - camera.center.y) * px_per_m};
}

Vec2 ViewTransform::ToWorld(Vec2 px) const {
  return {camera.center.x + (px.x - origin_px.x) / px_per_m, camera.center.y - (px.y - origin_px.y) / px_per_m};
}

namespace {

// Robots drawn smaller than this on screen [px at 720 p] get the simplified look: one heading marker in
// their colour, no wheels, estimate outline or label; trails and edges thin down with them. A
// 1000-robot formation on a 1280x720 frame is about 2-4 px a robot, the paper's three robots 40.
constexpr double kDetailRobotPx = 8.0;
// Reserved panel columns grow in steps of this many px (at 720 p), so the view does not creep.
constexpr double kColumnStepPx = 24.0;
// The panels sit beside the scene while that leaves it at least this fraction of the image width;
// otherwise above it.
constexpr double kMinSceneWidthFraction = 0.45;

// Everything one Draw call paints with: the batch, the text queue, the view, the UI scale and fonts.
struct Painter {
  Batch& b;
  std::vector<TextItem>& texts;
  TextRasterizer& text;
  ViewTransform view;
  double s;
  int W, H;
  int font_hud, font_title, font_small, font_legend;
  double margin, pad;
  void Text(std::string str, Vec2 pos, int px, bool bold, Rgba col) { texts.push_back({std::move(str), pos, px, bold, col}); }
};

struct PanelSize {
  double w = 0.0, h = 0.0;  // [px], 0 when the frame has no such panel
};

// The HUD's line heights and its size.
PanelSize HudSize(const Frame& frame, Painter& p, std::vector<double>* heights) {
  PanelSize out;
  if (frame.hud.empty()) return out;
  double w = 0, h = 0;
  for (std::size_t i = 0; i < frame.hud.size(); ++i) {
    const int px = i == 0 ? p.font_title : p.font_hud;
    w = std::max(w, p.text.Measure(frame.hud[i].text, px, frame.hud[i].bold).width);
    const double lh = std::round(px * 1.38) + (i > 0 && frame.hud[i].bold ? 5 * p.s : 0);
    if (heights) heights->push_back(lh);
    h += lh;
  }
  return {w + 2 * p.pad, h + 2 * p.pad - 4 * p.s};
}

PanelSize LegendSize(const Frame& frame, Painter& p) {
  if (frame.legend.empty()) return {};
  const double sym = 28 * p.s, lh = std::round(p.font_legend * 1.55);
  double w = 0;
  for (const LegendItem& it : frame.legend) w = std::max(w, p.text.Measure(it.text, p.font_legend, false).width);
  const bool has_scale = std::any_of(frame.legend.begin(), frame.legend.end(),
                                     [](const LegendItem& i) { return i.symbol == LegendSymbol::kEdgeScale; });
  return {w + sym + 3 * p.pad, lh * static_cast<double>(frame.legend.size()) + (has_scale ? lh : 0) + 2 * p.pad};
}

// The robot's extent from its origin [m] and its chassis' rear, front and half width along its x [m].
struct RobotSize {
  double extent = 0.0, rear = 0.0, fwd = 0.0, half_w = 0.0;
  bool has_chassis = false;
};
RobotSize SizeOf(const RobotView& r) {
  RobotSize z;
  double rear = 1e300, fwd = -1e300, half_w = 0.0;
  for (const Footprint& f : r.shapes) {
    if (f.role == ShapeRole::kChassis) {
      z.has_chassis = true;
      if (f.is_circle) {
        rear = std::min(rear, f.center.x - f.radius);
        fwd = std::max(fwd, f.center.x + f.radius);
        half_w = std::max(half_w, f.radius);
      }
      for (const Vec2& q : f.polygon) rear = std::min(rear, q.x), fwd = std::max(fwd, q.x), half_w = std::max(half_w, std::abs(q.y));
    }
    if (f.is_circle) z.extent = std::max(z.extent, Len(f.center) + f.radius);
    for (const Vec2& q : f.polygon) z.extent = std::max(z.extent, Len(q));
  }
  if (!z.has_chassis) rear = -z.extent, fwd = z.extent, half_w = 0.6 * z.extent;
  z.rear = rear, z.fwd = fwd, z.half_w = half_w;
  return z;
}

// The robots' typical on-screen size [px]: the median extent (0 without robots).
double TypicalRobotPx(const std::vector<RobotSize>& sizes, double ppm) {
  std::vector<double> px;
  px.reserve(sizes.size());
  for (const RobotSize& z : sizes) px.push_back(z.extent * ppm);
  if (px.empty()) return 0.0;
  std::nth_element(px.begin(), px.begin() + static_cast<std::ptrdiff_t>(px.size() / 2), px.end());
  return px[px.size() / 2];
}

void DrawStatic(const Frame& frame, Painter& p, Batch& sb, double major, double minor) {
  const ViewTransform& view = p.view;
  const double s = p.s;
  const double ppm = view.px_per_m;
  const double wx0 = view.ToWorld({0, 0}).x, wx1 = view.ToWorld({static_cast<double>(p.W), 0}).x;
  const double wy0 = view.ToWorld({0, static_cast<double>(p.H)}).y, wy1 = view.ToWorld({0, 0}).y;
  if (frame.grid) {
    auto lines = [&](double step, double width, Rgba col, bool skip_major) {
      for (long k = static_cast<long>(std::ceil(wx0 / step)); k * step <= wx1; ++k) {
        if (skip_major && std::lround(k * step / major * 1e6) % 1000000 == 0) continue;
        const double px = view.ToPixel({k * step, 0}).x;
        sb.Rect(px - 0.5 * width, 0, px + 0.5 * width, p.H, col);
      }
      for (long k = static_cast<long>(std::ceil(wy0 / step)); k * step <= wy1; ++k) {
        if (skip_major && std::lround(k * step / major * 1e6) % 1000000 == 0) continue;
        const double py = view.ToPixel({0, k * step}).y;
        sb.Rect(0, py - 0.5 * width, p.W, py + 0.5 * width, col);
      }
    };
    if (minor * ppm >= kMinorGridMinPx * s) lines(minor, 1.0 * s, kGridMinor, true);
    lines(major, 1.2 * s, kGridMajor, false);
    const Vec2 o = view.ToPixel({0, 0});
    if (o.x >= 0 && o.x <= p.W) sb.Rect(o.x - 0.8 * s, 0, o.x + 0.8 * s, p.H, kAxis);
    if (o.y >= 0 && o.y <= p.H) sb.Rect(0, o.y - 0.8 * s, p.W, o.y + 0.8 * s, kAxis);
  }
  // Reference paths: each robot's in a light tint of its colour, the base path thinner and dashed.
  for (const PathView& c : frame.paths) {
    std::vector<Vec2> pts;
    if (c.is_circle) {
      pts = Batch::CirclePoints(view.ToPixel(c.center), c.radius * ppm, 48);
    } else {
      for (const Vec2& q : c.points) pts.push_back(view.ToPixel(q));
    }
    const Rgba col = c.base ? Rgba{0.55F, 0.57F, 0.62F, 0.9F} : Mix(c.color, Rgba{1, 1, 1, 1}, 0.35F);
    const bool closed = c.is_circle || c.closed;
    if (!c.base) {
      sb.Stroke(pts, 2.2 * s, {col}, closed);
      continue;
    }
    // Dashes of 10 px with 7 px gaps along the pixel polyline: dash k covers [k (d + g), k (d + g) + d] of its
    // length (at most kMaxDashes of them; a longer one is drawn solid).
    constexpr double kMaxDashes = 20000;
    if (closed && !pts.empty()) pts.push_back(pts.front());
    std::vector<double> at(pts.size(), 0.0);  // cumulative length [px]
    for (std::size_t k = 1; k < pts.size(); ++k) at[k] = at[k - 1] + std::hypot(pts[k].x - pts[k - 1].x, pts[k].y - pts[k - 1].y);
    const double dash = 10.0 * s, period = 17.0 * s, total = pts.empty() ? 0.0 : at.back();
    if (!(total > 0.0)) continue;
    if (total / period > kMaxDashes) {
      sb.Stroke(pts, 1.3 * s, {col}, false);
      continue;
    }
    auto point_at = [&](double u, std::size_t& seg) {  // the point u px along, from segment `seg` on
      while (seg + 2 < pts.size() && at[seg + 1] < u) ++seg;
      const double len = at[seg + 1] - at[seg], w = len > 0.0 ? (u - at[seg]) / len : 0.0;
      return Vec2{pts[seg].x + (pts[seg + 1].x - pts[seg].x) * w, pts[seg].y + (pts[seg + 1].y - pts[seg].y) * w};
    };
    std::size_t seg = 0;
    const auto dashes = static_cast<long>(std::ceil(total / period));
    std::vector<Vec2> cur;
    for (long k = 0; k < dashes; ++k) {
      const double a = static_cast<double>(k) * period, b = std::min(total, a + dash);
      if (a >= total) break;
      cur.clear();
      cur.push_back(point_at(a, seg));
      for (std::size_t q = seg + 1; q + 1 < pts.size() && at[q] < b; ++q) cur.push_back(pts[q]);
      std::size_t seg_b = seg;
      cur.push_back(point_at(b, seg_b));
      sb.Stroke(cur, 1.3 * s, {col}, false);
    }
  }
  // Obstacles: slate fill with a darker outline.
  const Rgba fill{0.42F, 0.45F, 0.50F, 1.0F}, edge{0.22F, 0.24F, 0.28F, 1.0F};
  for (const ObstacleView& o : frame.obstacles) {
    std::vector<Vec2> pts;
    if (o.is_circle) {
      pts = Batch::CirclePoints(view.ToPixel(o.center), o.radius * ppm, 48);
    } else {
      for (const Vec2& q : o.polygon) pts.push_back(view.ToPixel(q));
    }
    sb.FillPolygon(pts, fill);
    sb.Stroke(pts, 1.5 * s, {edge}, true);
  }
}

// Trails: fading from transparent (oldest) to the robot's colour; simplified in pixel space first
// (within `tolerance` [px]).
void DrawTrails(const Frame& frame, Painter& p, double width, double tolerance) {
  std::vector<Vec2> all, pts;
  std::vector<Rgba> cols;
  for (const RobotView& r : frame.robots) {
    if (r.trail.size() < 2) continue;
    all.clear();
    for (const Vec2& q : r.trail) all.push_back(p.view.ToPixel(q));
    const std::vector<std::size_t> keep = SimplifyPolyline(all, tolerance);
    pts.clear();
    cols.clear();
    for (std::size_t i : keep) {
      pts.push_back(all[i]);
      const float w = static_cast<float>(i) / static_cast<float>(r.trail.size() - 1);
      cols.push_back(WithAlpha(Darker(r.color, 0.9F), 0.04F + 0.81F * w));
    }
    p.b.Stroke(pts, width, cols, false);
  }
}

// Formation edges coloured by |error| (over a white halo when there is room for one).
void DrawEdges(const Frame& frame, Painter& p, double width, bool halo) {
  for (const EdgeView& e : frame.edges) {
    const Vec2 a = p.view.ToPixel(e.a), c = p.view.ToPixel(e.b);
    if (halo) p.b.Line(a, c, 2.0 * width, Rgba{1, 1, 1, 0.75F});
    p.b.Line(a, c, width, ErrorColor(std::abs(e.error_m) / frame.edge_error_scale_m));
  }
}

// Robots: footprints at the true pose, heading chevron; the estimate as a dashed outline; a label.
// Robots too small on screen for that: one heading marker in their colour.
void DrawRobots(const Frame& frame, const std::vector<RobotSize>& sizes, Painter& p) {
  const double s = p.s, ppm = p.view.px_per_m;
  auto place = [&](const Pose& pose, Vec2 q) {
    const double c = std::cos(pose.yaw), sn = std::sin(pose.yaw);
    return p.view.ToPixel({pose.x + c * q.x - sn * q.y, pose.y + sn * q.x + c * q.y});
  };
  auto outline_of = [&](const Pose& pose, const Footprint& f) {
    std::vector<Vec2> pts;
    if (f.is_circle) {
      pts = Batch::CirclePoints(place(pose, f.center), f.radius * ppm, 16);
    } else {
      for (const Vec2& q : f.polygon) pts.push_back(place(pose, q));
    }
    return pts;
  };
  for (std::size_t k = 0; k < frame.robots.size(); ++k) {
    const RobotView& r = frame.robots[k];
    const RobotSize& z = sizes[k];
    if (z.extent * ppm < kDetailRobotPx * s) {
      const double rad = std::max(z.extent * ppm, 2.5 * s), c = std::cos(r.pose.yaw), sn = std::sin(r.pose.yaw);
      const Vec2 o = p.view.ToPixel({r.pose.x, r.pose.y});
      auto at = [&](double fwd, double left) { return Vec2{o.x + rad * (c * fwd - sn * left), o.y - rad * (sn * fwd + c * left)}; };
      p.b.FillPolygon({at(1.0, 0.0), at(-0.7, 0.75), at(-0.35, 0.0), at(-0.7, -0.75)},
                      r.faulted ? kFaultRing : Darker(r.color, 0.85F));
      continue;
    }
    const Rgba body = r.faulted ? kFaultedBody : r.color, edge = Darker(body, 0.55F);
    for (const Footprint& f : r.shapes) {
      const auto pts = outline_of(r.pose, f);
      switch (f.role) {
        case ShapeRole::kChassis:
        case ShapeRole::kOther:
          p.b.FillPolygon(pts, body);
          p.b.Stroke(pts, 1.4 * s, {edge}, true);
          break;
        case ShapeRole::kWheel:
          p.b.FillPolygon(pts, kWheel);
          break;
        case ShapeRole::kCaster:
          p.b.FillPolygon(pts, kCaster);
          p.b.Stroke(pts, 1.0 * s, {kWheel}, true);
          break;
      }
    }
    // Heading: an arrowhead from the chassis centre to near its front, pointing along the robot's +x.
    const double len = z.fwd - z.rear, mid = 0.5 * (z.rear + z.fwd);
    const double tip = z.fwd - 0.10 * len, back = mid - 0.12 * len, notch = back + 0.16 * len, wing = 0.62 * z.half_w;
    p.b.FillPolygon({place(r.pose, {tip, 0}), place(r.pose, {back, wing}), place(r.pose, {notch, 0}), place(r.pose, {back, -wing})},
                    kHeading);
    if (r.faulted)  // a fault in force: a red ring around the robot
      p.b.Dashed(Batch::CirclePoints(p.view.ToPixel({r.pose.x, r.pose.y}), 1.35 * z.extent * ppm, 32), true, 2.2 * s, 6.0 * s,
                 3.0 * s, kFaultRing);
    if (r.has_ghost) {
      for (const Footprint& f : r.shapes) {
        if (f.role != ShapeRole::kChassis && !(f.role == ShapeRole::kOther && !z.has_chassis)) continue;
        p.b.Dashed(outline_of(r.ghost, f), true, 1.6 * s, 5.0 * s, 3.5 * s, Darker(r.color, 0.45F));
      }
      p.b.Line(place(r.ghost, {0, 0}), place(r.ghost, {1.15 * z.fwd, 0}), 1.6 * s, Darker(r.color, 0.45F));
    }
    if (r.label.empty()) continue;
    // Label to the upper right of the robot.
    const Vec2 c = p.view.ToPixel({r.pose.x, r.pose.y});
    const double off = z.extent * ppm + 4.0 * s;
    const TextExtent te = p.text.Measure(r.label, p.font_small, true);
    const Vec2 lp{c.x + 0.7 * off, c.y - 0.7 * off};
    p.b.FillPolygon(Batch::RoundedRect(lp.x - 3 * s, lp.y - te.ascent, lp.x + te.width + 3 * s, lp.y + te.descent, 3 * s),
                    Rgba{1, 1, 1, 0.70F});
    p.Text(r.label, lp, p.font_small, true, Darker(r.color, 0.7F));
  }
}

void DrawEdgeLabels(const Frame& frame, Painter& p) {
  const double s = p.s;
  for (const EdgeView& e : frame.edges) {
    if (e.label.empty()) continue;
    const Vec2 mid = Scale(Add(p.view.ToPixel(e.a), p.view.ToPixel(e.b)), 0.5);
    const TextExtent te = p.text.Measure(e.label, p.font_small, false);
    const Vec2 lp{mid.x - 0.5 * te.width, mid.y + 0.5 * (te.ascent - te.descent)};
    const auto box = Batch::RoundedRect(lp.x - 4 * s, lp.y - te.ascent - 1 * s, lp.x + te.width + 4 * s, lp.y + te.descent + 1 * s, 4 * s);
    p.b.FillPolygon(box, Rgba{1, 1, 1, 0.85F});
    p.b.Stroke(box, 1.2 * s, {ErrorColor(std::abs(e.error_m) / frame.edge_error_scale_m)}, true);
    p.Text(e.label, lp, p.font_small, false, kInk);
  }
}

// HUD panel, top left.
void DrawHud(const Frame& frame, Painter& p) {
  std::vector<double> heights;
  const PanelSize size = HudSize(frame, p, &heights);
  if (frame.hud.empty()) return;
  const double x0 = p.margin, y0 = p.margin;
  const auto rr = Batch::RoundedRect(x0, y0, x0 + size.w, y0 + size.h, 7 * p.s);
  p.b.FillPolygon(rr, kPanel);
  p.b.Stroke(rr, 1.0 * p.s, {kPanelBorder}, true);
  double y = y0 + p.pad;
  for (std::size_t i = 0; i < frame.hud.size(); ++i) {
    const int px = i == 0 ? p.font_title : p.font_hud;
    y += heights[i];
    p.Text(frame.hud[i].text, {x0 + p.pad, y - std::round(px * 0.38)}, px, frame.hud[i].bold, frame.hud[i].color);
  }
}

void DrawLegendSymbol(const LegendItem& it, Painter& p, double sx0, double sx1, double cy, double lh, double bar_end,
                      const Frame& frame) {
  const double s = p.s;
  switch (it.symbol) {
    case LegendSymbol::kRobot: {
      const auto sq = Batch::RoundedRect(sx0 + 6 * s, cy - 7 * s, sx1 - 6 * s, cy + 7 * s, 3 * s);
      p.b.FillPolygon(sq, it.color);
      p.b.Stroke(sq, 1.2 * s, {Darker(it.color, 0.55F)}, true);
      break;
    }
    case LegendSymbol::kGhost:
      p.b.Dashed(Batch::RoundedRect(sx0 + 6 * s, cy - 7 * s, sx1 - 6 * s, cy + 7 * s, 1 * s), true, 1.6 * s, 5 * s, 3.5 * s, kInk);
      break;
    case LegendSymbol::kTrail: {
      std::vector<Vec2> pts;
      std::vector<Rgba> cols;
      for (int k = 0; k <= 8; ++k) {
        pts.push_back({sx0 + (sx1 - sx0) * k / 8.0, cy + 3 * s * std::sin(k * 0.8)});
        cols.push_back(WithAlpha(kMuted, 0.04F + 0.81F * static_cast<float>(k) / 8.0F));
      }
      p.b.Stroke(pts, 4.5 * s, cols, false);
      break;
    }
    case LegendSymbol::kPath:
      p.b.Line({sx0, cy}, {sx1, cy}, 1.6 * s, Mix(kMuted, Rgba{1, 1, 1, 1}, 0.45F));
      break;
    case LegendSymbol::kEdgeScale: {
      constexpr int kSteps = 16;
      for (int k = 0; k < kSteps; ++k) {
        const double u0 = static_cast<double>(k) / kSteps, u1 = static_cast<double>(k + 1) / kSteps;
        const Rgba c0 = ErrorColor(u0), c1 = ErrorColor(u1);
        const Vec2 a{sx0 + (bar_end - sx0) * u0, cy + lh - 5 * s}, bb{sx0 + (bar_end - sx0) * u1, cy + lh - 5 * s};
        const Vec2 c{bb.x, cy + lh + 5 * s}, d{a.x, cy + lh + 5 * s};
        p.b.Triangle(a, bb, c, c0, c1, c1);
        p.b.Triangle(a, c, d, c0, c1, c0);
      }
      p.b.Line({sx0, cy}, {sx1, cy}, 3.0 * s, ErrorColor(0.0));
      const std::string scale_text = "0 … " + LengthLabel(frame.edge_error_scale_m);
      p.Text(scale_text, {bar_end - p.text.Measure(scale_text, p.font_small, false).width, cy + lh + 5 * s + p.font_small},
             p.font_small, false, kMuted);
      break;
    }
  }
}

// Legend panel, top right.
void DrawLegend(const Frame& frame, Painter& p) {
  if (frame.legend.empty()) return;
  const PanelSize size = LegendSize(frame, p);
  const double sym = 28 * p.s, lh = std::round(p.font_legend * 1.55);
  const double x1 = p.W - p.margin, x0 = x1 - size.w, y0 = p.margin;
  const auto rr = Batch::RoundedRect(x0, y0, x1, y0 + size.h, 7 * p.s);
  p.b.FillPolygon(rr, kPanel);
  p.b.Stroke(rr, 1.0 * p.s, {kPanelBorder}, true);
  double y = y0 + p.pad;
  for (const LegendItem& it : frame.legend) {
    const double cy = y + 0.5 * lh, sx0 = x0 + p.pad, sx1 = sx0 + sym;
    DrawLegendSymbol(it, p, sx0, sx1, cy, lh, x1 - p.pad, frame);
    p.Text(it.text, {sx1 + p.pad, cy + 0.36 * p.font_legend}, p.font_legend, false, kInk);
    y += lh;
  }
}

// Scale bar, bottom left.
void DrawScaleBar(const Frame& frame, Painter& p, double major) {
  if (!frame.scale_bar) return;
  const double s = p.s, ppm = p.view.px_per_m;
  const double len_m = NiceBelow(160.0 * s / ppm), len_px = len_m * ppm;
  const std::string label = LengthLabel(len_m);
  const std::string grid_label = frame.grid ? "grid " + LengthLabel(major) : std::string();
  const TextExtent te = p.text.Measure(label, p.font_hud, true);
  const TextExtent tg = p.text.Measure(grid_label, p.font_small, false);
  const double x0 = p.margin, y1 = p.H - p.margin;
  const double pw = std::max(len_px, te.width) + std::max(tg.width + 3 * p.pad, 0.0) + 2 * p.pad;
  const double ph = 2 * p.pad + te.ascent + 12 * s;
  const auto rr = Batch::RoundedRect(x0, y1 - ph, x0 + pw, y1, 7 * s);
  p.b.FillPolygon(rr, kPanel);
  p.b.Stroke(rr, 1.0 * s, {kPanelBorder}, true);
  const double bx = x0 + p.pad, by = y1 - p.pad - 4 * s;
  p.b.Rect(bx, by - 2.5 * s, bx + len_px, by + 2.5 * s, kInk);
  p.b.Rect(bx, by - 8 * s, bx + 2 * s, by + 2.5 * s, kInk);
  p.b.Rect(bx + len_px - 2 * s, by - 8 * s, bx + len_px, by + 2.5 * s, kInk);
  p.Text(label, {bx + 0.5 * (len_px - te.width), by - 11 * s}, p.font_hud, true, kInk);
  if (!grid_label.empty()) p.Text(grid_label, {bx + std::max(len_px, te.width) + 2 * p.pad, by + 1 * s}, p.font_small, false, kMuted);
}

// Where the scene goes: the camera's region fitted beside the HUD (left) and legend (right) panels, or
// below them when columns would leave the scene too narrow; never under a panel.
ViewTransform SceneView(const Frame& frame, Painter& p, double& left, double& right, double& top, FrameLayout& layout) {
  const PanelSize hud = HudSize(frame, p, nullptr), legend = LegendSize(frame, p);
  layout.hud = hud.w > 0 ? Viewport{p.margin, p.margin, p.margin + hud.w, p.margin + hud.h} : Viewport{};
  layout.legend = legend.w > 0 ? Viewport{p.W - p.margin - legend.w, p.margin, p.W - p.margin, p.margin + legend.h} : Viewport{};
  const double step = kColumnStepPx * p.s;
  auto reserve = [&](double size) { return size > 0 ? std::ceil((size + 2 * p.margin) / step) * step : 0.0; };
  left = std::max(left, reserve(hud.w));
  right = std::max(right, reserve(legend.w));
  const double W = p.W, H = p.H;
  if (W - left - right >= kMinSceneWidthFraction * W) {
    layout.scene = {left, 0, W - right, H};
  } else {
    top = std::max(top, reserve(std::max(hud.h, legend.h)));
    layout.scene = {0, std::min(top, 0.5 * H), W, H};
  }
  return ViewTransform(frame.camera, p.W, p.H, layout.scene);
}

}  // namespace

struct Renderer::Impl {
  OSMesaContext ctx = nullptr;
  std::vector<std::uint8_t> buffer;  // the OSMesa colour buffer (RGBA, top row first)
  GLuint fbo = 0, color_rb = 0;
  int samples = 0;
  Image image;
  TextRasterizer text;
  Batch batch;         // the frame's moving parts, overlays
  Batch static_batch;  // ground, grid and paths: drawn once per camera into bg_fbo
  std::vector<std::uint8_t> bg_pixels;  // the static layer, RGBA top row first
  bool bg_valid = false;
  Camera bg_camera;
  bool bg_grid = false;
  std::vector<PathView> bg_paths;
  std::vector<ObstacleView> bg_obstacles;
  std::vector<TextItem> texts;

  double bg_px_per_m = 0.0;
  Vec2 bg_origin_px;
  // Image columns (or a band at the top) kept free of the scene for the HUD and legend panels [px];
  // they only grow during a renderer's life, in steps, so the view does not move from frame to frame.
  double left_column = 0.0, right_column = 0.0, top_band = 0.0;
  std::optional<ViewTransform> last_view;
  FrameLayout layout;

  bool StaticLayerIs(const Frame& f, const ViewTransform& view) const {
    if (!bg_valid || f.grid != bg_grid || view.px_per_m != bg_px_per_m || view.origin_px.x != bg_origin_px.x ||
        view.origin_px.y != bg_origin_px.y || f.camera.center.x != bg_camera.center.x ||
        f.camera.center.y != bg_camera.center.y || f.paths.size() != bg_paths.size() || f.obstacles.size() != bg_obstacles.size())
      return false;
    for (std::size_t i = 0; i < f.paths.size(); ++i)
      if (!(f.paths[i] == bg_paths[i])) return false;
    for (std::size_t i = 0; i < f.obstacles.size(); ++i)
      if (!(f.obstacles[i] == bg_obstacles[i])) return false;
    return true;
  }

  // GL: the batches into the framebuffer, the static layer composited, then the text.
  void Present(const Frame& frame, const Batch& static_layer, bool rebuild_static, int W, int H) {
    const bool cached = samples <= 1;
    // GL: into the multisampled FBO (static layer included in the batch), or: the cached background
    // blitted into the OSMesa framebuffer, then the batch with anti-aliased edges.
    auto setup = [&](GLuint target) {
      glBindFramebuffer(GL_FRAMEBUFFER, target);
      glViewport(0, 0, W, H);
      glDisable(GL_DEPTH_TEST);
      glDisable(GL_CULL_FACE);
      glEnable(GL_BLEND);
      glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
      glMatrixMode(GL_PROJECTION);
      glLoadIdentity();
      glOrtho(0.0, W, H, 0.0, -1.0, 1.0);
      glMatrixMode(GL_MODELVIEW);
      glLoadIdentity();
      glEnableClientState(GL_VERTEX_ARRAY);
      glEnableClientState(GL_COLOR_ARRAY);
    };
    if (cached) {
      if (rebuild_static) {  // the static layer, once: drawn, then kept as pixels
        setup(0);
        glClearColor(kBackground.r, kBackground.g, kBackground.b, 1.0F);
        glClear(GL_COLOR_BUFFER_BIT);
        static_layer.Draw();
        glFinish();
        bg_pixels = buffer;
        bg_valid = true;
        bg_camera = frame.camera;
        bg_px_per_m = last_view->px_per_m;
        bg_origin_px = last_view->origin_px;
        bg_grid = frame.grid;
        bg_paths = frame.paths;
        bg_obstacles = frame.obstacles;
      }
      // The moving parts over transparent black; with these blend factors the result is premultiplied
      // colour and coverage, composited over the static layer on the CPU below.
      setup(0);
      glClearColor(0.0F, 0.0F, 0.0F, 0.0F);
      glClear(GL_COLOR_BUFFER_BIT);
      batch.Draw();
    } else {
      setup(fbo);
      glEnable(GL_MULTISAMPLE);
      glClearColor(kBackground.r, kBackground.g, kBackground.b, 1.0F);
      glClear(GL_COLOR_BUFFER_BIT);
      batch.Draw();
      glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
      glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
      glBlitFramebuffer(0, 0, W, H, 0, 0, W, H, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
    glDisableClientState(GL_COLOR_ARRAY);
    glDisableClientState(GL_VERTEX_ARRAY);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glFinish();
    const GLenum err = glGetError();
    if (err != GL_NO_ERROR) throw std::runtime_error("OpenGL error " + std::to_string(err) + " while drawing a frame");

    if (cached) {  // out = layer + background * (1 - layer alpha)
      image.rgba.resize(buffer.size());
      const std::uint8_t* fg = buffer.data();
      const std::uint8_t* bg = bg_pixels.data();
      std::uint8_t* out = image.rgba.data();
      for (std::size_t i = 0, n = buffer.size(); i < n; i += 4) {
        const unsigned a = fg[i + 3];
        if (a == 0) {
          std::memcpy(out + i, bg + i, 4);
        } else if (a == 255) {
          std::memcpy(out + i, fg + i, 4);
        } else {
          const unsigned inv = 255 - a;
          for (int c = 0; c < 3; ++c) {
            const unsigned v = fg[i + c] + (bg[i + c] * inv + 127) / 255;
            out[i + c] = static_cast<std::uint8_t>(v > 255 ? 255 : v);
          }
          out[i + 3] = 255;
        }
      }
    } else {
      image.rgba.assign(buffer.begin(), buffer.end());
    }
    for (const TextItem& t : texts) text.Draw(image, t.text, t.pos.x, t.pos.y, t.px, t.bold, t.color);
    for (std::size_t i = 3; i < image.rgba.size(); i += 4) image.rgba[i] = 255;
  }

  Impl(const std::string& font, const std::string& bold) : text(font, bold) {}
  ~Impl() {
    if (ctx) {
      if (fbo) glDeleteFramebuffers(1, &fbo);
      if (color_rb) glDeleteRenderbuffers(1, &color_rb);
      OSMesaDestroyContext(ctx);
    }
  }
};

Renderer::Renderer(RendererOptions options) : options_(std::move(options)) {
  if (options_.width < 16 || options_.height < 16 || options_.width > 8192 || options_.height > 8192 ||
      options_.width % 2 != 0 || options_.height % 2 != 0)
    throw InputError(SourceLocation{}, "image size " + std::to_string(options_.width) + "x" +
                                           std::to_string(options_.height) +
                                           " is not supported (even sizes from 16 to 8192 px)");
  if (options_.ui_scale <= 0.0) options_.ui_scale = options_.height / 720.0;
  // llvmpipe allocates and frees several MB of bins per frame. With glibc's default thresholds each
  // frame maps and unmaps them and page faults took about 40 % of a 3-robot frame; keeping them in
  // the heap avoids that. Process-wide, but it only changes where glibc takes memory from.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  mallopt(M_TOP_PAD, 64 << 20);
  impl_ = std::make_unique<Impl>(options_.font_path, options_.bold_font_path);
  Impl& m = *impl_;
  const int attribs[] = {OSMESA_FORMAT,     OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                         OSMESA_ACCUM_BITS, 0,           OSMESA_PROFILE,    OSMESA_COMPAT_PROFILE, 0};
  m.ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!m.ctx) throw std::runtime_error("OSMesa: cannot create an off-screen context");
  m.buffer.assign(static_cast<std::size_t>(options_.width) * static_cast<std::size_t>(options_.height) * 4, 0);
  if (!OSMesaMakeCurrent(m.ctx, m.buffer.data(), GL_UNSIGNED_BYTE, options_.width, options_.height))
    throw std::runtime_error("OSMesa: cannot make the context current");
  OSMesaPixelStore(OSMESA_Y_UP, 0);
  if (!glGetString(GL_VERSION))
    throw std::runtime_error("OSMesa: no GL (is libGL linked as well as libOSMesa? link only `pkg-config osmesa`)");

  GLint max_samples = 0;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  m.samples = std::clamp(options_.msaa_samples, 0, static_cast<int>(max_samples));
  if (m.samples > 1) {
    glGenRenderbuffers(1, &m.color_rb);
    glBindRenderbuffer(GL_RENDERBUFFER, m.color_rb);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, m.samples, GL_RGBA8, options_.width, options_.height);
    glGenFramebuffers(1, &m.fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, m.fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, m.color_rb);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("OSMesa: the multisampled framebuffer is incomplete");
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }
  m.batch.SetAntialias(m.samples <= 1);
  m.static_batch.SetAntialias(m.samples <= 1);
  m.image.width = options_.width;
  m.image.height = options_.height;
}

Renderer::~Renderer() = default;

const Image& Renderer::Draw(const Frame& frame) {
  Impl& m = *impl_;
  const int W = options_.width, H = options_.height;
  const double s = options_.ui_scale;
  OSMesaMakeCurrent(m.ctx, m.buffer.data(), GL_UNSIGNED_BYTE, W, H);
  m.batch.Clear();
  m.texts.clear();
  Painter p{m.batch, m.texts, m.text, ViewTransform(frame.camera, W, H), s, W, H,
            static_cast<int>(std::lround(16 * s)), static_cast<int>(std::lround(19 * s)),
            static_cast<int>(std::lround(13 * s)), static_cast<int>(std::lround(15 * s)), 14 * s, 11 * s};
  p.view = SceneView(frame, p, m.left_column, m.right_column, m.top_band, m.layout);
  m.last_view = p.view;
  const double ppm = p.view.px_per_m;
  const double major = NiceBelow(std::max(110.0 * s / ppm, 1e-6));
  const double mantissa = major / std::pow(10.0, std::floor(std::log10(major)));
  const double minor = major / (std::lround(mantissa) == 2 ? 4.0 : 5.0);
  // Ground, grid and reference paths: built (and, without multisampling, drawn into the cached
  // background) only when the view or the paths change.
  const bool cached = m.samples <= 1;
  const bool rebuild_static = !cached || !m.StaticLayerIs(frame, p.view);
  Batch& sb = cached ? m.static_batch : m.batch;
  if (cached && rebuild_static) sb.Clear();
  if (rebuild_static) DrawStatic(frame, p, sb, major, minor);
  // Level of detail: trails and edges as wide as the robots allow on screen.
  std::vector<RobotSize> sizes;  // of each robot's footprints, once per frame
  sizes.reserve(frame.robots.size());
  for (const RobotView& r : frame.robots) sizes.push_back(SizeOf(r));
  const double robot_px = TypicalRobotPx(sizes, ppm);
  const bool detailed = frame.robots.empty() || robot_px >= kDetailRobotPx * s;
  if (detailed) {
    DrawTrails(frame, p, 4.5 * s, kTrailSimplifyPx);
  } else {  // thin trails of many small robots: coarser, without the anti-aliasing fringe (a third of the triangles)
    m.batch.SetAntialias(false);
    DrawTrails(frame, p, std::clamp(0.8 * robot_px, 1.0, 4.5 * s), kCoarseTrailSimplifyPx);
    m.batch.SetAntialias(m.samples <= 1);
  }
  DrawEdges(frame, p, detailed ? 3.0 * s : std::clamp(0.35 * robot_px, 1.0, 3.0 * s), detailed);
  DrawRobots(frame, sizes, p);
  if (detailed) DrawEdgeLabels(frame, p);
  DrawHud(frame, p);
  DrawLegend(frame, p);
  DrawScaleBar(frame, p, major);
  m.Present(frame, sb, rebuild_static, W, H);
  return m.image;
}

const FrameLayout& Renderer::layout() const { return impl_->layout; }

const ViewTransform& Renderer::view() const {
  FORMSIM_ASSERT(impl_->last_view.has_value(), "Renderer::view before the first Draw");
  return *impl_->last_view;
}

}  // namespace formsim::render
