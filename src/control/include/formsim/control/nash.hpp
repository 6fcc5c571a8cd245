// The whole DMPC problem of N robots: their local problems, the Nash iteration of Algorithm 1 (block
// Jacobi), its convergence condition (eq. 17-19), and for comparison the exact Nash fixed point and a
// centralized MPC. Stacked plans U = [u-tilde_0; ...; u-tilde_{N-1}] have N * 2M entries.
#pragma once
#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>

#include <memory>
#include <span>
#include <vector>

#include "formsim/control/local_problem.hpp"
#include "formsim/control/params.hpp"

namespace formsim::control {

// Convergence condition of eq. 19: rho(G^{-1} T) < 1 guarantees the Nash iteration converges.
struct ConvergenceReport {
  double spectral_radius = 0.0;  // rho(G^{-1} T)
  double gershgorin_bound = 0.0;  // max_i d_i sum_j w_ij >= rho, with d_i = Psi_i G_i^{-1} Psi_i^T (< 1 for valid params)
  bool guaranteed = true;         // spectral_radius < 1
};

// rho(G^{-1} T) of dense G (block diagonal, invertible) and T, by a general eigenvalue solve.
double JacobiSpectralRadius(const Eigen::MatrixXd& G, const Eigen::MatrixXd& T);

// rho(G^{-1} T) = rho(W D) from d_i = Psi_i G_i^{-1} Psi_i^T (N) and the couplings (W): kDense solves the
// N x N eigenvalue problem (O(N^3)); kIterative uses restarted Lanczos (W symmetric) or Arnoldi on the sparse
// matrix (O(N) per iteration; equal to the dense figure to 1e-12, tested); kAuto is dense up to 200 robots.
enum class RhoMethod { kAuto, kDense, kIterative };
double JacobiRho(const Eigen::VectorXd& d, std::span<const Coupling> couplings, RhoMethod method = RhoMethod::kAuto);

// Logs rho through formsim::Logger() (info when < 1, warn when >= 1) and returns the report for `rho`, `bound`.
ConvergenceReport ReportConvergence(double rho, double bound);

class DmpcProblem {
 public:
  // Validates `p` (throws InputError listing every problem), builds every local problem, and computes and
  // logs rho(G^{-1} T). Allocates.
  explicit DmpcProblem(DmpcParams p);

  const DmpcParams& params() const { return params_; }
  int N() const { return params_.N; }
  int nu() const { return 2 * params_.M; }                 // inputs per robot, 2M
  int size() const { return params_.N * 2 * params_.M; }   // N * 2M
  const LocalProblem& local(RobotId i) const { return locals_[static_cast<std::size_t>(i)]; }
  const ConvergenceReport& convergence() const { return convergence_; }
  // Input limits: the command robot i applied at the previous control step (for its acceleration rows).
  void SetPreviousCommand(RobotId i, const Twist2& cmd) { locals_[static_cast<std::size_t>(i)].SetPreviousCommand(cmd); }
  // Paths: robot i's local problem relinearized about its reference over the horizon (LocalProblem::Relinearize),
  // and its neighbour k's progress gains. Each robot's controller steps only its own.
  bool Relinearize(RobotId i, std::span<const StepReference> steps, const ProgressGains& gains) {
    return locals_[static_cast<std::size_t>(i)].Relinearize(steps, gains);
  }
  void SetNeighbourGains(RobotId i, int k, const ProgressGains& gains) {
    locals_[static_cast<std::size_t>(i)].SetNeighbourGains(k, gains);
  }
  // A formation change (world events): robot i's couplings become `own` (each with c.i == i, in the order its
  // local problem takes its neighbours); its local problem is set up again about its nominal reference (its
  // controller relinearizes it at its next step). Not validated: the world's checks ran at load. rho(G^{-1} T)
  // is that of the old graph until UpdateConvergence. Allocates.
  void SetCouplings(RobotId i, std::span<const Coupling> own);
  // Computes and logs rho(G^{-1} T) for the couplings now (after the SetCouplings of one formation change).
  const ConvergenceReport& UpdateConvergence();
  // Increases whenever a local problem is rebuilt or relinearized (joint solvers rebuild themselves then).
  long long revision() const;
  bool constrained() const;  // any robot has limits

