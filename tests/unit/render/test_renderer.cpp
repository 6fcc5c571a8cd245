#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "formsim/core/diagnostics.hpp"
#include "formsim/render/frame_builder.hpp"
#include "formsim/render/renderer.hpp"
#include "synthetic_run.hpp"

namespace formsim::render {
namespace {

constexpr int kW = 640, kH = 360;
constexpr double kViewWidthM = 8.0;  // 80 px per metre
constexpr int kFillTol = 2;          // an opaque fill's pixel vs its colour [8-bit levels]
constexpr int kPathContrast = 40;    // a path pixel differs from the ground by at least [8-bit levels, sum of RGB]
constexpr double kPathSearchPx = 1.5;  // the path is looked for within this distance of the radius [px]
constexpr double kClearOfPathM = 0.15; // this far from the path the ground is untouched [m]

const Rgba kRobotColor{0.90F, 0.30F, 0.20F, 1.0F};
const Rgba kPathColor{0.20F, 0.40F, 0.80F, 1.0F};
// A robot's circle path of `radius` [m] about `c`, in kPathColor.
PathView CirclePathView(Vec2 c, double radius) {
  PathView v;
  v.center = c;
  v.radius = radius;
  v.color = kPathColor;
  return v;
}

Frame BareFrame() {
  Frame f;
  f.camera = {{0.0, 0.0}, kViewWidthM};
  f.grid = false;
  f.scale_bar = false;
  return f;
}

RobotView OneRobot(Pose pose) {
  RobotView r;
  r.color = kRobotColor;
  r.pose = pose;
  Footprint chassis;
  chassis.role = ShapeRole::kChassis;
  chassis.polygon = {{-0.2, -0.1}, {0.2, -0.1}, {0.2, 0.1}, {-0.2, 0.1}};  // 0.4 x 0.2 m
  r.shapes = {chassis};
  return r;
}

struct Px {
  int r, g, b;
};
Px At(const Image& img, const ViewTransform& v, Vec2 world) {
  const Vec2 p = v.ToPixel(world);
  const std::uint8_t* q = img.Pixel(static_cast<int>(std::floor(p.x)), static_cast<int>(std::floor(p.y)));
  return {q[0], q[1], q[2]};
}
bool Near(Px p, Rgba c, int tol) {
  return std::abs(p.r - std::lround(c.r * 255)) <= tol && std::abs(p.g - std::lround(c.g * 255)) <= tol &&
         std::abs(p.b - std::lround(c.b * 255)) <= tol;
}
bool IsWhitish(Px p) { return p.r > 235 && p.g > 235 && p.b > 235; }

// The robot of OneRobot({1.0, 0.5, 0.0}): its colour in the rear half, the white arrowhead in front.
void ExpectRobotFacingPlusX(const Image& img, const ViewTransform& v) {
  EXPECT_TRUE(Near(At(img, v, {1.0 - 0.12, 0.5}), kRobotColor, kFillTol));
  EXPECT_TRUE(IsWhitish(At(img, v, {1.0 + 0.10, 0.5})));
}

RendererOptions Small() {
  RendererOptions o;
  o.width = kW;
  o.height = kH;
  return o;
}

TEST(Renderer, ImageHasTheConfiguredSize) {
  Renderer r(Small());
  const Image& img = r.Draw(BareFrame());
  EXPECT_EQ(img.width, kW);
  EXPECT_EQ(img.height, kH);
  EXPECT_EQ(img.rgba.size(), static_cast<std::size_t>(kW * kH * 4));
}

TEST(Renderer, RobotAppearsAtItsPoseInItsColourWithTheHeadingMarkerInFront) {
  Renderer r(Small());
  Frame f = BareFrame();
  f.robots.push_back(OneRobot({1.0, 0.5, 0.0}));
  const Image& img = r.Draw(f);
  const ViewTransform v(f.camera, kW, kH);
  ExpectRobotFacingPlusX(img, v);
  // Outside the chassis: the ground.
  EXPECT_FALSE(Near(At(img, v, {1.0 + 0.30, 0.5}), kRobotColor, 40));
}

TEST(Renderer, HeadingMarkerTurnsWithTheRobot) {
  Renderer r(Small());
  Frame f = BareFrame();
  f.robots.push_back(OneRobot({-1.0, -0.5, std::numbers::pi / 2}));  // facing +y: up in the image
  const Image& img = r.Draw(f);
  const ViewTransform v(f.camera, kW, kH);
  EXPECT_TRUE(IsWhitish(At(img, v, {-1.0, -0.5 + 0.10})));
  EXPECT_TRUE(Near(At(img, v, {-1.0, -0.5 - 0.12}), kRobotColor, kFillTol));
  EXPECT_LT(v.ToPixel({-1.0, -0.5 + 0.10}).y, v.ToPixel({-1.0, -0.5}).y);  // world +y is image up
}

TEST(Renderer, CircleOfKnownRadiusPassesThroughTheExpectedPixels) {
  Renderer r(Small());
  Frame f = BareFrame();
  const double radius = 1.5;
  f.paths.push_back(CirclePathView({0.5, -0.25}, radius));
  const Image& img = r.Draw(f);
  const ViewTransform v(f.camera, kW, kH);
  const Px ground = At(img, v, {0.5, -0.25});
  for (int k = 0; k < 16; ++k) {
    const double a = 2.0 * std::numbers::pi * k / 16.0;
    const Vec2 dir{std::cos(a), std::sin(a)};
    int best = 0;
    for (double d = -kPathSearchPx; d <= kPathSearchPx; d += 0.5) {
      const double rr = radius + d / v.px_per_m;
      const Px p = At(img, v, {0.5 + rr * dir.x, -0.25 + rr * dir.y});
      best = std::max(best, std::abs(p.r - ground.r) + std::abs(p.g - ground.g) + std::abs(p.b - ground.b));
    }
    EXPECT_GE(best, kPathContrast) << "no path pixel at angle " << a;
    for (double off : {-kClearOfPathM, kClearOfPathM}) {
      const double rr = radius + off;
      const Px p = At(img, v, {0.5 + rr * dir.x, -0.25 + rr * dir.y});
      EXPECT_EQ(p.r, ground.r);
      EXPECT_EQ(p.g, ground.g);
      EXPECT_EQ(p.b, ground.b);
    }
  }
}

TEST(Renderer, SameFrameGivesTheSameBytes) {
  Frame f = BareFrame();
  f.grid = true;
  f.scale_bar = true;
  f.robots.push_back(OneRobot({0.3, 0.2, 0.7}));
  f.robots[0].label = "r1";
  f.robots[0].has_ghost = true;
  f.robots[0].ghost = {0.35, 0.15, 0.6};
  f.robots[0].trail = {{-1, 0}, {-0.5, 0.1}, {0.0, 0.15}, {0.3, 0.2}};
  f.paths.push_back(CirclePathView({0, 0}, 1.0));
  f.edges.push_back({{0.3, 0.2}, {-1.0, -1.0}, 0.03, "+0.030 m"});
  f.hud.push_back({"t = 1.00 s", {}, true});
  f.legend.push_back({LegendSymbol::kRobot, kRobotColor, "r1"});
  f.legend.push_back({LegendSymbol::kEdgeScale, {}, "edge"});
  Renderer a(Small()), b(Small());
  const std::vector<std::uint8_t> first = a.Draw(f).rgba;
  EXPECT_EQ(first, a.Draw(f).rgba);
  EXPECT_EQ(first, b.Draw(f).rgba);
}

TEST(Renderer, MultisampledModeDrawsTheSameScene) {
  RendererOptions o = Small();
  o.msaa_samples = 4;
  Renderer r(o);
  Frame f = BareFrame();
  f.robots.push_back(OneRobot({1.0, 0.5, 0.0}));
  const Image& img = r.Draw(f);
  ExpectRobotFacingPlusX(img, ViewTransform(f.camera, kW, kH));
}

TEST(Renderer, MissingFontIsAClearError) {
  RendererOptions o = Small();
  o.font_path = "/nonexistent/DejaVuSans.ttf";
  try {
    Renderer r(o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/DejaVuSans.ttf"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("fonts-dejavu-core"), std::string::npos) << e.what();
  }
}

// The HUD and the legend never cover the formation: every robot's footprint lies inside the region the
// scene was fitted into and clear of both panels, at 3, 100 and 1000 robots on a 1280x720 frame (a
// 100-robot formation used to be partly hidden under the HUD).
class PanelsBesideTheScene : public ::testing::TestWithParam<int> {};

TEST_P(PanelsBesideTheScene, NoRobotUnderAPanel) {
  testing::SyntheticRunOptions o;
  o.robots = GetParam();
  o.duration_s = 2.0;
  o.record_every = 8;
  const RunData run = testing::MakeSyntheticRun(o);
  FrameBuilder builder(run.scene, FrameBuilderOptions{});
  for (const TickSample& sample : run.samples) builder.Push(sample);
  const Frame f = builder.Build();
  ASSERT_FALSE(f.hud.empty());
  ASSERT_FALSE(f.legend.empty());
  Renderer r(RendererOptions{});
  r.Draw(f);
  const FrameLayout& layout = r.layout();
  const ViewTransform& view = r.view();
  auto overlaps = [](const Viewport& a, const Viewport& b) { return a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1; };
  auto inside = [](const Viewport& a, const Viewport& b) { return a.x0 >= b.x0 && a.x1 <= b.x1 && a.y0 >= b.y0 && a.y1 <= b.y1; };
  ASSERT_GT(layout.hud.x1, layout.hud.x0);
  ASSERT_GT(layout.legend.x1, layout.legend.x0);
  for (const RobotView& robot : f.robots) {
    double extent = 0.0;  // [m] from the robot's origin
    for (const Footprint& fp : robot.shapes) {
      if (fp.is_circle) extent = std::max(extent, std::hypot(fp.center.x, fp.center.y) + fp.radius);
      for (const Vec2& q : fp.polygon) extent = std::max(extent, std::hypot(q.x, q.y));
    }
    const Vec2 c = view.ToPixel({robot.pose.x, robot.pose.y});
    const double rad = extent * view.px_per_m;
    const Viewport box{c.x - rad, c.y - rad, c.x + rad, c.y + rad};
    EXPECT_FALSE(overlaps(box, layout.hud)) << robot.label << " at " << c.x << ", " << c.y << " px";
    EXPECT_FALSE(overlaps(box, layout.legend)) << robot.label << " at " << c.x << ", " << c.y << " px";
    EXPECT_TRUE(inside(box, layout.scene)) << robot.label << " at " << c.x << ", " << c.y << " px";
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, PanelsBesideTheScene, ::testing::Values(3, 100, 1000),
                         [](const ::testing::TestParamInfo<int>& info) { return "robots_" + std::to_string(info.param); });

TEST(Renderer, OddSizeIsRefused) {
  RendererOptions o = Small();
  o.width = 641;
  EXPECT_THROW(Renderer r(o), InputError);
}

}  // namespace
}  // namespace formsim::render
