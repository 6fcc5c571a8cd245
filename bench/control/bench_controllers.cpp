// Cost per control step of every shipped controller (issue 9), for chains of N robots: nash_dmpc (P/M = 3/1,
// the paper's), centralized_mpc (the same cost, one joint sparse solve), consensus, leader_follower and the
// example plug-in (examples/controllers/proportional_follower.cpp compiled in; through a plug-in the same
// virtual calls run), and a null controller (the floor: beliefs and exchange only). Each iteration is one control step driven as formsim's in-process exchange does it:
// every robot's Begin (round 0), rounds r = 1, 2, ... (each robot hears its neighbours' messages of round
// r - 1) until every robot is converged or MaxRounds, then every Decide. The robots' beliefs move along
// their circles by omega_r T per step with small deterministic errors, so warm starts see a new state every
// step (making the beliefs is in the timing, the same for every controller: N sin/cos pairs).
// Counter: us_per_robot (time per step / N), rounds (exchange rounds of the last step).
#include <benchmark/benchmark.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

#include "formsim/control/centralized.hpp"
#include "formsim/control/consensus_robot.hpp"
#include "formsim/control/leader_follower_robot.hpp"
#include "formsim/control/nash_robot.hpp"
#include "formsim/control/plugin_api.hpp"

extern "C" formsim::control::RobotController* formsim_create_controller(const formsim::control::RobotTask* task,
                                                                       const formsim::control::PluginParams* params,
                                                                       char* error, std::size_t error_size);

namespace {
using namespace formsim::control;
using formsim::Pose2;

constexpr double kOmegaR = 1.5, kPeriod = 0.15, kSep = std::numbers::pi / 6.0;
double Radius(int i) { return i % 2 == 0 ? 1.0 : 2.0; }  // alternating 1 m / 2 m circles, base R = 1 m
double Phase(int i) { return -i * kSep; }                 // the formation's polar angles on the base path

// The concentric circle of radius Radius(i) about the 1 m base circle.
formsim::path::ParallelPath CirclePath(int i) {
  static const auto base = std::make_shared<const formsim::path::Path>(formsim::path::Path::Circle({0, 0}, 1.0));
  return formsim::path::ParallelPath::Concentric(base, Radius(i));
}

std::vector<RobotTask> ChainTasks(int N) {
  std::vector<RobotTask> tasks(static_cast<std::size_t>(N));
  for (int i = 0; i < N; ++i) {
    RobotTask& t = tasks[static_cast<std::size_t>(i)];
    t.id = i;
    t.team_size = N;
    t.path = CirclePath(i);
    t.reference.speed = kOmegaR * 1.0;
    t.reference.yaw_rate = kOmegaR;
    t.period = kPeriod;
    t.drive = {0.05, 0.3, 100.0, 0.0};
    t.initial_belief = {Radius(i) * std::cos(Phase(i)), Radius(i) * std::sin(Phase(i)), Phase(i) + std::numbers::pi / 2};
  }
  for (int i = 0; i + 1 < N; ++i) {  // s^R = pi/6 on every chain edge, w = 100 (the paper's)
    tasks[static_cast<std::size_t>(i)].edges.push_back({i + 1, kSep, 100.0, CirclePath(i + 1)});
    tasks[static_cast<std::size_t>(i + 1)].edges.push_back({i, -kSep, 100.0, CirclePath(i)});
  }
  return tasks;
}

std::shared_ptr<DmpcProblem> ChainProblem(int N) {
  DmpcParams p;
  p.N = N;
  p.P = 3;
  p.M = 1;
  for (int i = 0; i < N; ++i) p.radii.push_back(Radius(i));
  p.omega_r = kOmegaR;
  p.T = kPeriod;
  p.Q.assign(static_cast<std::size_t>(N), 100.0 * Eigen::Matrix3d::Identity());
  p.S.assign(static_cast<std::size_t>(N), Eigen::Matrix2d::Identity());
  p.couplings = ChainCouplings(N, 100.0, kSep);
  p.eps = 1e-6;
  p.max_iter = 1000;
  return std::make_shared<DmpcProblem>(p);
}

// Beliefs of control step k: on the circles, advanced by omega_r T k, with errors of a few cm / cdeg.
void Beliefs(int N, long long k, std::vector<ControlInput>& in) {
  for (int i = 0; i < N; ++i) {
    const double e = 0.02 * std::sin(0.7 * static_cast<double>(k) + i), phi = Phase(i) + kOmegaR * kPeriod * static_cast<double>(k) + e;
    const double r = Radius(i) + e;
    ControlInput& c = in[static_cast<std::size_t>(i)];
    c.t = kPeriod * static_cast<double>(k);
    c.step = k;
    c.belief = {r * std::cos(phi), r * std::sin(phi), phi + std::numbers::pi / 2 + e};
  }
}

// One control step of a team of robot controllers over an in-process exchange (every message heard at once).
class Team {
 public:
  Team(std::vector<std::unique_ptr<RobotController>> team, const std::vector<RobotTask>& tasks)
      : team_(std::move(team)), tasks_(tasks), msg_(team_.size()), next_(team_.size()), heard_(team_.size()) {
    for (std::size_t i = 0; i < team_.size(); ++i) heard_[i].resize(tasks_[i].edges.size());
  }
  int Step(const std::vector<ControlInput>& in, std::vector<Command>& out) {
    const std::size_t n = team_.size();
    int max_rounds = 1;
    for (std::size_t i = 0; i < n; ++i) {
      team_[i]->Begin(in[i], msg_[i]);
      max_rounds = std::max(max_rounds, team_[i]->MaxRounds());
    }
    int r = 1;
    for (; r <= max_rounds; ++r) {
      bool all = true;
      for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t k = 0; k < heard_[i].size(); ++k) {
          const formsim::RobotId j = tasks_[i].edges[k].j;
          heard_[i][k] = {j, true, true, in[i].step, r - 1, &msg_[static_cast<std::size_t>(j)]};
        }
        next_[i] = msg_[i];
        const RoundOutput o = team_[i]->Round(r, heard_[i], next_[i]);
        all = all && o.converged;
      }
      msg_.swap(next_);
      if (all) break;
    }
    for (std::size_t i = 0; i < n; ++i) out[i] = team_[i]->Decide();
    return std::min(r, max_rounds);
  }

 private:
  std::vector<std::unique_ptr<RobotController>> team_;
  std::vector<RobotTask> tasks_;
  std::vector<Message> msg_, next_;
  std::vector<std::vector<Heard>> heard_;
};

