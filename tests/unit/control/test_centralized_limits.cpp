// The centralized MPC under input limits (issue 11): the joint QP over every robot's inputs with the same
// rows as the robots' Nash local problems. Inactive limits give the unconstrained joint optimum; binding
// limits give a solved QP whose solution meets every row and is optimal (KKT: stationarity with
// non-negative multipliers), whose cost is at most the constrained Nash point's and at least the
// unconstrained optimum's.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "formsim/control/centralized.hpp"
#include "problem_gen.hpp"

namespace formsim::control {
namespace {

// Inactive limits: the issue asks for the unconstrained joint optimum to 1e-12 [m/s, rad/s]. Through the
// pre-check the difference is exactly 0; through the QP (always_qp) the dense Cholesky vs the sparse LDL^T
// differ by round-off, measured 4.4e-13 over these 24 cases.
constexpr double kInactiveTol = 1e-12;
// A row may be exceeded by this much [m/s, rad/s]: the QP's violation test is 1e-12 (1 + |b|) with |b| of a
// few m/s; measured below 1e-14.
constexpr double kRowTol = 1e-9;
// KKT stationarity residual, relative to max(1, |g|) [-]: measured ~1e-13.
constexpr double kKktTol = 1e-9;
// sum J comparisons [cost units], relative: round-off only.
constexpr double kCostRelTol = 1e-9;

InputConstraints Loose() {
  InputConstraints c;
  c.v_min = -1e3, c.v_max = 1e3, c.omega_min = -1e3, c.omega_max = 1e3;
  c.wheel_radius = 0.05, c.track = 0.3, c.wheel_speed_max = 1e5;
  c.accel_v = 1e6, c.accel_omega = 1e6;
  return c;
}

// The paper's wheel (r = 0.05 m, track 0.3 m) with tight limits that bind at the enlarged errors below.
InputConstraints Tight(unsigned seed) {
  InputConstraints c;
  c.wheel_radius = 0.05, c.track = 0.3, c.wheel_speed_max = 30.0 + seed;
  c.v_min = 0.0, c.v_max = 0.8 + 0.05 * seed, c.omega_min = -3.0, c.omega_max = 3.0;
  c.accel_v = 1.0, c.accel_omega = 3.0;
  return c;
}

DmpcParams WithLimits(DmpcParams p, const InputConstraints& c) {
  p.constraints.assign(static_cast<std::size_t>(p.N), c);
  return p;
}

TEST(CentralizedLimits, InactiveLimitsGiveTheUnconstrainedOptimum) {
  double worst_pre = 0.0, worst_qp = 0.0;
  for (unsigned seed = 1; seed <= 24; ++seed) {
    const auto g = static_cast<testing::Graph>(seed % 4);
    const int M = seed % 2 ? 1 : 5, P = M == 1 ? 3 : 10;
    const testing::RandomCase c = testing::MakeRandomCase(seed, 2 + static_cast<int>(seed % 5), P, M, g);
    const DmpcProblem free_pb(c.params);
    DmpcProblem lim_pb(WithLimits(c.params, Loose()));
    for (RobotId i = 0; i < lim_pb.N(); ++i) lim_pb.SetPreviousCommand(i, {1.0, 1.5});
    const Eigen::VectorXd U0 = CentralizedSolver(free_pb).Solve(c.x, c.s);
    ConstrainedCentralizedSolver pre(lim_pb), qp(lim_pb);
    qp.set_always_qp(true);
    ASSERT_TRUE(pre.constrained());
    Eigen::VectorXd Ua(lim_pb.size()), Ub(lim_pb.size());
    const CentralSolveInfo ia = pre.Solve(c.x, c.s, Ua), ib = qp.Solve(c.x, c.s, Ub);
    EXPECT_TRUE(ia.constrained && ib.constrained);
    EXPECT_EQ(ia.status, QpStatus::kSolved);
    EXPECT_EQ(ib.status, QpStatus::kSolved);
    EXPECT_EQ(ia.active + ib.active, 0);
    EXPECT_EQ(ib.iterations, 0);
    worst_pre = std::max(worst_pre, (Ua - U0).cwiseAbs().maxCoeff());
    worst_qp = std::max(worst_qp, (Ub - U0).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst_pre, kInactiveTol);
  EXPECT_LE(worst_qp, kInactiveTol);
  std::printf("[measured] inactive limits: max |U - U_free| = %.3g (pre-check), %.3g (QP)\n", worst_pre, worst_qp);
}

TEST(CentralizedLimits, BindingLimitsGiveTheConstrainedOptimum) {
  int binding = 0;
  double worst_row = 0.0, worst_kkt = 0.0;
  for (unsigned seed = 1; seed <= 30; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const int M = seed % 2 ? 1 : 3, P = M == 1 ? 3 : 8;
    testing::RandomCase c = testing::MakeRandomCase(seed, 3 + static_cast<int>(seed % 3), P, M,
                                                    static_cast<testing::Graph>(seed % 4));
    for (auto& x : c.x) x *= 3.0;  // larger errors: the limits bind
    DmpcProblem pb(WithLimits(c.params, Tight(seed)));
    if (seed % 3 != 0)
      for (RobotId i = 0; i < pb.N(); ++i) pb.SetPreviousCommand(i, {0.5 + 0.02 * seed, 0.3});
    ConstrainedCentralizedSolver cs(pb);
    Eigen::VectorXd U(pb.size());
    const CentralSolveInfo info = cs.Solve(c.x, c.s, U);
    ASSERT_TRUE(info.constrained);
    ASSERT_EQ(info.status, QpStatus::kSolved);
    ASSERT_FALSE(info.relaxed);
    binding += info.active > 0;
    // Every row holds.
    const Eigen::VectorXd slack = cs.b() - cs.A() * U;
    worst_row = std::max(worst_row, -slack.minCoeff());
    EXPECT_GE(slack.minCoeff(), -kRowTol);
    if (info.active == 0) continue;
    // KKT: H U + g + A_act^T lambda = 0, lambda >= 0 (1/2 U^T H U + g^T U, H = CentralizedSolver::hessian).
    Eigen::VectorXd r = cs.central().hessian() * U + cs.g();
    const auto act = cs.qp().active_set();
    ASSERT_EQ(static_cast<int>(act.size()), info.active);
    for (int k = 0; k < info.active; ++k) {
      EXPECT_GE(cs.qp().multiplier(k), 0.0);
      EXPECT_LE(std::abs(slack(act[static_cast<std::size_t>(k)])), kRowTol);
      r += cs.qp().multiplier(k) * cs.A().row(act[static_cast<std::size_t>(k)]).transpose();
    }
    const double kkt = r.cwiseAbs().maxCoeff() / std::max(1.0, cs.g().cwiseAbs().maxCoeff());
    worst_kkt = std::max(worst_kkt, kkt);
    EXPECT_LE(kkt, kKktTol);
    // Costs: unconstrained optimum <= constrained optimum <= the constrained Nash point (feasible for all).
    NashSolver nash(pb);
    Eigen::VectorXd Un = Eigen::VectorXd::Zero(pb.size());
    const NashResult nr = nash.Solve(c.x, c.s, Un);
    const double j_c = pb.TotalCost(c.x, c.s, U), j_free = pb.TotalCost(c.x, c.s, cs.central().Solve(c.x, c.s));
    EXPECT_GE(j_c, j_free * (1.0 - kCostRelTol));
    if (nr.status == NashStatus::kConverged && nr.qp_not_solved == 0) {
      EXPECT_LE(j_c, pb.TotalCost(c.x, c.s, Un) * (1.0 + kCostRelTol));
    }
  }
  EXPECT_GE(binding, 20);  // the limits really bind in most cases
  std::printf("[measured] binding: %d of 30 with active rows, worst row excess %.3g, worst KKT residual %.3g\n",
              binding, worst_row, worst_kkt);
}

}  // namespace
}  // namespace formsim::control
