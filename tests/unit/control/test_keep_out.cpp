// Keep-out constraints of the Nash DMPC's local problem (keep_out.hpp, LocalProblem::SetKeepOut): the position
// map of eq. 3 and its Jacobian, the half-plane rows (geometry, range, nearest first), the local QP with
// active rows against an independent solver (enumeration of active sets with the KKT system of each, Eigen's
// dense LU), the slack when rows contradict each other, and that an empty row set changes nothing.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "formsim/control/error_state.hpp"
#include "formsim/control/keep_out.hpp"
#include "formsim/control/local_problem.hpp"
#include "paper_scenario.hpp"

namespace formsim::control {
namespace {

// Round-trip of eq. 3 [m]: a few operations on numbers of order 1 m; measured ~4e-16.
constexpr double kRoundTripTolM = 1e-12;
// Central differences with h = 1e-6 on functions of order 1: truncation ~h^2, round-off ~1e-16/h; measured ~2e-10.
constexpr double kJacobianTol = 1e-8;
// The QP's solution against the enumerated active sets [u units]; both solve the same small KKT systems,
// measured ~1e-14.
constexpr double kEnumTol = 1e-9;
// A row counts as met with this excess [m]: the QP's violation test is 1e-12 (1 + |b|).
constexpr double kRowTolM = 1e-9;

geom::Convex2 Disc(double x, double y, double r) { return {{{x, y}}, r}; }

TEST(KeepOut, PositionFromErrorInvertsEq3) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int n = 0; n < 200; ++n) {
    const Pose2 robot{u(rng), u(rng), u(rng)}, vv{u(rng), u(rng), u(rng)};
    const Eigen::Vector3d x = ErrorFromPoses(robot, vv);
    const geom::Vec2 q = PositionFromError(vv, x);
    EXPECT_NEAR(q.x, robot.x, kRoundTripTolM);
    EXPECT_NEAR(q.y, robot.y, kRoundTripTolM);
  }
}

TEST(KeepOut, JacobianMatchesFiniteDifferences) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double h = 1e-6;
  for (int n = 0; n < 100; ++n) {
    const Pose2 vv{3 * u(rng), 3 * u(rng), 3 * u(rng)};
    const Eigen::Vector3d x(u(rng), u(rng), u(rng));
    const Eigen::Matrix<double, 2, 3> J = PositionJacobian(vv, x);
    for (int c = 0; c < 3; ++c) {
      Eigen::Vector3d xp = x, xm = x;
      xp(c) += h;
      xm(c) -= h;
      const geom::Vec2 qp = PositionFromError(vv, xp), qm = PositionFromError(vv, xm);
      EXPECT_NEAR(J(0, c), (qp.x - qm.x) / (2 * h), kJacobianTol);
      EXPECT_NEAR(J(1, c), (qp.y - qm.y) / (2 * h), kJacobianTol);
    }
  }
}

// The virtual vehicle on the x axis heading +x, at x = 0.5, 1.0, 1.5 over three steps; the robot on it.
std::vector<Pose2> Straight() { return {{0.5, 0.0, 0.0}, {1.0, 0.0, 0.0}, {1.5, 0.0, 0.0}}; }

TEST(KeepOut, HalfPlaneIsTheTangentAtTheNearestPointMovedOut) {
  // A disc of radius 0.1 m at (1, 0.3): at step 2 the robot (on the line) is 0.2 m from it, the nearest point
  // (1, 0.2), the normal from it towards the robot (0, -1). Robot disc 0.2 m, margin 0.1 m: q_y <= -0.1,
  // i.e. (q = p_T - (x_e, y_e) with every heading 0) y_e >= 0.1.
  KeepOutParams p;
  p.enabled = true;
  p.margin = 0.1;
  p.range = 0.5;
  const std::vector<geom::Convex2> obs{Disc(1.0, 0.3, 0.1)};
  std::vector<KeepOutRow> rows;
  BuildKeepOutRows(p, Eigen::VectorXd::Zero(9), Straight(), obs, 0.2, rows);
  // Steps 1 and 3 are sqrt(0.25 + 0.09) - 0.1 = 0.483 m away, minus the robot's 0.2: within the range too.
  ASSERT_EQ(rows.size(), 3u);
  const KeepOutRow& r = rows[1];
  EXPECT_EQ(r.step, 2);
  EXPECT_EQ(r.obstacle, 0);
  EXPECT_NEAR(r.distance, 0.2, 1e-15);
  EXPECT_NEAR(r.c(0), 0.0, 1e-15);
  EXPECT_NEAR(r.c(1), 1.0, 1e-15);
  EXPECT_NEAR(r.c(2), 0.0, 1e-15);
  EXPECT_NEAR(r.d, 0.1, 1e-15);
  // Steps 1 and 3: the normal points from the disc's nearest point to the robot, symmetric about x = 1.
  EXPECT_NEAR(rows[0].c(0), -rows[2].c(0), 1e-15);
  EXPECT_NEAR(rows[0].c(1), rows[2].c(1), 1e-15);
  EXPECT_NEAR(rows[0].d, rows[2].d, 1e-15);
  // A row holds at x exactly when the position of x (to first order) is radius + margin from the disc:
  // y_e = 0.1 puts the robot at distance 0.3 at step 2.
  Eigen::Vector3d x(0.0, 0.1, 0.0);
  EXPECT_NEAR(r.c.dot(x), r.d, 1e-15);
  const geom::Vec2 q = PositionFromError(Straight()[1], x);
  EXPECT_NEAR(geom::ClosestToPoint(obs[0], q).distance, 0.2 + 0.1, 1e-15);
  // Out of range (distance minus the robot's radius, 0.2 - 0.05 m at the nearest step, above 0.1 m): nothing.
  p.range = 0.1;
  BuildKeepOutRows(p, Eigen::VectorXd::Zero(9), Straight(), obs, 0.05, rows);
  EXPECT_TRUE(rows.empty());
}

