// The per-step solve does not allocate: every heap allocation of this binary (malloc family, which
// Eigen's aligned_malloc and libstdc++'s operator new both reach, and operator new itself) is counted
// while LocalProblem::Solve, NashSolver::Solve, DmpcProblem::TotalCost/LocalCost and DmpcController::Step
// run, without and with input limits (DenseQp, the constrained local solve).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <string>
#include <tuple>
#include <vector>

#include "formsim/control/controller.hpp"
#include "paper_scenario.hpp"
#include "formsim_test/alloc_counter.hpp"  // this binary's counting malloc/new


namespace formsim::control {
namespace {

struct CountScope {
  CountScope() { formsim_test::g_allocs = 0; formsim_test::g_alloc_counting = true; }
  ~CountScope() { formsim_test::g_alloc_counting = false; }
  long allocations() const { return formsim_test::g_allocs.load(); }
};

TEST(Allocation, CounterSeesAllocations) {  // the instrument works: this test can fail
  long n = 0;
  {
    CountScope scope;
    std::vector<double> v(100);
    Eigen::VectorXd e(100);
    v[0] = e.size();
    n = scope.allocations();
  }
  EXPECT_GE(n, 2);
}

class SolveAllocation : public ::testing::TestWithParam<std::tuple<int, int, int>> {};

TEST_P(SolveAllocation, LocalAndNashSolvesDoNotAllocate) {
  const auto [N, P, M] = GetParam();
  DmpcParams p;
  p.N = N;
  p.P = P;
  p.M = M;
  for (int i = 0; i < N; ++i) p.radii.push_back(1.0 + 0.1 * i);
  p.Q.assign(N, 100.0 * Eigen::Matrix3d::Identity());
  p.S.assign(N, Eigen::Matrix2d::Identity());
  p.couplings = ChainCouplings(N, 100.0, 0.5);
  p.eps = 1e-10;
  const DmpcProblem pb(p);
  NashSolver nash(pb);
  std::vector<Eigen::Vector3d> x(N, Eigen::Vector3d(0.1, -0.2, 0.05));
  std::vector<double> s(N);
  for (int i = 0; i < N; ++i) s[i] = -0.4 * i;
  Eigen::VectorXd U = Eigen::VectorXd::Zero(pb.size());
  const LocalProblem& lp = pb.local(1);
  std::vector<double> nb_u(static_cast<std::size_t>(2 * M), 0.01);
  std::vector<NeighbourPlan> plans;
  for (RobotId j : lp.neighbours()) plans.push_back({j, s[j], nb_u});
  Eigen::VectorXd u(pb.nu());
  lp.Solve(x[1], s[1], plans, u);  // warm-up outside the window
  long n = 0;
  NashResult r;
  {
    CountScope scope;
    for (int k = 0; k < 100; ++k) lp.Solve(x[1], s[1], plans, u);
    for (int k = 0; k < 5; ++k) {
      x[0](1) += 0.01;  // a new control step: new state, warm start from the last plans
      r = nash.Solve(x, s, U);
    }
    n = scope.allocations();
  }
  EXPECT_EQ(n, 0) << "allocations during the solves";
  EXPECT_EQ(r.status, NashStatus::kConverged);
  EXPECT_GT(r.iterations, 1);  // the rounds really ran

  // The costs J_i and their sum at the plans, which the Nash-gap monitor evaluates twice per control step
  // (issue 14: before, 3-4 allocations per robot per control step).
  double j = pb.TotalCost(x, s, U);  // warm-up: the thread's scratch takes its size
  {
    CountScope scope;
    for (int k = 0; k < 10; ++k) j += pb.TotalCost(x, s, U) + pb.LocalCost(1, x, s, U);
    n = scope.allocations();
  }
  EXPECT_EQ(n, 0) << "allocations during the cost evaluations";
  EXPECT_GT(j, 0.0);  // a real cost: the team is off its formation
}

INSTANTIATE_TEST_SUITE_P(Sizes, SolveAllocation,
                         ::testing::Values(std::tuple{3, 3, 1}, std::tuple{10, 10, 5}, std::tuple{50, 3, 1}),
                         [](const ::testing::TestParamInfo<std::tuple<int, int, int>>& info) {
                           // std::get, not a structured binding: its commas would split the macro's arguments
                           return "N" + std::to_string(std::get<0>(info.param)) + "_P" + std::to_string(std::get<1>(info.param)) +
                                  "_M" + std::to_string(std::get<2>(info.param));
                         });

TEST(Allocation, ControllerStepDoesNotAllocate) {
  testing::ScenarioOptions o;
  ControllerConfig cfg;
  cfg.params = testing::PaperParams(o);
  std::vector<Pose2> poses;
  for (int i = 0; i < 3; ++i)
    poses.push_back(testing::PolarStart(o.start[i][0], o.start[i][1], o.start[i][2], 1.5));
  DmpcController ctl(cfg, poses);
  sim::UnicyclePlant plant(poses, testing::kPlantSubsteps);
  std::vector<Twist2> cmd(3);
  ctl.Step(plant.poses(), 0.0, cmd);
  long n = 0;
  {
    CountScope scope;
    for (int k = 1; k <= 50; ++k) {
      ctl.Step(plant.poses(), 0.15 * k, cmd);
      plant.Step(cmd, 0.15);
    }
    n = scope.allocations();
  }
  EXPECT_EQ(n, 0);
}

// Input limits that bind (wheel speed, rates, v and omega bounds), P/M = 3/1 and 10/5: the constrained local
// solves, the Nash iteration over them and the controller step do not allocate.
class ConstrainedAllocation : public ::testing::TestWithParam<std::tuple<int, int>> {};

InputConstraints TightLimits() {
  InputConstraints c;
  c.v_min = 0.0;
  c.v_max = 2.5;
  c.omega_min = -2.0;
  c.omega_max = 2.0;
  c.wheel_radius = 0.05;
  c.track = 0.3;
  c.wheel_speed_max = 55.0;
  c.accel_v = 1.0;
  c.accel_omega = 3.0;
  return c;
}

TEST_P(ConstrainedAllocation, ConstrainedSolvesDoNotAllocate) {
  const auto [P, M] = GetParam();
  testing::ScenarioOptions o;
  o.P = P;
  o.M = M;
  ControllerConfig cfg;
  cfg.params = testing::PaperParams(o);
  cfg.params.constraints.assign(3, TightLimits());
  std::vector<Pose2> poses;
  for (int i = 0; i < 3; ++i)
    poses.push_back(testing::PolarStart(o.start[i][0], o.start[i][1], o.start[i][2], 1.5));
  DmpcController ctl(cfg, poses);
  sim::UnicyclePlant plant(poses, testing::kPlantSubsteps);
  std::vector<Twist2> cmd(3);
  ctl.Step(plant.poses(), 0.0, cmd);
  const LocalProblem& lp = ctl.problem().local(1);
  std::vector<double> nb_u(static_cast<std::size_t>(2 * M), 0.3);
  std::vector<NeighbourPlan> plans;
  for (RobotId j : lp.neighbours()) plans.push_back({j, 0.2 * j, nb_u});
  Eigen::VectorXd u(lp.num_inputs());
  long n = 0;
  int active_steps = 0;
  LocalSolveInfo info;
  {
    CountScope scope;
    info = lp.Solve(Eigen::Vector3d(0.3, -0.5, 0.4), 0.1, plans, u);
    for (int k = 1; k <= 50; ++k) {
      active_steps += ctl.Step(plant.poses(), 0.15 * k, cmd).active_robots > 0;
      plant.Step(cmd, 0.15);
    }
    n = scope.allocations();
  }
  EXPECT_EQ(n, 0);
  EXPECT_GT(info.active, 0);     // the single solve had active limits
  EXPECT_GT(active_steps, 0);   // and so did some controller steps
}

INSTANTIATE_TEST_SUITE_P(Horizons, ConstrainedAllocation, ::testing::Values(std::tuple{3, 1}, std::tuple{10, 5}));

}  // namespace
}  // namespace formsim::control

