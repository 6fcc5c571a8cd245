// A small dense strictly convex QP solver: Goldfarb-Idnani's dual active-set method (Math. Prog. 27, 1983),
//   minimize 1/2 u^T G u + g^T u  subject to  A u <= b  (m rows)  and  Aeq u = beq  (optional),
// with G (n x n) symmetric positive definite, fixed at setup (Cholesky factor and J = L^{-T} computed once).
// Per solve: g, A, b (and Aeq, beq) in, u out; allocation-free (every work array is sized at setup).
// Warm start: the constraints active at the previous solve are tried first (any violated constraint may be
// added in the dual method, so the order changes the path, never the answer). Statuses are values.
#pragma once
#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <span>
#include <vector>

namespace formsim::control {

enum class QpStatus { kSolved, kMaxIterations, kInfeasible };

// A row a^T u <= b is violated when b - a^T u < -kQpViolationTol (1 + |b|) (units of the row). Tighter than
// the 1e-8 agreement the tests ask of the solution; loose enough not to chase round-off (slacks of active
// rows sit at ~1e-16 relative). Exposed so that a caller's own feasibility pre-check agrees with the solver.
inline constexpr double kQpViolationTol = 1e-12;
const char* ToString(QpStatus s);

struct QpResult {
  QpStatus status = QpStatus::kSolved;
  int iterations = 0;      // add/drop steps of the active set (0: the unconstrained minimizer was feasible)
  int active_count = 0;    // inequality rows in the final active set
  double objective = 0.0;  // 1/2 u^T G u + g^T u at the returned u
};

class DenseQp {
 public:
  DenseQp() = default;
  // Setup: G (n x n, SPD), at most `max_ineq` inequality and `max_eq` equality rows, and a cap on the
  // add/drop steps per solve (0: 10 (n + max_ineq + max_eq) + 10). Allocates. Returns false (and the solver
  // is unusable) when G is not positive definite.
  bool Setup(const Eigen::MatrixXd& G, int max_ineq, int max_eq = 0, int max_iterations = 0);

  // A new G of the same size (the row counts of Setup kept): refactored in place, the warm start forgotten.
  // Allocation-free. Returns false (and the solver is unusable) when G is not positive definite.
  bool Refactor(const Eigen::MatrixXd& G);

  int num_variables() const { return n_; }

  // Solves with inequalities A u <= b (A: m x n, b: m, m <= max_ineq; rows with b = +inf are never active).
  // u: out (n). On kInfeasible / kMaxIterations u is the last iterate (it satisfies the active rows only).
  // Allocation-free.
  QpResult Solve(const Eigen::Ref<const Eigen::VectorXd>& g, const Eigen::Ref<const Eigen::MatrixXd>& A,
                 const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Ref<Eigen::VectorXd> u);
  // The same with equality rows Aeq u = beq (Aeq: me x n, me <= max_eq).
  QpResult Solve(const Eigen::Ref<const Eigen::VectorXd>& g, const Eigen::Ref<const Eigen::MatrixXd>& A,
                 const Eigen::Ref<const Eigen::VectorXd>& b, const Eigen::Ref<const Eigen::MatrixXd>& Aeq,
                 const Eigen::Ref<const Eigen::VectorXd>& beq, Eigen::Ref<Eigen::VectorXd> u);

  // Inequality rows active at the end of the last solve (indices into A), in the order they were added.
  std::span<const int> active_set() const { return {warm_.data(), static_cast<std::size_t>(warm_count_)}; }
  // Lagrange multiplier (>= 0) of active_set()[k] after the last solve.
  double multiplier(int k) const { return mult_(me_ + k); }
  // Forget the previous active set: the next solve starts from the unconstrained minimizer alone.
  void ResetWarmStart() { warm_count_ = 0; }

 private:
  bool AddConstraint();                 // appends the row whose J^T normal is in d_ to the QR of the active set
  void DeleteConstraint(int row);       // removes active row `row` (an index into A) and restores R, J
  void Direction(const Eigen::VectorXd& np);  // d = J^T np, z = J2 d2, r = R^{-1} d1
  void Restart();                       // x = -G^{-1} g, empty active set (J, R reset)

  int n_ = 0;
  int max_ineq_ = 0;
  int max_eq_ = 0;
  int max_iter_ = 0;
  Eigen::MatrixXd G_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::MatrixXd J0_;  // L^{-T}
  // Work arrays (sized at setup).
  Eigen::MatrixXd J_, R_;
  Eigen::VectorXd x_, d_, z_, r_, np_, s_, mult_, gx_;
  Eigen::MatrixXd no_eq_;  // (0 x n), for the solve without equalities
  Eigen::VectorXd no_beq_;
  std::vector<int> active_;   // active rows: -1 - k for equality k, else the inequality index
  std::vector<char> in_set_;  // per inequality row: 1 when active
  std::vector<char> excluded_;  // per inequality row: 1 when left out after a degenerate add
  std::vector<int> warm_;     // the previous solve's active inequality rows
  int warm_count_ = 0;
  int iq_ = 0;                // size of the active set (equalities first)
  int me_ = 0;                // equalities in this solve
  double r_norm_ = 1.0;
  bool factor_dirty_ = false;  // J_, R_, in_set_ changed since the last reset
};

}  // namespace formsim::control
