// The controller boundary (docs/controllers.md, "The contract"; runner/controller_guard.hpp): a controller
// handed to the simulation by a program's factory breaks the contract on one robot and one control step,
// in process and over the radio (loss 0). Every case ends the run as a runtime failure - Simulation::failed(),
// run.json "failed", no trace.csv that looks complete - whose message names the robot, the control step, the
// time and the callback; a finite over-limit command is saturated by the drive instead. Before the boundary
// was checked these cases passed a bad message on (in process), aborted in src/comms/network.cpp (radio),
// killed the process (`throw 42`) or failed later as a "physics failure" blaming the physics (NaN).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "../data/plugins/faulty_controller.hpp"
#include "formsim/core/atomic_file.hpp"
#include "formsim/runner/controller_guard.hpp"
#include "formsim/runner/runner.hpp"
#include "formsim_test/scratch_dir.hpp"

namespace formsim::runner {
namespace {

namespace fs = std::filesystem;
using test_support::Fault;
const fs::path kSource = FORMSIM_SOURCE_DIR;

// The misbehaving robot (r2) and the control step on which it misbehaves: t = 2 x 0.15 s.
constexpr int kBadRobot = 1;
constexpr long long kBadStep = 2;
constexpr double kPeriodS = 0.15;
constexpr double kTimeTolS = 1e-9;

struct Case {
  Fault fault;
  const char* callback;  // what the message names
  const char* what;      // and what it says was wrong
};

const Case kCases[] = {
    {Fault::kBeginSize17, "in Begin", "size 17, outside 0..16"},
    {Fault::kBeginSizeNegative, "in Begin", "size -1, outside 0..16"},
    {Fault::kRoundValueNaN, "in Round 1", "values[0] is nan"},
    {Fault::kRoundScalarInf, "in Round 1", "scalar is inf"},
    {Fault::kRoundSize17, "in Round 1", "size 17, outside 0..16"},
    {Fault::kDecideNaN, "in Decide", "v is nan"},
    {Fault::kDecideInf, "in Decide", "omega is inf"},
    {Fault::kDecideWheelNaN, "in Decide", "left wheel speed is nan"},
    {Fault::kDecideBadKind, "in Decide", "kind 7"},
    {Fault::kThrowInt, "in Round 1", "not a std::exception (int)"},
    {Fault::kThrowStd, "in Decide", "threw std::runtime_error: the controller's own error"},
};

struct Param {
  Case c;
  bool radio;
};
void PrintTo(const Param& p, std::ostream* os) { *os << static_cast<int>(p.c.fault) << (p.radio ? "_radio" : "_in_process"); }

std::vector<scenario::Override> Overrides(bool radio, const char* plant = "unicycle") {
  std::vector<scenario::Override> o{{"duration", "1.5", {"test", 0, 0, ""}}, {"plant", plant, {"test", 0, 0, ""}}};
  if (radio) o.push_back({"comms", "{latency: 0, loss: 0}", {"test", 0, 0, ""}});
  return o;
}

PreparedWorld World(bool radio, const char* plant = "unicycle") {
  return Prepare((kSource / "worlds" / "paper_three_robots_kinematic.yaml").string(), Overrides(radio, plant));
}

Simulation::ControllerFactory Faulty(Fault f) {
  return [f](const control::RobotTask& t) { return std::make_unique<test_support::FaultyController>(t, f, kBadRobot, kBadStep); };
}

class Boundary : public ::testing::TestWithParam<Param> {};

TEST_P(Boundary, IsARuntimeFailureNamingRobotStepTimeAndCallback) {
  const Param& p = GetParam();
  const PreparedWorld world = World(p.radio);
  test_support::ScratchDir dir;
  Simulation sim(world, Faulty(p.c.fault), "faulty");
  RunOptions opt;
  opt.out_dir = dir.path().string();
  const RunResult r = runner::Run(sim, opt);
  ASSERT_TRUE(sim.failed());
  const std::string& e = sim.failure();
  EXPECT_NE(e.find("controller failure: robot 'r2' at control step 2 (t = 0.3 s)"), std::string::npos) << e;
  EXPECT_NE(e.find(p.c.callback), std::string::npos) << e;
  EXPECT_NE(e.find(p.c.what), std::string::npos) << e;
  EXPECT_EQ(e.find("physics"), std::string::npos) << e;
  EXPECT_NEAR(sim.time(), kBadStep * kPeriodS, kTimeTolS);
  EXPECT_EQ(r.summary.status, "failed");
  EXPECT_EQ(r.summary.error, e);
  const auto run = nlohmann::json::parse(ReadFile((dir.path() / "run.json").string()));
  EXPECT_EQ(run["status"], "failed");
  EXPECT_EQ(run["error"], e);
  EXPECT_FALSE(fs::exists(dir.path() / "trace.csv"));  // left as trace.csv.partial: visibly incomplete
  EXPECT_TRUE(fs::exists(dir.path() / "trace.csv.partial"));
  // The trace holds nothing non-finite: the bad values never left the controller.
  const std::string trace = ReadFile((dir.path() / "trace.csv.partial").string());
  EXPECT_EQ(trace.find("nan"), std::string::npos);
  EXPECT_EQ(trace.find("inf"), std::string::npos);
}

std::vector<Param> AllParams() {
  std::vector<Param> out;
  for (const Case& c : kCases)
    for (bool radio : {false, true}) out.push_back({c, radio});
  return out;
}
INSTANTIATE_TEST_SUITE_P(Cases, Boundary, ::testing::ValuesIn(AllParams()));

TEST(BoundaryMaxRounds, ZeroFailsBeforeTheFirstStep) {
  for (bool radio : {false, true}) {
    const PreparedWorld world = World(radio);
    Simulation sim(world, Faulty(Fault::kMaxRoundsZero), "faulty");
    ASSERT_TRUE(sim.failed());
    EXPECT_NE(sim.failure().find("robot 'r2' at control step 0 (t = 0 s), in MaxRounds: it returned 0"), std::string::npos)
        << sim.failure();
    EXPECT_FALSE(sim.Run());
    EXPECT_EQ(sim.tick(), 0);
  }
}

TEST(BoundaryReport, AnExceptionNamesTheRobotAndReport) {
  const PreparedWorld world = World(false);
  Simulation sim(world, Faulty(Fault::kReportThrows), "faulty");
  ASSERT_TRUE(sim.Run());
  try {
    sim.ControllerFigures();
    FAIL() << "Report's exception was swallowed";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("robot 'r2' at control step 10 (t = 1.5 s), in Report: threw std::logic_error: no figures today"),
              std::string::npos)
        << e.what();
  }
}

// A finite command beyond the drive's limits is saturated as documented (the physics plant scales the wheel
// speeds to the motor's limit keeping their ratio), not a fault: 1e308 used to become inf wheel speeds,
// inf * 0 = NaN targets and a "physics failure".
TEST(BoundarySaturation, AFiniteHugeCommandIsSaturatedOnThePhysicsPlant) {
  const PreparedWorld world = World(false, "bullet");
  Simulation sim(world, Faulty(Fault::kDecideHuge), "faulty");
  sim.StepUntil(kBadStep * kPeriodS + 0.1);
  ASSERT_FALSE(sim.failed()) << sim.failure();
  const RobotSimState& r = sim.state().robots[kBadRobot];
  EXPECT_TRUE(r.targets.saturated);
  for (double w : r.targets.speeds) {
    EXPECT_TRUE(std::isfinite(w));
    EXPECT_LE(std::abs(w), world.models[kBadRobot].drive.max_speed * (1 + 1e-12));
  }
  EXPECT_TRUE(std::isfinite(r.drive_command.v));
  EXPECT_TRUE(std::isfinite(r.drive_command.omega));
}

// On the kinematic plant, which does not saturate, the same command drives the robot out of the world's
// range: the plant's health check fails the run naming the robot, the tick and the quantity (it used to
// complete with inf and NaN in trace.csv).
TEST(KinematicHealth, AHugeCommandFailsTheRunNamingRobotTickAndQuantity) {
  const PreparedWorld world = World(false);
  Simulation sim(world, Faulty(Fault::kDecideHuge), "faulty");
  EXPECT_FALSE(sim.Run());
  ASSERT_TRUE(sim.failed());
  EXPECT_NE(sim.failure().find("kinematic plant failure: robot 'r2' at tick 73 (t = 0.304167 s): speed 1e+308 m/s exceeds the limit"),
            std::string::npos)
      << sim.failure();
}

// A team controller (the shipped centralized MPC is one) is checked the same way: a bad command names the
// team controller and the robot it was for; an exception the team controller.
class BadTeam final : public control::TeamController {
 public:
  explicit BadTeam(bool throws) : throws_(throws) {}
  void Step(std::span<const control::ControlInput>, std::span<control::Command> out) override {
    if (throws_) throw 42;
    for (auto& c : out) c = {};
    out[kBadRobot].twist.v = std::numeric_limits<double>::quiet_NaN();
  }

