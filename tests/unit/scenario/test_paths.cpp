// formation.path in the world file: every kind parsed into the built path, the paper's circle form mapped
// onto it (offsets, the clockwise separations), starts on the base path, and the warnings.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "formsim/scenario/scenario.hpp"

namespace formsim::scenario {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kExactM = 1e-12;  // a few operations on the file's numbers [m, rad]
const std::string kUrdf = std::string(FORMSIM_SOURCE_DIR) + "/models/formsim_diffbot.urdf";

std::string World(const std::string& formation, const std::string& robots) {
  return "duration: 5.0\nformation:\n" + formation + "controller: {period: 0.15, arc_progress: speed}\nrobots:\n" + robots;
}
std::string Robot(const std::string& name, const std::string& rest) {
  return "  - {name: " + name + ", urdf: " + kUrdf + ", " + rest + "}\n";
}

TEST(FormationPath, ThePapersCircleFormIsACircleWithConcentricOffsets) {
  const Scenario sc = ParseScenario(World("  center: [1.0, 2.0]\n  omega_r: 1.5\n  base_radius: 1.0\n  edges:\n"
                                          "    - {i: a, j: b, separation: 0.5}\n",
                                          Robot("a", "path_radius: 2.0, start: {x: 3, y: 2, yaw: 1.57}") +
                                              Robot("b", "path_radius: 1.0, start: {x: 2, y: 2, yaw: 1.57}")),
                                    "paper.yaml");
  const FormationSpec& f = sc.formation;
  EXPECT_TRUE(f.paper_circle);
  ASSERT_NE(f.base, nullptr);
  EXPECT_EQ(f.base->kind(), path::Kind::kCircle);
  EXPECT_DOUBLE_EQ(f.base->radius(), 1.0);
  EXPECT_FALSE(f.base->clockwise());
  EXPECT_DOUBLE_EQ(f.speed, 1.5);  // |omega_r| R
  EXPECT_DOUBLE_EQ(sc.robots[0].offset, -1.0);  // outside the counter-clockwise base circle: to the right
  EXPECT_DOUBLE_EQ(sc.robots[1].offset, 0.0);
  EXPECT_DOUBLE_EQ(f.edges[0].separation, 0.5);
}

TEST(FormationPath, ClockwiseCirclesKeepTheirSeparationsMeaning) {
  // omega_r < 0: progress runs clockwise, so the file's counter-clockwise separation is negated (the same
  // formation as before progress was measured along the travel).
  const Scenario sc = ParseScenario(World("  omega_r: -1.5\n  base_radius: 1.0\n  edges:\n    - {i: a, j: b, separation: 0.5}\n",
                                          Robot("a", "path_radius: 2.0, start: {angle: 0.5, distance: 2.0}") +
                                              Robot("b", "path_radius: 1.0, start: {angle: 0.0, distance: 1.0}")),
                                    "cw.yaml");
  EXPECT_TRUE(sc.formation.base->clockwise());
  EXPECT_DOUBLE_EQ(sc.formation.edges[0].separation, -0.5);
  EXPECT_DOUBLE_EQ(sc.robots[0].offset, 1.0);  // outside a clockwise circle is left of the travel
  EXPECT_NEAR(sc.robots[0].start.yaw, 0.5 - 0.5 * kPi, kExactM);
}

TEST(FormationPath, EveryKindIsBuiltAsWritten) {
  auto one = [](const std::string& path) {
    return ParseScenario(World("  speed: 0.5\n  path: " + path + "\n  edges: []\n", Robot("a", "start: {along: 0.5}")), "k.yaml");
  };
  const Scenario line = one("{kind: line, start: [1, 2], heading: 1.0, length: 7.0}");
  EXPECT_EQ(line.formation.base->kind(), path::Kind::kLine);
  EXPECT_NEAR(line.formation.base->length(), 7.0, kExactM);
  EXPECT_FALSE(line.formation.paper_circle);
  EXPECT_DOUBLE_EQ(line.formation.speed, 0.5);
  EXPECT_DOUBLE_EQ(line.formation.deceleration, 0.25);  // the default
  const Scenario arc = one("{kind: arc, center: [0, 0], radius: 2.0, start_angle: 0.3, sweep: -1.0}");
  EXPECT_NEAR(arc.formation.base->length(), 2.0, kExactM);
  EXPECT_DOUBLE_EQ(arc.formation.base->CurvatureAt(1.0), -0.5);
  const Scenario circle = one("{kind: circle, center: [1, 1], radius: 3.0, direction: clockwise}");
  EXPECT_TRUE(circle.formation.base->clockwise());
  EXPECT_NEAR(circle.formation.base->length(), 6.0 * kPi, kExactM);
  const Scenario wp = one("{kind: waypoints, points: [[0, 0], [6, 0], [6, 4], [0, 4]], closed: true, corner_radius: [1, 1, 1, 1], transition: 0}");
  EXPECT_TRUE(wp.formation.base->closed());
  EXPECT_NEAR(wp.formation.base->length(), 2.0 * (6 + 4) - 8.0 + 2.0 * kPi, 1e-9);
}

TEST(FormationPath, StartsOnTheBasePathAndTheirDefaultLateralIsTheRobotsOffset) {
  const Scenario sc = ParseScenario(
      World("  speed: 0.5\n  path: {kind: line, start: [1, 2], heading: 0.5, length: 20}\n  edges: []\n",
            Robot("a", "offset: 0.4, start: {along: 3.0, heading_error: 0.1}") +
                Robot("b", "start: {along: 1.0, lateral: -0.3}")),
      "s.yaml");
  const Pose2& a = sc.robots[0].start;
  EXPECT_NEAR(a.x, 1.0 + 3.0 * std::cos(0.5) - 0.4 * std::sin(0.5), kExactM);
  EXPECT_NEAR(a.y, 2.0 + 3.0 * std::sin(0.5) + 0.4 * std::cos(0.5), kExactM);
  EXPECT_NEAR(a.yaw, 0.5 - 0.1, kExactM);
  const Pose2& b = sc.robots[1].start;
  EXPECT_NEAR(b.x, 1.0 + std::cos(0.5) + 0.3 * std::sin(0.5), kExactM);
  EXPECT_DOUBLE_EQ(sc.robots[1].offset, 0.0);
  EXPECT_TRUE(sc.warnings.empty());
}

TEST(FormationPath, AStartFarFromItsPathIsWarnedWithTheDistance) {
  const Scenario sc = ParseScenario(World("  speed: 0.5\n  path: {kind: line, length: 20}\n  edges: []\n",
                                          Robot("a", "offset: 0.5, start: {x: 4, y: 3, yaw: 0}")),
                                    "far.yaml");
  ASSERT_EQ(sc.warnings.size(), 1u);
  EXPECT_NE(sc.warnings[0].find("robot 'a' starts 2.5 m from its path"), std::string::npos) << sc.warnings[0];
  EXPECT_NE(sc.warnings[0].find("far.yaml:"), std::string::npos);
}

TEST(FormationPath, RenderCameraModes) {
  const std::string base = World("  speed: 0.5\n  path: {kind: line, length: 40}\n  edges: []\n", Robot("a", "start: {along: 0.5}"));
  EXPECT_EQ(*ParseScenario(base + "render: {camera: follow, camera_width: 8}\n", "r.yaml").render.camera, CameraChoice::kFollow);
  EXPECT_THROW(ParseScenario(base + "render: {camera: orbit}\n", "r.yaml"), InputError);
  EXPECT_THROW(ParseScenario(base + "render: {camera: follow, camera_width: 8, camera_center: [0, 0]}\n", "r.yaml"), InputError);
}

}  // namespace
}  // namespace formsim::scenario
