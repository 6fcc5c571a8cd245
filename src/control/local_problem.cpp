#include "formsim/control/local_problem.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

namespace formsim::control {

// Arc progress models (docs/controller.md, "arc_progress: speed" and "Paths"). Progress sigma on the base path is
// measured in the direction of travel; both models are sigma(k+1) = sigma(k) + (the reference's advance) - T g
// F_i u_i(k), so the input enters through Psi_i = -T g F-tilde_i.
//  * omega (eq. 12-13): sigma advances with the yaw rate, by R (omega_r - u2) sign(omega_r) on the circles
//    (F_i = [0 1], g = R sign(omega_r)): the progress gain per radian turned, 1/k on a path of curvature k.
//  * speed: with the projection definition and phi_dot = v cos(alpha_e) / r at distance r from the centre, to
//    first order in (x, u) sigma_dot = v_r - (R/R_i) u1 - (R/R_i) |omega_r| y_e on a circle (g = R/R_i =
//    1/(1 - k d_i), F_i = [1 0]); the y_e term is a known state term of robot i that would need y_e,j in every
//    neighbour message; it is dropped (it vanishes at the equilibrium).
Eigen::VectorXd CouplingRow(const DmpcParams& p, RobotId i) {
  Eigen::VectorXd psi = Eigen::VectorXd::Zero(2 * p.M);
  if (!p.nominal.empty()) {
    CouplingRowFromGains(p.arc_progress, p.T, p.nominal[static_cast<std::size_t>(i)].gains, psi);
    return psi;
  }
  const double rt = p.R_base * p.T;
  if (p.arc_progress == ArcProgress::kOmega) {
    psi(1) = -rt * (p.omega_r >= 0.0 ? 1.0 : -1.0);  // F = [0 sign(omega_r)]
  } else {
    psi(0) = -rt / p.radii[static_cast<std::size_t>(i)];  // F = [1/R_i 0]
  }
  return psi;
}

void CouplingRowFromGains(ArcProgress progress, double T, const ProgressGains& g, Eigen::Ref<Eigen::VectorXd> psi) {
  psi.setZero();
  if (progress == ArcProgress::kOmega) psi(1) = -T * g.yaw;
  else psi(0) = -T * g.speed;
}

CouplingsByRobot::CouplingsByRobot(const DmpcParams& p) : begin_(static_cast<std::size_t>(p.N) + 1, 0) {
  for (const Coupling& c : p.couplings) {
    FORMSIM_ASSERT(c.i >= 0 && c.i < p.N, "CouplingsByRobot: a coupling's robot is out of range (not validated)");
    ++begin_[static_cast<std::size_t>(c.i) + 1];
  }
  for (std::size_t i = 1; i < begin_.size(); ++i) begin_[i] += begin_[i - 1];
  std::vector<std::size_t> next(begin_.begin(), begin_.end() - 1);
  sorted_.resize(p.couplings.size());
  for (const Coupling& c : p.couplings) sorted_[next[static_cast<std::size_t>(c.i)]++] = c;
}

LocalProblem::LocalProblem(const DmpcParams& p, RobotId i, std::span<const Coupling> own)
    : id_(i), nu_(2 * p.M), P_(p.P), T_(p.T), tail_(p.tail), progress_(p.arc_progress) {
  const auto ui = static_cast<std::size_t>(i);
  const StepReference nominal = NominalStep(p, i);
  model_ = Discretize(ErrorModelAt(nominal.v, nominal.omega), p.T);
  pred_ = BuildPrediction(model_, p.P, p.M, p.tail);
  steps_.assign(static_cast<std::size_t>(p.P), nominal);
  gains_ = NominalGains(p, i);
  Qt_ = Eigen::MatrixXd::Zero(3 * p.P, 3 * p.P);
  for (int k = 0; k < p.P; ++k) Qt_.block<3, 3>(3 * k, 3 * k) = p.Q[ui];
  St_ = Eigen::MatrixXd::Zero(nu_, nu_);
  for (int k = 0; k < p.M; ++k) St_.block<2, 2>(2 * k, 2 * k) = p.S[ui];
  psi_ = CouplingRow(p, i);
  double wsum = 0.0;
  for (const Coupling& c : own) {
    terms_.push_back({c.j, c.w, c.s_ref, NominalGains(p, c.j), CouplingRow(p, c.j)});
    nbr_ids_.push_back(c.j);
    wsum += c.w;
  }
  wsum_ = wsum;
  G0_ = pred_.B_tilde.transpose() * Qt_ * pred_.B_tilde + St_;
  G_ = G0_ + wsum * psi_ * psi_.transpose();
  H_ = pred_.B_tilde.transpose() * Qt_ * pred_.A_tilde;
  llt_.compute(G_);
  hessian_rcond_ = llt_.info() == Eigen::Success ? llt_.rcond() : 0.0;
  if (!usable()) return;  // ValidateParams reports it; Solve refuses to run on it
  models_.assign(static_cast<std::size_t>(p.P), model_);
  bq_.resize(nu_, 3 * p.P);
  A_.resize(0, nu_);
  if (!p.constraints.empty() && p.constraints[ui].Any()) BuildConstraints(p.constraints[ui], p.T);
  if (p.keep_out.enabled) {
    keep_out_ = true;
    ko_weight_ = p.keep_out.slack_weight;
    ko_max_ = p.P * p.keep_out.max_per_step;
    const auto nA = A_.rows();
    ko_G_ = Eigen::MatrixXd::Zero(nu_ + 1, nu_ + 1);
    ko_G_.topLeftCorner(nu_, nu_) = G_;
    ko_G_(nu_, nu_) = ko_weight_;
    ko_A_ = Eigen::MatrixXd::Zero(nA + 1 + ko_max_, nu_ + 1);
    ko_A_.topLeftCorner(nA, nu_) = A_;
    ko_A_(nA, nu_) = -1.0;  // t >= 0
    ko_cx_ = Eigen::MatrixXd::Zero(ko_max_, 3);
    ko_d_ = Eigen::VectorXd::Zero(ko_max_);
    const bool ok = ko_qp_.Setup(ko_G_, static_cast<int>(ko_A_.rows()));
    FORMSIM_ASSERT(ok, "G_i is not positive definite");
    ko_g_.resize(nu_ + 1);
    ko_b_.resize(ko_A_.rows());
    ko_z_.resize(nu_ + 1);
    g_.resize(nu_);
    b_.resize(nA);
  }
}

bool LocalProblem::Relinearize(std::span<const StepReference> steps, const ProgressGains& gains) {
  FORMSIM_ASSERT(usable(), "LocalProblem::Relinearize: G_i is not numerically positive definite (not validated)");
  FORMSIM_ASSERT(static_cast<int>(steps.size()) == P_, "LocalProblem::Relinearize: one reference per step of the horizon");
  const bool same_steps = std::equal(steps.begin(), steps.end(), steps_.begin());
  if (same_steps && gains == gains_) return false;
  if (!same_steps) {
    for (std::size_t k = 0; k < steps.size(); ++k) {
      if (k > 0 && steps[k] == steps[k - 1]) {
        models_[k] = models_[k - 1];
      } else if (!(steps[k] == steps_[k])) {
        models_[k] = Discretize(ErrorModelAt(steps[k].v, steps[k].omega), T_);
      }
      steps_[k] = steps[k];
    }
    BuildPrediction(models_, nu_ / 2, tail_, pred_, phi_);
  }
  gains_ = gains;
  CouplingRowFromGains(progress_, T_, gains_, psi_);
  bq_.noalias() = pred_.B_tilde.transpose() * Qt_;
  G0_.noalias() = bq_ * pred_.B_tilde;
  G0_ += St_;
  G_ = G0_;
  G_.noalias() += wsum_ * psi_ * psi_.transpose();
  H_.noalias() = bq_ * pred_.A_tilde;
  // Only the factorization's success is checked here: Eigen's rcond estimate allocates, and G_i moves little
  // along a path (hessian_rcond() stays the nominal G_i's, which ValidateParams judged).
  llt_.compute(G_);
  FORMSIM_ASSERT(llt_.info() == Eigen::Success, "LocalProblem::Relinearize: G_i is not positive definite along the path");
  if (constrained_) {
    UpdateRowConstants();
    const bool ok = qp_.Refactor(G_);
    FORMSIM_ASSERT(ok, "G_i is not positive definite");
    rhs_dirty_ = true;
  }
  if (keep_out_) {
    ko_G_.topLeftCorner(nu_, nu_) = G_;
    const bool ok = ko_qp_.Refactor(ko_G_);
    FORMSIM_ASSERT(ok, "G_i is not positive definite");
  }
  ++revision_;
  return true;
}

void LocalProblem::SetNeighbourGains(int k, const ProgressGains& gains) {
  Term& t = terms_[static_cast<std::size_t>(k)];
  if (t.gains_j == gains) return;
  t.gains_j = gains;
  CouplingRowFromGains(progress_, T_, gains, t.psi_j);
  ++revision_;
}

// Rows on u-tilde for each step k of the control horizon, with u1 = u(2k), u2 = u(2k+1), c = v_r,k cos(alpha_e):
// v_k = c - u1, omega_k = omega_r,k - u2 (eq. 8, the same map as CommandFromInput, with the measured alpha_e
// for the whole horizon). Each row: A u <= k0 + kc c + kv v_prev + kw omega_prev, k0 = c0 + cw omega_r,k.
void LocalProblem::BuildConstraints(const InputConstraints& c, double T) {
  struct Row {
    LimitKind kind;
    int step;
    std::vector<std::pair<int, double>> a;
    std::array<double, 4> rhs;  // c0 (then k0), kc, kv, kw
    double cw;                  // k0 = c0 + cw omega_r,k
  };
  std::vector<Row> rows;
  const int M = nu_ / 2;
  for (int k = 0; k < M; ++k) {
    const int u1 = 2 * k, u2 = 2 * k + 1;
    if (std::isfinite(c.v_max)) rows.push_back({LimitKind::kVMax, k, {{u1, -1.0}}, {c.v_max, -1.0, 0, 0}, 0.0});
    if (std::isfinite(c.v_min)) rows.push_back({LimitKind::kVMin, k, {{u1, 1.0}}, {-c.v_min, 1.0, 0, 0}, 0.0});
    if (std::isfinite(c.omega_max))  // omega_max - omega_r
      rows.push_back({LimitKind::kOmegaMax, k, {{u2, -1.0}}, {c.omega_max, 0, 0, 0}, -1.0});
    if (std::isfinite(c.omega_min))  // omega_r - omega_min
      rows.push_back({LimitKind::kOmegaMin, k, {{u2, 1.0}}, {-c.omega_min, 0, 0, 0}, 1.0});
    if (std::isfinite(c.wheel_speed_max)) {
      // v + sigma h omega = c + sigma h omega_r - (u1 + sigma h u2), within +-W.
      const double W = c.wheel_radius * c.wheel_speed_max, h = c.track / 2.0;
      for (const double sigma : {1.0, -1.0}) {
        const bool right = sigma > 0.0;
        rows.push_back({right ? LimitKind::kRightWheelMax : LimitKind::kLeftWheelMax, k,
                        {{u1, -1.0}, {u2, -sigma * h}}, {W, -1.0, 0, 0}, -(sigma * h)});
        rows.push_back({right ? LimitKind::kRightWheelMin : LimitKind::kLeftWheelMin, k,
                        {{u1, 1.0}, {u2, sigma * h}}, {W, 1.0, 0, 0}, sigma * h});
      }
    }
    // v_k - v_{k-1} = -(u1_k - u1_{k-1}) for k >= 1; for k = 0 it is c - u1 - v_prev (likewise omega).
    if (std::isfinite(c.accel_v)) {
      const double dv = c.accel_v * T;
      if (k == 0) {
        rows.push_back({LimitKind::kAccelVUp, 0, {{u1, -1.0}}, {dv, -1.0, 1.0, 0}, 0.0});
        rows.push_back({LimitKind::kAccelVDown, 0, {{u1, 1.0}}, {dv, 1.0, -1.0, 0}, 0.0});
      } else {
        rows.push_back({LimitKind::kAccelVUp, k, {{u1, -1.0}, {u1 - 2, 1.0}}, {dv, 0, 0, 0}, 0.0});
        rows.push_back({LimitKind::kAccelVDown, k, {{u1, 1.0}, {u1 - 2, -1.0}}, {dv, 0, 0, 0}, 0.0});
      }
    }
    if (std::isfinite(c.accel_omega)) {
      const double dw = c.accel_omega * T;
      if (k == 0) {  // dw - omega_r and dw + omega_r
        rows.push_back({LimitKind::kAccelOmegaUp, 0, {{u2, -1.0}}, {dw, 0, 0, 1.0}, -1.0});
        rows.push_back({LimitKind::kAccelOmegaDown, 0, {{u2, 1.0}}, {dw, 0, 0, -1.0}, 1.0});
      } else {
        rows.push_back({LimitKind::kAccelOmegaUp, k, {{u2, -1.0}, {u2 - 2, 1.0}}, {dw, 0, 0, 0}, 0.0});
        rows.push_back({LimitKind::kAccelOmegaDown, k, {{u2, 1.0}, {u2 - 2, -1.0}}, {dw, 0, 0, 0}, 0.0});
      }
    }
  }
  A_ = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(rows.size()), nu_);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    for (const auto& [col, v] : rows[r].a) A_(static_cast<Eigen::Index>(r), col) = v;
    rows_.push_back({rows[r].kind, rows[r].step});
    const auto& a = rows[r].a;
    sparse_.push_back({a[0].first, a.size() > 1 ? a[1].first : -1, a[0].second, a.size() > 1 ? a[1].second : 0.0});
    rhs_.push_back(rows[r].rhs);
    k0_.push_back({rows[r].rhs[0], rows[r].cw});
  }
  UpdateRowConstants();
  constrained_ = true;
  const bool ok = qp_.Setup(G_, static_cast<int>(rows.size()));
  FORMSIM_ASSERT(ok, "G_i is not positive definite");
  g_.resize(nu_);
  b_.resize(static_cast<Eigen::Index>(rows.size()));
}