 private:
  bool throws_;
};

TEST(BoundaryTeam, ABadCommandNamesTheRobotAndAnExceptionTheTeamController) {
  std::vector<control::ControlInput> in(3);
  for (auto& x : in) x = {0.45, 3, {}, Eigen::Matrix3d::Zero()};
  std::vector<control::Command> out(3);
  BadTeam nan(false), throws(true);
  const auto f = GuardTeamStep(nan, in, out);
  ASSERT_TRUE(f);
  EXPECT_EQ(FormatFault(*f, "r2").rfind("controller failure: the team controller, robot 'r2' at control step 3 (t = 0.45 s), in Step: its command's v is nan", 0), 0u)
      << FormatFault(*f, "r2");
  const auto g = GuardTeamStep(throws, in, out);
  ASSERT_TRUE(g);
  EXPECT_NE(FormatFault(*g, "").find("the team controller at control step 3 (t = 0.45 s), in Step: threw an exception that is not a std::exception (int)"),
            std::string::npos)
      << FormatFault(*g, "");
}

// A robot's relaxed local QP solves (the `qp_relaxed` figure of nash_dmpc with controller.constraints: solves
// made feasible by dropping rate rows, docs/controller.md "Infeasible rate limits") are reported per robot in
// summary.json and, when above 0, as a run.json warning naming the robot: a run that says converged no longer
// hides them.
class Relaxing final : public control::RobotController {
 public:
  explicit Relaxing(const control::RobotTask& t) : id_(t.id) {}
  bool Begin(const control::ControlInput&, control::Message&) override { return false; }
  control::RoundOutput Round(int, std::span<const control::Heard>, control::Message&) override { return {}; }
  control::Command Decide() override { return {}; }
  control::Figures Report() const override { return {{"qp_relaxed", id_ == kBadRobot ? 3.0 : 0.0}}; }

