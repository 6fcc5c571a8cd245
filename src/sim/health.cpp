// Physics health checks and the stall counter (see health.hpp for the limits and where they come from).
#include "formsim/sim/health.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace formsim::sim {
namespace {

// Floor on a robot's extent [m]: a model without collision geometry still has some size.
constexpr double kMinExtentM = 0.05;
// Floor on the top rim speed [m/s], so that a robot with tiny motors still has room to be pushed around.
constexpr double kMinTopSpeedMps = 0.1;

std::string Number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// Axis-aligned extent of a placed shape: the largest coordinate along +-x, +-y, +-z, from LowestPointZ
// of the shape seen through rotations that bring each direction to -z.
Eigen::Vector3d AbsExtent(const Shape& s, const Eigen::Isometry3d& pose) {
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  for (int axis = 0; axis < 3; ++axis) {
    for (double sign : {-1.0, 1.0}) {
      Eigen::Vector3d dir = Eigen::Vector3d::Zero();
      dir(axis) = sign;
      const Eigen::Quaterniond to_down = Eigen::Quaterniond::FromTwoVectors(dir, -Eigen::Vector3d::UnitZ());
      Eigen::Isometry3d rot = Eigen::Isometry3d::Identity();
      rot.linear() = to_down.toRotationMatrix();
      out(axis) = std::max(out(axis), -LowestPointZ(s, rot * pose));
    }
  }
  return out;
}

}  // namespace

double RobotExtent(const RobotModel& m) {
  const Eigen::Isometry3d robot_from_root = m.drive.root_to_robot.inverse();
  Eigen::Vector3d box = Eigen::Vector3d::Zero();
  for (std::size_t b = 0; b < m.bodies.size() && b < m.body_in_root.size(); ++b)
    for (const auto& ps : m.bodies[b].collisions) box = box.cwiseMax(AbsExtent(ps.shape, robot_from_root * m.body_in_root[b] * ps.pose));
  return std::max(kMinExtentM, box.norm());
}

HealthLimits HealthLimitsFor(const RobotModel& m, const PhysicsSettings& s, double max_friction) {
  const double g = s.gravity.norm();
  const double h = RobotExtent(m);
  const DriveModel& d = m.drive;
  const double v_top = std::max(kMinTopSpeedMps, d.max_speed * d.wheel_radius);
  const double v_base = v_top + std::sqrt(2.0 * g * h);
  const double n_wheels = static_cast<double>(d.wheels.size());
  const double a_motor = m.total_mass > 0 && d.wheel_radius > 0 ? n_wheels * d.max_torque / (d.wheel_radius * m.total_mass) : 0.0;
  HealthLimits l;
  l.max_speed = kHealthMargin * v_base;
  l.max_height = kHealthMargin * (h + (g > 0 ? v_base * v_base / (2.0 * g) : 0.0));
  l.max_acceleration = kHealthMargin * (g * (1.0 + max_friction) + a_motor + v_top / s.dt);
  l.max_yaw_rate = kHealthMargin * (2.0 * v_top / std::max(d.track, kMinExtentM) + v_base / h);
  return l;
}

std::string HealthFailure::Describe() const {
  if (kind == Kind::kNotFinite) return quantity + " is " + Number(value);
  return quantity + " " + Number(value) + " " + unit + " exceeds the limit " + Number(limit) + " " + unit;
}

std::optional<HealthFailure> HealthMonitor::Check(const RobotState& s) {
  using K = HealthFailure::Kind;
  auto not_finite = [](const std::string& q, double v) -> std::optional<HealthFailure> {
    if (std::isfinite(v)) return std::nullopt;
    return HealthFailure{K::kNotFinite, q, v, 0.0, ""};
  };
  const Eigen::Vector3d p = s.robot_in_world.translation();
  const std::pair<const char*, double> scalars[] = {{"x", p.x()},           {"y", p.y()},           {"z", p.z()},
                                                    {"yaw", s.pose.yaw},    {"roll", s.roll},       {"pitch", s.pitch},
                                                    {"vx", s.velocity.x()}, {"vy", s.velocity.y()}, {"vz", s.velocity.z()},
                                                    {"omega", s.twist.omega}};
  for (const auto& [q, v] : scalars)
    if (auto f = not_finite(q, v)) return f;
  for (std::size_t k = 0; k < s.wheel_speed.size(); ++k) {
    const std::string w = "[" + std::to_string(k) + "]";
    if (auto f = not_finite("wheel_speed" + w, s.wheel_speed[k])) return f;
    if (auto f = not_finite("wheel_angle" + w, s.wheel_angle[k])) return f;
    if (auto f = not_finite("wheel_torque" + w, s.wheel_torque[k])) return f;
  }
  const double speed = s.velocity.norm();
  const double accel = have_last_ ? (s.velocity - last_velocity_).norm() / dt_ : 0.0;
  peak_.max_speed = std::max(peak_.max_speed, speed / limits_.max_speed);
  peak_.max_height = std::max(peak_.max_height, std::abs(p.z()) / limits_.max_height);
  peak_.max_yaw_rate = std::max(peak_.max_yaw_rate, std::abs(s.twist.omega) / limits_.max_yaw_rate);
  peak_.max_acceleration = std::max(peak_.max_acceleration, accel / limits_.max_acceleration);
  if (speed > limits_.max_speed) return HealthFailure{K::kSpeed, "speed", speed, limits_.max_speed, "m/s"};
  if (std::abs(p.z()) > limits_.max_height) return HealthFailure{K::kHeight, "height z", p.z(), limits_.max_height, "m"};
  if (std::abs(s.twist.omega) > limits_.max_yaw_rate)
    return HealthFailure{K::kYawRate, "yaw rate", s.twist.omega, limits_.max_yaw_rate, "rad/s"};
  if (accel > limits_.max_acceleration) return HealthFailure{K::kAcceleration, "acceleration", accel, limits_.max_acceleration, "m/s^2"};
  last_velocity_ = s.velocity;
  have_last_ = true;
  return std::nullopt;
}