// k0 = c0 + cw omega_r,k: on the paper's circles omega_max - omega_r, omega_r - omega_min, W -+ h omega_r and
// dw -+ omega_r, operation for operation as they were written before the reference could change.
void LocalProblem::UpdateRowConstants() {
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    const double w = steps_[static_cast<std::size_t>(rows_[r].step)].omega;
    const auto& [c0, cw] = k0_[r];
    if (cw == 0.0) rhs_[r][0] = c0;
    else if (cw == 1.0) rhs_[r][0] = w + c0;    // omega_r - omega_min, dw + omega_r
    else if (cw == -1.0) rhs_[r][0] = c0 - w;   // omega_max - omega_r, dw - omega_r
    else rhs_[r][0] = cw > 0.0 ? c0 + cw * w : c0 - -cw * w;  // W + h omega_r, W - h omega_r
  }
}

void LocalProblem::SetPreviousCommand(const Twist2& cmd) {
  prev_ = cmd;
  have_prev_ = std::isfinite(cmd.v) && std::isfinite(cmd.omega);
  rhs_dirty_ = true;
}

void LocalProblem::ConstraintRhs(double alpha_e, Eigen::Ref<Eigen::VectorXd> b) const {
  FORMSIM_ASSERT(b.size() == A_.rows(), "LocalProblem::ConstraintRhs: b must have one entry per row");
  const double ca = std::cos(alpha_e);
  for (std::size_t r = 0; r < rhs_.size(); ++r) {
    const auto& k = rhs_[r];
    const double c = steps_[static_cast<std::size_t>(rows_[r].step)].v * ca;
    const bool needs_prev = k[2] != 0.0 || k[3] != 0.0;
    b(static_cast<Eigen::Index>(r)) = needs_prev && !have_prev_
                                          ? std::numeric_limits<double>::infinity()
                                          : k[0] + k[1] * c + k[2] * prev_.v + k[3] * prev_.omega;
  }
}

