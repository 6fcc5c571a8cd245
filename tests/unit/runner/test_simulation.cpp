// The step-wise Simulation: stepping by hand equals Run(), what a user reads between steps, the caller's
// controllers through the factory, the exchange against the in-process Nash solver, the centralized baseline.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>

#include "formsim/control/controller.hpp"
#include "formsim/control/error_state.hpp"
#include "formsim/control/nash_robot.hpp"
#include "formsim/core/atomic_file.hpp"
#include "formsim/runner/exchange.hpp"
#include "formsim/runner/run_writer.hpp"
#include "formsim/runner/runner.hpp"
#include "formsim_test/scratch_dir.hpp"

namespace formsim::runner {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
const fs::path kWorlds = fs::path(FORMSIM_SOURCE_DIR) / "worlds";

using TestDir = test_support::ScratchDir;

std::string Trace(const fs::path& dir) { return ReadFile((dir / "trace.csv").string()); }

TEST(Simulation, SteppingByHandWritesTheSameRunAsRun) {
  const PreparedWorld w = Prepare((kWorlds / "paper_three_robots.yaml").string());
  TestDir tmp;
  runner::Run(w, {tmp / "run"});
  {
    Simulation sim(w);
    RunWriter writer(sim, tmp / "hand");
    sim.AddObserver(&writer);
    sim.StepUntil(10.0);
    while (!sim.Done()) sim.Step();
    sim.Finish();
    writer.WriteSummary(sim, "complete", {}, {});
  }
  const std::string a = Trace(tmp / "run"), b = Trace(tmp / "hand");
  ASSERT_GT(a.size(), 100000u);
  EXPECT_TRUE(a == b) << "stepping by hand changed the trace";
  EXPECT_EQ(ReadFile((fs::path(tmp / "run") / "formation.csv").string()), ReadFile((fs::path(tmp / "hand") / "formation.csv").string()));
}

// Between steps the state is the tick's: its time, the truth at that tick, and beliefs close to it.
// The paper world's EKF is within 0.30 m of the truth during start-up and within a few mm once settled
// (docs/estimation.md); 5 cm at 10 s leaves a wide margin.
constexpr double kSettledBeliefErrorM = 0.05;

TEST(Simulation, StateBetweenStepsIsTheCurrentTick) {
  const PreparedWorld w = Prepare((kWorlds / "paper_three_robots.yaml").string());
  Simulation sim(w);
  EXPECT_EQ(sim.tick(), 0);
  EXPECT_FALSE(sim.Done());
  sim.StepUntil(10.0);
  EXPECT_EQ(sim.tick(), 2400);  // dt = 1/240 s
  EXPECT_DOUBLE_EQ(sim.time(), 2400 * w.scenario.physics.dt);
  ASSERT_EQ(sim.state().robots.size(), 3u);
  for (const RobotSimState& r : sim.state().robots) {
    EXPECT_LT(std::hypot(r.belief.x - r.truth.pose.x, r.belief.y - r.truth.pose.y), kSettledBeliefErrorM);
    EXPECT_GT(r.covariance(0, 0), 0.0);  // the EKF's, not a placeholder
    EXPECT_GT(r.truth.twist.v, 1.0);     // moving along the circles (v_r = 1.5 / 3 m/s)
  }
  EXPECT_EQ(sim.state().control.steps, 67);  // control ticks 0, 36, ..., 2376 (T = 36 physics steps)
  EXPECT_GE(sim.state().control.last.rounds, 1);
  EXPECT_TRUE(sim.state().control.last.converged);
  ASSERT_EQ(sim.state().edge_error.size(), 2u);
  EXPECT_LT(std::abs(sim.state().edge_error[0]), 0.5);
}

TEST(Simulation, CallerControllersThroughTheFactoryRunLikeTheWorldsOwn) {
  const PreparedWorld w = Prepare((kWorlds / "paper_three_robots.yaml").string());
  TestDir tmp;
  runner::Run(w, {tmp / "world"});
  auto problem = std::make_shared<control::DmpcProblem>(ControllerParams(w.scenario));
  int made = 0;
  {
    Simulation sim(w, [&](const control::RobotTask& t) {
      ++made;
      return std::make_unique<control::NashRobotController>(problem, t);
    }, "my_nash");
    RunWriter writer(sim, tmp / "factory");
    sim.AddObserver(&writer);
    sim.Run();
    writer.WriteSummary(sim, "complete", {}, {});
    EXPECT_EQ(sim.controller_type(), "my_nash");
  }
  EXPECT_EQ(made, 3);
  EXPECT_TRUE(Trace(tmp / "world") == Trace(tmp / "factory"));
  const Json s = Json::parse(ReadFile((fs::path(tmp / "factory") / "summary.json").string()));
  EXPECT_EQ(s["controller"]["type"], "my_nash");
}

TEST(Simulation, CallerControllersNeedAControllerSection) {
  const PreparedWorld w = Prepare((kWorlds / "scripted_drive.yaml").string());
  auto make = [](const control::RobotTask&) -> std::unique_ptr<control::RobotController> { return nullptr; };
  EXPECT_THROW(Simulation(w, make), InputError);
}

// The in-process exchange over NashRobotControllers is Algorithm 1 as the team-level NashSolver runs it:
// the same rounds and the same commands, bit for bit, over several steps of fixed beliefs.
TEST(Exchange, InProcessRoundsEqualTheTeamNashSolver) {
  const PreparedWorld w = Prepare((kWorlds / "paper_three_robots.yaml").string());
  const scenario::Scenario& sc = w.scenario;
  std::vector<Pose2> beliefs;
  for (const auto& r : sc.robots) beliefs.push_back(r.start);
  control::ControllerConfig cfg;
  cfg.params = ControllerParams(sc);
  control::DmpcController team(cfg, beliefs);
  auto problem = std::make_shared<control::DmpcProblem>(cfg.params);
  const auto tasks = RobotTasks(w, beliefs);
  const auto robots = control::MakeNashTeam(problem, tasks);
  Exchange ex(robots, tasks, 36, std::nullopt);
  std::vector<control::ControlInput> in(3);
  std::vector<control::Command> cmd(3);
  std::vector<Twist2> want(3);
  for (int step = 0; step < 5; ++step) {
    for (std::size_t i = 0; i < 3; ++i) {
      beliefs[i].x += 0.05 * step;  // a different error state every step
      in[i] = {0.15 * step, step, beliefs[i], Eigen::Matrix3d::Identity()};
    }
    const control::NashResult r = team.Step(beliefs, 0.15 * step, want);
    ASSERT_TRUE(ex.Advance(36 * step, in, beliefs, cmd));
    EXPECT_EQ(ex.last().rounds, r.iterations);
    EXPECT_EQ(ex.last().last_change, r.last_change);
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(cmd[i].twist.v, want[i].v) << "step " << step << " robot " << i;
      EXPECT_EQ(cmd[i].twist.omega, want[i].omega);
    }
    EXPECT_FALSE(ex.Advance(36 * step + 1, in, beliefs, cmd));  // nothing between control ticks
  }
}

