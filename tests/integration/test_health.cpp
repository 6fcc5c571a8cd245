// The physics health check and the stall counter through the runner: a world that blows up stops with
// status "failed" and a message naming robot, tick, time and quantity; a robot with motors too weak to
// move it is counted as stalled; MarkRunFailed turns a "running" run.json into "failed".
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>

#include "formsim/core/atomic_file.hpp"
#include "formsim/runner/runner.hpp"
#include "formsim_test/scratch_dir.hpp"

namespace formsim::runner {
namespace {

namespace fs = std::filesystem;
const fs::path kData = fs::path(FORMSIM_SOURCE_DIR) / "tests" / "data";


nlohmann::json ReadJson(const fs::path& p) { return nlohmann::json::parse(ReadFile(p.string())); }

TEST(Health, AWorldThatBlowsUpFailsWithANamedQuantity) {
  const PreparedWorld w = Prepare((kData / "exploding_world.yaml").string());
  const test_support::ScratchDir scratch;
  const fs::path dir = scratch.path() / "boom";
  const RunResult r = runner::Run(w, {dir.string()});
  EXPECT_EQ(r.summary.status, "failed");
  // Measured: the wheel damping of 1e9 launches the robot at ~1500 m/s on the second step.
  EXPECT_LT(r.summary.steps, 10);
  EXPECT_NE(r.summary.error.find("robot 'boom'"), std::string::npos) << r.summary.error;
  EXPECT_NE(r.summary.error.find("at tick " + std::to_string(r.summary.steps)), std::string::npos) << r.summary.error;
  EXPECT_NE(r.summary.error.find("(t = "), std::string::npos) << r.summary.error;
  EXPECT_NE(r.summary.error.find("exceeds the limit"), std::string::npos) << r.summary.error;
  const auto run = ReadJson(dir / "run.json");
  EXPECT_EQ(run["status"], "failed");
  EXPECT_EQ(run["error"], r.summary.error);
  EXPECT_EQ(ReadJson(dir / "summary.json")["status"], "failed");
  EXPECT_TRUE(fs::exists(dir / "trace.csv.partial"));
  EXPECT_FALSE(fs::exists(dir / "trace.csv")) << "a failed run's trace must not look complete";
}

TEST(Health, HealthyShippedRunStaysFarFromItsLimits) {
  const PreparedWorld w = Prepare((fs::path(FORMSIM_SOURCE_DIR) / "worlds" / "scripted_drive.yaml").string());
  const test_support::ScratchDir scratch;
  const fs::path dir = scratch.path() / "healthy";
  ASSERT_EQ(runner::Run(w, {dir.string()}).summary.status, "complete");
  // scripted_drive (1 -> 3 m/s steps, spins) measured peaks: speed 0.041, acceleration 0.0055, yaw rate
  // 0.0046, height 3e-5 of their limits; a healthy run must stay below 1/kHealthMargin (0.1) of each.
  // The parsed file kept in a variable: a range-for over a member of a temporary reads freed memory.
  const auto run = ReadJson(dir / "run.json");
  for (const auto& robot : run["robots"])
    for (const auto& [q, frac] : robot["health"]["peak_fraction"].items()) EXPECT_LT(frac.get<double>(), 0.1) << q;
}

TEST(Health, MotorsTooWeakToMoveTheRobotAreCountedAsStalled) {
  const PreparedWorld w = Prepare((kData / "stalled_motor_world.yaml").string());
  const test_support::ScratchDir scratch;
  const fs::path dir = scratch.path() / "stall";
  const RunResult r = runner::Run(w, {dir.string()});
  ASSERT_EQ(r.summary.status, "complete");
  // 2 s with 0.001 N*m against 0.005 N*m of wheel friction: the wheels never turn, pinned from the first
  // step; counted once pinned 0.5 s, so nearly all 480 steps.
  constexpr long long kSteps = 480, kMinStalled = 470;
  EXPECT_GE(r.summary.robots[0].stalled_steps, kMinStalled);
  EXPECT_LE(r.summary.robots[0].stalled_steps, kSteps);
  EXPECT_EQ(ReadJson(dir / "run.json")["robots"][0]["stalled_steps"], r.summary.robots[0].stalled_steps);
  EXPECT_EQ(ReadJson(dir / "summary.json")["robots"][0]["stalled_steps"], r.summary.robots[0].stalled_steps);
}

TEST(Health, MarkRunFailedKeepsTheRunJsonAndSaysWhy) {
  const test_support::ScratchDir scratch;
  const fs::path dir = scratch.path() / "mark";
  fs::create_directories(dir);
  WriteFileAtomically((dir / "run.json").string(), R"({"format_version": 1, "status": "running", "seed": 7})");
  ASSERT_TRUE(MarkRunFailed(dir.string(), "disk full"));
  const auto run = ReadJson(dir / "run.json");
  EXPECT_EQ(run["status"], "failed");
  EXPECT_EQ(run["error"], "disk full");
  EXPECT_EQ(run["seed"], 7);
  EXPECT_FALSE(MarkRunFailed((dir / "no" / "such" / "folder").string(), "x"));
}

}  // namespace
}  // namespace formsim::runner
