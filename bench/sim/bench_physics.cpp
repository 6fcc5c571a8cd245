// Physics benchmarks (not tests): steps per second for N robots, formsim's loop against bare Bullet
// stepping of the same bodies in the same process, and the accuracy/speed trade-off behind the defaults.
//   ./build/bench/sim/bench_physics --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "formsim/runner/runner.hpp"
#include "formsim/sim/diff_drive.hpp"
#include "formsim/sim/physics_world.hpp"
#include "formsim/sim/urdf_loader.hpp"

namespace {

using namespace formsim;
namespace fs = std::filesystem;

const sim::RobotModel& Model() {
  static const sim::RobotModel m = sim::LoadRobotModel(std::string(FORMSIM_SOURCE_DIR) + "/models/formsim_diffbot.urdf");
  return m;
}

// N robots on a grid 3 m apart (no robot-robot contact), each driving its own 1 m circle at 1.5 m/s.
std::unique_ptr<sim::PhysicsWorld> MakeWorld(int n, const sim::PhysicsSettings& ps) {
  auto w = std::make_unique<sim::PhysicsWorld>(ps, sim::GroundSettings{});
  const int side = static_cast<int>(std::ceil(std::sqrt(n)));
  const auto targets = sim::TwistToWheelTargets(Model().drive, {1.5, 1.5});
  for (int i = 0; i < n; ++i) {
    const int id = w->AddRobot(Model(), {3.0 * (i % side), 3.0 * (i / side), 0.0}, {});
    w->SetWheelCommands(id, targets.speeds);
  }
  for (int k = 0; k < 240; ++k) w->Step();  // past spin-up
  return w;
}

void BM_BareBullet(benchmark::State& state) {
  auto w = MakeWorld(static_cast<int>(state.range(0)), {});
  for (auto _ : state) w->StepEngineOnly();
  state.counters["robot_steps/s"] = benchmark::Counter(static_cast<double>(state.iterations() * state.range(0)), benchmark::Counter::kIsRate);
}

void BM_FormsimStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  auto w = MakeWorld(n, {});
  for (auto _ : state) {
    for (int i = 0; i < n; ++i) w->SetWheelCommands(i, sim::TwistToWheelTargets(Model().drive, {1.5, 1.5}).speeds);
    w->Step();
  }
  state.counters["robot_steps/s"] = benchmark::Counter(static_cast<double>(state.iterations() * n), benchmark::Counter::kIsRate);
}

BENCHMARK(BM_BareBullet)->Arg(1)->Arg(3)->Arg(30)->Arg(100)->Arg(300)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FormsimStep)->Arg(1)->Arg(3)->Arg(30)->Arg(100)->Arg(300)->Unit(benchmark::kMicrosecond);

// formsim's step (motor lag, joint damping, state read-out, wheel kinematics) against bare Bullet stepping
// of an identical world, interleaved in blocks of 50 steps so that the load of this shared machine hits both
// alike. Reports the overhead ratio formsim / bare.
void BM_OverheadPaired(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  auto bare = MakeWorld(n, {});
  auto full = MakeWorld(n, {});
  constexpr int kBlock = 50;
  double t_bare = 0, t_full = 0;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < kBlock; ++k) bare->StepEngineOnly();
    auto t1 = std::chrono::steady_clock::now();
    for (int k = 0; k < kBlock; ++k) {
      for (int i = 0; i < n; ++i) full->SetWheelCommands(i, sim::TwistToWheelTargets(Model().drive, {1.5, 1.5}).speeds);
      full->Step();
    }
    auto t2 = std::chrono::steady_clock::now();
    t_bare += std::chrono::duration<double>(t1 - t0).count();
    t_full += std::chrono::duration<double>(t2 - t1).count();
  }
  state.counters["overhead_ratio"] = t_full / t_bare;
  state.counters["bare_us/robot-step"] = t_bare / (static_cast<double>(state.iterations()) * kBlock * n) * 1e6;
  state.counters["formsim_us/robot-step"] = t_full / (static_cast<double>(state.iterations()) * kBlock * n) * 1e6;
}
BENCHMARK(BM_OverheadPaired)->Arg(1)->Arg(3)->Arg(30)->Arg(100)->Arg(300)->Unit(benchmark::kMillisecond);

