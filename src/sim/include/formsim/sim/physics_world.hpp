// PhysicsWorld: robots as Bullet btMultiBody articulated bodies on a ground plane, stepped at a fixed dt.
// Only this module includes Bullet; the interface is plain data. A robot moves because its wheel motors
// (velocity-controlled, torque-limited) turn its wheels against the ground through friction.
//
// Why btMultiBody (Featherstone, reduced coordinates) and not rigid bodies + hinge constraints: joints
// cannot drift apart (fast-spinning wheels on hinges drift off their axes under PGS), link frames and
// joint motors map directly to URDF joints, and with the exact MLCP contact solver it reaches a circle
// radius error of -0.0017 % at 240 Hz at about the same cost as the rigid-body version (BENCHMARKS.md,
// "Accuracy against speed").
#pragma once
#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "formsim/core/types.hpp"
#include "formsim/geom/obstacle.hpp"
#include "formsim/sim/robot_model.hpp"

namespace formsim::sim {

enum class SolverKind {
  kMlcpDantzig,  // exact direct contact solve per island (btMultiBodyMLCPConstraintSolver + btDantzigSolver)
  kPgs,          // Bullet's projected Gauss-Seidel with solver_iterations iterations
};

struct PhysicsSettings {
  double dt = 1.0 / 240.0;                          // physics step [s]
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};         // [m/s^2]
  SolverKind solver = SolverKind::kMlcpDantzig;
  int solver_iterations = 10;                       // PGS iterations (also the MLCP fallback)
  double global_cfm = 1e-6;                         // constraint force mixing; keeps the MLCP matrix regular
  double erp = 0.2;                                 // contact error reduction per step
  double contact_breaking_threshold = 0.02;         // [m] persistent-contact distance (absolute)
  bool warm_starting = true;
  double max_joint_speed = 1000.0;                  // [rad/s] Bullet's clamp on any joint speed
  bool sphere_wheels = true;                        // drive wheels collide as spheres (see worlds/README.md)
  double tip_angle = 1.0471975511965976;            // [rad] tilt past which a robot counts as tipped (60 deg)
  // Threads for the physics step: 1 = in turn on the calling thread; n > 1 = a private TBB arena of n
  // threads; 0 = the caller's current TBB arena (e.g. one the runner set up with tbb::task_arena or limited
  // with tbb::global_control). Results are byte-identical for every value (see "Shards" below).
  int threads = 1;
  // Shards: robots live in several Bullet worlds; robots that may touch within the next step always share
  // one, and worlds are stepped independently. At the first step robots are packed into shards of up to
  // this many robots (groups that touch kept whole, nearby groups together); as robots move, a group that
  // comes within reach of another shard's robots moves into one shard. The layout depends only on the
  // robots' poses, never on `threads`. A world of at most this many robots is one Bullet world, as before.
  int shard_capacity = 32;
};

// Contact material of a surface. Combined with the ground's by multiplication (as Bullet does).
struct SurfaceMaterial {
  double lateral_friction = 1.0;   // Coulomb friction coefficient [-]
  double rolling_friction = 0.0;   // rolling resistance [m] (Bullet's rolling friction)
  double spinning_friction = 0.0;  // torsional friction about the contact normal [m]
  double restitution = 0.0;        // [-]
};

struct GroundSettings {
  SurfaceMaterial material{1.0, 0.0, 0.0, 0.0};
  double contact_stiffness = 0.0;  // [N/m]; 0 = rigid contact (Bullet's default)
  double contact_damping = 0.0;    // [N*s/m]; used with contact_stiffness
};

// A per-link change of some of a material's coefficients; the others keep the link's group material.
struct SurfaceOverride {
  std::optional<double> lateral_friction, rolling_friction, spinning_friction, restitution;
  SurfaceMaterial Apply(SurfaceMaterial m) const;
};

struct RobotSurfaces {
  SurfaceMaterial wheel{1.0, 0.0, 0.0, 0.0};
  SurfaceMaterial caster{0.01, 0.0, 0.0, 0.0};
  SurfaceMaterial body{0.5, 0.0, 0.0, 0.0};
  std::map<std::string, SurfaceOverride> per_link;  // by URDF link name, applied over the link's group
};

// Ground-truth state of one robot after a step (what sensors and the trace see).
struct RobotState {
  Eigen::Isometry3d robot_in_world = Eigen::Isometry3d::Identity();  // the robot frame (axle midpoint)
  Pose2 pose;                  // planar pose of the robot frame; yaw unwrapped across steps
  double roll = 0.0, pitch = 0.0;
  Twist2 twist;                // forward speed of the robot frame origin [m/s], yaw rate [rad/s]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // world velocity of the robot frame origin [m/s]
  std::vector<double> wheel_target;    // per drive wheel: motor velocity target [rad/s] (after lag)
  std::vector<double> wheel_speed;     // joint speed [rad/s]
  std::vector<double> wheel_angle;     // joint position [rad]
  std::vector<double> wheel_torque;    // motor torque applied in the last step [N*m]
  std::vector<double> wheel_slip;      // (rim speed - contact ground speed) / max(|rim|, |ground|, 0.01 m/s)
  bool tipped = false;                 // tilt exceeded PhysicsSettings::tip_angle at some step
  double tilt = 0.0;                   // current tilt of the robot's z axis from vertical [rad]
};