 private:
  RobotId id_;
};

TEST(RelaxedRates, AreReportedPerRobotAndWarned) {
  const PreparedWorld world = World(false);
  test_support::ScratchDir dir;
  Simulation sim(world, [](const control::RobotTask& t) { return std::make_unique<Relaxing>(t); }, "relaxing");
  RunOptions opt;
  opt.out_dir = dir.path().string();
  const RunResult r = runner::Run(sim, opt);
  ASSERT_EQ(r.summary.status, "complete");
  ASSERT_TRUE(r.summary.robots[kBadRobot].qp_relaxed);
  EXPECT_EQ(*r.summary.robots[kBadRobot].qp_relaxed, 3.0);
  EXPECT_EQ(*r.summary.robots[0].qp_relaxed, 0.0);
  const auto summary = nlohmann::json::parse(ReadFile((dir.path() / "summary.json").string()));
  EXPECT_EQ(summary["robots"][kBadRobot]["qp_relaxed"], 3.0);
  const auto run = nlohmann::json::parse(ReadFile((dir.path() / "run.json").string()));
  int warned = 0;
  for (const auto& w : run["warnings"]) {
    const std::string text = w.get<std::string>();
    warned += text.find("robot 'r2': its local QP was infeasible with the rate limits in 3 solves") != std::string::npos;
    EXPECT_EQ(text.find("robot 'r1': its local QP"), std::string::npos) << text;
  }
  EXPECT_EQ(warned, 1);
}

}  // namespace
}  // namespace formsim::runner
