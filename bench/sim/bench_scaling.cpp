// Cost per robot-step against N (not a test). N robots on a grid 3 m apart, each on its own 1 m circle at
// 1.5 m/s, past spin-up; formsim's full PhysicsWorld::Step. All worlds live at once and are measured in
// interleaved rounds so that the load of a shared machine hits every N alike; prints the median over the
// rounds of CPU time (whole process) and wall time per robot-step, and each N's ratio to the first N.
// With --speedup T, every N also gets a world stepped on T threads, interleaved with the 1-thread one (which
// of the two goes first alternates from round to round): the wall-time speedup of each round's adjacent pair
// of blocks, its median and range over the rounds (robust to a shared machine's drift between rounds), and a
// check that both worlds end in the same state. With --speedup 2 each round also steps two independent
// 1-thread worlds at once, one per std::thread (nothing shared, no TBB): `ceiling`, what two cores of this
// machine give this workload (shared caches, memory, the host), the bound for the 2-thread speedup.
// --capacity C sets PhysicsSettings::shard_capacity.
//   ./build/bench/sim/bench_scaling [--threads T] [--speedup T] [--rounds R] [--capacity C] N...
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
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
  int threads = 1, rounds = 5, speedup = 0, capacity = 0;
  std::vector<int> ns;
  const char* usage = "bench_scaling [--threads T] [--speedup T] [--rounds R] [--capacity C] N...";
  for (int a = 1; a < argc; ++a) {
    const bool value = a + 1 < argc;
    if (!std::strcmp(argv[a], "--threads") && value) threads = bench::IntArg("--threads", argv[++a], 0, 1024, usage);
    else if (!std::strcmp(argv[a], "--rounds") && value) rounds = bench::IntArg("--rounds", argv[++a], 1, 1000, usage);
    else if (!std::strcmp(argv[a], "--speedup") && value) speedup = bench::IntArg("--speedup", argv[++a], 2, 1024, usage);
    else if (!std::strcmp(argv[a], "--capacity") && value) capacity = bench::IntArg("--capacity", argv[++a], 1, 100000, usage);
    else ns.push_back(bench::IntArg("N (robots)", argv[a], 1, 100000, usage));
  }
  if (ns.empty()) ns = {10, 100, 300, 1000};
  const sim::RobotModel model = sim::LoadRobotModel(std::string(FORMSIM_SOURCE_DIR) + "/models/formsim_diffbot.urdf");
  const auto targets = sim::TwistToWheelTargets(model.drive, {1.5, 1.5});
  auto make = [&](int n, int t) {
    sim::PhysicsSettings ps;
    ps.threads = t;
    if (capacity > 0) ps.shard_capacity = capacity;
    auto w = std::make_unique<sim::PhysicsWorld>(ps, sim::GroundSettings{});
    const int side = static_cast<int>(std::ceil(std::sqrt(n)));
    for (int i = 0; i < n; ++i) w->SetWheelCommands(w->AddRobot(model, {3.0 * (i % side), 3.0 * (i / side), 0.0}, {}), targets.speeds);
    for (int k = 0; k < 240; ++k) w->Step();  // past spin-up
    return w;
  };
  std::vector<std::unique_ptr<sim::PhysicsWorld>> worlds, parallel, twin_a, twin_b;
  const bool ceiling = speedup == 2;
  for (int n : ns) {
    worlds.push_back(make(n, speedup > 0 ? 1 : threads));
    if (speedup > 0) parallel.push_back(make(n, speedup));
    if (ceiling) {
      twin_a.push_back(make(n, 1));
      twin_b.push_back(make(n, 1));
    }
  }
  constexpr double kRobotStepsPerBlock = 20000;  // about 0.2 s of work per world and round
  std::vector<std::vector<double>> cpu(ns.size()), wall(ns.size()), wall_par(ns.size()), wall_pair(ns.size());
  for (int r = 0; r < rounds; ++r) {
    for (std::size_t i = 0; i < ns.size(); ++i) {
      const int steps = std::max(20, static_cast<int>(kRobotStepsPerBlock / ns[i]));
      // Runs f() and returns its wall time [us] per robot-step of one world.
      auto wall_us = [&](const auto& f) {
        const auto t0 = std::chrono::steady_clock::now();
        f();
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / (steps * ns[i]) * 1e6;
      };
      auto serial_block = [&] {
        const double c0 = CpuSeconds();
        wall[i].push_back(wall_us([&] { for (int k = 0; k < steps; ++k) worlds[i]->Step(); }));
        cpu[i].push_back((CpuSeconds() - c0) / (steps * ns[i]) * 1e6);
      };
      auto parallel_block = [&] {
        wall_par[i].push_back(wall_us([&] { for (int k = 0; k < steps; ++k) parallel[i]->Step(); }));
      };
      auto pair_block = [&] {  // two more 1-thread worlds at once: wall time per robot-step of one of them
        wall_pair[i].push_back(wall_us([&] {
          std::thread other([&] {
            for (int k = 0; k < steps; ++k) twin_b[i]->Step();
          });
          for (int k = 0; k < steps; ++k) twin_a[i]->Step();
          other.join();
        }));
      };
      if (speedup > 0 && r % 2 == 1) {
        if (ceiling) pair_block();
        parallel_block();
        serial_block();
      } else {
        serial_block();
        if (speedup > 0) parallel_block();
        if (ceiling) pair_block();
      }
    }
  }
  if (speedup > 0) {
    std::printf("speedup: 1 thread vs %d threads, same run (median wall us per robot-step; speedup: median of the rounds' "
                "pairs, and their range; ceiling: two 1-thread worlds at once, 2 x 1_thread / their time)\n"
                "%8s %8s %12s %12s %10s %16s %10s %16s %10s\n",
                speedup, "N", "shards", "1_thread", "T_threads", "speedup", "range", "ceiling", "range", "same_state");
    for (std::size_t i = 0; i < ns.size(); ++i) {
      bool same = true;
      for (int r = 0; r < ns[i]; ++r) {
        const auto &a = worlds[i]->State(r).pose, &b = parallel[i]->State(r).pose;
        same = same && a.x == b.x && a.y == b.y && a.yaw == b.yaw;
      }
      std::vector<double> pairs;
      for (std::size_t r = 0; r < wall[i].size(); ++r) pairs.push_back(wall[i][r] / wall_par[i][r]);
      const auto [lo, hi] = std::minmax_element(pairs.begin(), pairs.end());
      std::vector<double> ceil_pairs;
      for (std::size_t r = 0; r < wall_pair[i].size(); ++r) ceil_pairs.push_back(2.0 * wall[i][r] / wall_pair[i][r]);
      char ceil_text[64] = "-", ceil_range[64] = "-";
      if (!ceil_pairs.empty()) {
        const auto [clo, chi] = std::minmax_element(ceil_pairs.begin(), ceil_pairs.end());
        std::snprintf(ceil_text, sizeof ceil_text, "%.3f", Median(ceil_pairs));
        std::snprintf(ceil_range, sizeof ceil_range, "%.3f - %.3f", *clo, *chi);
      }
      std::printf("%8d %8d %12.2f %12.2f %10.3f %7.3f - %6.3f %10s %16s %10s\n", ns[i], worlds[i]->ShardCount(), Median(wall[i]),
                  Median(wall_par[i]), Median(pairs), *lo, *hi, ceil_text, ceil_range, same ? "yes" : "NO");
    }
  }
  std::printf("threads=%d rounds=%d\n%8s %14s %14s %12s %12s\n", threads, rounds, "N", "cpu_us/rstep", "wall_us/rstep",
              "cpu_ratio", "wall_ratio");
  for (std::size_t i = 0; i < ns.size(); ++i)
    std::printf("%8d %14.2f %14.2f %12.3f %12.3f\n", ns[i], Median(cpu[i]), Median(wall[i]), Median(cpu[i]) / Median(cpu[0]),
                Median(wall[i]) / Median(wall[0]));
  return 0;
}
