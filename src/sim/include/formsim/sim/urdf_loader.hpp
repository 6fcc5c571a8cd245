// LoadRobotModel: URDF (urdfdom) -> RobotModel, with diff-drive detection and all user overrides.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "formsim/core/diagnostics.hpp"
#include "formsim/sim/robot_model.hpp"

namespace formsim::sim {

// How the world file configures one robot's model (all optional). Locations point into the world file
// so that errors about them (e.g. a wheel joint that does not exist) name the world file's line.
struct ModelOptions {
  std::vector<std::string> model_paths;      // search path for package:// and relative mesh URIs
  std::vector<std::string> left_wheels, right_wheels;  // named drive joints; empty = detect
  SourceLocation wheels_location;            // where the names were given
  std::optional<double> wheel_radius, track;  // [m] overrides
  std::optional<double> max_torque;          // [N·m] per wheel
  std::optional<double> max_speed;           // [rad/s] per wheel
  double motor_lag = 0.0;                    // [s]
  double max_acceleration = 0.0;             // [rad/s^2], 0 = none
  SourceLocation location;                   // where the robot is declared (for other errors)
};

// The mesh search path from the environment variable FORMSIM_MODEL_PATH (':'-separated, like
// ROS_PACKAGE_PATH); each entry may be a package folder or a folder holding packages.
std::vector<std::string> ModelPathFromEnvironment();

// Loads `urdf_path`. Throws InputError naming the file, the element and the reason when the URDF cannot
// be parsed or the robot cannot be driven; non-fatal oddities go to RobotModel::warnings.
RobotModel LoadRobotModel(const std::string& urdf_path, const ModelOptions& options = {});

}  // namespace formsim::sim