// The rows have one or two entries each: checked sparsely, with the QP's own violation test.
bool LocalProblem::ClosedFormFeasible(const Eigen::Ref<const Eigen::VectorXd>& u) const {
  for (std::size_t r = 0; r < sparse_.size(); ++r) {
    const SparseRow& q = sparse_[r];
    const double b = b_(static_cast<Eigen::Index>(r));
    const double au = q.a0 * u(q.c0) + (q.c1 >= 0 ? q.a1 * u(q.c1) : 0.0);
    if (b - au < -kQpViolationTol * (1.0 + std::abs(b))) return false;
  }
  return true;
}

std::string RowName(const ConstraintRow& row) {
  static const char* const kNames[] = {"v_max", "v_min", "omega_max", "omega_min", "right_wheel_max",
                                       "right_wheel_min", "left_wheel_max", "left_wheel_min", "accel_v_up",
                                       "accel_v_down", "accel_omega_up", "accel_omega_down"};
  return std::string(kNames[static_cast<int>(row.kind)]) + "[" + std::to_string(row.step) + "]";
}

LocalSolveInfo LocalProblem::Solve(const Eigen::Vector3d& x, double sigma, std::span<const NeighbourPlan> nbrs,
                         Eigen::Ref<Eigen::VectorXd> u_out) const {
  FORMSIM_ASSERT(usable(), "LocalProblem::Solve: G_i is not numerically positive definite (not validated)");
  FORMSIM_ASSERT(nbrs.size() == terms_.size(), "LocalProblem::Solve: one plan per neighbour is required");
  FORMSIM_ASSERT(u_out.size() == nu_, "LocalProblem::Solve: u_out must have 2M entries");
  double sum = 0.0;  // sum_j w_ij Phi_ij
  for (std::size_t k = 0; k < terms_.size(); ++k) {
    const Term& t = terms_[k];
    const NeighbourPlan& n = nbrs[k];
    FORMSIM_ASSERT(n.id == t.j && n.u.size() == static_cast<std::size_t>(nu_),
                   "LocalProblem::Solve: plan does not match neighbours() (id or size)");
    const Eigen::Map<const Eigen::VectorXd> uj(n.u.data(), nu_);
    const double phi = sigma - n.sigma - t.psi_j.dot(uj) - t.s_ref;
    sum += t.w * phi;
  }
  u_out.noalias() = H_ * x;  // eq. 16 in closed form
  u_out += sum * psi_;
  if (ko_count_ > 0) return SolveKeepOut(x, u_out);
  if (!constrained_) {
    llt_.solveInPlace(u_out);
    u_out = -u_out;
    return {};
  }
  g_ = u_out;  // the QP's linear term: exactly eq. 16's (the QP's first iterate is the closed-form minimizer)
  llt_.solveInPlace(u_out);
  u_out = -u_out;
  if (rhs_dirty_ || !(x(2) == rhs_alpha_)) {  // b changes per control step, not per Nash round
    ConstraintRhs(x(2), b_);
    rhs_alpha_ = x(2);
    rhs_dirty_ = false;
  }
  return SolveInputLimits(u_out);
}

