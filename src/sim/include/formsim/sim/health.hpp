// Physics health: a check of each robot's ground-truth state after every step, so that a simulation that
// has blown up (NaN/Inf, or speeds, heights and accelerations far beyond anything the world allows) stops
// with a named failure instead of writing garbage; and a stall counter for motors pinned at their torque
// limit while the wheel does not follow. Plain data in, plain data out (no Bullet).
//
// The limits come from the world's own numbers (HealthLimitsFor), each multiplied by kHealthMargin:
//   speed        v_top + sqrt(2 |g| h)        wheel top rim speed plus the speed of a fall from the robot's height
//   height       |z| <= h + v^2 / (2 |g|)    the robot's height plus the ballistic rise at the speed limit's base
//   acceleration |g| (1 + mu) + a_motor + v_top / dt   gravity, traction, the motors' own push, and a rigid
//                                            impact that stops the robot from top speed within one step
//                                            (times the margin, a one-step jump below the speed limit still fails)
//   yaw rate     2 v_top / track + v_top / h  spinning on the spot at top speed, plus tumbling
// where h is the largest extent of the robot's collision geometry from its robot frame.
#pragma once
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "formsim/sim/physics_world.hpp"
#include "formsim/sim/robot_model.hpp"

namespace formsim::sim {

// Factor between the largest value the world's own numbers allow and the limit that fails a run. The
// shipped worlds reach at most 0.045 of the speed limit, 0.016 of the acceleration limit, 0.005 of the
// yaw-rate limit and 3e-5 of the height limit (measured on all worlds/*.yaml: run.json's
// robots[].health.peak_fraction), so a factor of 10 over the physical bound leaves a healthy run 20x
// below every limit and still catches the blow-ups seen (1.5 km/s launches on the second step, 37 km
// altitudes, NaN from the fourth tick).
inline constexpr double kHealthMargin = 10.0;

struct HealthLimits {
  double max_speed = 0.0;         // [m/s] robot frame origin
  double max_height = 0.0;        // [m] |z| of the robot frame
  double max_acceleration = 0.0;  // [m/s^2] of the robot frame origin, from successive steps
  double max_yaw_rate = 0.0;      // [rad/s]
};

// Largest distance [m] of any collision point of the model from its robot frame origin at q = 0.
double RobotExtent(const RobotModel& model);

// The limits for one robot in a world with these settings and the largest friction coefficient of its
// contacts (wheel x ground).
HealthLimits HealthLimitsFor(const RobotModel& model, const PhysicsSettings& settings, double max_friction);

// What went wrong with a robot's state.
struct HealthFailure {
  enum class Kind { kNotFinite, kSpeed, kHeight, kAcceleration, kYawRate, kPosition };
  Kind kind = Kind::kNotFinite;
  std::string quantity;  // e.g. "speed", "z", "wheel_speed[1]"
  double value = 0.0;    // its value (NaN/Inf for kNotFinite)
  double limit = 0.0;    // the limit it broke (0 for kNotFinite)
  std::string unit;      // of value and limit
  // "speed 1612 m/s exceeds the limit 42.1 m/s" / "x is NaN"
  std::string Describe() const;
};

// One robot's health check. Keeps the previous velocity to estimate the acceleration.
class HealthMonitor {
 public:
  HealthMonitor(const HealthLimits& limits, double dt) : limits_(limits), dt_(dt) {}
  // Checks the state after a step; the first call only checks values and latches the velocity.
  std::optional<HealthFailure> Check(const RobotState& state);
  const HealthLimits& limits() const { return limits_; }
  // The largest value / limit seen so far, per quantity (how close a healthy run came to failing).
  const HealthLimits& peak_fraction() const { return peak_; }

