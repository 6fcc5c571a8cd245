// One robot's local MPC problem (eq. 11, 14-16): built once (G_i, H_i and the Cholesky factor of G_i at
// setup), then solved allocation-free against whatever neighbour plans the robot has heard.
// Inputs to Solve: own error state x_i (3), own progress sigma_i on the base path [m], each neighbour's
// {sigma_j [m], u-tilde_j (2M)}. Output: u-tilde_i (2M) = [u_i(k); ...; u_i(k+M-1)], each u = (u1 [m/s], u2 [rad/s]).
// On a path whose curvature changes (docs/controller.md, "Paths") the robot's controller relinearizes the
// problem each control step about the reference over the horizon (Relinearize): the model becomes time-varying
// and G_i, H_i and the factorization are rebuilt in place. On the paper's circles the reference never changes
// and nothing is rebuilt.
// With input limits (DmpcParams::constraints, issue 11) the same cost is minimized as a small dense QP
// (DenseQp) under linear rows on u-tilde built at setup; only their right-hand side changes per solve.
#pragma once
#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <array>
#include <span>
#include <string>
#include <vector>

#include "formsim/control/model.hpp"
#include "formsim/control/params.hpp"
#include "formsim/control/qp.hpp"

namespace formsim::control {

// What robot i knows of neighbour j at this Nash round (the content of j's message).
struct NeighbourPlan {
  RobotId id = -1;              // j
  double sigma = 0.0;           // sigma_j(k) [m], j's progress on the base path
  std::span<const double> u;    // u-tilde_j (2M values), j's latest plan
};

// Psi_i^T (2M) of eq. 14: the coupling row -R T F-tilde_i, where F-tilde_i = [F_i, 0, ..., 0] with
// F_i = [0, sign(omega_r)] (ArcProgress::kOmega, the paper) or [1/R_i, 0] (ArcProgress::kSpeed), on the paper's
// circles; -T [g_speed, 0, ...] or -T [0, g_yaw, ...] with the robot's progress gains otherwise.
Eigen::VectorXd CouplingRow(const DmpcParams& p, RobotId i);
// The same from progress gains (paths other than circles): into `psi` (2M), allocation-free.
void CouplingRowFromGains(ArcProgress progress, double T, const ProgressGains& g, Eigen::Ref<Eigen::VectorXd> psi);

// What one local solve did. Unconstrained problems (eq. 16 in closed form): constrained = false.
struct LocalSolveInfo {
  bool constrained = false;
  QpStatus status = QpStatus::kSolved;
  int iterations = 0;    // QP add/drop steps
  int active = 0;        // active rows at the solution
  bool relaxed = false;  // infeasible: solved again with rate rows dropped (status stays kInfeasible)
  int dropped_rows = 0;  // relaxed: how many rate rows were dropped (LocalProblem::Solve: as few as possible)
  // Keep-out (DmpcParams::keep_out): rows of this solve, those active at its solution, the slack t [m] (the
  // largest violation of a keep-out row the solution accepts: 0 when they can all be met), and whether the
  // keep-out rows were dropped because the input limits could not be met with them (then the input-limit
  // solve as without keep-out, with its own relaxation).
  int keep_out_rows = 0;
  int keep_out_active = 0;
  double slack = 0.0;
  bool keep_out_dropped = false;
};

// Which limit a constraint row is, at which step of the control horizon (for reports).
enum class LimitKind {
  kVMax, kVMin, kOmegaMax, kOmegaMin,
  kRightWheelMax, kRightWheelMin, kLeftWheelMax, kLeftWheelMin,  // v +- omega track/2 (right: +)
  kAccelVUp, kAccelVDown, kAccelOmegaUp, kAccelOmegaDown,         // v_k - v_{k-1} <= a T, >= -a T
};
struct ConstraintRow {
  LimitKind kind;
  int step;  // 0 .. M-1
};
// "v_max[0]", "left_wheel_min[2]", "accel_v_up[1]", ...
std::string RowName(const ConstraintRow& row);

// Smallest reciprocal condition number of a local Hessian G_i accepted (ValidateParams). Below it a solve with
// G_i loses more than 12 of double's ~16 digits, and Cholesky may fail outright: weights (Q, S, W) or T that
// span that many orders of magnitude. The shipped worlds' G_i have 3.9e-4 or more (turtlebot3_team; the paper's
// 0.64; tests/integration/test_world_checks.cpp), eight orders of magnitude above it.
inline constexpr double kMinHessianRcond = 1e-12;

// p.couplings grouped by robot i, each robot's in their order in p.couplings (valid parameters: 0 <= i < N).
class CouplingsByRobot {
 public:
  explicit CouplingsByRobot(const DmpcParams& p);
  std::span<const Coupling> of(RobotId i) const {
    const auto ui = static_cast<std::size_t>(i);
    return std::span<const Coupling>(sorted_).subspan(begin_[ui], begin_[ui + 1] - begin_[ui]);
  }