// The input-limit solve from the closed-form minimizer u_out, with g_ and b_ set.
LocalSolveInfo LocalProblem::SolveInputLimits(Eigen::Ref<Eigen::VectorXd> u_out) const {
  if (ClosedFormFeasible(u_out)) {  // no limit active: what the QP would return, without its setup cost
    qp_.ResetWarmStart();
    return {true, QpStatus::kSolved, 0, 0, false};
  }
  LocalSolveInfo info;
  info.constrained = true;
  QpResult r = qp_.Solve(g_, A_, b_, u_out);
  if (r.status == QpStatus::kInfeasible) {
    // The per-step limits are feasible by validation; only the rate rows can make the problem infeasible (a
    // previous command far outside the limits), and of those only step 0's, which bind the first command to
    // the previous one (a constant plan within the per-step limits keeps every later rate row). Keep the
    // per-step limits and drop as few rate rows as possible, trying in this order (docs/controller.md,
    // "Infeasible rate limits"): step 0's v rows; step 0's omega rows; both; every rate row.
    const Eigen::VectorXd b0 = b_;
    using K = LimitKind;
    const auto v_rate = [](const ConstraintRow& w) { return w.step == 0 && (w.kind == K::kAccelVUp || w.kind == K::kAccelVDown); };
    const auto w_rate = [](const ConstraintRow& w) {
      return w.step == 0 && (w.kind == K::kAccelOmegaUp || w.kind == K::kAccelOmegaDown);
    };
    const std::function<bool(const ConstraintRow&)> tries[] = {
        v_rate, w_rate, [&](const ConstraintRow& w) { return v_rate(w) || w_rate(w); },
        [](const ConstraintRow& w) { return w.kind >= K::kAccelVUp; }};
    rhs_dirty_ = true;  // b_ no longer holds every rate row
    int iterations = r.iterations;
    QpResult r2;
    for (const auto& drop : tries) {
      b_ = b0;
      int dropped = 0;
      for (std::size_t k = 0; k < rows_.size(); ++k)
        if (drop(rows_[k]) && std::isfinite(b_(static_cast<Eigen::Index>(k)))) {
          b_(static_cast<Eigen::Index>(k)) = std::numeric_limits<double>::infinity();
          ++dropped;
        }
      if (dropped == 0) continue;
      r2 = qp_.Solve(g_, A_, b_, u_out);
      iterations += r2.iterations;
      info.dropped_rows = dropped;
      if (r2.status != QpStatus::kInfeasible) break;
    }
    info.relaxed = true;
    r = {QpStatus::kInfeasible, iterations, r2.active_count, r2.objective};
    if (r2.status == QpStatus::kMaxIterations) r.status = QpStatus::kMaxIterations;
  }
  info.status = r.status;
  info.iterations = r.iterations;
  info.active = r.active_count;
  return info;
}

