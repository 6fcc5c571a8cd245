// The start-up spectral radii computed iteratively for large teams (issue 14): rho(G^-1 T) of the Nash
// iteration (JacobiRho, restarted Lanczos / Arnoldi) and the DMPC closed loop (CheckClosedLoop, Arnoldi on
// the closed-loop operator) against the dense eigenvalue solves they replace above 200 / 64 robots.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "formsim/control/nash.hpp"
#include "formsim/control/stability.hpp"
#include "problem_gen.hpp"

namespace formsim::control {
namespace {

// The requirement: the reported figure exact to 1e-9. Measured differences between the two methods:
// rho(W D) <= 3e-15, closed loop <= 2e-13 (round-off of the dense QR reduction); both far inside.
constexpr double kExactTo = 1e-9;

Eigen::VectorXd Ds(const DmpcParams& p) {
  const DmpcProblem pb(p);
  Eigen::VectorXd d(p.N);
  for (RobotId i = 0; i < p.N; ++i) d(i) = pb.local(i).psi().dot(pb.local(i).G().llt().solve(pb.local(i).psi()));
  return d;
}

// A generated team as swarm_100.yaml: rings of one robot per metre from 2 m, chain or ring-per-ring graph,
// Q = 100 I, S = I, w = 100, omega_r = 0.25 rad/s, R = 2 m, P = 3, M = 1.
DmpcParams Swarm(int n, bool rings, ArcProgress ap = ArcProgress::kOmega, double omega_r = 0.25) {
  DmpcParams p;
  p.N = n;
  p.P = 3;
  p.M = 1;
  p.T = 0.15;
  p.omega_r = omega_r;
  p.R_base = 2.0;
  p.arc_progress = ap;
  std::vector<int> ring_first;
  for (int k = 0, placed = 0; placed < n; ++k) {
    const double r = 2.0 + k;
    const int cap = std::min(n - placed, static_cast<int>(std::floor(2.0 * std::numbers::pi * r)));
    ring_first.push_back(placed);
    for (int j = 0; j < cap; ++j) p.radii.push_back(r);
    placed += cap;
  }
  ring_first.push_back(n);
  p.Q.assign(static_cast<std::size_t>(n), 100.0 * Eigen::Matrix3d::Identity());
  p.S.assign(static_cast<std::size_t>(n), Eigen::Matrix2d::Identity());
  auto edge = [&](int i, int j) {
    p.couplings.push_back({i, j, 100.0, 0.0});
    p.couplings.push_back({j, i, 100.0, 0.0});
  };
  if (!rings) {
    for (int i = 0; i + 1 < n; ++i) edge(i, i + 1);
    return p;
  }
  for (std::size_t k = 0; k + 1 < ring_first.size(); ++k) {
    const int a = ring_first[k], b = ring_first[k + 1] - 1;
    for (int i = a; i < b; ++i) edge(i, i + 1);
    if (b - a >= 2) edge(b, a);
    if (k > 0) edge(ring_first[k - 1], a);
  }
  return p;
}

TEST(ScalableRho, JacobiRhoIterativeEqualsDenseOnChainsRingsAndRandomGraphs) {
  using testing::Graph;
  for (const Graph g : {Graph::kChain, Graph::kRing, Graph::kRandom}) {
    const int n = g == Graph::kRandom ? 60 : 300;
    const DmpcParams p = testing::MakeRandomCase(7, n, 3, 2, g).params;
    const Eigen::VectorXd d = Ds(p);
    const double dense = JacobiRho(d, p.couplings, RhoMethod::kDense);
    const double iter = JacobiRho(d, p.couplings, RhoMethod::kIterative);
    EXPECT_GT(dense, 0.0);
    EXPECT_NEAR(iter, dense, kExactTo * dense) << "graph " << static_cast<int>(g);
  }
}

TEST(ScalableRho, JacobiRhoIterativeEqualsDenseForAsymmetricWeights) {
  const DmpcParams p = testing::MakeRandomCase(11, 250, 3, 1, testing::Graph::kChain, /*asymmetric=*/true).params;
  const Eigen::VectorXd d = Ds(p);
  const double dense = JacobiRho(d, p.couplings, RhoMethod::kDense);
  EXPECT_NEAR(JacobiRho(d, p.couplings, RhoMethod::kIterative), dense, kExactTo * dense);
}

TEST(ScalableRho, SwarmTeamsReportTheDenseFigure) {
  for (const bool rings : {false, true}) {
    const DmpcParams p = Swarm(400, rings);
    const Eigen::VectorXd d = Ds(p);
    EXPECT_NEAR(JacobiRho(d, p.couplings, RhoMethod::kIterative), JacobiRho(d, p.couplings, RhoMethod::kDense), kExactTo);
  }
}

TEST(ScalableRho, ClosedLoopIterativeEqualsDense) {
  for (const bool rings : {false, true})
    for (const auto def : {ErrorDefinition::kPathFollowing, ErrorDefinition::kTrajectory})
      for (const auto ap : {ArcProgress::kOmega, ArcProgress::kSpeed}) {
        const DmpcParams p = Swarm(40, rings, ap);
        const ClosedLoopReport dense = CheckClosedLoop(p, def, RhoMethod::kDense);
        const ClosedLoopReport iter = CheckClosedLoop(p, def, RhoMethod::kIterative);
        EXPECT_EQ(iter.states, dense.states);
        EXPECT_NEAR(iter.spectral_radius, dense.spectral_radius, kExactTo)
            << "rings " << rings << " def " << static_cast<int>(def) << " ap " << static_cast<int>(ap);
      }
}

// The default (kAuto) path at 100 robots, where the iterative solve is taken: the chain of swarm_1000.yaml
// (omega_r = 0.15 rad/s) has its dominant modes in a cluster just below 1 (1 - 1.7e-5, 1 - 6.5e-5, ...) and a
// better separated complex pair of modulus 0.999699, on which Arnoldi for the largest modulus alone stopped
// (it reported 0.999699; the dense figure is 0.999983). Rings of the same team for the other structure.
TEST(ScalableRho, ClosedLoopDefaultPathEqualsDenseOnClusteredChains) {
  for (const bool rings : {false, true})
    for (const auto ap : {ArcProgress::kOmega, ArcProgress::kSpeed}) {
      const DmpcParams p = Swarm(100, rings, ap, 0.15);
      const ClosedLoopReport dense = CheckClosedLoop(p, ErrorDefinition::kPathFollowing, RhoMethod::kDense);
      const ClosedLoopReport def = CheckClosedLoop(p, ErrorDefinition::kPathFollowing);
      EXPECT_EQ(def.states, dense.states);
      EXPECT_NEAR(def.spectral_radius, dense.spectral_radius, kExactTo) << "rings " << rings << " ap " << static_cast<int>(ap);
    }
}

TEST(ScalableRho, ClosedLoopIterativeEqualsDenseOnRandomTeams) {
  // Random radii, weights and SPD Q, S (problem_gen.hpp), P = 3, M = 2 (two inputs per plan step). Their
  // closed loops are unstable with isolated dominant eigenvalues (|lambda| 1.8-1.9) far from 1: the
  // largest-modulus Arnoldi finds them, the shift-invert about 1 does not.
  for (unsigned seed : {3u, 4u}) {
    const DmpcParams p = testing::MakeRandomCase(seed, 30, 3, 2, testing::Graph::kRing).params;
    const ClosedLoopReport dense = CheckClosedLoop(p, ErrorDefinition::kPathFollowing, RhoMethod::kDense);
    EXPECT_NEAR(CheckClosedLoop(p, ErrorDefinition::kPathFollowing, RhoMethod::kIterative).spectral_radius,
                dense.spectral_radius, kExactTo) << "seed " << seed;
  }
}

}  // namespace
}  // namespace formsim::control

namespace formsim::control {
namespace {

// team.weight: 0 with 300 robots or more (issue 24): every coupling weighs 0, so nothing couples the robots and
// rho = 0; the Lanczos iteration on the zero matrix broke down ("TridiagEigen: eigen decomposition failed",
// a run ending in exit 1) where the dense solve below 200 robots gave 0.
TEST(ScalableRho, ZeroWeightsGiveZeroAtEverySize) {
  for (const int n : {50, 300, 1000}) {
    DmpcParams p = Swarm(n, false);
    for (Coupling& c : p.couplings) c.w = 0.0;
    const Eigen::VectorXd d = Eigen::VectorXd::Ones(n);
    EXPECT_EQ(JacobiRho(d, p.couplings, RhoMethod::kIterative), 0.0) << n;
    EXPECT_EQ(JacobiRho(d, p.couplings, RhoMethod::kAuto), 0.0) << n;
  }
}

}  // namespace
}  // namespace formsim::control
