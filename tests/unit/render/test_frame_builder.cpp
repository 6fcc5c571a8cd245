#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "formsim/core/diagnostics.hpp"
#include "formsim/render/frame_builder.hpp"
#include "synthetic_run.hpp"

namespace formsim::render {
namespace {

constexpr double kGeomTolM = 1e-12;   // exact geometry, up to rounding [m]
constexpr double kTimeTolS = 1e-12;   // [s]

SceneVisual Box(double sx, double sy, std::array<double, 6> pose) {
  SceneVisual v;
  v.role = "chassis";
  v.type = SceneVisual::Type::kBox;
  v.size = {sx, sy, 0.1};
  v.pose = pose;
  return v;
}

TEST(Footprints, BoxIsItsRectangle) {
  SceneRobot r;
  r.visuals.push_back(Box(0.4, 0.2, {0.1, 0, 0.05, 0, 0, 0}));
  const auto fp = FootprintsOf(r);
  ASSERT_EQ(fp.size(), 1u);
  ASSERT_FALSE(fp[0].is_circle);
  ASSERT_EQ(fp[0].polygon.size(), 4u);
  double min_x = 1e9, max_x = -1e9, max_y = -1e9;
  for (const Vec2& p : fp[0].polygon) min_x = std::min(min_x, p.x), max_x = std::max(max_x, p.x), max_y = std::max(max_y, p.y);
  EXPECT_NEAR(min_x, -0.1, kGeomTolM);
  EXPECT_NEAR(max_x, 0.3, kGeomTolM);
  EXPECT_NEAR(max_y, 0.1, kGeomTolM);
}

TEST(Footprints, WheelCylinderWithHorizontalAxisIsARectangleAndDrawsOnTop) {
  SceneRobot r;
  r.visuals.push_back(Box(0.3, 0.25, {0, 0, 0.08, 0, 0, 0}));
  SceneVisual w;
  w.role = "wheel";
  w.type = SceneVisual::Type::kCylinder;
  w.radius = 0.05;
  w.length = 0.03;
  w.pose = {0, 0.15, 0.05, -std::numbers::pi / 2, 0, 0};
  r.visuals.insert(r.visuals.begin(), w);
  const auto fp = FootprintsOf(r);
  ASSERT_EQ(fp.size(), 2u);
  EXPECT_EQ(fp[0].role, ShapeRole::kChassis);
  ASSERT_EQ(fp[1].role, ShapeRole::kWheel);
  double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
  for (const Vec2& p : fp[1].polygon)
    min_x = std::min(min_x, p.x), max_x = std::max(max_x, p.x), min_y = std::min(min_y, p.y), max_y = std::max(max_y, p.y);
  EXPECT_NEAR(max_x - min_x, 0.10, 1e-9);  // diameter along x
  EXPECT_NEAR(max_y - min_y, 0.03, 1e-9);  // length along y
  EXPECT_NEAR(0.5 * (min_y + max_y), 0.15, 1e-9);
}

TEST(Footprints, VerticalCylinderAndSphereAreCircles) {
  SceneRobot r;
  SceneVisual c;
  c.type = SceneVisual::Type::kCylinder;
  c.radius = 0.2;
  c.length = 0.1;
  c.pose = {0.1, 0.2, 0.05, 0, 0, 0.3};
  SceneVisual s;
  s.role = "caster";
  s.type = SceneVisual::Type::kSphere;
  s.radius = 0.02;
  s.pose = {-0.1, 0, 0.02, 0, 0, 0};
  r.visuals = {c, s};
  const auto fp = FootprintsOf(r);
  ASSERT_EQ(fp.size(), 2u);
  EXPECT_TRUE(fp[0].is_circle);
  EXPECT_NEAR(fp[0].radius, 0.2, kGeomTolM);
  EXPECT_NEAR(fp[0].center.y, 0.2, kGeomTolM);
  EXPECT_TRUE(fp[1].is_circle);
  EXPECT_EQ(fp[1].role, ShapeRole::kCaster);
}

TEST(Camera, FitShowsTheBoundsAndPathsWithMargin) {
  Scene scene;
  scene.bounds_min = {-1, -1};
  scene.bounds_max = {1, 1};
  scene.paths.push_back({0, {4.0, 0.0}, 1.0});
  const Camera c = FitCamera(scene, 0.1);
  const double half_w = 0.5 * c.width_m, half_h = 0.5 * c.height_m;
  EXPECT_LE(c.center.x - half_w, -1.0);
  EXPECT_GE(c.center.x + half_w, 5.0);
  EXPECT_LE(c.center.y - half_h, -1.0);
  EXPECT_GE(c.center.y + half_h, 1.0);
}

TEST(FrameSchedule, OneFramePerPeriodFromTheFirstSample) {
  FrameSchedule sch(30.0);
  const double dt = 1.0 / 240.0;
  int frames = 0;
  for (int tick = 0; tick <= 240 * 2; ++tick) frames += sch.DueAt(tick * dt);
  EXPECT_EQ(frames, 61);  // 0 .. 2 s inclusive at 30 fps
  EXPECT_EQ(FrameSchedule::FrameCount(0.0, 2.0, 30.0), 61);
  EXPECT_EQ(FrameSchedule::FrameCount(0.0, 45.0, 30.0), 1351);
  EXPECT_NEAR(sch.TimeOf(30), 1.0, kTimeTolS);
}

TEST(FrameSchedule, ACoarseTraceRepeatsFrames) {
  FrameSchedule sch(30.0);
  EXPECT_EQ(sch.DueAt(0.0), 1);
  EXPECT_EQ(sch.DueAt(0.1), 3);  // frames at 1/30, 2/30, 3/30 s
  EXPECT_EQ(sch.DueAt(0.11), 0);
}

TEST(FrameBuilder, TrailsCoverTheLastSecondsAndEndAtTheRobot) {
  testing::SyntheticRunOptions o;
  o.duration_s = 10.0;
  const RunData run = testing::MakeSyntheticRun(o);
  FrameBuilderOptions fo;
  fo.trail_seconds = 2.0;
  FrameBuilder b(run.scene, fo);
  for (const TickSample& s : run.samples) b.Push(s);
  const Frame f = b.Build();
  ASSERT_EQ(f.robots.size(), 3u);
  const RobotView& r = f.robots[0];
  ASSERT_GT(r.trail.size(), 2u);
  EXPECT_NEAR(r.trail.back().x, r.pose.x, kGeomTolM);
  EXPECT_NEAR(r.trail.back().y, r.pose.y, kGeomTolM);
  // About 2 s of points at 30 per second.
  EXPECT_NEAR(static_cast<double>(r.trail.size()), 2.0 * 30.0 + 1.0, 2.0);
  EXPECT_TRUE(r.has_ghost);
  EXPECT_EQ(f.edges.size(), 2u);
  EXPECT_NEAR(f.time_s, 10.0, kTimeTolS);
  ASSERT_FALSE(f.hud.empty());
  EXPECT_EQ(f.hud[0].text, "t = 10.00 s");
}

TEST(FrameBuilder, RejectsASampleThatDoesNotMatchTheScene) {
  const RunData run = testing::MakeSyntheticRun({.robots = 3, .duration_s = 0.1});
  FrameBuilder b(run.scene, {});
  TickSample s = run.samples[0];
  s.robots.pop_back();
  EXPECT_THROW(b.Push(s), InputError);
}

TEST(BuildFrameAt, MatchesTheScheduleAndRejectsTimesOutsideTheRun) {
  const RunData run = testing::MakeSyntheticRun({.robots = 3, .duration_s = 2.0});
  const Frame f = BuildFrameAt(run, {}, 1.0);
  EXPECT_NEAR(f.time_s, 1.0, kTimeTolS);
  EXPECT_THROW(BuildFrameAt(run, {}, 2.5), InputError);
  EXPECT_THROW(BuildFrameAt(run, {}, -0.5), InputError);
}

// A run with events (scene.json events[], trace.csv faults): the HUD lists the events so far with their times,
// a robot with a fault in force is flagged (drawn greyed and ringed), an edge without a sample (removed by a
// formation change) is not drawn, and the legend explains the mark.
TEST(FrameBuilder, MarksEventsFaultedRobotsAndRemovedEdges) {
  RunData run = testing::MakeSyntheticRun({.robots = 3, .duration_s = 4.0});
  ASSERT_EQ(run.scene.edges.size(), 2u);
  run.scene.events = {{1.0, "motor_off r1", "motor_off", 1, true}, {2.0, "wider", "formation", -1, false},
                      {3.5, "late", "formation", -1, false}};
  for (TickSample& s : run.samples) {
    if (s.t >= 1.0) s.robots[1].faults = 1;
    if (s.t >= 2.0) s.edges[1].error = std::nan("");
  }
  auto hud_has = [](const Frame& f, const std::string& text) {
    for (const auto& l : f.hud)
      if (l.text.find(text) != std::string::npos) return true;
    return false;
  };
  const Frame before = BuildFrameAt(run, {}, 0.5);
  EXPECT_TRUE(hud_has(before, "none yet (next at 1.00 s)"));
  EXPECT_FALSE(before.robots[1].faulted);
  EXPECT_EQ(before.edges.size(), 2u);

  const Frame after = BuildFrameAt(run, {}, 2.5);
  EXPECT_TRUE(hud_has(after, "1.00 s  motor_off r1"));
  EXPECT_TRUE(hud_has(after, "2.00 s  wider"));
  EXPECT_FALSE(hud_has(after, "late"));  // not yet
  EXPECT_FALSE(after.robots[0].faulted);
  EXPECT_TRUE(after.robots[1].faulted);
  EXPECT_EQ(after.edges.size(), 1u);  // the second edge is out of the formation
  bool legend = false;
  for (const auto& l : after.legend) legend = legend || l.text == "robot with a fault";
  EXPECT_TRUE(legend);
}

}  // namespace
}  // namespace formsim::render