void LocalProblem::SetKeepOut(std::span<const KeepOutRow> rows) {
  FORMSIM_ASSERT(keep_out_ || rows.empty(), "LocalProblem::SetKeepOut: keep-out is not enabled (DmpcParams::keep_out)");
  FORMSIM_ASSERT(static_cast<int>(rows.size()) <= ko_max_, "LocalProblem::SetKeepOut: more rows than P * max_per_step");
  const auto r0 = A_.rows() + 1;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const KeepOutRow& k = rows[r];
    FORMSIM_ASSERT(k.step >= 1 && k.step <= P_, "LocalProblem::SetKeepOut: a row's step is outside 1..P");
    const auto i = static_cast<Eigen::Index>(r);
    const auto x0 = static_cast<Eigen::Index>(3 * (k.step - 1));
    // c . x_k >= d with x_k = A~_k x + B~_k u: -c^T B~_k u - t <= c^T A~_k x - d.
    ko_A_.row(r0 + i).head(nu_).noalias() = -(k.c.transpose() * pred_.B_tilde.middleRows(x0, 3));
    ko_A_(r0 + i, nu_) = -1.0;
    ko_cx_.row(i).noalias() = k.c.transpose() * pred_.A_tilde.middleRows(x0, 3);
    ko_d_(i) = k.d;
  }
  ko_count_ = static_cast<int>(rows.size());
}