// A Nash robot given a neighbour's message from an earlier control step (lost radio messages, a silent
// neighbour) plans as if it had heard that plan carried forward - the neighbour's progress advanced with the
// reference over the message's age, its inputs shifted - and past the prediction horizon as if it had heard
// nothing (docs/controller.md, "Messages that arrive late or not at all").
TEST(NashRobot, AnOlderMessageIsCarriedForwardThenLeftUncoupled) {
  const PreparedWorld w = Prepare((kWorlds / "paper_three_robots.yaml").string());
  std::vector<Pose2> beliefs;
  for (const auto& r : w.scenario.robots) beliefs.push_back(r.start);
  control::ControllerConfig cfg;
  cfg.params = ControllerParams(w.scenario);
  const auto tasks = RobotTasks(w, beliefs);
  ASSERT_EQ(tasks[0].edges.size(), 1u);  // r1's neighbour is r2
  const int P = cfg.params.P;
  const std::int64_t step = 10;
  const double T = tasks[0].period, t = static_cast<double>(step) * T;
  // What r1 plans in round 0 of `step` when it hears `h`.
  auto plan_after = [&](const control::Heard& h) {
    auto problem = std::make_shared<control::DmpcProblem>(cfg.params);
    auto team = control::MakeNashTeam(problem, tasks);
    control::Message out;
    EXPECT_TRUE(team[0]->Begin({t, step, beliefs[0], Eigen::Matrix3d::Identity()}, out));
    const std::vector<control::Heard> heard{h};
    team[0]->Round(0, heard, out);
    return std::vector<double>(out.values.begin(), out.values.begin() + out.size);
  };
  control::Message old;  // r2's message of two steps ago: its progress then and a non-zero plan
  old.scalar = 0.5;
  old.size = 2 * cfg.params.M;
  for (int k = 0; k < old.size; ++k) old.values[static_cast<std::size_t>(k)] = 0.01 * (k + 1);
  const std::int64_t age = 2;
  ASSERT_LE(age, P);
  control::Message carried = old;  // the same plan as r2 would have carried it out until now
  const double sent = t - static_cast<double>(age) * T;
  carried.scalar = old.scalar + (control::TrajectoryProgress(tasks[0].reference, 0.0, t) -
                                 control::TrajectoryProgress(tasks[0].reference, 0.0, sent));
  for (int k = 0; k < carried.size; ++k)
    carried.values[static_cast<std::size_t>(k)] = k + 2 * age < carried.size ? old.values[static_cast<std::size_t>(k + 2 * age)] : 0.0;
  ASSERT_NE(carried.scalar, old.scalar);

  const auto aged = plan_after({1, true, false, step - age, 0, &old});
  EXPECT_EQ(aged, plan_after({1, true, true, step, 0, &carried}));
  EXPECT_NE(aged, plan_after({1, true, true, step, 0, &old}));  // the old message taken as current differs
  // Older than the prediction horizon: as if nothing had been heard from r2.
  EXPECT_EQ(plan_after({1, true, false, step - P - 1, 0, &old}), plan_after({1, false, false, -1, 0, nullptr}));
  EXPECT_NE(plan_after({1, true, false, step - P, 0, &old}), plan_after({1, false, false, -1, 0, nullptr}));
}

