#include "formsim/runner/plant.hpp"

#include <algorithm>

#include "formsim/sim/unicycle_plant.hpp"

namespace formsim::runner {
namespace {

class PhysicsPlant final : public Plant {
 public:
  PhysicsPlant(const sim::PhysicsSettings& physics, const sim::GroundSettings& ground, const std::vector<PlantRobot>& robots,
               std::span<const geom::StaticBodyDef> statics)
      : world_(physics, ground) {
    for (const geom::StaticBodyDef& b : statics) world_.AddStatic(b);
    for (const PlantRobot& r : robots) {
      world_.AddRobot(*r.model, r.start, r.surfaces);
      drives_.push_back(&r.model->drive);
      max_wheels_ = std::max(max_wheels_, r.model->drive.wheels.size());
    }
  }
  void Actuate(std::size_t i, const control::Command& c, Actuation& a) override {
    const sim::DriveModel& drive = *drives_[i];
    if (c.kind == control::Command::Kind::kWheelSpeeds) {
      sim::SideSpeedsToWheelTargets(drive, c.left, c.right, a.targets);
      a.executed = sim::SideSpeedsToTwist(drive, c.left * a.targets.scale, c.right * a.targets.scale);
    } else {
      sim::TwistToWheelTargets(drive, c.twist, a.targets);
      a.executed = {c.twist.v * a.targets.scale, c.twist.omega * a.targets.scale};
    }
    world_.SetWheelCommands(static_cast<int>(i), a.targets.speeds);
  }
  void Step() override { world_.Step(); }
  void SetThreads(int threads) override { world_.SetThreads(threads); }
  void SetWheelFault(std::size_t i, std::size_t wheel, sim::WheelFault fault) override {
    world_.SetWheelFault(static_cast<int>(i), wheel, fault);
  }
  void SetMaxWheelSpeed(std::size_t i, double max_speed) override {
    limited_.push_back(std::make_unique<sim::DriveModel>(*drives_[i]));  // the robot's drive with the new limit
    limited_.back()->max_speed = max_speed;
    drives_[i] = limited_.back().get();
  }
  TruthState Truth(std::size_t i) const override {
    const sim::RobotState& s = world_.State(static_cast<int>(i));
    return {s.pose, s.twist, s.robot_in_world.translation().z(), s.roll, s.pitch, s.tilt, s.tipped, &s};
  }
  std::size_t MaxWheels() const override { return max_wheels_; }
  bool physical() const override { return true; }
  std::span<const sim::Contact> Contacts() const override { return world_.Contacts(); }
  bool contacts_simulated() const override { return true; }
  const sim::PhysicsWorld* physics_world() const override { return &world_; }

 private:
  sim::PhysicsWorld world_;
  std::vector<const sim::DriveModel*> drives_;
  std::vector<std::unique_ptr<sim::DriveModel>> limited_;  // drives changed by events (drives_ points at them)
  std::size_t max_wheels_ = 0;
};

class UnicyclePlant final : public Plant {
 public:
  UnicyclePlant(double dt, const std::vector<PlantRobot>& robots) : dt_(dt), plant_(Starts(robots), 1) {
    for (const PlantRobot& r : robots) drives_.push_back(&r.model->drive);
    commands_.resize(robots.size());
  }
  void Actuate(std::size_t i, const control::Command& c, Actuation& a) override {
    commands_[i] = c.kind == control::Command::Kind::kWheelSpeeds ? sim::SideSpeedsToTwist(*drives_[i], c.left, c.right)
                                                                   : c.twist;
    a.executed = commands_[i];
    a.targets = {};
  }
  void Step() override { plant_.Step(commands_, dt_); }
  TruthState Truth(std::size_t i) const override { return {plant_.poses()[i], commands_[i]}; }
  bool physical() const override { return false; }

 private:
  static std::vector<Pose2> Starts(const std::vector<PlantRobot>& robots) {
    std::vector<Pose2> s;
    for (const PlantRobot& r : robots) s.push_back(r.start);
    return s;
  }
  double dt_;
  sim::UnicyclePlant plant_;
  std::vector<const sim::DriveModel*> drives_;
  std::vector<Twist2> commands_;
};

}  // namespace

std::unique_ptr<Plant> MakePhysicsPlant(const sim::PhysicsSettings& physics, const sim::GroundSettings& ground,
                                        const std::vector<PlantRobot>& robots, std::span<const geom::StaticBodyDef> statics) {
  return std::make_unique<PhysicsPlant>(physics, ground, robots, statics);
}

std::unique_ptr<Plant> MakeUnicyclePlant(double dt, const std::vector<PlantRobot>& robots) {
  return std::make_unique<UnicyclePlant>(dt, robots);
}

}  // namespace formsim::runner
