// Set-up cost of a large world (not a test): N standing robots on a grid 3 m apart are added to one
// PhysicsWorld; prints the wall time of the set-up, of the first step and the process's peak RSS. One N per
// process so that the peak RSS is this N's.
//   ./build/bench/sim/bench_setup 1000
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "formsim/sim/diff_drive.hpp"
#include "formsim/sim/physics_world.hpp"
#include "formsim/sim/urdf_loader.hpp"
#include "bench_timing.hpp"

int main(int argc, char** argv) {
  using namespace formsim;
  using Clock = std::chrono::steady_clock;
  const char* usage = "bench_setup N [threads]";
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: %s\n", usage);
    return 2;
  }
  const int n = bench::IntArg("N (robots)", argv[1], 1, 1000000, usage);
  sim::PhysicsSettings ps;
  if (argc > 2) ps.threads = bench::IntArg("threads", argv[2], 0, 1024, usage);
  const sim::RobotModel model = sim::LoadRobotModel(std::string(FORMSIM_SOURCE_DIR) + "/models/formsim_diffbot.urdf");
  const auto t0 = Clock::now();
  sim::PhysicsWorld w(ps, sim::GroundSettings{});
  const int side = static_cast<int>(std::ceil(std::sqrt(n)));
  for (int i = 0; i < n; ++i) w.AddRobot(model, {3.0 * (i % side), 3.0 * (i / side), 0.0}, {});
  const auto t1 = Clock::now();
  w.Step();
  const auto t2 = Clock::now();
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  std::printf("N=%d setup_s=%.3f first_step_s=%.3f peak_rss_MB=%.1f\n", n, std::chrono::duration<double>(t1 - t0).count(),
              std::chrono::duration<double>(t2 - t1).count(), static_cast<double>(ru.ru_maxrss) / 1024.0);
  return 0;
}