std::optional<HealthFailure> CheckKinematicState(const Pose2& pose, const Twist2& twist, const KinematicLimits& limits) {
  using K = HealthFailure::Kind;
  // The twist first: it is the cause when the pose has gone (a 1e308 speed makes y inf within one step).
  for (const auto& [q, v] : {std::pair<const char*, double>{"v", twist.v}, {"omega", twist.omega}})
    if (!std::isfinite(v)) return HealthFailure{K::kNotFinite, q, v, 0.0, ""};
  if (std::abs(twist.v) > limits.max_speed) return HealthFailure{K::kSpeed, "speed", twist.v, limits.max_speed, "m/s"};
  if (std::abs(twist.omega) > limits.max_yaw_rate)
    return HealthFailure{K::kYawRate, "yaw rate", twist.omega, limits.max_yaw_rate, "rad/s"};
  for (const auto& [q, v] : {std::pair<const char*, double>{"x", pose.x}, {"y", pose.y}, {"yaw", pose.yaw}})
    if (!std::isfinite(v)) return HealthFailure{K::kNotFinite, q, v, 0.0, ""};
  for (const auto& [q, v] : {std::pair<const char*, double>{"x", pose.x}, {"y", pose.y}})
    if (std::abs(v) > limits.max_coordinate) return HealthFailure{K::kPosition, q, v, limits.max_coordinate, "m"};
  return std::nullopt;
}

bool StallCounter::Observe(const RobotState& s) {
  bool stalled = false;
  for (std::size_t k = 0; k < s.wheel_torque.size() && k < s.wheel_target.size(); ++k) {
    const bool pinned = std::abs(s.wheel_torque[k]) >= kStallTorqueFraction * max_torque_;
    const double miss = std::abs(s.wheel_target[k] - s.wheel_speed[k]);
    const bool lagging = miss > std::max(kStallSpeedFraction * std::abs(s.wheel_target[k]), kStallSpeedFloorRadps);
    stalled = stalled || (pinned && lagging);
  }
  pinned_run_ = stalled ? pinned_run_ + 1 : 0;
  if (pinned_run_ == min_steps_) {
    stalled_steps_ += min_steps_;
    ++stalls_;
  } else if (pinned_run_ > min_steps_) {
    ++stalled_steps_;
  }
  return pinned_run_ >= min_steps_;
}

WorldHealth::WorldHealth(const std::vector<const RobotModel*>& models, const PhysicsSettings& settings,
                         const std::vector<double>& max_friction) {
  for (std::size_t i = 0; i < models.size(); ++i) {
    monitors_.emplace_back(HealthLimitsFor(*models[i], settings, max_friction.at(i)), settings.dt);
    stalls_.emplace_back(models[i]->drive, settings.dt);
  }
  last_.resize(models.size());
}

std::optional<RobotHealthFailure> WorldHealth::Check(const PhysicsWorld& world) {
  CheckRange(world, 0, static_cast<std::size_t>(world.RobotCount()));
  return FirstFailure();
}

void WorldHealth::CheckRange(const PhysicsWorld& world, std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    const RobotState& s = world.State(static_cast<int>(i));
    stalls_[i].Observe(s);
    last_[i] = monitors_[i].Check(s);
  }
}

std::optional<RobotHealthFailure> WorldHealth::FirstFailure() const {
  for (std::size_t i = 0; i < last_.size(); ++i)
    if (last_[i]) return RobotHealthFailure{static_cast<int>(i), *last_[i]};
  return std::nullopt;
}

}  // namespace formsim::sim
