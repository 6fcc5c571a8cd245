// Input limits in the local problems (issue 11): validation, the rows' meaning (commands within the limits),
// optimality of the constrained local solve (against an enumeration of active sets on the same J_i), the
// unconstrained result when no limit is active, the infeasible-rate fallback, and a closed loop of the
// paper's scenario with wheel-speed and acceleration limits.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <vector>

#include "formsim/control/controller.hpp"
#include "paper_scenario.hpp"
#include "problem_gen.hpp"

namespace formsim::control {
namespace {

// A command may exceed a limit by this much [m/s, rad/s]: the QP's final feasibility check is 1e-9 (1 + |b|)
// with |b| of a few m/s; measured violations are below 1e-14.
constexpr double kLimitTol = 1e-8;
// Inactive limits: the issue asks for the unconstrained result to 1e-12 (the QP starts from the same
// closed-form minimizer, so the measured difference is exactly 0).
constexpr double kInactiveTol = 1e-12;
// Constrained local solution vs the best enumerated active set on the same J_i [m/s, rad/s]; measured ~1e-14.
constexpr double kEnumTol = 1e-9;

// The paper's robots with a wheel (r = 0.05 m, track 0.3 m: 64.5 rad/s on the outer wheel at 3 m/s, 1.5 rad/s).
InputConstraints PaperLimits() {
  InputConstraints c;
  c.wheel_radius = 0.05;
  c.track = 0.3;
  c.wheel_speed_max = 66.0;
  c.accel_v = 1.0;
  c.accel_omega = 3.0;
  c.v_min = 0.0;
  c.v_max = 3.4;
  c.omega_min = -3.0;
  c.omega_max = 3.0;
  return c;
}

struct Cmd {
  double v, w;
};
// Commands (v_k, omega_k) of plan u at heading error alpha_e (eq. 8 inverted, alpha_e held over the horizon).
std::vector<Cmd> Commands(const Eigen::VectorXd& u, double v_r, double omega_r, double alpha_e) {
  std::vector<Cmd> out;
  for (Eigen::Index k = 0; k < u.size() / 2; ++k) out.push_back({v_r * std::cos(alpha_e) - u(2 * k), omega_r - u(2 * k + 1)});
  return out;
}

// The physical limits of `c` hold for the command sequence (and its change from `prev`, if given).
void ExpectWithinLimits(const InputConstraints& c, const std::vector<Cmd>& cmds, const Twist2* prev, double T) {
  const double h = c.track / 2.0, W = c.wheel_radius * c.wheel_speed_max;
  for (std::size_t k = 0; k < cmds.size(); ++k) {
    SCOPED_TRACE("step " + std::to_string(k));
    const Cmd& q = cmds[k];
    EXPECT_LE(q.v, c.v_max + kLimitTol);
    EXPECT_GE(q.v, c.v_min - kLimitTol);
    EXPECT_LE(q.w, c.omega_max + kLimitTol);
    EXPECT_GE(q.w, c.omega_min - kLimitTol);
    if (std::isfinite(W)) {
      EXPECT_LE(std::abs(q.v + h * q.w), W + kLimitTol);
      EXPECT_LE(std::abs(q.v - h * q.w), W + kLimitTol);
    }
    const bool have_prev = k > 0 || prev != nullptr;
    if (!have_prev) continue;
    const double pv = k > 0 ? cmds[k - 1].v : prev->v, pw = k > 0 ? cmds[k - 1].w : prev->omega;
    EXPECT_LE(std::abs(q.v - pv), c.accel_v * T + kLimitTol);
    EXPECT_LE(std::abs(q.w - pw), c.accel_omega * T + kLimitTol);
  }
}

// The exact minimizer of J_i over {A u <= b} by enumeration of active sets (up to n rows), using J_i through
// LocalProblem::Cost only (J = u^T G u + 2 g^T u + c: g from central differences, exact for a quadratic).
Eigen::VectorXd EnumeratedMinimizer(const LocalProblem& lp, const Eigen::Vector3d& x, double s,
                                    std::span<const NeighbourPlan> nbrs, const Eigen::VectorXd& b) {
  const int n = lp.num_inputs();
  const Eigen::MatrixXd& A = lp.constraint_matrix();
  const Eigen::MatrixXd& G = lp.G();
  Eigen::VectorXd g(n);
  for (int k = 0; k < n; ++k) {
    const Eigen::VectorXd e = Eigen::VectorXd::Unit(n, k);
    g(k) = (lp.Cost(x, s, nbrs, e) - lp.Cost(x, s, nbrs, -e)) / 4.0;
  }
  const int m = static_cast<int>(A.rows());
  double best = INFINITY;
  Eigen::VectorXd best_u;
  std::vector<int> set;
  auto consider = [&](const std::vector<int>& act) {
    const int k = static_cast<int>(act.size());
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + k, n + k);
    Eigen::VectorXd rhs(n + k);
    K.topLeftCorner(n, n) = G;
    rhs.head(n) = -g;
    for (int r = 0; r < k; ++r) {
      K.block(n + r, 0, 1, n) = A.row(act[static_cast<std::size_t>(r)]);
      K.block(0, n + r, n, 1) = A.row(act[static_cast<std::size_t>(r)]).transpose();
      rhs(n + r) = b(act[static_cast<std::size_t>(r)]);
    }
    Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
    if (!lu.isInvertible()) return;
    const Eigen::VectorXd u = lu.solve(rhs).head(n);
    if (((A * u - b).array() > 1e-10).any()) return;
    const double j = lp.Cost(x, s, nbrs, u);
    if (j < best) { best = j; best_u = u; }
  };
  std::function<void(int)> rec = [&](int from) {
    consider(set);
    if (static_cast<int>(set.size()) == n) return;
    for (int r = from; r < m; ++r) {
      if (!std::isfinite(b(r))) continue;
      set.push_back(r);
      rec(r + 1);
      set.pop_back();
    }
  };
  rec(0);
  return best_u;
}

DmpcParams WithLimits(DmpcParams p, const InputConstraints& c) {
  p.constraints.assign(static_cast<std::size_t>(p.N), c);
  return p;
}

TEST(Constraints, ValidationNamesEachProblem) {
  DmpcParams p = testing::PaperParams({});
  InputConstraints bad;
  bad.v_min = 1.0;
  bad.v_max = 0.5;
  bad.wheel_speed_max = 10.0;  // no radius, no track
  bad.accel_v = -1.0;
  p.constraints = {bad, InputConstraints{}, InputConstraints{}};
  const Diagnostics d = ValidateParams(p);
  std::vector<std::string> keys;
  for (const auto& e : d.All()) keys.push_back(e.where.key);
  for (const char* k : {"constraints[0].v", "constraints[0].wheel_radius", "constraints[0].track", "constraints[0].accel_v"})
    EXPECT_NE(std::find(keys.begin(), keys.end(), k), keys.end()) << k;
  p.constraints.resize(2);
  EXPECT_TRUE(ValidateParams(p).HasErrors());  // size != N
  // A box no wheel speed can reach: v >= 4 m/s needs 80 rad/s at r = 0.05 m.
  InputConstraints empty = PaperLimits();
  empty.v_min = 4.0;
  empty.v_max = 5.0;
  p.constraints.assign(3, empty);
  ASSERT_TRUE(ValidateParams(p).HasErrors());
  EXPECT_EQ(ValidateParams(p).All()[0].where.key, "constraints[0].wheel_speed_max");
  p.constraints.assign(3, PaperLimits());
  EXPECT_FALSE(ValidateParams(p).HasErrors());
}

TEST(Constraints, NoLimitsMeansTheClosedForm) {
  DmpcParams p = testing::PaperParams({});
  p.constraints.assign(3, InputConstraints{});  // all infinite: not constrained
  const DmpcProblem pb(p);
  EXPECT_FALSE(pb.constrained());
  EXPECT_EQ(pb.local(0).constraint_matrix().rows(), 0);
}

// Loose limits on random problems (chains, rings, stars, random graphs, P/M 3/1 and 10/5): the Nash result
// equals the unconstrained one.
TEST(Constraints, InactiveLimitsGiveTheUnconstrainedNashResult) {
  InputConstraints loose;
  loose.v_min = -1e3;
  loose.v_max = 1e3;
  loose.omega_min = -1e3;
  loose.omega_max = 1e3;
  loose.wheel_radius = 0.05;
  loose.track = 0.3;
  loose.wheel_speed_max = 1e5;
  loose.accel_v = 1e6;
  loose.accel_omega = 1e6;
  double worst = 0.0;
  for (unsigned seed = 1; seed <= 24; ++seed) {
    const auto g = static_cast<testing::Graph>(seed % 4);
    const int M = seed % 2 ? 1 : 5, P = M == 1 ? 3 : 10;
    const testing::RandomCase c = testing::MakeRandomCase(seed, 2 + static_cast<int>(seed % 5), P, M, g);
    const DmpcProblem free_pb(c.params), lim_pb(WithLimits(c.params, loose));
    ASSERT_TRUE(lim_pb.constrained());
    NashSolver a(free_pb), b(lim_pb);
    Eigen::VectorXd Ua = Eigen::VectorXd::Zero(free_pb.size()), Ub = Ua;
    const NashResult ra = a.Solve(c.x, c.s, Ua), rb = b.Solve(c.x, c.s, Ub);
    EXPECT_EQ(ra.iterations, rb.iterations);
    EXPECT_EQ(rb.qp_solves, rb.iterations * c.params.N);
    EXPECT_EQ(rb.qp_not_solved, 0);
    EXPECT_EQ(rb.active_robots, 0);
    EXPECT_EQ(ra.qp_solves, 0);
    worst = std::max(worst, (Ua - Ub).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, kInactiveTol);
  std::printf("[measured] inactive limits: max |U_constrained - U_free| = %.3g\n", worst);
}

// Binding limits: the local solve is the exact constrained minimizer of J_i, and its commands are within the
// limits at every step of the horizon, from the previous command on.
TEST(Constraints, LocalSolveIsTheConstrainedMinimizerWithinLimits) {
  int binding = 0;
  for (unsigned seed = 1; seed <= 40; ++seed) {
    const int M = seed % 2 ? 1 : 2, P = M == 1 ? 3 : 6;
    testing::RandomCase c = testing::MakeRandomCase(seed, 3, P, M, testing::Graph::kChain);
    InputConstraints lim = PaperLimits();
    lim.wheel_speed_max = 30.0 + seed;       // 1.5 .. 3.5 m/s on a wheel
    lim.v_max = 0.8 + 0.05 * seed;
    lim.accel_v = 1.0;
    lim.accel_omega = 3.0;
    const DmpcProblem pb(WithLimits(c.params, lim));
    LocalProblem lp = pb.local(1);
    const Twist2 prev{0.5 + 0.02 * seed, 0.3};
    if (seed % 3 != 0) lp.SetPreviousCommand(prev);
    // Neighbours' plans: random, as in a Nash round.
    std::vector<std::vector<double>> bufs;
    std::vector<NeighbourPlan> nbrs;
    for (RobotId j : lp.neighbours()) bufs.push_back(std::vector<double>(static_cast<std::size_t>(2 * M), 0.1 * j));
    for (std::size_t k = 0; k < bufs.size(); ++k) nbrs.push_back({lp.neighbours()[k], c.s[static_cast<std::size_t>(lp.neighbours()[k])], bufs[k]});
    const Eigen::Vector3d x = c.x[1] * 3.0;  // larger errors: limits bind
    Eigen::VectorXd u(lp.num_inputs());
    const LocalSolveInfo info = lp.Solve(x, c.s[1], nbrs, u);
    ASSERT_TRUE(info.constrained);
    ASSERT_EQ(info.status, QpStatus::kSolved) << "seed " << seed;
    EXPECT_EQ(info.active, static_cast<int>(lp.active_set().size()));
    binding += info.active > 0;
    Eigen::VectorXd b(lp.constraint_matrix().rows());
    lp.ConstraintRhs(x(2), b);
    const Eigen::VectorXd ue = EnumeratedMinimizer(lp, x, c.s[1], nbrs, b);
    ASSERT_EQ(ue.size(), u.size());
    EXPECT_LE((u - ue).cwiseAbs().maxCoeff(), kEnumTol) << "seed " << seed;
    const double v_r = ReferenceSpeed(c.params.radii[1], c.params.omega_r);
    SCOPED_TRACE("seed " + std::to_string(seed));
    ExpectWithinLimits(lim, Commands(u, v_r, c.params.omega_r, x(2)), seed % 3 != 0 ? &prev : nullptr, c.params.T);
  }
  EXPECT_GE(binding, 30);  // the limits really bind in most cases
}

// A previous command far outside the rate limits: infeasible with them; solved again without the rates,
// reported kInfeasible and relaxed, with the per-step limits still held.
TEST(Constraints, InfeasibleRatesAreReportedAndDropped) {
  DmpcParams p = WithLimits(testing::PaperParams({}), PaperLimits());
  p.constraints[1].v_min = 0.5;
  const DmpcProblem pb0(p);
  LocalProblem lp = pb0.local(1);
  const Twist2 prev{-2.0, 0.0};  // v must be >= 0.5 but within 0.3 m/s of -2
  lp.SetPreviousCommand(prev);
  std::vector<double> z(2, 0.0);
  std::vector<NeighbourPlan> nbrs;
  for (RobotId j : lp.neighbours()) nbrs.push_back({j, 0.0, z});
  Eigen::VectorXd u(2);
  const LocalSolveInfo info = lp.Solve(Eigen::Vector3d(0.1, 0.1, 0.1), 0.0, nbrs, u);
  EXPECT_EQ(info.status, QpStatus::kInfeasible);
  EXPECT_TRUE(info.relaxed);
  InputConstraints no_rates = p.constraints[1];
  no_rates.accel_v = no_rates.accel_omega = InputConstraints::kNone;
  ExpectWithinLimits(no_rates, Commands(u, ReferenceSpeed(1.0, 1.5), 1.5, 0.1), nullptr, p.T);
}

// The reproduction of issue 24: v's rate limit cannot be kept (v must rise from -2 m/s to at least 0.5 m/s
// within 0.3 m/s), omega's can. The relaxation drops as few rate rows as it can (step 0's v rows, first): the
// command still holds omega's rate limit from the previous command, and every per-step limit. It dropped
// every rate row at every step before, omega's too.
TEST(Constraints, InfeasibleRatesDropTheFewestRows) {
  for (int m : {1, 3}) {
    DmpcParams p = WithLimits(testing::PaperParams({}), PaperLimits());
    p.M = m;
    p.P = std::max(p.P, m);
    p.constraints[1].v_min = 0.5;
    const DmpcProblem pb0(p);
    LocalProblem lp = pb0.local(1);
    const Twist2 prev{-2.0, 1.2};  // omega_r = 1.5 is within omega's rate (3 rad/s^2 x 0.15 s) of 1.2
    lp.SetPreviousCommand(prev);
    std::vector<double> z(static_cast<std::size_t>(2 * m), 0.0);
    std::vector<NeighbourPlan> nbrs;
    for (RobotId j : lp.neighbours()) nbrs.push_back({j, 0.0, z});
    Eigen::VectorXd u(2 * m);
    const LocalSolveInfo info = lp.Solve(Eigen::Vector3d(0.1, 0.1, 0.1), 0.0, nbrs, u);
    EXPECT_EQ(info.status, QpStatus::kInfeasible);
    EXPECT_TRUE(info.relaxed);
    EXPECT_EQ(info.dropped_rows, 2) << "step 0's accel_v_up and accel_v_down only";
    const std::vector<Cmd> cmds = Commands(u, ReferenceSpeed(1.0, 1.5), 1.5, 0.1);
    EXPECT_LE(std::abs(cmds[0].w - prev.omega), p.constraints[1].accel_omega * p.T + kLimitTol) << "omega's rate held";
    InputConstraints no_v_rate = p.constraints[1];
    no_v_rate.accel_v = InputConstraints::kNone;
    ExpectWithinLimits(no_v_rate, cmds, &prev, p.T);
  }
}

// The paper's scenario under wheel-speed and acceleration limits: every command the controller issues is
// within them, every QP is solved and every Nash iteration converges. The same run without limits breaks
// them (so they bind).
struct LoopStats {
  int active_steps = 0, not_solved = 0, not_converged = 0, max_rows = 0, violating_steps = 0;
  double y_max = 0.0;
};
LoopStats RunPaperLoop(bool limited, bool check) {
  testing::ScenarioOptions o;
  ControllerConfig cfg;
  cfg.params = testing::PaperParams(o);
  if (limited) cfg.params = WithLimits(cfg.params, PaperLimits());
  std::vector<Pose2> poses;
  for (int i = 0; i < 3; ++i)
    poses.push_back(testing::PolarStart(o.start[i][0], o.start[i][1], o.start[i][2], 1.5));
  DmpcController ctl(cfg, poses);
  sim::UnicyclePlant plant(poses, testing::kPlantSubsteps);
  std::vector<Twist2> cmd(3), last(3);
  LoopStats st;
  const InputConstraints lim = PaperLimits();
  const double h = lim.track / 2.0, W = lim.wheel_radius * lim.wheel_speed_max;
  for (int k = 0; k <= 300; ++k) {  // 45 s
    const NashResult r = ctl.Step(plant.poses(), 0.15 * k, cmd);
    st.active_steps += r.active_robots > 0;
    st.not_solved += r.qp_not_solved;
    st.not_converged += r.status != NashStatus::kConverged;
    st.max_rows = std::max(st.max_rows, r.active_rows);
    bool violates = false;
    for (std::size_t i = 0; i < 3; ++i) {
      const Twist2 q = cmd[i];
      violates |= std::abs(q.v) + h * std::abs(q.omega) > W + kLimitTol;
      violates |= k > 0 && (std::abs(q.v - last[i].v) > lim.accel_v * 0.15 + kLimitTol ||
                            std::abs(q.omega - last[i].omega) > lim.accel_omega * 0.15 + kLimitTol);
      if (!check) continue;
      SCOPED_TRACE("step " + std::to_string(k) + " robot " + std::to_string(i));
      ExpectWithinLimits(lim, {{q.v, q.omega}}, k > 0 ? &last[i] : nullptr, 0.15);
    }
    st.violating_steps += violates;
    last = cmd;
    plant.Step(cmd, 0.15);
  }
  for (const ErrorState& e : ctl.errors()) st.y_max = std::max(st.y_max, std::abs(e.x(1)));
  return st;
}

TEST(Constraints, PaperScenarioClosedLoopStaysWithinLimits) {
  const LoopStats free = RunPaperLoop(false, false), lim = RunPaperLoop(true, true);
  EXPECT_GE(free.violating_steps, 1);  // without limits the commands break them
  EXPECT_EQ(lim.violating_steps, 0);
  EXPECT_GE(lim.active_steps, 1);
  EXPECT_EQ(lim.not_solved, 0);
  EXPECT_EQ(lim.not_converged, 0);
  EXPECT_LE(lim.y_max, 0.01);  // still on the circles at 45 s [m] (the unconstrained run ends at 1.8e-4 m)
  std::printf("[measured] paper scenario: unconstrained commands break the limits at %d of 301 steps; with them "
              "%d steps have an active limit (max %d rows), final max |y_e| %.3g m (unconstrained %.3g m)\n",
              free.violating_steps, lim.active_steps, lim.max_rows, lim.y_max, free.y_max);
}

}  // namespace
}  // namespace formsim::control