namespace formsim::control {
namespace {

// On a path whose curvature changes, each robot's local problem is relinearized every control step: that
// rebuilds its model (a matrix exponential per distinct step), prediction, G_i, H_i and factorization in place,
// and must not allocate either, without and with input limits (the QP refactored in place).
TEST(Allocation, RelinearizeDoesNotAllocate) {
  for (const bool limited : {false, true}) {
    DmpcParams p;
    p.N = 2;
    p.P = 6;
    p.M = 2;
    p.T = 0.15;
    p.Q.assign(2, Eigen::Vector3d(100, 400, 100).asDiagonal());
    p.S.assign(2, Eigen::Matrix2d::Identity());
    p.couplings = ChainCouplings(2, 100.0, 0.6);
    p.arc_progress = ArcProgress::kSpeed;
    p.nominal.assign(2, {{0.8, 0.0}, {1.0, 0.0}});
    if (limited) {
      InputConstraints c;
      c.v_min = 0.0;
      c.v_max = 1.2;
      c.omega_min = -2.0;
      c.omega_max = 2.0;
      c.accel_v = 1.0;
      p.constraints.assign(2, c);
    }
    LocalProblem lp(p, 0, CouplingsByRobot(p).of(0));
    std::vector<StepReference> a(6), b(6);
    for (int k = 0; k < 6; ++k) {
      a[static_cast<std::size_t>(k)] = {0.8 - 0.01 * k, 0.05 * k};
      b[static_cast<std::size_t>(k)] = {0.7 + 0.01 * k, -0.04 * k};
    }
    ASSERT_TRUE(lp.Relinearize(a, {1.1, 0.0}));  // the first call may size its scratch
    long n = 0;
    {
      CountScope scope;
      for (int r = 0; r < 10; ++r) {
        lp.Relinearize(r % 2 ? a : b, {r % 2 ? 1.1 : 0.9, 0.0});
        lp.SetNeighbourGains(0, {r % 2 ? 1.2 : 0.8, 0.0});
      }
      n = scope.allocations();
    }
    EXPECT_EQ(n, 0) << (limited ? "with input limits" : "without limits");
    EXPECT_EQ(lp.revision(), 21);
  }
}

}  // namespace
}  // namespace formsim::control