TEST(KeepOut, LinearizedAboutThePredictedTrajectoryNotTheReference) {
  // The predicted error state puts the robot off the line, rotated: the row is exact at x-bar (its value is
  // radius + margin - distance away from being met) and its gradient is J^T n there.
  KeepOutParams p;
  p.enabled = true;
  p.margin = 0.05;
  const std::vector<geom::Convex2> obs{Disc(1.2, 0.5, 0.15)};
  Eigen::VectorXd xbar(9);
  xbar << 0.02, -0.1, 0.2, 0.01, -0.15, 0.3, 0.0, -0.2, 0.35;
  std::vector<KeepOutRow> rows;
  const std::vector<Pose2> line = Straight();
  BuildKeepOutRows(p, xbar, line, obs, 0.2, rows);
  ASSERT_EQ(rows.size(), 3u);
  for (const KeepOutRow& r : rows) {
    const Eigen::Vector3d xk = xbar.segment<3>(3 * (r.step - 1));
    const Pose2& vv = line[static_cast<std::size_t>(r.step - 1)];
    const geom::Closest cl = geom::ClosestToPoint(obs[0], PositionFromError(vv, xk));
    EXPECT_NEAR(r.distance, cl.distance, 1e-15);
    EXPECT_NEAR(r.d - r.c.dot(xk), 0.2 + 0.05 - cl.distance, 1e-14);
    const Eigen::Vector3d g = PositionJacobian(vv, xk).transpose() * Eigen::Vector2d(cl.normal.x, cl.normal.y);
    EXPECT_NEAR((r.c - g).norm(), 0.0, 1e-15);
  }
}

TEST(KeepOut, KeepsTheNearestPerStep) {
  KeepOutParams p;
  p.enabled = true;
  p.range = 5.0;
  p.max_per_step = 2;
  // At step 2 (x = 1): distances 0.4, 0.2, 0.3, 0.2 (last two tie: obstacle order) -> 1 and 3 kept.
  const std::vector<geom::Convex2> obs{Disc(1.0, 0.5, 0.1), Disc(1.0, -0.3, 0.1), Disc(1.0, 0.4, 0.1), Disc(1.0, -0.3, 0.1)};
  std::vector<KeepOutRow> rows;
  BuildKeepOutRows(p, Eigen::VectorXd::Zero(9), Straight(), obs, 0.0, rows);
  ASSERT_EQ(rows.size(), 6u);
  EXPECT_EQ(rows[2].step, 2);
  EXPECT_EQ(rows[2].obstacle, 1);
  EXPECT_EQ(rows[3].obstacle, 3);
}

// One robot of the paper's scenario (robot 0 on R = 2 m, neighbour robot 1) with P = 6, M = 3.
DmpcParams OneRobotParams(bool keep_out, bool limits) {
  testing::ScenarioOptions o;
  o.P = 6;
  o.M = 3;
  DmpcParams p = testing::PaperParams(o);
  if (keep_out) {
    p.keep_out.enabled = true;
    p.keep_out.max_per_step = 2;
  }
  if (limits) {
    InputConstraints c;
    c.v_min = 0.0;
    c.v_max = 3.4;
    c.omega_min = -3.0;
    c.omega_max = 3.0;
    p.constraints.assign(3, c);
  }
  return p;
}