 private:
  std::vector<Coupling> sorted_;
  std::vector<std::size_t> begin_;  // robot i's are sorted_[begin_[i], begin_[i + 1])
};

class LocalProblem {
 public:
  // Setup for robot `i` of valid parameters `p` (see ValidateParams; not re-validated here), given its
  // couplings `own` (CouplingsByRobot(p).of(i): building all N robots' problems is then O(N + couplings)).
  // Allocates. Parameters whose G_i is not numerically positive definite (hessian_rcond() < kMinHessianRcond)
  // give an unusable problem: ValidateParams refuses them by building this, and Solve aborts on one.
  LocalProblem(const DmpcParams& p, RobotId i, std::span<const Coupling> own);

  // Reciprocal condition number of the nominal G_i (Eigen's LLT 1-norm estimate; 0 if its Cholesky factorization
  // fails). Relinearize does not update it.
  double hessian_rcond() const { return hessian_rcond_; }
  bool usable() const { return hessian_rcond_ >= kMinHessianRcond; }

  RobotId id() const { return id_; }
  int num_inputs() const { return nu_; }                           // 2M
  std::span<const RobotId> neighbours() const { return nbr_ids_; }  // eta_i, in the order Solve expects

  // The reference over the horizon (P steps) and this robot's progress gains at its place: the model, the
  // prediction, G_i, H_i and their factorization (and the constraint rows' right-hand sides) are rebuilt when
  // they differ from the current ones; nothing happens when they are equal. Allocation-free after the first
  // call (its constrained QP is refactored in place). Returns true if anything was rebuilt.
  bool Relinearize(std::span<const StepReference> steps, const ProgressGains& gains);
  // Neighbour number k's progress gains at its place (its coupling row Psi_j in Phi_ij). Allocation-free.
  void SetNeighbourGains(int k, const ProgressGains& gains);
  // The reference of step k (k < P) the problem is linearized about, and the robot's own progress gains.
  const StepReference& step_reference(int k) const { return steps_[static_cast<std::size_t>(k)]; }
  const ProgressGains& gains() const { return gains_; }
  // Counts the rebuilds (0 until the first Relinearize that changes something): a joint solver built on
  // the local problems rebuilds itself when it changes.
  long long revision() const { return revision_; }

  // Eq. 16: u_out (2M) = -G_i^{-1} (H_i x + Psi_i^T sum_j w_ij Phi_ij). `nbrs` in the order of neighbours(),
  // each u of size 2M (checked: a mismatch is a caller bug and aborts). With limits: the minimizer of the
  // same J_i subject to them (warm-started from the previous solve's active set). Allocation-free.
  LocalSolveInfo Solve(const Eigen::Vector3d& x, double sigma, std::span<const NeighbourPlan> nbrs,
                       Eigen::Ref<Eigen::VectorXd> u_out) const;

  // Input limits. constrained(): this robot has any. The command applied at the previous control step
  // feeds the acceleration rows of step 0; without one (the first step, or after Clear) they are left out.
  bool constrained() const { return constrained_; }
  void SetPreviousCommand(const Twist2& cmd);
  void ClearPreviousCommand() { have_prev_ = false; rhs_dirty_ = true; }
  const Eigen::MatrixXd& constraint_matrix() const { return A_; }  // (rows x 2M): rows . u-tilde <= b
  std::span<const ConstraintRow> constraint_rows() const { return rows_; }
  // b for measured heading error alpha_e [rad] (and the previous command, if set). Allocation-free.
  void ConstraintRhs(double alpha_e, Eigen::Ref<Eigen::VectorXd> b) const;
  // Rows active at the last solve (indices into constraint_rows()) of the input-limit QP (a solve with keep-out
  // rows has its own QP; its figures are in LocalSolveInfo).
  std::span<const int> active_set() const { return qp_.active_set(); }

  // Keep-out (DmpcParams::keep_out enabled): this control step's half-planes c . x_k >= d on the predicted error
  // states (BuildKeepOutRows), at most P * max_per_step (extra rows abort: a caller bug). Each becomes the row
  // -c^T B~_k u~ - t <= c^T A~_k x - d with one slack t >= 0 shared by every keep-out row, penalized by
  // slack_weight (t + t^2 / 2) in the same QP as the input limits. Call after Relinearize (the rows use this
  // step's A~, B~). Allocation-free. An empty span: no keep-out rows (the solve is then exactly the one without).
  bool keep_out() const { return keep_out_; }
  void SetKeepOut(std::span<const KeepOutRow> rows);
  int keep_out_rows() const { return ko_count_; }

  // J_i of eq. 14 at plan `u` (2M) given the same inputs as Solve [dimensionless cost]. Allocation-free
  // after the first call on a thread (its products go to thread-local scratch vectors).
  double Cost(const Eigen::Vector3d& x, double sigma, std::span<const NeighbourPlan> nbrs,
              const Eigen::Ref<const Eigen::VectorXd>& u) const;

