// URDF loading of formsim's own model and the third-party models in models/thirdparty:
// masses, wheel radius and track against the figures in each file (and its SOURCE.md).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "formsim/core/diagnostics.hpp"
#include "formsim/sim/urdf_loader.hpp"
#include "formsim_test/scratch_dir.hpp"

namespace formsim::sim {
namespace {

const std::string kThirdParty = std::string(FORMSIM_SOURCE_DIR) + "/models/thirdparty/";
const std::string kModels = std::string(FORMSIM_SOURCE_DIR) + "/models/";
// Masses are sums of the files' <mass> values; 1 g covers the rounding of the SOURCE.md totals.
constexpr double kMassTolKg = 0.001;
// Radii and tracks are read from the files' geometry, printed with 3-6 digits.
constexpr double kLengthTolM = 1e-6;

int CountSide(const RobotModel& m, WheelSide side) {
  int n = 0;
  for (const auto& w : m.drive.wheels) n += w.side == side;
  return n;
}

TEST(UrdfLoader, OwnModel) {
  const RobotModel m = LoadRobotModel(kModels + "formsim_diffbot.urdf");
  EXPECT_EQ(m.root_link, "base_footprint");
  EXPECT_NEAR(m.total_mass, 5.4 + 2 * 0.3 + 2 * 0.05, kMassTolKg);
  ASSERT_EQ(m.drive.wheels.size(), 2u);
  EXPECT_EQ(m.drive.wheels[0].joint_name, "left_wheel_joint");
  EXPECT_EQ(m.drive.wheels[0].side, WheelSide::kLeft);
  EXPECT_EQ(m.drive.wheels[1].joint_name, "right_wheel_joint");
  EXPECT_NEAR(m.drive.wheel_radius, 0.05, kLengthTolM);
  EXPECT_NEAR(m.drive.track, 0.30, kLengthTolM);
  EXPECT_DOUBLE_EQ(m.drive.max_torque, 2.0);
  EXPECT_DOUBLE_EQ(m.drive.max_speed, 100.0);
  EXPECT_EQ(m.drive.torque_source, LimitSource::kUrdf);
  // Fixed joints merged: base_footprint + base_link + two casters form the root body.
  EXPECT_EQ(m.bodies.size(), 3u);
  EXPECT_EQ(m.bodies[0].links.size(), 4u);
  // The robot frame sits on the ground at the axle midpoint.
  EXPECT_NEAR(m.drive.root_to_robot.translation().norm(), 0.0, kLengthTolM);
  int casters = 0;
  for (const auto& c : m.bodies[0].collisions) casters += c.role == BodyRole::kCaster;
  EXPECT_EQ(casters, 2);
  EXPECT_TRUE(m.warnings.empty());
}

TEST(UrdfLoader, MergedInertiaIsAboutTheCombinedCom) {
  const RobotModel m = LoadRobotModel(kModels + "formsim_diffbot.urdf");
  const Body& root = m.bodies[0];
  EXPECT_NEAR(root.mass, 5.4 + 2 * 0.05, kMassTolKg);
  // COM: (5.4 * (-0.01, 0, 0.08) + 0.05 * (0.12, 0, 0.023) + 0.05 * (-0.12, 0, 0.02)) / 5.5
  EXPECT_NEAR(root.com.x(), 5.4 * -0.01 / 5.5, 1e-9);
  EXPECT_NEAR(root.com.z(), (5.4 * 0.08 + 0.05 * 0.023 + 0.05 * 0.02) / 5.5, 1e-9);
  // Parallel-axis theorem adds the casters' m d^2 to Izz.
  const double dxc = 0.12 - root.com.x(), dxr = -0.12 - root.com.x(), dxb = -0.01 - root.com.x();
  const double izz = 0.068625 + 5.4 * dxb * dxb + 8e-6 * 2 + 0.05 * (dxc * dxc + dxr * dxr);
  EXPECT_NEAR(root.inertia(2, 2), izz, 1e-9);
}

TEST(UrdfLoader, TurtleBot3Burger) {
  const RobotModel m = LoadRobotModel(kThirdParty + "turtlebot3/turtlebot3_burger.urdf", {{kThirdParty + "turtlebot3"}});
  EXPECT_EQ(m.root_link, "base_footprint");
  EXPECT_NEAR(m.total_mass, 1.0017, kMassTolKg);
  EXPECT_NEAR(m.drive.wheel_radius, 0.033, kLengthTolM);
  EXPECT_NEAR(m.drive.track, 0.160, kLengthTolM);
  EXPECT_EQ(m.drive.wheels[0].joint_name, "wheel_left_joint");
  EXPECT_EQ(m.drive.wheels[1].joint_name, "wheel_right_joint");
}

TEST(UrdfLoader, TurtleBot3Waffle) {
  const RobotModel m = LoadRobotModel(kThirdParty + "turtlebot3/turtlebot3_waffle.urdf", {{kThirdParty + "turtlebot3"}});
  EXPECT_NEAR(m.total_mass, 1.5539, kMassTolKg);
  EXPECT_NEAR(m.drive.wheel_radius, 0.033, kLengthTolM);
  EXPECT_NEAR(m.drive.track, 0.288, kLengthTolM);
  EXPECT_EQ(CountSide(m, WheelSide::kLeft), 1);
}

TEST(UrdfLoader, HuskySkidSteerFourWheels) {
  const RobotModel m = LoadRobotModel(kThirdParty + "husky_bullet3/husky_optenv_expanded.urdf");
  EXPECT_EQ(m.root_link, "base_footprint");
  EXPECT_NEAR(m.total_mass, 44.003, kMassTolKg);
  ASSERT_EQ(m.drive.wheels.size(), 4u);
  EXPECT_EQ(CountSide(m, WheelSide::kLeft), 2);
  EXPECT_EQ(CountSide(m, WheelSide::kRight), 2);
  EXPECT_NEAR(m.drive.wheel_radius, 0.17775, kLengthTolM);
  EXPECT_NEAR(m.drive.track, 0.5708, kLengthTolM);
}

TEST(UrdfLoader, GazeboDemoRootChassisSphereWheels) {
  const RobotModel m = LoadRobotModel(kThirdParty + "gazebo_ros2_control_diff_drive/test_diff_drive.urdf");
  EXPECT_EQ(m.root_link, "chassis");
  EXPECT_NEAR(m.total_mass, 5.14895, kMassTolKg);
  EXPECT_NEAR(m.drive.wheel_radius, 0.3, kLengthTolM);
  EXPECT_NEAR(m.drive.track, 1.250058, kLengthTolM);
  const Joint& left = m.joints[m.drive.wheels[0].joint];
  EXPECT_DOUBLE_EQ(left.damping, 0.2);
}

TEST(UrdfLoader, Kobuki) {
  const RobotModel m = LoadRobotModel(kThirdParty + "kobuki_turtlebot2/kobuki.urdf");
  EXPECT_NEAR(m.drive.wheel_radius, 0.035, kLengthTolM);
  EXPECT_NEAR(m.drive.track, 0.230, kLengthTolM);
  EXPECT_NEAR(m.total_mass, 4.015, 0.01);
}

TEST(UrdfLoader, NamedWheelsOverrideDetection) {
  ModelOptions opt;
  opt.left_wheels = {"front_left_wheel"};
  opt.right_wheels = {"front_right_wheel"};
  opt.track = 0.9;
  opt.max_torque = 30.0;
  const RobotModel m = LoadRobotModel(kThirdParty + "husky_bullet3/husky_optenv_expanded.urdf", opt);
  ASSERT_EQ(m.drive.wheels.size(), 2u);
  EXPECT_DOUBLE_EQ(m.drive.track, 0.9);
  EXPECT_TRUE(m.drive.track_overridden);
  EXPECT_DOUBLE_EQ(m.drive.max_torque, 30.0);
  EXPECT_EQ(m.drive.torque_source, LimitSource::kWorld);
}

std::string LoadError(const std::string& path, const ModelOptions& opt = {}) {
  try {
    LoadRobotModel(path, opt);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(UrdfLoader, VerbatimHuskyXacroLeftoverIsRefused) {
  const std::string err = LoadError(kThirdParty + "husky_bullet3/husky.urdf");
  EXPECT_NE(err.find("husky.urdf:"), std::string::npos) << err;
  EXPECT_NE(err.find("xacro leftover '$(optenv HUSKY_IMU_RPY"), std::string::npos) << err;
  EXPECT_NE(err.find("imu_joint"), std::string::npos) << err;
}

TEST(UrdfLoader, PioneerFixedWheelsAreRefused) {
  const std::string err = LoadError(kThirdParty + "pioneer3dx_amr/pioneer3dx.urdf");
  EXPECT_NE(err.find("pioneer3dx.urdf:"), std::string::npos) << err;
  EXPECT_NE(err.find("cannot be driven"), std::string::npos) << err;
  EXPECT_NE(err.find("left_wheel_joint"), std::string::npos) << err;
  EXPECT_NE(err.find("fixed"), std::string::npos) << err;
}

TEST(UrdfLoader, MissingNamedWheelNamesTheWorldFile) {
  ModelOptions opt;
  opt.left_wheels = {"no_such_joint"};
  opt.right_wheels = {"right_wheel_joint"};
  opt.wheels_location = {"w.yaml", 12, 9, "robots[0].wheels"};
  const std::string err = LoadError(kModels + "formsim_diffbot.urdf", opt);
  EXPECT_NE(err.find("w.yaml:12:9: error: wheel joint 'no_such_joint' does not exist"), std::string::npos) << err;
}


TEST(UrdfLoader, StlCollisionMeshesBecomeConvexHullsThroughTheModelPath) {
  ModelOptions opt;
  opt.model_paths = {kThirdParty + "husky_bullet3"};
  const RobotModel m = LoadRobotModel(std::string(FORMSIM_SOURCE_DIR) + "/tests/data/mesh_collision_robot.urdf", opt);
  ASSERT_EQ(m.drive.wheels.size(), 2u);
  for (const auto& w : m.drive.wheels) {
    const Body& b = m.bodies[m.joints[w.joint].child_body];
    ASSERT_EQ(b.collisions.size(), 1u) << w.joint_name;
    EXPECT_EQ(b.collisions[0].shape.type, ShapeType::kConvexHull);
    EXPECT_GE(b.collisions[0].shape.points.size(), 8u);
    // The Husky tyre mesh: radius 0.1778 m about its y axis (its URDF says 0.17775 for the cylinder).
    EXPECT_NEAR(w.radius, 0.17775, 0.002) << w.joint_name;
  }
  EXPECT_TRUE(m.warnings.size() == 2u) << "only the two motor-limit defaults are expected";
}

TEST(UrdfLoader, PackageUrisResolveThroughTheEnvironmentVariable) {
  // A copy away from its meshes, so that only the search path can find them.
  const test_support::ScratchDir dir;
  const std::string urdf = dir / "turtlebot3_burger.urdf";
  std::filesystem::copy_file(kThirdParty + "turtlebot3/turtlebot3_burger.urdf", urdf,
                             std::filesystem::copy_options::overwrite_existing);
  auto lds_hull = [](const RobotModel& m) {
    for (const auto& v : m.visuals)
      if (v.placed.link == "base_scan") return v.placed.shape.type == ShapeType::kConvexHull;
    return false;
  };
  unsetenv("FORMSIM_MODEL_PATH");
  EXPECT_FALSE(lds_hull(LoadRobotModel(urdf))) << "without a model path the LiDAR mesh cannot be found";
  // search_path/ holds the package folder turtlebot3_description/ (see models/thirdparty/turtlebot3/SOURCE.md).
  setenv("FORMSIM_MODEL_PATH", ("/nonexistent:" + kThirdParty + "turtlebot3/search_path").c_str(), 1);
  EXPECT_TRUE(lds_hull(LoadRobotModel(urdf)));
  unsetenv("FORMSIM_MODEL_PATH");
}

// The loader keeps recently parsed URDF texts (and mesh hulls) so that a team from one file parses it once,
// but only the most recent ones: a session loading many different files stays bounded. Whatever is kept or
// dropped, a file edited in place gives the edited model, and one loaded again after many others gives the
// same model as the first time.
TEST(UrdfLoader, EditedAndReloadedFilesGiveTheirOwnModel) {
  std::ifstream in(kModels + "formsim_diffbot.urdf");
  std::stringstream original;
  original << in.rdbuf();
  const std::string text = original.str();
  const std::string chassis = "<mass value=\"5.4\"/>";
  ASSERT_NE(text.find(chassis), std::string::npos);
  const test_support::ScratchDir dir;
  const std::string urdf = dir / "edited.urdf";
  // More variants than any cache of recent files would keep (16 URDF texts; see urdf_loader.cpp).
  constexpr int kVariants = 40;
  constexpr double kOtherMassKg = 2 * 0.3 + 2 * 0.05, kStepKg = 0.125;  // wheels and casters; a step in binary
  auto write_variant = [&](int k) {
    std::string t = text;
    t.replace(t.find(chassis), chassis.size(), "<mass value=\"" + std::to_string(5.0 + kStepKg * k) + "\"/>");
    std::ofstream(urdf, std::ios::trunc) << t;
  };
  for (int k = 0; k < kVariants; ++k) {
    write_variant(k);
    EXPECT_NEAR(LoadRobotModel(urdf).total_mass, 5.0 + kStepKg * k + kOtherMassKg, kMassTolKg) << "variant " << k;
  }
  write_variant(0);
  EXPECT_NEAR(LoadRobotModel(urdf).total_mass, 5.0 + kOtherMassKg, kMassTolKg) << "the first variant again";
  EXPECT_NEAR(LoadRobotModel(kModels + "formsim_diffbot.urdf").total_mass, 5.4 + kOtherMassKg, kMassTolKg);
}

}  // namespace
}  // namespace formsim::sim