// The keep-out solve: the closed-form minimizer `u_out` (H x + Psi^T sum w Phi in g_... set by the caller) is
// the answer when it meets every row; otherwise the QP over (u~, t).
LocalSolveInfo LocalProblem::SolveKeepOut(const Eigen::Vector3d& x, Eigen::Ref<Eigen::VectorXd> u_out) const {
  g_ = u_out;
  llt_.solveInPlace(u_out);
  u_out = -u_out;
  const auto nA = A_.rows();
  if (constrained_ && (rhs_dirty_ || !(x(2) == rhs_alpha_))) {
    ConstraintRhs(x(2), b_);
    rhs_alpha_ = x(2);
    rhs_dirty_ = false;
  }
  const auto m = nA + 1 + ko_count_;
  ko_b_.head(nA) = b_.head(nA);
  ko_b_(nA) = 0.0;
  ko_b_.segment(nA + 1, ko_count_).noalias() = ko_cx_.topRows(ko_count_) * x;
  ko_b_.segment(nA + 1, ko_count_) -= ko_d_.head(ko_count_);
  LocalSolveInfo info;
  info.constrained = true;
  info.keep_out_rows = ko_count_;
  bool feasible = !constrained_ || ClosedFormFeasible(u_out);
  for (int r = 0; feasible && r < ko_count_; ++r) {
    const auto i = nA + 1 + r;
    const double b = ko_b_(i);
    if (b - ko_A_.row(i).head(nu_).dot(u_out) < -kQpViolationTol * (1.0 + std::abs(b))) feasible = false;
  }
  if (feasible) {
    ko_qp_.ResetWarmStart();
    return info;
  }
  ko_g_.head(nu_) = g_;
  ko_g_(nu_) = ko_weight_;
  ko_z_.head(nu_) = u_out;
  ko_z_(nu_) = 0.0;
  const QpResult r = ko_qp_.Solve(ko_g_, ko_A_.topRows(m), ko_b_.head(m), ko_z_);
  if (r.status == QpStatus::kInfeasible) {
    // With the slack the keep-out rows can always be met; only the input limits' rate rows can make this
    // infeasible. Then drop the keep-out rows for this solve and solve as without them (with the rate rows'
    // own relaxation), and say so.
    ko_qp_.ResetWarmStart();
    u_out = g_;
    llt_.solveInPlace(u_out);
    u_out = -u_out;
    LocalSolveInfo again = SolveInputLimits(u_out);
    again.keep_out_rows = ko_count_;
    again.keep_out_dropped = true;
    return again;
  }
  u_out = ko_z_.head(nu_);
  info.status = r.status;
  info.iterations = r.iterations;
  info.slack = std::max(0.0, ko_z_(nu_));
  for (const int k : ko_qp_.active_set()) {
    if (k < nA) ++info.active;
    else if (k > nA) ++info.keep_out_active;
  }
  return info;
}

