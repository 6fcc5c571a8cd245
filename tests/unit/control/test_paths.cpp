// The DMPC on paths other than circles: the time-varying prediction (equal bit for bit to the constant one on
// a constant reference), relinearization of a local problem (a no-op when nothing changes; the same matrices
// as a problem built about the new reference when it does), and the reference schedule and progress gains
// along a path against their closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

#include "formsim/control/local_problem.hpp"
#include "formsim/control/model.hpp"
#include "formsim/control/reference.hpp"

namespace formsim::control {
namespace {

constexpr double kPi = std::numbers::pi;
// Two builds of the same matrices by products in another order [-]: agreement to rounding.
constexpr double kSameMatrixTol = 1e-9;

TEST(TimeVaryingPrediction, EqualsTheConstantOneBitForBitOnAConstantModel) {
  const DiscreteModel m = Discretize(ErrorModel(2.0, 1.5), 0.15);
  for (const auto& [P, M] : {std::pair{3, 1}, std::pair{6, 2}, std::pair{10, 10}}) {
    for (const Tail tail : {Tail::kHold, Tail::kZero}) {
      const Prediction a = BuildPrediction(m, P, M, tail);
      Prediction b;
      std::vector<Eigen::Matrix3d> phi;
      const std::vector<DiscreteModel> steps(static_cast<std::size_t>(P), m);
      BuildPrediction(steps, M, tail, b, phi);
      EXPECT_TRUE(a.A_tilde == b.A_tilde) << P << " " << M;
      EXPECT_TRUE(a.B_tilde == b.B_tilde) << P << " " << M;
    }
  }
}

TEST(TimeVaryingPrediction, ChainsTheStepsModels) {
  // x(3) = A2 A1 A0 x + A2 A1 B0 u0 + ... with three different models, checked by stepping them.
  const std::vector<DiscreteModel> steps{Discretize(ErrorModelAt(1.0, 0.0), 0.15), Discretize(ErrorModelAt(1.0, 0.5), 0.15),
                                         Discretize(ErrorModelAt(0.8, -0.3), 0.15)};
  Prediction pr;
  std::vector<Eigen::Matrix3d> phi;
  BuildPrediction(steps, 3, Tail::kHold, pr, phi);
  const Eigen::Vector3d x0(0.1, -0.2, 0.05);
  const Eigen::Vector2d u[3] = {{0.1, 0.2}, {-0.1, 0.05}, {0.02, -0.1}};
  Eigen::Vector3d x = x0;
  Eigen::VectorXd ut(6);
  for (int k = 0; k < 3; ++k) ut.segment<2>(2 * k) = u[k];
  for (int k = 0; k < 3; ++k) {
    x = steps[static_cast<std::size_t>(k)].A * x + steps[static_cast<std::size_t>(k)].B * u[k];
    const Eigen::Vector3d predicted = pr.A_tilde.block<3, 3>(3 * k, 0) * x0 + pr.B_tilde.middleRows(3 * k, 3) * ut;
    EXPECT_LT((predicted - x).norm(), 1e-14) << "step " << k;
  }
}

DmpcParams Pair(const std::vector<NominalReference>& nominal) {
  DmpcParams p;
  p.N = 2;
  p.P = 6;
  p.M = 2;
  p.T = 0.15;
  p.Q.assign(2, Eigen::Vector3d(100, 400, 100).asDiagonal());
  p.S.assign(2, Eigen::Matrix2d::Identity());
  p.couplings = ChainCouplings(2, 100.0, 0.6);
  p.arc_progress = ArcProgress::kSpeed;
  p.nominal = nominal;
  return p;
}

TEST(Relinearize, IsANoOpWhenNothingChangesAndRebuildsWhenItDoes) {
  const NominalReference line{{0.8, 0.0}, {1.0, 0.0}};
  const DmpcParams p = Pair({line, line});
  const CouplingsByRobot own(p);
  LocalProblem lp(p, 0, own.of(0));
  const Eigen::MatrixXd G0 = lp.G();
  const std::vector<StepReference> same(6, line.step);
  EXPECT_FALSE(lp.Relinearize(same, line.gains));
  EXPECT_EQ(lp.revision(), 0);
  EXPECT_TRUE(lp.G() == G0);
  // Onto an arc of curvature 0.5 at 0.5 m offset: the matrices of a problem built about that reference.
  const NominalReference arc{{0.8 * (1 - 0.25), 0.5 * 0.8}, {1.0 / (1 - 0.25), 2.0}};
  const std::vector<StepReference> on_arc(6, arc.step);
  EXPECT_TRUE(lp.Relinearize(on_arc, arc.gains));
  EXPECT_EQ(lp.revision(), 1);
  const DmpcParams q = Pair({arc, line});
  const LocalProblem fresh(q, 0, CouplingsByRobot(q).of(0));
  EXPECT_LT((lp.G() - fresh.G()).cwiseAbs().maxCoeff(), kSameMatrixTol * fresh.G().cwiseAbs().maxCoeff());
  EXPECT_LT((lp.H() - fresh.H()).cwiseAbs().maxCoeff(), kSameMatrixTol * fresh.H().cwiseAbs().maxCoeff());
  EXPECT_TRUE(lp.psi() == fresh.psi());
  EXPECT_EQ(lp.step_reference(3), arc.step);
}

std::shared_ptr<const path::Path> Track() {
  path::WaypointsSpec w;
  w.points = {{0, 0}, {12, 0}, {12, 6}, {0, 6}};
  w.closed = true;
  w.corner_radius = {2.0};
  w.transition = 0.5;
  return std::make_shared<const path::Path>(path::Path::Waypoints(w));
}

TEST(ReferenceSchedule, OnAStretchOfConstantCurvatureIsItsExactReference) {
  const auto base = Track();
  const path::ParallelPath inside(base, 0.5);
  const path::ReferenceMotion ref{1.0};
  std::vector<StepReference> s(3);
  ReferenceSchedule(inside, ref, 1.0, 0.0, 0.15, s);  // on the first straight leg
  for (const auto& r : s) EXPECT_EQ(r, (StepReference{1.0, 0.0}));
  // In the middle of the first corner's arc (curvature 1/2): v_r (1 - k d), k v_r.
  double mid = 0.0;
  for (const path::Piece& pc : base->pieces())
    if (pc.type == path::Piece::Type::kArc) { mid = pc.s0 + 0.5 * pc.length; break; }
  ReferenceSchedule(inside, ref, mid - 0.2, 0.0, 0.15, s);
  for (const auto& r : s) EXPECT_EQ(r, (StepReference{1.0 * (1.0 - 0.5 * 0.5), 0.5 * 1.0}));
  EXPECT_EQ(Gains(inside, ref, mid - 0.2, 0.0, 0.15), (ProgressGains{1.0 / (1.0 - 0.5 * 0.5), 2.0}));
}

TEST(ReferenceSchedule, OnAClothoidIsTheMeanOverEachStep) {
  const auto base = Track();
  const path::ParallelPath p(base, -0.4);
  const path::ReferenceMotion ref{1.0};
  const path::Piece* cl = nullptr;
  for (const path::Piece& pc : base->pieces())
    if (pc.type == path::Piece::Type::kClothoid) { cl = &pc; break; }
  ASSERT_NE(cl, nullptr);
  const double s0 = cl->s0 + 0.1;
  std::vector<StepReference> s(4);
  ReferenceSchedule(p, ref, s0, 0.0, 0.15, s);
  for (int k = 0; k < 4; ++k) {
    const double a = s0 + 0.15 * k, b = a + 0.15;
    EXPECT_NEAR(s[static_cast<std::size_t>(k)].omega, (base->HeadingAt(b) - base->HeadingAt(a)) / 0.15, 1e-12);
    EXPECT_NEAR(s[static_cast<std::size_t>(k)].v, (p.Arc(b) - p.Arc(a)) / 0.15, 1e-12);
  }
  EXPECT_GT(s[3].omega, s[0].omega);  // the curvature grows along the clothoid
}

TEST(ReferenceSchedule, BrakesToRestAtTheEndOfAnOpenPath) {
  const path::ParallelPath line(std::make_shared<const path::Path>(path::Path::Line({0, 0}, 0.0, 10.0)), 0.0);
  const path::ReferenceMotion ref{1.0, 9.0, 0.25};  // stops 9 m on: brakes from t = 7 s to t = 11 s
  std::vector<StepReference> s(3);
  ReferenceSchedule(line, ref, 0.0, 6.0, 0.15, s);
  for (const auto& r : s) EXPECT_EQ(r, (StepReference{1.0, 0.0}));  // cruising
  ReferenceSchedule(line, ref, 0.0, 9.0, 0.15, s);
  EXPECT_NEAR(s[0].v, (ref.DistanceAt(9.15) - ref.DistanceAt(9.0)) / 0.15, 1e-12);
  EXPECT_LT(s[2].v, s[0].v);
  ReferenceSchedule(line, ref, 0.0, 12.0, 0.15, s);
  for (const auto& r : s) EXPECT_EQ(r, (StepReference{0.0, 0.0}));  // at rest
}

TEST(ReferenceSchedule, ThePapersCircleGivesItsOwnNumbers) {
  const auto base = std::make_shared<const path::Path>(path::Path::Circle({0, 0}, 1.0));
  path::ReferenceMotion ref;
  ref.speed = 1.5;
  ref.yaw_rate = 1.5;
  std::vector<StepReference> s(3);
  ReferenceSchedule(path::ParallelPath::Concentric(base, 2.0), ref, 0.3, 5.0, 0.15, s);
  for (const auto& r : s) EXPECT_EQ(r, (StepReference{ReferenceSpeed(2.0, 1.5), 1.5}));  // |omega_r| R_i, omega_r
  EXPECT_EQ(Gains(path::ParallelPath::Concentric(base, 2.0), ref, 0.3, 5.0, 0.15), (ProgressGains{1.0 / 2.0, 1.0}));
}

}  // namespace
}  // namespace formsim::control
