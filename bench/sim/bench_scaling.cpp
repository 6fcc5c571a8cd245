// Cost per robot-step against N (not a test). N robots on a grid 3 m apart, each on its own 1 m circle at
// 1.5 m/s, past spin-up; formsim's full PhysicsWorld::Step. All worlds live at once and are measured in
// interleaved rounds so that the load of a shared machine hits every N alike; prints the median over the
// rounds of CPU time (whole process) and wall time per robot-step, and each N's ratio to the first N.
// With --speedup T, every N also gets a world stepped on T threads, interleaved with the 1-thread one: the
// wall-time speedup of the same run, and a check that both worlds end in the same state.
//   ./build/bench/sim/bench_scaling [--threads T] [--speedup T] [--rounds R] N...
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "formsim/sim/diff_drive.hpp"
#include "formsim/sim/physics_world.hpp"
#include "formsim/sim/urdf_loader.hpp"
#include "bench_timing.hpp"

namespace {

using namespace formsim;

using bench::CpuSeconds;
using bench::Median;

}  // namespace

int main(int argc, char** argv) {
  int threads = 1, rounds = 5, speedup = 0;
  std::vector<int> ns;
  const char* usage = "bench_scaling [--threads T] [--speedup T] [--rounds R] N...";
  for (int a = 1; a < argc; ++a) {
    const bool value = a + 1 < argc;
    if (!std::strcmp(argv[a], "--threads") && value) threads = bench::IntArg("--threads", argv[++a], 0, 1024, usage);
    else if (!std::strcmp(argv[a], "--rounds") && value) rounds = bench::IntArg("--rounds", argv[++a], 1, 1000, usage);
    else if (!std::strcmp(argv[a], "--speedup") && value) speedup = bench::IntArg("--speedup", argv[++a], 2, 1024, usage);
    else ns.push_back(bench::IntArg("N (robots)", argv[a], 1, 100000, usage));
  }
  if (ns.empty()) ns = {10, 100, 300, 1000};
  const sim::RobotModel model = sim::LoadRobotModel(std::string(FORMSIM_SOURCE_DIR) + "/models/formsim_diffbot.urdf");
  const auto targets = sim::TwistToWheelTargets(model.drive, {1.5, 1.5});
  auto make = [&](int n, int t) {
    sim::PhysicsSettings ps;
    ps.threads = t;
    auto w = std::make_unique<sim::PhysicsWorld>(ps, sim::GroundSettings{});
    const int side = static_cast<int>(std::ceil(std::sqrt(n)));
    for (int i = 0; i < n; ++i) w->SetWheelCommands(w->AddRobot(model, {3.0 * (i % side), 3.0 * (i / side), 0.0}, {}), targets.speeds);
    for (int k = 0; k < 240; ++k) w->Step();  // past spin-up
    return w;
  };
  std::vector<std::unique_ptr<sim::PhysicsWorld>> worlds, parallel;
  for (int n : ns) {
    worlds.push_back(make(n, speedup > 0 ? 1 : threads));
    if (speedup > 0) parallel.push_back(make(n, speedup));
  }
  constexpr double kRobotStepsPerBlock = 20000;  // about 0.2 s of work per world and round
  std::vector<std::vector<double>> cpu(ns.size()), wall(ns.size()), wall_par(ns.size());
  for (int r = 0; r < rounds; ++r) {
    for (std::size_t i = 0; i < ns.size(); ++i) {
      const int steps = std::max(20, static_cast<int>(kRobotStepsPerBlock / ns[i]));
      const double c0 = CpuSeconds();
      const auto t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < steps; ++k) worlds[i]->Step();
      const double dw = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double dc = CpuSeconds() - c0;
      cpu[i].push_back(dc / (steps * ns[i]) * 1e6);
      wall[i].push_back(dw / (steps * ns[i]) * 1e6);
      if (speedup > 0) {
        const auto p0 = std::chrono::steady_clock::now();
        for (int k = 0; k < steps; ++k) parallel[i]->Step();
        wall_par[i].push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - p0).count() / (steps * ns[i]) * 1e6);
      }
    }
  }
  if (speedup > 0) {
    std::printf("speedup: 1 thread vs %d threads, same run (median wall us per robot-step)\n%8s %8s %12s %12s %10s %10s\n",
                speedup, "N", "shards", "1_thread", "T_threads", "speedup", "same_state");
    for (std::size_t i = 0; i < ns.size(); ++i) {
      bool same = true;
      for (int r = 0; r < ns[i]; ++r) {
        const auto &a = worlds[i]->State(r).pose, &b = parallel[i]->State(r).pose;
        same = same && a.x == b.x && a.y == b.y && a.yaw == b.yaw;
      }
      std::printf("%8d %8d %12.2f %12.2f %10.3f %10s\n", ns[i], worlds[i]->ShardCount(), Median(wall[i]), Median(wall_par[i]),
                  Median(wall[i]) / Median(wall_par[i]), same ? "yes" : "NO");
    }
  }
  std::printf("threads=%d rounds=%d\n%8s %14s %14s %12s %12s\n", threads, rounds, "N", "cpu_us/rstep", "wall_us/rstep",
              "cpu_ratio", "wall_ratio");
  for (std::size_t i = 0; i < ns.size(); ++i)
    std::printf("%8d %14.2f %14.2f %12.3f %12.3f\n", ns[i], Median(cpu[i]), Median(wall[i]), Median(cpu[i]) / Median(cpu[0]),
                Median(wall[i]) / Median(wall[0]));
  return 0;
}