 private:
  HealthLimits limits_;
  HealthLimits peak_;
  double dt_;
  Eigen::Vector3d last_velocity_ = Eigen::Vector3d::Zero();
  bool have_last_ = false;
};

// A motor is pinned on a step when its torque is at the limit (within kStallTorqueFraction) while its
// wheel misses its speed target by more than kStallSpeedFraction of the target (and at least
// kStallSpeedFloorRadps, so that a robot holding still is not counted for noise). It counts
// as stalled once it has been pinned for kStallMinDurationS without a break: a torque-limited spin-up
// pins the motors too, but briefly (the shipped scripted_drive's 1 -> 3 m/s step: 8 steps, 33 ms).
inline constexpr double kStallTorqueFraction = 0.999;
inline constexpr double kStallSpeedFraction = 0.1;
inline constexpr double kStallSpeedFloorRadps = 0.1;
inline constexpr double kStallMinDurationS = 0.5;

// Counts the steps on which any drive wheel of a robot was stalled (including the first kStallMinDurationS
// of each stall, once it has lasted that long).
class StallCounter {
 public:
  StallCounter(const DriveModel& drive, double dt)
      : max_torque_(drive.max_torque),
        min_steps_(std::max(1LL, static_cast<long long>(std::ceil(kStallMinDurationS / dt)))) {}
  // Returns true if the robot counts as stalled on this step.
  bool Observe(const RobotState& state);
  long long stalled_steps() const { return stalled_steps_; }
  long long stalls() const { return stalls_; }  // separate stall episodes

 private:
  double max_torque_;
  long long min_steps_;
  long long pinned_run_ = 0;  // consecutive pinned steps so far
  long long stalled_steps_ = 0, stalls_ = 0;
};

// The health of every robot in a PhysicsWorld: the runner calls Check after each step.
struct RobotHealthFailure {
  int robot = 0;
  HealthFailure failure;
};

// The kinematic plant's health (the unicycle of eq. 1: no physics to blow up, but an unsaturated finite
// command can drive it anywhere, and NaN passes through the integration): every coordinate finite, the
// position within max_coordinate of the origin, the executed twist within the speed and yaw-rate limits.
// The runner sets the limits (health_hook.cpp): kHealthMargin times the world's coordinate range and the
// drive's top rim speed and spin rate.
struct KinematicLimits {
  double max_coordinate = 0.0;  // |x|, |y| [m]
  double max_speed = 0.0;       // |v| [m/s]
  double max_yaw_rate = 0.0;    // |omega| [rad/s]
};
std::optional<HealthFailure> CheckKinematicState(const Pose2& pose, const Twist2& twist, const KinematicLimits& limits);

class WorldHealth {
 public:
  // `max_friction` per robot: the largest wheel x ground friction coefficient.
  WorldHealth(const std::vector<const RobotModel*>& models, const PhysicsSettings& settings,
              const std::vector<double>& max_friction);
  // Checks every robot's state (in robot order) and counts stalls; the first failure, if any.
  std::optional<RobotHealthFailure> Check(const PhysicsWorld& world);
  // The same in parts: CheckRange for robots [begin, end) (disjoint ranges may run on several threads at
  // once: each robot's monitor and counter are its own), then FirstFailure, the failure of the lowest robot
  // index among them, whatever the ranges were.
  void CheckRange(const PhysicsWorld& world, std::size_t begin, std::size_t end);
  std::optional<RobotHealthFailure> FirstFailure() const;
  long long stalled_steps(int robot) const { return stalls_.at(static_cast<std::size_t>(robot)).stalled_steps(); }
  const HealthLimits& limits(int robot) const { return monitors_.at(static_cast<std::size_t>(robot)).limits(); }
  const HealthLimits& peak_fraction(int robot) const { return monitors_.at(static_cast<std::size_t>(robot)).peak_fraction(); }

 private:
  std::vector<HealthMonitor> monitors_;
  std::vector<StallCounter> stalls_;
  std::vector<std::optional<HealthFailure>> last_;  // per robot: the failure found by the last CheckRange
};

}  // namespace formsim::sim
