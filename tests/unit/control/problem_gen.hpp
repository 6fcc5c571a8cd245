// Seeded random DMPC problems for the property tests (chain, ring, star and random graphs).
#pragma once
#include <random>
#include <vector>

#include "formsim/control/params.hpp"

namespace formsim::control::testing {

enum class Graph { kChain, kRing, kStar, kRandom };

struct RandomCase {
  DmpcParams params;
  std::vector<Eigen::Vector3d> x;
  std::vector<double> s;
};

inline Eigen::MatrixXd RandomSpd(std::mt19937& rng, int n, double scale) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Eigen::MatrixXd A(n, n);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) A(r, c) = U(rng);
  return scale * (A * A.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n));
}

// N robots, horizons P/M, graph `g`; symmetric weights unless `asymmetric`.
inline RandomCase MakeRandomCase(unsigned seed, int N, int P, int M, Graph g, bool asymmetric = false,
                                 ArcProgress ap = ArcProgress::kOmega, Tail tail = Tail::kHold) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0), Rr(0.5, 3.0), Wr(1.0, 300.0);
  RandomCase c;
  DmpcParams& p = c.params;
  p.N = N;
  p.P = P;
  p.M = M;
  p.T = 0.15;
  p.omega_r = (seed % 2 == 0) ? 1.5 : -1.2;
  p.R_base = 1.0;
  p.tail = tail;
  p.arc_progress = ap;
  p.eps = 1e-12;
  p.max_iter = 100000;
  for (int i = 0; i < N; ++i) {
    p.radii.push_back(Rr(rng));
    p.Q.push_back(RandomSpd(rng, 3, 30.0));
    p.S.push_back(RandomSpd(rng, 2, 1.0));
  }
  std::vector<std::pair<int, int>> edges;
  for (int i = 0; i + 1 < N; ++i)
    if (g == Graph::kChain || g == Graph::kRing) edges.push_back({i, i + 1});
  if (g == Graph::kRing && N > 2) edges.push_back({N - 1, 0});
  if (g == Graph::kStar)
    for (int i = 1; i < N; ++i) edges.push_back({0, i});
  if (g == Graph::kRandom)
    for (int i = 0; i < N; ++i)
      for (int j = i + 1; j < N; ++j)
        if (U(rng) > 0.3) edges.push_back({i, j});
  for (auto [i, j] : edges) {
    const double w = Wr(rng), sr = U(rng);
    p.couplings.push_back({i, j, w, sr});
    p.couplings.push_back({j, i, asymmetric ? Wr(rng) : w, -sr});
  }
  for (int i = 0; i < N; ++i) {
    c.x.emplace_back(0.3 * U(rng), 0.3 * U(rng), 0.3 * U(rng));
    c.s.push_back(p.radii[static_cast<std::size_t>(i)] * 2.0 * U(rng));
  }
  return c;
}

}  // namespace formsim::control::testing