// The centralized MPC on the paper's world in Bullet with EKFs: measured formation RMS over the last 10 s
// 1.75 / 1.68 mm and settling at 15.8 / 11.1 s; bounds x3 and +10 s.
constexpr double kCentralRmsMaxM = 0.006;
constexpr double kCentralSettleMaxS = 26.0;

TEST(CentralizedMpc, ConvergesOnThePaperWorldAndIsLabelledCentralized) {
  TestDir tmp;
  runner::Run(Prepare((kWorlds / "paper_centralized_mpc.yaml").string()), {tmp / "c"});
  const Json s = Json::parse(ReadFile((fs::path(tmp / "c") / "summary.json").string()));
  const Json run = Json::parse(ReadFile((fs::path(tmp / "c") / "run.json").string()));
  EXPECT_EQ(s["controller"]["centralized"], true);
  EXPECT_EQ(run["controller"]["centralized"], true);
  EXPECT_EQ(run["controller"]["type"], "centralized_mpc");
  for (const auto& e : s["edges"]) {
    EXPECT_LT(e["formation_error_m"]["rms_last_10s"].get<double>(), kCentralRmsMaxM);
    ASSERT_FALSE(e["formation_error_m"]["settle_time_s"].is_null());
    EXPECT_LT(e["formation_error_m"]["settle_time_s"].get<double>(), kCentralSettleMaxS);
  }
}

// The Nash equilibrium's cost is never below the joint optimum of the same cost; on the paper's world the
// measured mean gap is 3.1 % (max 5.9 %).
constexpr double kPaperNashGapMaxRel = 0.15;

TEST(NashDmpc, ReportsItsGapToTheCentralizedOptimum) {
  TestDir tmp;
  runner::Run(Prepare((kWorlds / "paper_three_robots.yaml").string()), {tmp / "n"});
  const Json s = Json::parse(ReadFile((fs::path(tmp / "n") / "summary.json").string()));
  const Json& f = s["controller"]["nash_dmpc"];
  EXPECT_GE(f["nash_gap_rel_mean"].get<double>(), 0.0);
  EXPECT_GT(f["nash_gap_rel_max"].get<double>(), 0.0);  // the equilibrium is not the optimum here
  EXPECT_LT(f["nash_gap_rel_max"].get<double>(), kPaperNashGapMaxRel);
  EXPECT_GE(f["nash_cost_mean"].get<double>(), f["central_cost_mean"].get<double>());
  EXPECT_EQ(s["controller"]["centralized"], false);
}

// controller.arc_progress defaults to auto: the paper's eq. 12 (omega) where every robot is on a circle, first
// order in the speed on any other path, where omega would be refused; an explicit value is kept.
TEST(NashDmpc, ArcProgressAutoIsOmegaOnCirclesAndSpeedOnOtherPaths) {
  const auto kinds = [](const std::string& path, const std::string& controller) {
    const std::string urdf = (fs::path(FORMSIM_SOURCE_DIR) / "models" / "formsim_diffbot.urdf").string();
    const std::string text = "duration: 1.0\nformation:\n  path: " + path + "\n  speed: 0.5\n"
                             "  edges: [{i: a, j: b, separation: 0.5}]\ncontroller: " + controller + "\nrobots:\n"
                             "  - {name: a, urdf: " + urdf + ", offset: 0.0, start: {along: 1.0}}\n"
                             "  - {name: b, urdf: " + urdf + ", offset: 0.3, start: {along: 0.5}}\n";
    return ControllerParams(scenario::ParseScenario(text, "auto.yaml")).arc_progress;
  };
  const std::string line = "{kind: line, start: [0, 0], heading: 0, length: 20}";
  const std::string circle = "{kind: circle, center: [0, 0], radius: 2}";
  EXPECT_EQ(ControllerParams(Prepare((kWorlds / "paper_three_robots.yaml").string()).scenario).arc_progress,
            control::ArcProgress::kOmega);
  EXPECT_EQ(kinds(circle, "{period: 0.15}"), control::ArcProgress::kOmega);
  EXPECT_EQ(kinds(line, "{period: 0.15}"), control::ArcProgress::kSpeed);
  EXPECT_EQ(kinds(circle, "{period: 0.15, arc_progress: speed}"), control::ArcProgress::kSpeed);
  EXPECT_EQ(kinds(line, "{period: 0.15, arc_progress: omega}"), control::ArcProgress::kOmega);  // refused later, by the checks
}

}  // namespace
}  // namespace formsim::runner