enum Kind { kNash, kCentralized, kConsensus, kLeaderFollower, kPlugin, kNull };

// The floor every robot controller's figure includes: a controller that does nothing (one round, sends its
// round-0 message, commands zero), so the beliefs and the exchange alone.
class NullController final : public RobotController {
 public:
  bool Begin(const ControlInput& in, Message& out) override {
    out.scalar = in.belief.x;
    return true;
  }
  RoundOutput Round(int, std::span<const Heard>, Message&) override { return {true, 0.0, false}; }
  Command Decide() override { return {}; }
};

void BM_Controller(benchmark::State& st) {
  const auto kind = static_cast<Kind>(st.range(0));
  const int N = static_cast<int>(st.range(1));
  const std::vector<RobotTask> tasks = ChainTasks(N);
  std::vector<ControlInput> in(static_cast<std::size_t>(N));
  std::vector<Command> out(static_cast<std::size_t>(N));
  std::unique_ptr<Team> team;
  std::unique_ptr<CentralizedMpcController> central;
  if (kind == kNash || kind == kCentralized) {
    auto pb = ChainProblem(N);
    if (kind == kNash) team = std::make_unique<Team>(MakeNashTeam(pb, tasks), tasks);
    else central = std::make_unique<CentralizedMpcController>(pb, tasks);
  } else {
    std::vector<std::unique_ptr<RobotController>> v;
    std::vector<RobotTask> used = tasks;
    if (kind == kLeaderFollower && !LeaderStarTasks(tasks, 0, used).empty()) st.SkipWithError("leader star");
    PluginParams params;
    char err[256];
    for (const RobotTask& t : used) {
      if (kind == kConsensus) v.push_back(std::make_unique<ConsensusRobotController>(ConsensusParams{}, t));
      else if (kind == kLeaderFollower) v.push_back(std::make_unique<LeaderFollowerRobotController>(LeaderFollowerParams{}, t));
      else if (kind == kPlugin) v.emplace_back(formsim_create_controller(&t, &params, err, sizeof err));
      else v.push_back(std::make_unique<NullController>());
    }
    team = std::make_unique<Team>(std::move(v), used);
  }
  long long k = 0;
  int rounds = 1;
  for (auto _ : st) {
    Beliefs(N, k++, in);
    if (central) central->Step(in, out);
    else rounds = team->Step(in, out);
    benchmark::DoNotOptimize(out.data());
  }
  st.counters["rounds"] = rounds;
  st.counters["us_per_robot"] = benchmark::Counter(N * 1e-6, benchmark::Counter::kIsIterationInvariantRate |
                                                                 benchmark::Counter::kInvert);
}

void ControllerArgs(benchmark::internal::Benchmark* b) {
  for (int n : {3, 100, 1000})
    for (int kind : {kNash, kCentralized, kConsensus, kLeaderFollower, kPlugin, kNull}) b->Args({kind, n});
  b->ArgNames({"controller", "N"})->Unit(benchmark::kMicrosecond);
}
BENCHMARK(BM_Controller)->Apply(ControllerArgs);

}  // namespace

int main(int argc, char** argv) {
  spdlog::set_level(spdlog::level::warn);  // the rho line per setup is not a benchmark figure
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