  // Coupling residual Psi_i u + Phi_ij [m] for neighbour number k (in neighbours() order).
  double CouplingResidual(int k, double sigma, const NeighbourPlan& nbr, const Eigen::Ref<const Eigen::VectorXd>& u) const;

  const DiscreteModel& model() const { return model_; }
  const Prediction& prediction() const { return pred_; }
  const Eigen::MatrixXd& G() const { return G_; }      // (2M x 2M) B~^T Q~ B~ + S~ + sum_j w_ij Psi^T Psi
  const Eigen::MatrixXd& G0() const { return G0_; }    // (2M x 2M) B~^T Q~ B~ + S~ (G_i without coupling)
  const Eigen::MatrixXd& H() const { return H_; }      // (2M x 3)  B~^T Q~ A~
  const Eigen::VectorXd& psi() const { return psi_; }  // (2M) Psi_i^T
  // Data of neighbour number k: weight w_ij, s^R_ij [m], its progress gains and Psi_j^T (2M).
  struct Term {
    RobotId j;
    double w;
    double s_ref;
    ProgressGains gains_j;
    Eigen::VectorXd psi_j;
  };
  const std::vector<Term>& terms() const { return terms_; }

 private:
  RobotId id_;
  int nu_;
  int P_;
  double T_;
  Tail tail_;
  ArcProgress progress_;
  DiscreteModel model_;
  Prediction pred_;
  std::vector<StepReference> steps_;  // P: the reference each step is linearized about
  ProgressGains gains_;
  long long revision_ = 0;
  // Relinearize's workspace.
  std::vector<DiscreteModel> models_;
  std::vector<Eigen::Matrix3d> phi_;
  Eigen::MatrixXd bq_;  // (2M x 3P) B~^T Q~
  double wsum_ = 0.0;
  Eigen::MatrixXd Qt_;  // (3P x 3P) Q-tilde
  Eigen::MatrixXd St_;  // (2M x 2M) S-tilde
  Eigen::MatrixXd G0_;
  Eigen::MatrixXd G_;
  Eigen::MatrixXd H_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  double hessian_rcond_ = 0.0;
  Eigen::VectorXd psi_;
  std::vector<Term> terms_;
  std::vector<RobotId> nbr_ids_;

  void BuildConstraints(const InputConstraints& c, double T);
  void UpdateRowConstants();  // k0 of every row from its step's reference yaw rate
  // Rows: A_ u <= k0 + kc v_r,k cos(alpha_e) + kv v_prev + kw omega_prev (rows with kv or kw: +inf without a
  // previous command), k0 = c0 + cw omega_r,k with (v_r,k, omega_r,k) the reference of the row's step.
  bool constrained_ = false;
  Eigen::MatrixXd A_;
  std::vector<ConstraintRow> rows_;
  std::vector<std::array<double, 4>> rhs_;  // k0, kc, kv, kw per row
  std::vector<std::array<double, 2>> k0_;   // c0, cw per row
  struct SparseRow {  // the (at most two) entries of a row of A_
    int c0, c1;       // columns (c1 = -1: one entry)
    double a0, a1;
  };
  std::vector<SparseRow> sparse_;
  bool ClosedFormFeasible(const Eigen::Ref<const Eigen::VectorXd>& u) const;  // every row holds at u (b_ set)
  bool have_prev_ = false;
  Twist2 prev_;
  // Keep-out: variables z = (u~, t); rows [A_ 0] (input limits), -t <= 0, then the keep-out rows.
  bool keep_out_ = false;
  double ko_weight_ = 0.0;
  int ko_max_ = 0, ko_count_ = 0;
  Eigen::MatrixXd ko_G_;                 // diag(G_i, slack_weight)
  Eigen::MatrixXd ko_A_;                 // (A_.rows() + 1 + ko_max_) x (2M + 1)
  Eigen::MatrixXd ko_cx_;                // (ko_max_ x 3): c^T A~_k x is the rhs's state part
  Eigen::VectorXd ko_d_;                 // (ko_max_)
  mutable DenseQp ko_qp_;
  mutable Eigen::VectorXd ko_g_, ko_b_, ko_z_;
  LocalSolveInfo SolveInputLimits(Eigen::Ref<Eigen::VectorXd> u_out) const;
  LocalSolveInfo SolveKeepOut(const Eigen::Vector3d& x, Eigen::Ref<Eigen::VectorXd> u_out) const;
  // Per-solve workspace of the constrained solve (the QP keeps its warm start here).
  mutable DenseQp qp_;
  mutable Eigen::VectorXd g_, b_;
  mutable double rhs_alpha_ = 0.0;  // alpha_e that b_ was computed for
  mutable bool rhs_dirty_ = true;   // b_ must be recomputed (new previous command, or relaxed)
};

}  // namespace formsim::control
