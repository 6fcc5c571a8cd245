// Physics shards and threads: the result of a world does not depend on PhysicsSettings::threads, and
// robots in different shards still collide when they meet (the layout moves them into one shard).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "formsim/sim/diff_drive.hpp"
#include "formsim/sim/physics_world.hpp"
#include "formsim/sim/urdf_loader.hpp"

namespace formsim::sim {
namespace {

const RobotModel& Model() {
  static const RobotModel m = LoadRobotModel(std::string(FORMSIM_SOURCE_DIR) + "/models/formsim_diffbot.urdf");
  return m;
}

// Centre distance two formsim_diffbots keep when they meet head on: their chassis boxes are 0.30 m long
// (each reaches 0.15 m ahead of its robot frame, 0.15 m behind) and the rigid contact lets them sink into
// each other by millimetres only; 0.25 m leaves 5 cm of margin. Passing through would reach 0.
constexpr double kHeadOnMinDistanceM = 0.25;

// Everything a step leaves in a robot's state, as bytes.
std::vector<unsigned char> Bytes(const PhysicsWorld& w) {
  std::vector<unsigned char> out;
  auto put = [&](const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    out.insert(out.end(), c, c + n);
  };
  for (int i = 0; i < w.RobotCount(); ++i) {
    const RobotState& s = w.State(i);
    put(&s.pose, sizeof s.pose);
    put(&s.twist, sizeof s.twist);
    put(s.velocity.data(), 3 * sizeof(double));
    put(&s.roll, sizeof s.roll);
    put(&s.pitch, sizeof s.pitch);
    for (const auto* v : {&s.wheel_speed, &s.wheel_angle, &s.wheel_torque, &s.wheel_slip}) put(v->data(), v->size() * sizeof(double));
  }
  return out;
}

// 24 robots in 3 rows of 8, 0.8 m apart, in shards of at most 4: the middle row turns to +y and drives
// into the row ahead, which turns on small circles, so robots of different shards meet and touch.
// Returns the final states as bytes and how many robots changed shard.
std::vector<unsigned char> RunCrowd(int threads, int* shards_at_start, int* robots_moved) {
  PhysicsSettings ps;
  ps.threads = threads;
  ps.shard_capacity = 4;
  PhysicsWorld w(ps, GroundSettings{});
  for (int row = 0; row < 3; ++row) {
    for (int k = 0; k < 8; ++k) {
      const int id = w.AddRobot(Model(), {0.8 * k, 0.8 * row, row == 1 ? 0.5 * M_PI : 0.0}, {});
      const Twist2 cmd = row == 1 ? Twist2{0.6, 0.0} : Twist2{0.3, 0.5 * (k % 3) - 0.5};
      w.SetWheelCommands(id, TwistToWheelTargets(Model().drive, cmd).speeds);
    }
  }
  *shards_at_start = w.ShardCount();
  std::vector<int> first(24);
  for (int i = 0; i < 24; ++i) first[i] = w.ShardOf(i);
  for (int step = 0; step < 720; ++step) w.Step();  // 3 s
  *robots_moved = 0;
  for (int i = 0; i < 24; ++i) *robots_moved += w.ShardOf(i) != first[i] ? 1 : 0;
  return Bytes(w);
}

TEST(PhysicsShards, StateIsByteIdenticalForOneTwoAndThreeThreads) {
  int start1 = 0, moved1 = 0, start = 0, moved = 0;
  const std::vector<unsigned char> one = RunCrowd(1, &start1, &moved1);
  ASSERT_GT(start1, 1) << "the test needs several shards to mean anything";
  EXPECT_GT(moved1, 0) << "robots of different shards should have met";
  for (int threads : {2, 3}) {
    const std::vector<unsigned char> many = RunCrowd(threads, &start, &moved);
    EXPECT_EQ(start, start1);
    EXPECT_EQ(moved, moved1);
    ASSERT_EQ(many.size(), one.size());
    EXPECT_TRUE(std::memcmp(many.data(), one.data(), one.size()) == 0) << threads << " threads differ from 1";
  }
}

TEST(PhysicsShards, SmallWorldsAreOneBulletWorldAndTouchingRobotsShareAShard) {
  auto shards_for = [](int n, double spacing, int capacity) {
    PhysicsSettings ps;
    ps.shard_capacity = capacity;
    PhysicsWorld w(ps, GroundSettings{});
    for (int i = 0; i < n; ++i) w.AddRobot(Model(), {spacing * i, 0.0, 0.0}, {});
    return w.ShardCount();
  };
  const int capacity = PhysicsSettings{}.shard_capacity;
  EXPECT_EQ(shards_for(capacity, 3.0, capacity), 1);      // as before shards: one world
  EXPECT_EQ(shards_for(capacity + 1, 3.0, capacity), 2);  // apart: packed by capacity
  // Shards of equal shares: 100 robots apart at capacity 32 are 4 shards of 25 (not 32 + 32 + 32 + 4).
  {
    PhysicsSettings ps;
    ps.shard_capacity = 32;
    PhysicsWorld w(ps, GroundSettings{});
    for (int i = 0; i < 100; ++i) w.AddRobot(Model(), {3.0 * (i % 10), 3.0 * (i / 10), 0.0}, {});
    ASSERT_EQ(w.ShardCount(), 4);
    std::vector<int> robots(4, 0);
    for (int i = 0; i < 100; ++i) ++robots.at(static_cast<std::size_t>(w.ShardOf(i)));
    EXPECT_EQ(robots, std::vector<int>(4, 25));
  }
  // A chain of robots 0.35 m apart (their 0.30 m chassis boxes 5 cm apart, within reach) is one group
  // and is never split, whatever the capacity.
  EXPECT_EQ(shards_for(6, 0.35, 2), 1);
}

TEST(PhysicsShards, RobotsInDifferentShardsCollideWhenTheyMeet) {
  PhysicsSettings ps;
  ps.threads = 2;
  ps.shard_capacity = 1;  // every robot starts in a shard of its own
  PhysicsWorld w(ps, GroundSettings{});
  const int a = w.AddRobot(Model(), {-1.5, 0.0, 0.0}, {});
  const int b = w.AddRobot(Model(), {1.5, 0.0, M_PI}, {});
  for (int id : {a, b}) w.SetWheelCommands(id, TwistToWheelTargets(Model().drive, {1.0, 0.0}).speeds);
  ASSERT_NE(w.ShardOf(a), w.ShardOf(b));
  double min_distance = 1e9;
  for (int step = 0; step < 960; ++step) {  // 4 s: they meet after about 1.5 s at 1 m/s each
    w.Step();
    min_distance = std::min(min_distance, std::hypot(w.State(a).pose.x - w.State(b).pose.x, w.State(a).pose.y - w.State(b).pose.y));
  }
  EXPECT_EQ(w.ShardOf(a), w.ShardOf(b));
  EXPECT_GT(min_distance, kHeadOnMinDistanceM) << "the robots passed into each other";
  EXPECT_LT(w.State(a).pose.x, w.State(b).pose.x) << "robot a ended up beyond robot b";
}

}  // namespace
}  // namespace formsim::sim
