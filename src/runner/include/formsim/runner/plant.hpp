// What moves the robots: the Bullet world (wheels push the ground) or the paper's ideal unicycle (eq. 1).
// Both take a command per robot and report each robot's ground truth; the simulation does not know which.
#pragma once
#include <memory>
#include <span>
#include <vector>

#include "formsim/control/robot_controller.hpp"
#include "formsim/sim/diff_drive.hpp"
#include "formsim/sim/physics_world.hpp"
#include "formsim/sim/robot_model.hpp"

namespace formsim::runner {

// One robot's ground truth at the current tick.
struct TruthState {
  Pose2 pose;                      // yaw unwrapped
  Twist2 twist;                    // forward speed [m/s], yaw rate [rad/s]
  double z = 0.0, roll = 0.0, pitch = 0.0, tilt = 0.0;  // [m, rad, rad, rad]
  bool tipped = false;
  const sim::RobotState* wheels = nullptr;  // the physics plant's wheel states; nullptr on the unicycle
};

// What the drive executes of a command.
struct Actuation {
  Twist2 executed;           // the command after saturation at the wheel limits
  sim::WheelTargets targets; // wheel joint speed targets (physics plant; empty on the unicycle)
};

class Plant {
 public:
  virtual ~Plant() = default;
  // Applies robot i's command from this tick on (zero-order hold); `out` receives what the drive executes (its
  // targets' storage is reused: the caller passes last tick's, so the step does not allocate).
  // Actuate(i) and Truth(i) for different robots may run at once on the Simulation's threads: each touches
  // only robot i.
  virtual void Actuate(std::size_t i, const control::Command& command, Actuation& out) = 0;
  // Advances every robot by one physics step dt.
  virtual void Step() = 0;
  // Threads of Step as sim::PhysicsSettings::threads (0 = the caller's TBB arena); plants without threads ignore it.
  virtual void SetThreads(int /*threads*/) {}
  virtual TruthState Truth(std::size_t i) const = 0;
  // World events (physical plants; the unicycle has no wheels, and the scenario refuses drive faults on it):
  // drive wheel `wheel` of robot i gets `fault`; robot i's motor speed limit becomes `max_speed` [rad/s]
  // (commands above it are scaled down on both sides, as motor.max_speed).
  virtual void SetWheelFault(std::size_t /*i*/, std::size_t /*wheel*/, sim::WheelFault /*fault*/) {}
  virtual void SetMaxWheelSpeed(std::size_t /*i*/, double /*max_speed*/) {}
  virtual std::size_t MaxWheels() const { return 0; }  // wheel columns of the trace
  virtual bool physical() const = 0;
  // The robot-robot and robot-obstacle contacts of the last Step() (sorted, one per pair), when the plant
  // simulates contacts (contacts_simulated()); plain data, from the physics engine's contact manifolds.
  virtual std::span<const sim::Contact> Contacts() const { return {}; }
  virtual bool contacts_simulated() const { return false; }
  // The Bullet world behind a physical plant (health checks read it); nullptr otherwise.
  virtual const sim::PhysicsWorld* physics_world() const { return nullptr; }
};

struct PlantRobot {
  const sim::RobotModel* model;
  Pose2 start;
  sim::RobotSurfaces surfaces;
};

// Robots as btMultiBody articulated bodies on a ground plane (sim::PhysicsWorld), with the world's static
// bodies (obstacles) as Bullet static objects.
std::unique_ptr<Plant> MakePhysicsPlant(const sim::PhysicsSettings& physics, const sim::GroundSettings& ground,
                                        const std::vector<PlantRobot>& robots,
                                        std::span<const geom::StaticBodyDef> statics = {});
// The kinematic unicycle of eq. 1 (RK4 over each physics step); wheel-speed commands go through the
// forward kinematics of each robot's drive, unsaturated. Robots pass through obstacles and each other (no
// contacts are simulated; the runner counts footprint overlaps instead).
std::unique_ptr<Plant> MakeUnicyclePlant(double dt, const std::vector<PlantRobot>& robots);

}  // namespace formsim::runner
