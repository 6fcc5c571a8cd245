// Tests of the pre-run formation checks (formsim/control/stability.hpp): cycle consistency of the desired
// separations, the linearized plant the closed-loop check uses (against the nonlinear unicycle), and the
// closed-loop spectral radius against closed-loop runs of the DMPC on the unicycle plant.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <cstdio>
#include <numbers>

#include "formsim/control/stability.hpp"
#include "paper_scenario.hpp"

namespace formsim::control {
namespace {

constexpr double kPi = std::numbers::pi;

// Separations written as 17-digit decimals (as in world files) close a six-robot ring to round-off only.
constexpr double kRingRoundOffM = 1e-12;

// Three robots on concentric circles with the paper's weights (Q = 100 I, S = I) and a chain 0-1-2.
DmpcParams Team(std::vector<double> radii, double omega_r, ArcProgress ap, double w, int P, int M) {
  DmpcParams p;
  p.N = static_cast<int>(radii.size());
  p.radii = std::move(radii);
  p.R_base = p.radii[1];
  p.omega_r = omega_r;
  p.P = P;
  p.M = M;
  p.Q.assign(static_cast<std::size_t>(p.N), 100.0 * Eigen::Matrix3d::Identity());
  p.S.assign(static_cast<std::size_t>(p.N), Eigen::Matrix2d::Identity());
  p.couplings = ChainCouplings(p.N, w, p.R_base * kPi / 6.0);
  p.arc_progress = ap;
  p.eps = 1e-9;
  return p;
}

TEST(FormationCycles, ChainHasNoCycle) {
  const std::vector<SeparationEdge> e{{0, 1, 0.5}, {1, 2, 0.7}};
  EXPECT_TRUE(FindInconsistentCycles(3, e).empty());
}

TEST(FormationCycles, ConsistentRingIsAccepted) {
  // six_robots_ring.yaml: five edges of 2 m x 30 deg and the closing edge 2 m x (-150 deg).
  std::vector<SeparationEdge> e;
  for (int i = 0; i < 5; ++i) e.push_back({i, i + 1, 1.0471975511965976});
  e.push_back({5, 0, -5.235987755982989});
  EXPECT_TRUE(FindInconsistentCycles(6, e).empty());
  EXPECT_TRUE(FindInconsistentCycles(6, e, kRingRoundOffM).empty());
}

TEST(FormationCycles, InconsistentRingNamesCycleSumAndClosingValue) {
  // The ring: five robots, 2 pi/5 R on every edge of 1-2-3-4-5-1 (R = 2 m).
  const double R = 2.0, c = 2.0 * kPi / 5.0 * R;
  std::vector<SeparationEdge> e;
  for (int i = 0; i < 5; ++i) e.push_back({i, (i + 1) % 5, c});
  const auto bad = FindInconsistentCycles(5, e);
  ASSERT_EQ(bad.size(), 1u);
  EXPECT_EQ(bad[0].closing_edge, 4);  // the edge written last, r5 - r1
  EXPECT_EQ(bad[0].robots, (std::vector<int>{4, 0, 1, 2, 3, 4}));
  EXPECT_NEAR(bad[0].sum, 2.0 * kPi * R, 1e-12);            // once round the circle
  EXPECT_NEAR(bad[0].consistent_value, -4.0 * c, 1e-12);    // r5 - r1 must be -8 pi/5 R
  // With that value the ring is consistent.
  e[4].separation = bad[0].consistent_value;
  EXPECT_TRUE(FindInconsistentCycles(5, e).empty());
}

TEST(FormationCycles, EveryIndependentCycleIsReported) {
  // Two triangles sharing robot 2 and a consistent square elsewhere: only the two bad triangles are named.
  const std::vector<SeparationEdge> e{{0, 1, 1.0}, {1, 2, 1.0}, {2, 0, -1.5},   // sum 0.5
                                      {2, 3, 1.0}, {3, 4, 1.0}, {4, 2, -2.0},   // consistent
                                      {5, 6, 1.0}, {6, 7, 1.0}, {7, 8, 1.0}, {8, 5, -2.0}};  // sum 1.0
  const auto bad = FindInconsistentCycles(9, e);
  ASSERT_EQ(bad.size(), 2u);
  EXPECT_EQ(bad[0].closing_edge, 2);
  EXPECT_NEAR(bad[0].sum, 0.5, 1e-12);
  EXPECT_NEAR(bad[0].consistent_value, -2.0, 1e-12);
  EXPECT_EQ(bad[1].closing_edge, 9);
  EXPECT_NEAR(bad[1].sum, 1.0, 1e-12);
  EXPECT_NEAR(bad[1].consistent_value, -3.0, 1e-12);
}

// One control period of the nonlinear unicycle from a perturbed start on robot i's circle, in the plant
// coordinates of the check z = (y_e, alpha_e, s - R omega_r t) relative to the unperturbed run.
// s is the arc along the circle in the direction of travel.
Eigen::Vector3d NonlinearStep(double radius, double omega_r, double T, const Eigen::Vector3d& z, const Eigen::Vector2d& u) {
  const auto path = path::ParallelPath(std::make_shared<const path::Path>(path::Path::Circle({0, 0}, radius, omega_r < 0)), 0.0);
  const double sigma = omega_r >= 0.0 ? 1.0 : -1.0;
  const double phi0 = 0.3 + sigma * z(2) / radius;
  const Pose2 start = testing::PolarStart(phi0, radius + sigma * z(0) / std::cos(z(1)), z(1), omega_r);
  sim::UnicyclePlant plant({start}, 400);
  const Twist2 cmd = CommandFromInput(u, z(1), StepReference{ReferenceSpeed(radius, omega_r), omega_r});
  plant.Step(std::span<const Twist2>(&cmd, 1), T);
  const ErrorState e = PathFollowingError(plant.poses()[0], path, phi0);
  return {e.x(1), e.x(2), e.arc - sigma * radius * (0.3 + omega_r * T)};
}

TEST(ClosedLoopCheck, PlantModelIsTheUnicycleLinearized) {
  // Finite differences of the nonlinear plant agree with the ZOH-discretized linear plant to O(delta).
  constexpr double kDelta = 1e-5;
  constexpr double kRelTol = 1e-3;  // measured mismatch 1e-5 relative (second-order terms at delta = 1e-5)
  for (double omega_r : {1.5, -0.7}) {
    const double radius = 2.0, T = 0.15;
    const PlantLinearization pl = TruePlantModel(radius, omega_r, T, ErrorDefinition::kPathFollowing);
    const Eigen::Vector3d z0 = NonlinearStep(radius, omega_r, T, Eigen::Vector3d::Zero(), Eigen::Vector2d::Zero());
    EXPECT_LT(z0.norm(), 1e-9);
    for (int k = 0; k < 5; ++k) {
      Eigen::Vector3d z = Eigen::Vector3d::Zero();
      Eigen::Vector2d u = Eigen::Vector2d::Zero();
      if (k < 3) z(k) = kDelta; else u(k - 3) = kDelta;
      const Eigen::Vector3d got = (NonlinearStep(radius, omega_r, T, z, u) - z0) / kDelta;
      const Eigen::Vector3d want = k < 3 ? Eigen::Vector3d(pl.A.col(k)) : Eigen::Vector3d(pl.B.col(k - 3));
      EXPECT_LT((got - want).norm(), kRelTol * std::max(1.0, want.norm())) << "omega_r " << omega_r << " column " << k
                                                                           << "\n got " << got.transpose()
                                                                           << "\nwant " << want.transpose();
    }
  }
}

TEST(ClosedLoopCheck, NeutralRotationIsRemoved) {
  // The full matrix has the formation's common rotation as an eigenvalue 1; the report leaves it out.
  const DmpcParams p = testing::PaperParams({});
  const Eigen::MatrixXd a = ClosedLoopMatrix(p, ErrorDefinition::kPathFollowing);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(9);
  for (int i = 0; i < 3; ++i) v(3 * i + 2) = p.radii[static_cast<std::size_t>(i)];
  EXPECT_LT((a * v - v).norm(), 1e-12);
  const ClosedLoopReport r = CheckClosedLoop(p, ErrorDefinition::kPathFollowing);
  EXPECT_EQ(r.states, 8);
  EXPECT_LT(r.spectral_radius, 1.0);
}

// The check's verdicts on the paper's scenario follow docs/controller.md's sweep on the unicycle: the paper's
// omega model works at w = 100 and 300 and fails from w = 1000 on; the speed model works throughout.
TEST(ClosedLoopCheck, AgreesWithThePaperScenarioSweep) {
  constexpr double kPaperRhoMax = 0.99;  // measured 0.9847 (w = 100): stable, and no "barely stable" warning
  for (double w : {100.0, 300.0, 1000.0, 1e4}) {
    testing::ScenarioOptions o;
    o.w = w;
    const double rho_omega = CheckClosedLoop(testing::PaperParams(o), ErrorDefinition::kPathFollowing).spectral_radius;
    o.arc_progress = ArcProgress::kSpeed;
    const double rho_speed = CheckClosedLoop(testing::PaperParams(o), ErrorDefinition::kPathFollowing).spectral_radius;
    std::printf("[measured] paper scenario w = %g: rho omega %.6f, speed %.6f\n", w, rho_omega, rho_speed);
    if (w < 1000.0) EXPECT_LT(rho_omega, kPaperRhoMax);
    else EXPECT_GT(rho_omega, 1.0);
    EXPECT_LT(rho_speed, kPaperRhoMax);
  }
}

// Max over the chain's two edges of |s_ij - s^R_ij| [m] after `duration` [s] on the unicycle, from a start
// 0.1 m / 0.05 rad off the formation.
double FormationErrorAfter(const DmpcParams& p, double duration) {
  ControllerConfig cfg;
  cfg.params = p;
  std::vector<Pose2> poses;
  for (int i = 0; i < p.N; ++i) {
    const double r = p.radii[static_cast<std::size_t>(i)];
    poses.push_back(testing::PolarStart((1 - i) * kPi / 6.0 + 0.05 * i, r + 0.1, 0.05, p.omega_r));
  }
  DmpcController ctl(cfg, poses);
  sim::UnicyclePlant plant(poses, testing::kPlantSubsteps);
  std::vector<Twist2> cmd(static_cast<std::size_t>(p.N));
  double err = 0.0;
  const auto steps = std::llround(duration / p.T);
  for (long long k = 0; k <= steps; ++k) {
    ctl.Step(plant.poses(), static_cast<double>(k) * p.T, cmd);
    const auto& e = ctl.errors();
    err = 0.0;
    for (const Coupling& c : p.couplings)
      err = std::max(err, std::abs(p.R_base * (e[c.i].arc / p.radii[c.i] - e[c.j].arc / p.radii[c.j]) - c.s_ref));
    plant.Step(cmd, p.T);
  }
  return err;
}

// The rovers: 3/2/3 m circles at omega_r = 0.5 rad/s, P = 10, M = 5. With the paper's omega model the
// linearized closed loop is unstable, and the unicycle run from a small error drifts off; with speed it is
// stable and the run converges.
TEST(ClosedLoopCheck, UnstableConfigurationIsDetectedAndSpeedCuresIt) {
  constexpr double kDivergedM = 0.5;     // measured: omega ends metres off (see [measured])
  constexpr double kConvergedM = 1e-3;   // measured: speed ends below 1e-6 m
  const DmpcParams omega = Team({3.0, 2.0, 3.0}, 0.5, ArcProgress::kOmega, 100.0, 10, 5);
  const DmpcParams speed = Team({3.0, 2.0, 3.0}, 0.5, ArcProgress::kSpeed, 100.0, 10, 5);
  const ClosedLoopReport ro = CheckClosedLoop(omega, ErrorDefinition::kPathFollowing);
  const ClosedLoopReport rs = CheckClosedLoop(speed, ErrorDefinition::kPathFollowing);
  const double eo = FormationErrorAfter(omega, 60.0), es = FormationErrorAfter(speed, 60.0);
  std::printf("[measured] rovers 3/2/3 m, omega_r 0.5: rho omega %.6f (error after 60 s %.3g m), speed %.6f (%.3g m)\n",
              ro.spectral_radius, eo, rs.spectral_radius, es);
  EXPECT_FALSE(ro.stable());
  EXPECT_TRUE(rs.stable());
  EXPECT_FALSE(rs.barely_stable());
  EXPECT_GT(eo, kDivergedM);
  EXPECT_LT(es, kConvergedM);
}

TEST(ClosedLoopCheck, WeakCouplingIsBarelyStable) {
  // w = 1 against Q = 100: the formation error decays with a time constant of minutes.
  const ClosedLoopReport r = CheckClosedLoop(Team({3.0, 2.0, 3.0}, 0.5, ArcProgress::kSpeed, 1.0, 3, 1),
                                             ErrorDefinition::kPathFollowing);
  std::printf("[measured] rovers, w = 1: rho %.6f\n", r.spectral_radius);
  EXPECT_TRUE(r.stable());
  EXPECT_TRUE(r.barely_stable());
}

TEST(ClosedLoopCheck, TrajectoryDefinitionUsesTheModelPlant) {
  // With the trajectory definition the plant is eq. 7 itself; the paper's scenario is stable there.
  const ClosedLoopReport r = CheckClosedLoop(testing::PaperParams({}), ErrorDefinition::kTrajectory);
  EXPECT_EQ(r.states, 9);
  EXPECT_LT(r.spectral_radius, 0.9);  // measured 0.7776
}

}  // namespace
}  // namespace formsim::control