// Two bodies touching after a step, from Bullet's contact manifolds: a manifold between them holds a point
// closer than kContactDistanceM. Robot pairs have a < b; a robot-obstacle pair has the robot in `a` and the
// static body's index (AddStatic) in `b`. Ground contacts are not listed.
struct Contact {
  enum class Kind { kRobotRobot, kRobotObstacle };
  Kind kind = Kind::kRobotRobot;
  int a = 0, b = 0;
  double distance = 0.0;  // the deepest point's signed distance [m] (negative: penetration)
  double impulse = 0.0;   // normal impulse the solver applied over the pair's points in the step [N s]
};
// A manifold point this close or closer is a touch [m]: the 1 mm collision margin of boxes and cylinders.
inline constexpr double kContactDistanceM = 1e-3;
// A drive wheel's fault (world events, worlds/README.md "events"): its motor gives no torque, or the wheel is
// held at zero speed (a jammed gearbox).
enum class WheelFault { kNone, kMotorOff, kStuck };
// A stuck wheel's joint is held at zero speed with up to this many times the motor's torque limit: more than
// the ground can push back with (the diffbot's 2 N*m motors hold 20 N*m against a grip torque of about
// mu m g r / 2 = 1.5 N*m per wheel), so it does not turn.
inline constexpr double kStuckTorqueFactor = 10.0;

// Bullet's globals: gContactAddedCallback (set by every PhysicsWorld to the same function) and
// gContactBreakingThreshold (set before each step from the settings). Two PhysicsWorlds may be stepped
// from two threads at once only if their contact_breaking_threshold is the same; one world steps its own
// shards on several threads (PhysicsSettings::threads) safely.
// A robot's footprint: the convex hull of its collision shapes (as the physics world builds them, with
// `sphere_wheels`) at joint positions 0, projected on the ground, in the robot frame. Round shapes are taken
// as their circumscribed 16-gons (at most 2 % of their radius outside the circle).
geom::Convex2 RobotFootprint(const RobotModel& model, bool sphere_wheels);

class PhysicsWorld {
 public:
  PhysicsWorld(const PhysicsSettings& settings, const GroundSettings& ground);
  ~PhysicsWorld();
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  // Adds a robot standing on its wheels with its robot frame at `start` (z from the geometry).
  // `model` must outlive the world. Returns the robot's index (0, 1, ...).
  int AddRobot(const RobotModel& model, const Pose2& start, const RobotSurfaces& surfaces);

  // Adds a static body (an obstacle: its shapes as prisms on the ground, its material) to every shard. Returns
  // its index (0, 1, ...). Static bodies never join a robot's island, so they do not tie shards together.
  int AddStatic(const geom::StaticBodyDef& body);
  int StaticCount() const;

  // Sets the wheel joint speed commands [rad/s] of robot `robot`, one per DriveModel::wheels entry.
  // With a motor lag tau the motor target follows the command as a first-order system; with a maximum
  // acceleration its slew is limited to that rate.
  void SetWheelCommands(int robot, const std::vector<double>& joint_speeds);
  // Drive wheel `wheel` (a DriveModel::wheels index) of robot `robot` gets `fault` from the next step on.
  void SetWheelFault(int robot, std::size_t wheel, WheelFault fault);

  // Advances the world by one dt.
  void Step();
  // Benchmarks only: advances Bullet by one dt and nothing else (no joint damping, no state read-out),
  // the baseline that formsim's overhead is measured against.
  void StepEngineOnly();

  const RobotState& State(int robot) const;
  // The contacts after the last Step() (not StepEngineOnly), sorted by kind, a, b; one entry per pair.
  const std::vector<Contact>& Contacts() const;
  int RobotCount() const;
  const PhysicsSettings& settings() const { return settings_; }
  // Replaces PhysicsSettings::threads (not during a Step): the results are the same for every value.
  void SetThreads(int threads);
  // Total number of multibody links + bases (for benchmarks).
  int BodyCount() const;
  // Shards in use and robot `robot`'s shard (tests and benchmarks); both lay out robots added so far.
  int ShardCount();
  int ShardOf(int robot);
  // Pairs of robots (i < j) whose collision shapes intersect by more than `tolerance` [m] now (call it
  // before the first Step: overlapping start poses). Runs Bullet's collision detection, so use it on a
  // world made for the check, not on one being simulated.
  std::vector<std::pair<int, int>> OverlappingRobots(double tolerance);
  // (robot, static body) pairs whose shapes intersect by more than `tolerance` [m] now (as OverlappingRobots).
  std::vector<std::pair<int, int>> OverlappingStatics(double tolerance);

  struct Impl;

 private:
  PhysicsSettings settings_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace formsim::sim
