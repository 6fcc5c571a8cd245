// Heap allocations per robot per physics step in the loop (issue 14): this binary replaces the malloc family
// and operator new to count them while a 40-robot Bullet team (EKF, Nash DMPC, two physics shards) steps. The
// steps between control and trace ticks (Actuate, Advance, Sense) must not allocate per robot in formsim's code.
#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <string>

#include "formsim/core/atomic_file.hpp"
#include "formsim/runner/simulation.hpp"
#include "formsim/runner/world.hpp"
#include "formsim_test/scratch_dir.hpp"
#include "formsim_test/alloc_counter.hpp"  // this binary's counting malloc/new


namespace formsim::runner {
namespace {

namespace fs = std::filesystem;
constexpr int kRobots = 40;
// Control period 0.15 s = 36 physics ticks at 240 Hz; the trace at 30 Hz records every 8th tick.
constexpr int kControlEvery = 36;
constexpr int kRecordEvery = 8;

TEST(LoopAllocations, StepsBetweenControlAndTraceTicksDoNotAllocatePerRobot) {
  const test_support::ScratchDir tmp;
  const std::string path = (tmp.path() / "world.yaml").string();
  WriteFileAtomically(path, "name: alloc_test\nseed: 3\nduration: 2.0\nformation: {omega_r: 0.25, base_radius: 2.0}\n"
                            "team: {count: " + std::to_string(kRobots) + ", urdf: " +
                                (fs::path(FORMSIM_SOURCE_DIR) / "models" / "formsim_diffbot.urdf").string() +
                                ", graph: chain, weight: 100, start_offset: {distance: 0.1, arc: 0.1, heading_error: 0.1}}\n"
                                "controller: {period: 0.15, Q: 100, S: 1, arc_progress: speed, max_iter: 1000}\n"
                                "output: {trace_rate: 30}\n");
  const PreparedWorld w = Prepare(path);
  Simulation sim(w);
  sim.StepUntil(0.5);  // past the first layout, contact creation and the first control steps
  long plain = 0, plain_steps = 0, other = 0, other_steps = 0;
  for (int k = 0; k < 2 * kControlEvery; ++k) {
    const long tick = static_cast<long>(sim.state().tick);
    formsim_test::g_allocs = 0;
    formsim_test::g_alloc_counting = true;
    sim.Step();
    formsim_test::g_alloc_counting = false;
    const bool quiet = tick % kControlEvery != 0 && tick % kRecordEvery != 0;
    (quiet ? plain : other) += formsim_test::g_allocs.load();
    ++(quiet ? plain_steps : other_steps);
  }
  std::printf("[measured] %d robots: %.3f allocations per robot per plain step (%ld steps), %.3f on control/trace "
              "ticks (%ld steps)\n", kRobots, static_cast<double>(plain) / (plain_steps * kRobots), plain_steps,
              static_cast<double>(other) / (other_steps * kRobots), other_steps);
  // Measured 1.05 per robot: Bullet's own btDantzigSolver::solveMLCP allocates its work array once per island
  // solve (each robot is an island), plus 2 per step in Bullet's overlapping-pair cache (once per shard).
  // formsim's own code adds none; before the wheel targets reused their storage it was 2.05 (one more per
  // robot). The limit leaves 0.05 per robot of margin above Bullet's share, so any allocation per robot in
  // formsim's stages fails it.
  constexpr double kMaxPerRobotStep = 1.1;
  EXPECT_LE(static_cast<double>(plain), kMaxPerRobotStep * static_cast<double>(plain_steps * kRobots));
}

}  // namespace
}  // namespace formsim::runner