double LocalProblem::CouplingResidual(int k, double sigma, const NeighbourPlan& n, const Eigen::Ref<const Eigen::VectorXd>& u) const {
  const Term& t = terms_[static_cast<std::size_t>(k)];
  const Eigen::Map<const Eigen::VectorXd> uj(n.u.data(), nu_);
  return psi_.dot(u) + sigma - n.sigma - t.psi_j.dot(uj) - t.s_ref;
}

double LocalProblem::Cost(const Eigen::Vector3d& x, double sigma, std::span<const NeighbourPlan> nbrs,
                          const Eigen::Ref<const Eigen::VectorXd>& u) const {
  // The same operations, in the same order, as xt = A~ x + B~ u (Eigen assigns a sum with a product as
  // "= first; += product") and j = xt.(Q~ xt) + u.(S~ u), into scratch that keeps its storage.
  thread_local Eigen::VectorXd xt, qx, su;
  xt.noalias() = pred_.A_tilde * x;
  xt.noalias() += pred_.B_tilde * u;
  qx.noalias() = Qt_ * xt;
  su.noalias() = St_ * u;
  double j = xt.dot(qx) + u.dot(su);
  for (std::size_t k = 0; k < terms_.size(); ++k) {
    const double e = CouplingResidual(static_cast<int>(k), sigma, nbrs[k], u);
    j += terms_[k].w * e * e;
  }
  return j;
}

}  // namespace formsim::control
