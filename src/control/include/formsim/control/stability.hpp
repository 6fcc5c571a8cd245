// Checks of a formation problem that can be made before a run, from the parameters alone (pure, Eigen only):
//  * consistency of the desired separations around every cycle of the formation graph (a spanning tree and
//    its fundamental cycles: a consistent graph has potentials phi with s^R_ij = phi_i - phi_j);
//  * the closed loop of the unconstrained DMPC linearized about the formation: the Nash fixed point is a
//    linear feedback u = K z on the error states z = (y_e, alpha_e, s_i - offset) (or (x_e, y_e, alpha_e) for the
//    trajectory definition); its spectral radius per control step, without the neutral mode of the whole
//    formation turning together. The derivation is in docs/controller.md ("Closed-loop stability check").
#pragma once
#include <span>
#include <vector>

#include "formsim/control/controller.hpp"
#include "formsim/control/nash.hpp"
#include "formsim/control/params.hpp"

namespace formsim::control {

// Two desired separations that agree to this much are taken as equal around a cycle [m]. World files
// write separations as decimal expansions of multiples of pi (17 significant digits): their round-off around
// a ring of a few robots is 1e-15 m.
constexpr double kCycleToleranceM = 1e-6;

// An undirected formation edge: s^R_ij [m] on the base path, s^R_ji = -s^R_ij.
struct SeparationEdge {
  int i = 0;
  int j = 0;
  double separation = 0.0;
};

// One fundamental cycle whose separations do not add up to zero.
struct CycleInconsistency {
  std::vector<int> robots;  // the cycle i -> j -> ... -> i of the closing edge (i, j); front() == back()
  int closing_edge = -1;    // index (into the edge list) of the non-tree edge that closes the cycle
  double sum = 0.0;         // sum of the oriented separations around the cycle [m] (0 when consistent)
  double consistent_value = 0.0;  // the closing edge's separation (as s^R_ij of that edge) that makes the sum 0 [m]
};

// Every fundamental cycle whose oriented sum exceeds `tolerance` [m], of the spanning forest that takes edges in
// list order (so in a ring listed 1-2, 2-3, ..., n-1 the last edge closes the cycle). Empty when the separations are consistent. N robots, ids 0..N-1.
std::vector<CycleInconsistency> FindInconsistentCycles(int N, std::span<const SeparationEdge> edges,
                                                       double tolerance = kCycleToleranceM);

// Above this spectral radius per control step the formation's closed loop counts as barely stable: its
// slowest mode then decays by less than 1/e in 1000 steps (150 s at T = 0.15 s, longer than any shipped run).
constexpr double kBarelyStableRho = 0.999;

struct ClosedLoopReport {
  double spectral_radius = 0.0;  // of the linearized closed loop per control step, neutral rotation removed
  int states = 0;                // dimension of the (reduced) closed-loop matrix
  bool stable() const { return spectral_radius < 1.0; }
  bool barely_stable() const { return spectral_radius >= kBarelyStableRho; }
};

// The plant the closed-loop check linearizes, per robot, continuous time (docs/controller.md):
//   path_following: z = (y_e, alpha_e, s~) with s~ = s_i - R_i omega_r t,
//     y_e' = v_r alpha_e,  alpha_e' = -(|omega_r|/R_i) y_e - (sigma/R_i) u1 + u2,  s~' = -omega_r y_e - u1
//     (sigma = sign(omega_r); s~ the arc along the circle in the direction of travel),
//     and the controller sees x = (0, y_e, alpha_e) (x_e is second order under the projection);
//   trajectory: z = x = (x_e, y_e, alpha_e) with eq. 7 (exact to first order there) and s~ = -x_e.
// It holds for the paper's circles (constant curvature and speed); on other paths the pre-run check applies it to
// each stretch of constant curvature as if the whole path were like it (runner/world_checks.cpp).
// Returns the discrete (ZOH over T) state matrix A and input matrix B of one robot's plant (3 x 3, 3 x 2).
struct PlantLinearization {
  Eigen::Matrix3d A;
  Matrix32 B;
};
PlantLinearization TruePlantModel(double radius, double omega_r, double T, ErrorDefinition definition);
// The same about a reference moving at v_r [m/s] on a path of constant `curvature` [1/m] (signed; on a circle
// travelled at omega_r, curvature = omega_r / v_r): y_e' = v_r alpha_e, alpha_e' = -k^2 v_r y_e - k u1 + u2,
// s~' = -k v_r y_e - u1.
PlantLinearization TruePlantModelAt(double v_r, double curvature, double T, ErrorDefinition definition);

// The closed-loop matrix (3N x 3N) of the stacked robot plants under the Nash fixed point of valid `p`
// (U = -(G + T)^{-1} (H x + Pi), first input of each plan), before the neutral modes are removed.
Eigen::MatrixXd ClosedLoopMatrix(const DmpcParams& p, ErrorDefinition definition);

// Its spectral radius without the neutral modes (one per connected component of the coupling graph, for
// path_following: every robot of the component advanced by the same angle, which changes no cost term).
// kDense: the dense 3N x 3N eigenvalue problem (O(N^3)); kIterative: the larger of shift-invert about 1 (the
// eigenvalues nearest 1, one sparse LU of the bordered closed loop) and a bounded Arnoldi for the largest modulus
// (isolated dominant eigenvalues), O(N) for chains (equal to the dense figure to 1e-9, tested); kAuto: dense up
// to 64 robots. The iterative solve falls back to the dense one if neither converges.
ClosedLoopReport CheckClosedLoop(const DmpcParams& p, ErrorDefinition definition, RhoMethod method = RhoMethod::kAuto);

}  // namespace formsim::control
