// The runner end to end on a scripted world: run directory contents, determinism, interruption.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <thread>

#include "formsim/core/atomic_file.hpp"
#include "formsim/runner/runner.hpp"
#include "formsim_test/scratch_dir.hpp"

namespace formsim::runner {
namespace {

namespace fs = std::filesystem;
const std::string kWorld = std::string(FORMSIM_SOURCE_DIR) + "/worlds/scripted_drive.yaml";

using test_support::ScratchDir;

TEST(Runner, WritesTheRunDirectory) {
  const PreparedWorld w = Prepare(kWorld);
  const ScratchDir tmp;
  const fs::path dir = tmp.path() / "run";
  const RunResult r = runner::Run(w, {dir.string()});
  EXPECT_EQ(r.summary.status, "complete");
  EXPECT_EQ(r.summary.steps, std::llround(w.scenario.duration / w.scenario.physics.dt));
  for (const char* f : {"run.json", "trace.csv", "scene.json", "world.yaml"}) EXPECT_TRUE(fs::exists(dir / f)) << f;
  EXPECT_FALSE(fs::exists(dir / "trace.csv.partial"));
  const auto run = nlohmann::json::parse(ReadFile((dir / "run.json").string()));
  EXPECT_EQ(run["status"], "complete");
  EXPECT_EQ(run["format_version"], 1);
  EXPECT_EQ(run["robots"].size(), 2u);
  EXPECT_EQ(ReadFile((dir / "world.yaml").string()), ReadFile(kWorld));
  // 12 s at 60 Hz: 721 record ticks (0 .. 720) x 2 robots + header.
  const std::string trace = ReadFile((dir / "trace.csv").string());
  EXPECT_EQ(std::count(trace.begin(), trace.end(), '\n'), 1 + 721 * 2);
}

TEST(Runner, SameWorldSameSeedGivesIdenticalTraceBytes) {
  const PreparedWorld w = Prepare(kWorld);
  const ScratchDir tmp;
  const fs::path a = tmp.path() / "a", b = tmp.path() / "b";
  runner::Run(w, {a.string()});
  runner::Run(Prepare(kWorld), {b.string()});  // a fresh load too: nothing may depend on a previous load
  const std::string ta = ReadFile((a / "trace.csv").string()), tb = ReadFile((b / "trace.csv").string());
  ASSERT_GT(ta.size(), 10000u);
  EXPECT_TRUE(ta == tb) << "traces differ";
}

TEST(Runner, InterruptedRunIsMarkedIncomplete) {
  const PreparedWorld w = Prepare(kWorld);
  const ScratchDir tmp;
  const fs::path dir = tmp.path() / "run";
  std::atomic<bool> stop{false};
  RunOptions opt{dir.string(), &stop};
  int calls = 0;
  opt.progress = [&](double f) {
    if (++calls == 10) stop.store(true);  // stop about 9 % into the run
  };
  const RunResult r = runner::Run(w, opt);
  EXPECT_EQ(r.summary.status, "interrupted");
  EXPECT_LT(r.summary.steps, std::llround(w.scenario.duration / w.scenario.physics.dt));
  EXPECT_FALSE(fs::exists(dir / "trace.csv")) << "an interrupted trace must not look complete";
  ASSERT_TRUE(fs::exists(dir / "trace.csv.partial"));
  EXPECT_GT(fs::file_size(dir / "trace.csv.partial"), 1000u) << "what was recorded stays readable";
  const auto run = nlohmann::json::parse(ReadFile((dir / "run.json").string()));
  EXPECT_EQ(run["status"], "interrupted");
}

// controller.constraints reach each robot's local problem; wheel limits come from the robot's drive (here
// the URDF's r = 0.05 m, track 0.3 m, 100 rad/s) unless wheel_speed_max overrides the speed.
TEST(Runner, ControllerConstraintsTakeTheDriveLimits) {
  const PreparedWorld w = Prepare(std::string(FORMSIM_SOURCE_DIR) + "/tests/data/worlds/constrained_kinematic.yaml");
  control::DmpcParams p = ControllerParams(w.scenario, w.models);
  ASSERT_EQ(p.constraints.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& c = p.constraints[i];
    EXPECT_EQ(c.wheel_radius, w.models[i].drive.wheel_radius);
    EXPECT_EQ(c.track, w.models[i].drive.track);
    EXPECT_EQ(c.wheel_speed_max, 66.0);
    EXPECT_EQ(c.v_min, 0.0);
    EXPECT_EQ(c.v_max, 3.4);
    EXPECT_EQ(c.omega_min, -3.0);
    EXPECT_EQ(c.omega_max, 3.0);
    EXPECT_EQ(c.accel_v, 1.0);
    EXPECT_EQ(c.accel_omega, 3.0);
  }
  EXPECT_FALSE(control::ValidateParams(p).HasErrors());
  scenario::Scenario sc = w.scenario;
  sc.controller.constraints.wheel_speed_max.reset();
  sc.controller.constraints.min_forward_speed = 0.2;
  p = ControllerParams(sc, w.models);
  EXPECT_EQ(p.constraints[0].wheel_speed_max, w.models[0].drive.max_speed);
  EXPECT_EQ(p.constraints[0].wheel_speed_max, 100.0);
  EXPECT_EQ(p.constraints[0].v_min, 0.2);
  // Without the models the wheel rows have no radius: refused, not silently dropped.
  EXPECT_TRUE(control::ValidateParams(ControllerParams(sc)).HasErrors());
  // A world without the section: no limits at all.
  const PreparedWorld plain = Prepare(std::string(FORMSIM_SOURCE_DIR) + "/worlds/paper_three_robots_kinematic.yaml");
  EXPECT_TRUE(ControllerParams(plain.scenario, plain.models).constraints.empty());
}

}  // namespace
}  // namespace formsim::runner