  // Dense G = diag(G_i) and T (T(i,j) = T_ij = w_ij Psi_i^T R T F-tilde_j), both (N 2M x N 2M), for checks.
  Eigen::MatrixXd DenseG() const;
  Eigen::MatrixXd DenseT() const;
  // H x + Pi (N 2M) of eq. 19 for error states x (N) and progress sigma (N) on the base path [m].
  Eigen::VectorXd ConstantTerm(std::span<const Eigen::Vector3d> x, std::span<const double> sigma) const;
  // J_i at stacked plans U (each robot's neighbours' plans taken from U).
  double LocalCost(RobotId i, std::span<const Eigen::Vector3d> x, std::span<const double> sigma,
                   const Eigen::VectorXd& U) const;
  // sum_i J_i at U.
  double TotalCost(std::span<const Eigen::Vector3d> x, std::span<const double> sigma, const Eigen::VectorXd& U) const;
  // Progress on the base path of robots on the paper's circles from their arcs s_i on their own circles:
  // sigma_i = (R / R_i) s_i (N), as eq. 10 has it.
  std::vector<double> ProgressFromArcs(std::span<const double> s) const;

 private:
  void ComputeConvergence();
  DmpcParams params_;
  std::vector<LocalProblem> locals_;
  ConvergenceReport convergence_;
  long long replaced_revisions_ = 0;  // revisions of local problems since replaced (SetCouplings), plus one each
};

enum class NashStatus { kConverged, kMaxIter };
const char* ToString(NashStatus s);

// Outcome of one Nash iteration (a value, never an exception).
struct NashResult {
  NashStatus status = NashStatus::kMaxIter;
  int iterations = 0;          // rounds run, including the last
  double last_change = 0.0;    // max_i ||u_i^{p+1} - u_i^p||_2 of the last round
  // Input limits (zero without them): over all rounds, local QP solves, those whose status was not
  // kSolved, and their add/drop steps; in the last round, robots with an active limit and active rows.
  int qp_solves = 0;
  int qp_not_solved = 0;
  long qp_iterations = 0;
  int active_robots = 0;
  int active_rows = 0;
};

// Workspace of the in-process Nash iteration; one per problem, which must outlive it. The solve is
// allocation-free.
class NashSolver {
 public:
  explicit NashSolver(const DmpcProblem& problem);
  NashSolver(const NashSolver&) = delete;  // plans_ point into U_prev_
  NashSolver& operator=(const NashSolver&) = delete;
  NashSolver(NashSolver&&) = default;
  NashSolver& operator=(NashSolver&&) = default;
  // Algorithm 1 as block Jacobi: in round p+1 every robot solves eq. 16 against its neighbours' round-p
  // plans; stops when max_i ||u_i^{p+1} - u_i^p||_2 <= eps (converged) or after max_iter rounds.
  // U: in, the warm start U^0 (N 2M); out, U^{p+1} of the last round.
  NashResult Solve(std::span<const Eigen::Vector3d> x, std::span<const double> sigma, Eigen::Ref<Eigen::VectorXd> U);
  // Each robot's local solve in the last round of the last Solve (N); its active rows are
  // problem.local(i).active_set().
  std::span<const LocalSolveInfo> last_round() const { return last_round_; }

 private:
  const DmpcProblem* problem_;
  std::vector<LocalSolveInfo> last_round_;
  Eigen::VectorXd U_prev_;
  std::vector<NeighbourPlan> plans_;   // all robots' neighbour plans, robot i's at offsets_[i]
  std::vector<std::size_t> offsets_;   // N + 1
};

// The exact Nash fixed point: (G + T) U = -(H x + Pi), factored (sparse LU) at construction. The problem
// must outlive it.
class FixedPointSolver {
 public:
  explicit FixedPointSolver(const DmpcProblem& problem);
  Eigen::VectorXd Solve(std::span<const Eigen::Vector3d> x, std::span<const double> sigma) const;

 private:
  const DmpcProblem* problem_;
  Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> lu_;
};

// Centralized MPC: one joint minimization of sum_i J_i over U (sparse LDL^T of the joint Hessian, factored
// at construction, and again by Refresh when the local problems were relinearized). The problem must outlive it.
class CentralizedSolver {
 public:
  explicit CentralizedSolver(const DmpcProblem& problem);
  Eigen::VectorXd Solve(std::span<const Eigen::Vector3d> x, std::span<const double> sigma) const;
  const Eigen::SparseMatrix<double>& hessian() const { return hessian_; }  // (N 2M x N 2M), half of d2(sum J)/dU2
  // g (N 2M) with sum_i J_i = U^T hessian U + 2 g^T U + const at error states x and progress sigma; Solve
  // returns -hessian^{-1} g.
  Eigen::VectorXd LinearTerm(std::span<const Eigen::Vector3d> x, std::span<const double> sigma) const;
  // Rebuilds and refactors the joint Hessian if a local problem changed since (DmpcProblem::revision). True if it did.
  bool Refresh();

 private:
  void Build();
  const DmpcProblem* problem_;
  long long revision_ = 0;
  Eigen::SparseMatrix<double> hessian_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt_;
};

}  // namespace formsim::control