// min 1/2 u^T G u + g^T u s.t. A u <= b by enumerating active sets (KKT of each, LU): the feasible one
// with non-negative multipliers (unique for a strictly convex QP). An independent reference for small m.
Eigen::VectorXd EnumerateQp(const Eigen::MatrixXd& G, const Eigen::VectorXd& g, const Eigen::MatrixXd& A,
                            const Eigen::VectorXd& b) {
  const int n = static_cast<int>(G.rows()), m = static_cast<int>(A.rows());
  for (int mask = 0; mask < (1 << m); ++mask) {
    std::vector<int> act;
    for (int r = 0; r < m; ++r)
      if (mask & (1 << r)) act.push_back(r);
    const int k = static_cast<int>(act.size());
    if (k > n) continue;
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + k, n + k);
    Eigen::VectorXd rhs(n + k);
    K.topLeftCorner(n, n) = G;
    rhs.head(n) = -g;
    for (int i = 0; i < k; ++i) {
      K.block(0, n + i, n, 1) = A.row(act[static_cast<std::size_t>(i)]).transpose();
      K.block(n + i, 0, 1, n) = A.row(act[static_cast<std::size_t>(i)]);
      rhs(n + i) = b(act[static_cast<std::size_t>(i)]);
    }
    Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
    if (lu.rank() < n + k) continue;
    const Eigen::VectorXd s = lu.solve(rhs);
    if ((s.tail(k).array() < -1e-12).any()) continue;
    if (((A * s.head(n) - b).array() > 1e-10).any()) continue;
    return s.head(n);
  }
  return Eigen::VectorXd::Constant(n, std::numeric_limits<double>::quiet_NaN());
}

struct Case {
  DmpcParams params;
  Eigen::Vector3d x;
  std::vector<double> plan1;
};

Case PaperCase(bool keep_out, bool limits) {
  Case c{OneRobotParams(keep_out, limits), Eigen::Vector3d(0.0, 0.05, -0.1), std::vector<double>(6, 0.0)};
  return c;
}

TEST(KeepOut, ActiveRowsAreMetAndTheSolutionIsTheQpOptimum) {
  for (const bool limits : {false, true}) {
    Case c = PaperCase(true, limits);
    const CouplingsByRobot by(c.params);
    LocalProblem lp(c.params, 0, by.of(0));
    const std::vector<NeighbourPlan> nbrs{{1, 0.4, c.plan1}};
    Eigen::VectorXd u0(lp.num_inputs()), u(lp.num_inputs());
    lp.Solve(c.x, 0.0, nbrs, u0);  // no rows yet: the closed form (or the input-limit QP)
    // Two obstacles ahead and to the left along the predicted trajectory: they push y_e up (the robot right).
    const Prediction& pr = lp.prediction();
    const Eigen::VectorXd xbar = pr.A_tilde * c.x + pr.B_tilde * u0;
    std::vector<Pose2> vv;
    for (int k = 1; k <= c.params.P; ++k) vv.push_back({3.0 * 0.15 * k, 0.0, 0.0});  // a straight frame (test only)
    const std::vector<geom::Convex2> obs{Disc(0.9, -0.2, 0.1), Disc(1.8, -0.25, 0.1)};
    std::vector<KeepOutRow> rows;
    BuildKeepOutRows(c.params.keep_out, xbar, vv, obs, 0.2, rows);
    ASSERT_GE(rows.size(), 2u);
    lp.SetKeepOut(rows);
    const LocalSolveInfo info = lp.Solve(c.x, 0.0, nbrs, u);
    EXPECT_TRUE(info.constrained);
    EXPECT_EQ(info.status, QpStatus::kSolved);
    EXPECT_EQ(info.keep_out_rows, static_cast<int>(rows.size()));
    EXPECT_GE(info.keep_out_active, 1) << "the case must make a row active";
    EXPECT_LE(info.slack, kRowTolM);
    // Every row met by the predicted error states of the solution.
    const Eigen::VectorXd xt = pr.A_tilde * c.x + pr.B_tilde * u;
    for (const KeepOutRow& r : rows) EXPECT_GE(r.c.dot(xt.segment<3>(3 * (r.step - 1))), r.d - kRowTolM);
    // The independent reference: J_i's Hessian G and linear term (H x + Psi^T sum w Phi) under the same rows.
    const double phi = 0.0 - 0.4 - lp.terms()[0].psi_j.dot(Eigen::Map<const Eigen::VectorXd>(c.plan1.data(), 6)) -
                       lp.terms()[0].s_ref;
    const Eigen::VectorXd g = lp.H() * c.x + lp.terms()[0].w * phi * lp.psi();
    Eigen::MatrixXd A(static_cast<Eigen::Index>(rows.size()) + lp.constraint_matrix().rows(), lp.num_inputs());
    Eigen::VectorXd b(A.rows());
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const auto x0 = 3 * (rows[r].step - 1);
      A.row(static_cast<Eigen::Index>(r)) = -(rows[r].c.transpose() * pr.B_tilde.middleRows(x0, 3));
      b(static_cast<Eigen::Index>(r)) = rows[r].c.dot(pr.A_tilde.middleRows(x0, 3) * c.x) - rows[r].d;
    }
    if (limits) {
      const auto nA = lp.constraint_matrix().rows();
      A.bottomRows(nA) = lp.constraint_matrix();
      Eigen::VectorXd bl(nA);
      lp.ConstraintRhs(c.x(2), bl);
      b.tail(nA) = bl;
    }
    // The input-limit rows are many (24): enumerate over the keep-out rows and the limits active at the QP's answer.
    std::vector<int> keep;
    for (Eigen::Index r = 0; r < A.rows(); ++r)
      if (r < static_cast<Eigen::Index>(rows.size()) || A.row(r).dot(u) > b(r) - 1e-6) keep.push_back(static_cast<int>(r));
    Eigen::MatrixXd As(keep.size(), A.cols());
    Eigen::VectorXd bs(keep.size());
    for (std::size_t k = 0; k < keep.size(); ++k) {
      As.row(static_cast<Eigen::Index>(k)) = A.row(keep[k]);
      bs(static_cast<Eigen::Index>(k)) = b(keep[k]);
    }
    const Eigen::VectorXd ref = EnumerateQp(lp.G(), g, As, bs);
    ASSERT_TRUE(ref.allFinite());
    EXPECT_LE(((A * ref - b).array()).maxCoeff(), 1e-10) << "the reference meets every row";
    EXPECT_LE((u - ref).norm(), kEnumTol) << "limits " << limits;
  }
}

