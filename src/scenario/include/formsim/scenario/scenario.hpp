// Scenario: a world file, validated once, as immutable plain data. Every key, its unit and its default
// are documented in worlds/README.md. Nothing here knows Bullet: the runner maps these definitions onto
// the simulator's settings.
#pragma once
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "formsim/core/diagnostics.hpp"
#include "formsim/core/types.hpp"

namespace formsim::scenario {

struct PhysicsSpec {
  double dt = 1.0 / 240.0;                        // [s]
  std::array<double, 3> gravity{0.0, 0.0, -9.81};  // [m/s^2]
  std::string solver = "mlcp_dantzig";            // "mlcp_dantzig" | "pgs"
  int solver_iterations = 10;
  double global_cfm = 1e-6;
  double erp = 0.2;
  double contact_breaking_threshold = 0.02;       // [m]
  bool warm_starting = true;
  double max_joint_speed = 1000.0;                // [rad/s]
  bool sphere_wheels = true;
  double tip_angle = 1.0471975511965976;          // [rad]
};

struct SurfaceSpec {
  double lateral = 1.0;    // Coulomb friction coefficient
  double rolling = 0.0;    // [m]
  double spinning = 0.0;   // [m]
  double restitution = 0.0;
};

struct GroundSpec {
  SurfaceSpec surface{1.0, 0.0, 0.0, 0.0};
  double contact_stiffness = 0.0;  // [N/m], 0 = rigid
  double contact_damping = 0.0;    // [N*s/m]
};

// One piece of a scripted command, held from the previous segment's end until `until` [s].
struct ScriptSegment {
  double until = 0.0;  // [s]
  double a = 0.0;      // twist: v [m/s]; wheel_speeds: left side [rad/s]
  double b = 0.0;      // twist: omega [rad/s]; wheel_speeds: right side [rad/s]
};

struct Script {
  enum class Kind { kNone, kTwist, kWheelSpeeds } kind = Kind::kNone;
  std::vector<ScriptSegment> segments;  // increasing `until`; after the last one the robot stops
};

struct RobotSpec {
  std::string name;
  std::string urdf;                 // resolved path
  Pose2 start;                      // robot frame on the ground [m, m, rad]
  std::optional<std::array<double, 3>> color;  // RGB in [0, 1] for renderers
  std::vector<std::string> left_wheels, right_wheels;
  std::optional<double> wheel_radius, track;   // [m]
  std::optional<double> max_torque;            // [N*m]
  std::optional<double> max_speed;             // [rad/s]
  double motor_lag = 0.0;                      // [s]
  SurfaceSpec wheel_surface{1.0, 0.0, 0.0, 0.0};
  SurfaceSpec caster_surface{0.01, 0.0, 0.0, 0.0};
  SurfaceSpec body_surface{0.5, 0.0, 0.0, 0.0};
  std::map<std::string, SurfaceSpec> link_surfaces;
  Script script;
  SourceLocation location;          // the robot's entry in the world file
  SourceLocation wheels_location;   // its `wheels` key (or the entry)
  SourceLocation links_location;    // its `friction.links` key (or the entry)
};

struct OutputSpec {
  double trace_rate = 60.0;  // [Hz]; 0 = every physics step
};

struct Scenario {
  std::string file;          // world file path as given
  std::string text;          // its bytes (copied into the run directory, hashed into run.json)
  std::string name;
  std::uint64_t seed = 0;
  double duration = 0.0;     // [s]
  std::vector<std::string> model_paths;  // resolved
  PhysicsSpec physics;
  GroundSpec ground;
  std::vector<RobotSpec> robots;
  OutputSpec output;
};

// Reads and validates a world file. Throws InputError listing every problem as file:line:col.
Scenario LoadScenario(const std::string& path);
// The same from text (`path` names it in messages and anchors relative paths).
Scenario ParseScenario(const std::string& text, const std::string& path);

}  // namespace formsim::scenario