// The whole runner loop (script, kinematics, physics, trace at 60 Hz) on a generated N-robot world.
void BM_RunnerLoop(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const fs::path dir = fs::temp_directory_path() / ("formsim_bench_" + std::to_string(n));
  fs::create_directories(dir);
  const fs::path world = dir / "world.yaml";
  {
    std::ofstream f(world);
    f << "duration: 5.0\nrobots:\n";
    const int side = static_cast<int>(std::ceil(std::sqrt(n)));
    for (int i = 0; i < n; ++i)
      f << "  - {name: r" << i << ", urdf: " << FORMSIM_SOURCE_DIR << "/models/formsim_diffbot.urdf, start: {x: "
        << 3.0 * (i % side) << ", y: " << 3.0 * (i / side)
        << "}, command: {type: twist, segments: [{until: 5.0, v: 1.5, omega: 1.5}]}}\n";
  }
  const runner::PreparedWorld pw = runner::Prepare(world.string());
  double steps = 0, wall = 0;
  for (auto _ : state) {
    const runner::RunResult r = runner::Run(pw, {(dir / "out").string()});
    steps += static_cast<double>(r.summary.steps);
    wall += r.summary.timing.wall_time;
    state.SetIterationTime(r.summary.timing.wall_time);
  }
  state.counters["real_time_factor"] = steps * pw.scenario.physics.dt / wall;
  state.counters["us/robot-step"] = wall / (steps * n) * 1e6;
}
BENCHMARK(BM_RunnerLoop)->Arg(1)->Arg(3)->Arg(30)->Arg(100)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3);

// Accuracy against speed: radius error of the 2 m circle at 3 m/s (one 12 s drive per iteration) for
// engine settings around the defaults. Args: physics rate [Hz], solver (0 = MLCP Dantzig, k > 0 = PGS with
// k iterations).
void BM_CircleAccuracy(benchmark::State& state) {
  sim::PhysicsSettings ps;
  ps.dt = 1.0 / static_cast<double>(state.range(0));
  ps.solver = state.range(1) == 0 ? sim::SolverKind::kMlcpDantzig : sim::SolverKind::kPgs;
  if (state.range(1) > 0) ps.solver_iterations = static_cast<int>(state.range(1));
  const long long n = std::llround(12.0 / ps.dt);
  double radius = 0;
  for (auto _ : state) {
    sim::PhysicsWorld w(ps, {});
    w.AddRobot(Model(), {0, -2, 0}, {});
    w.SetWheelCommands(0, sim::TwistToWheelTargets(Model().drive, {3.0, 1.5}).speeds);
    std::vector<Eigen::Vector2d> pts;
    for (long long k = 0; k < n; ++k) {
      w.Step();
      if (k * ps.dt >= 4.0) pts.emplace_back(w.State(0).pose.x, w.State(0).pose.y);
    }
    Eigen::MatrixXd a(pts.size(), 3);
    Eigen::VectorXd b(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) {
      a.row(i) << pts[i].x(), pts[i].y(), 1.0;
      b(i) = -pts[i].squaredNorm();
    }
    const Eigen::Vector3d c = a.colPivHouseholderQr().solve(b);
    radius = std::sqrt(0.25 * (c(0) * c(0) + c(1) * c(1)) - c(2));
  }
  state.counters["radius_err_%"] = 100.0 * (radius - 2.0) / 2.0;
  state.counters["robot_steps/s"] = benchmark::Counter(static_cast<double>(state.iterations() * n), benchmark::Counter::kIsRate);
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(static_cast<double>(state.iterations()) * 12.0, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_CircleAccuracy)
    ->Args({240, 0})->Args({120, 0})->Args({480, 0})->Args({1000, 0})
    ->Args({240, 10})->Args({240, 50})->Args({1000, 10})
    ->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