TEST(KeepOut, ContradictingRowsAreSoftenedByTheLeastViolation) {
  Case c = PaperCase(true, false);
  const CouplingsByRobot by(c.params);
  LocalProblem lp(c.params, 0, by.of(0));
  const std::vector<NeighbourPlan> nbrs{{1, 0.4, c.plan1}};
  // y_e at step 3 >= 0.5 and <= -0.5: no plan meets both; the least largest violation is 0.5 m on each.
  const std::vector<KeepOutRow> rows{{3, Eigen::Vector3d(0, 1, 0), 0.5, 0, 0.0}, {3, Eigen::Vector3d(0, -1, 0), 0.5, 1, 0.0}};
  lp.SetKeepOut(rows);
  Eigen::VectorXd u(lp.num_inputs());
  const LocalSolveInfo info = lp.Solve(c.x, 0.0, nbrs, u);
  EXPECT_EQ(info.status, QpStatus::kSolved);
  EXPECT_GT(info.slack, 0.4);
  // The slack's penalty (1e6 per metre) dwarfs J_i's pull here: t is the least possible, 0.5 m, to 1e-4 m.
  EXPECT_NEAR(info.slack, 0.5, 1e-4);
  const Eigen::VectorXd xt = lp.prediction().A_tilde * c.x + lp.prediction().B_tilde * u;
  EXPECT_NEAR(xt(3 * 2 + 1), 0.0, 1e-4);
}

TEST(KeepOut, NoRowsIsTheSolveWithoutKeepOutBitForBit) {
  for (const bool limits : {false, true}) {
    Case on = PaperCase(true, limits), off = PaperCase(false, limits);
    const CouplingsByRobot by_on(on.params), by_off(off.params);
    LocalProblem a(on.params, 0, by_on.of(0)), b(off.params, 0, by_off.of(0));
    const std::vector<NeighbourPlan> nbrs{{1, 0.4, on.plan1}};
    Eigen::VectorXd ua(a.num_inputs()), ub(b.num_inputs());
    a.SetKeepOut({});
    const LocalSolveInfo ia = a.Solve(on.x, 0.0, nbrs, ua), ib = b.Solve(off.x, 0.0, nbrs, ub);
    EXPECT_EQ(ia.keep_out_rows, 0);
    EXPECT_EQ(ia.constrained, ib.constrained);
    for (Eigen::Index k = 0; k < ua.size(); ++k) EXPECT_EQ(ua(k), ub(k));
  }
}

TEST(KeepOut, ValidationNamesTheKey) {
  DmpcParams p = OneRobotParams(true, false);
  p.keep_out.margin = -0.1;
  p.keep_out.range = 0.0;
  p.keep_out.max_per_step = 0;
  p.keep_out.slack_weight = std::numeric_limits<double>::infinity();
  const Diagnostics d = ValidateParams(p);
  std::string all;
  for (const auto& e : d.All()) all += e.where.key + ";";
  EXPECT_NE(all.find("keep_out.margin"), std::string::npos) << all;
  EXPECT_NE(all.find("keep_out.range"), std::string::npos) << all;
  EXPECT_NE(all.find("keep_out.max_per_step"), std::string::npos) << all;
  EXPECT_NE(all.find("keep_out.slack_weight"), std::string::npos) << all;
}

}  // namespace
}  // namespace formsim::control
