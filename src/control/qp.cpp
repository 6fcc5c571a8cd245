// Goldfarb-Idnani dual active-set QP (see qp.hpp). Notation of the paper / of Turlach's quadprog: J = L^{-T}
// Q for the QR factorization of L^{-1} N (N: normals of the active rows), R upper triangular; a row a^T u <= b
// is the GI constraint n^T u >= b0 with n = -a, b0 = -b, slack s = b - a^T u. Plain loops throughout (n is
// small, at most a few tens): no temporaries, so nothing allocates after Setup.
#include "formsim/control/qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "formsim/core/diagnostics.hpp"

namespace formsim::control {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMachineEps = std::numeric_limits<double>::epsilon();
constexpr double kViolationTol = kQpViolationTol;  // see qp.hpp
// A new normal counts as linearly dependent on the active ones when the part of it outside their span (in
// the G^{-1} metric, |d2|^2 = n^T Z Z^T n) is below kDependentTol times its whole size |d|^2 = n^T G^{-1} n:
// an angle of about 1e-7 rad. Then no primal step exists and the dual step drops an active row.
constexpr double kDependentTol = 1e-14;
// After the solve every row must hold to kFinalTol (1 + |b_i|), else the result is reported infeasible.
constexpr double kFinalTol = 1e-9;

double Tol(double tol, double b) { return tol * (1.0 + std::abs(b)); }

}  // namespace

const char* ToString(QpStatus s) {
  switch (s) {
    case QpStatus::kSolved: return "solved";
    case QpStatus::kMaxIterations: return "max_iterations";
    case QpStatus::kInfeasible: return "infeasible";
  }
  return "?";
}

bool DenseQp::Setup(const Eigen::MatrixXd& G, int max_ineq, int max_eq, int max_iterations) {
  FORMSIM_ASSERT(G.rows() == G.cols() && G.rows() > 0 && max_ineq >= 0 && max_eq >= 0 && max_eq <= G.rows(),
                 "DenseQp::Setup: G must be square and nonempty, row counts non-negative, max_eq <= n");
  n_ = static_cast<int>(G.rows());
  max_ineq_ = max_ineq;
  max_eq_ = max_eq;
  max_iter_ = max_iterations > 0 ? max_iterations : 10 * (n_ + max_ineq + max_eq) + 10;
  G_ = G;
  llt_.compute(G_);
  if (llt_.info() != Eigen::Success) {
    n_ = 0;
    return false;
  }
  // J0 = L^{-T}: solve L^T J0 = I.
  J0_ = Eigen::MatrixXd::Identity(n_, n_);
  llt_.matrixU().solveInPlace(J0_);
  J_ = J0_;
  R_ = Eigen::MatrixXd::Zero(n_, n_);
  x_.resize(n_);
  d_.resize(n_);
  z_.resize(n_);
  r_.resize(n_ + 1);
  np_.resize(n_);
  gx_.resize(n_);
  s_.resize(std::max(max_ineq, 1));
  mult_.resize(n_ + 1);
  active_.assign(static_cast<std::size_t>(n_ + 1), 0);
  in_set_.assign(static_cast<std::size_t>(std::max(max_ineq, 1)), 0);
  excluded_.assign(in_set_.size(), 0);
  warm_.assign(static_cast<std::size_t>(n_ + 1), 0);
  warm_count_ = 0;
  no_eq_.resize(0, n_);
  no_beq_.resize(0);
  return true;
}

bool DenseQp::Refactor(const Eigen::MatrixXd& G) {
  FORMSIM_ASSERT(n_ > 0 && G.rows() == n_ && G.cols() == n_, "DenseQp::Refactor: G must keep the size of Setup");
  G_ = G;
  llt_.compute(G_);
  if (llt_.info() != Eigen::Success) {
    n_ = 0;
    return false;
  }
  J0_.setIdentity();
  llt_.matrixU().solveInPlace(J0_);
  J_ = J0_;
  R_.setZero();
  warm_count_ = 0;
  factor_dirty_ = true;  // the next Restart clears the rest of the active-set state
  return true;
}

void DenseQp::Direction(const Eigen::VectorXd& np) {
  for (int j = 0; j < n_; ++j) d_(j) = J_.col(j).dot(np);  // d = J^T n
  z_.setZero();                                             // z = J2 d2
  for (int j = iq_; j < n_; ++j) z_ += d_(j) * J_.col(j);
  for (int i = iq_ - 1; i >= 0; --i) {                      // r = R^{-1} d1 (back substitution)
    double sum = d_(i);
    for (int k = i + 1; k < iq_; ++k) sum -= R_(i, k) * r_(k);
    r_(i) = sum / R_(i, i);
  }
}

bool DenseQp::AddConstraint() {
  // Givens rotations zero d(iq+1..n-1) into d(iq); the same rotations are applied to J's columns.
  for (int j = n_ - 1; j >= iq_ + 1; --j) {
    double cc = d_(j - 1), ss = d_(j);
    const double h = std::hypot(cc, ss);
    if (h == 0.0) continue;
    d_(j) = 0.0;
    ss /= h;
    cc /= h;
    if (cc < 0.0) {
      cc = -cc;
      ss = -ss;
      d_(j - 1) = -h;
    } else {
      d_(j - 1) = h;
    }
    const double xny = ss / (1.0 + cc);
    for (int k = 0; k < n_; ++k) {
      const double t1 = J_(k, j - 1), t2 = J_(k, j);
      J_(k, j - 1) = t1 * cc + t2 * ss;
      J_(k, j) = xny * (t1 + J_(k, j - 1)) - t2;
    }
  }
  ++iq_;
  factor_dirty_ = true;
  for (int i = 0; i < iq_; ++i) R_(i, iq_ - 1) = d_(i);
  if (std::abs(d_(iq_ - 1)) <= kMachineEps * r_norm_) return false;  // numerically dependent
  r_norm_ = std::max(r_norm_, std::abs(d_(iq_ - 1)));
  return true;
}

void DenseQp::DeleteConstraint(int row) {
  int qq = -1;
  for (int i = me_; i < iq_; ++i)
    if (active_[static_cast<std::size_t>(i)] == row) { qq = i; break; }
  FORMSIM_ASSERT(qq >= 0, "DenseQp: deleting a row that is not active");
  in_set_[static_cast<std::size_t>(row)] = 0;
  for (int i = qq; i < iq_ - 1; ++i) {
    active_[static_cast<std::size_t>(i)] = active_[static_cast<std::size_t>(i + 1)];
    mult_(i) = mult_(i + 1);
    for (int k = 0; k < n_; ++k) R_(k, i) = R_(k, i + 1);
  }
  // The pending row (being added, at position iq) moves down with the rest.
  active_[static_cast<std::size_t>(iq_ - 1)] = active_[static_cast<std::size_t>(iq_)];
  mult_(iq_ - 1) = mult_(iq_);
  active_[static_cast<std::size_t>(iq_)] = 0;
  mult_(iq_) = 0.0;
  for (int k = 0; k < iq_; ++k) R_(k, iq_ - 1) = 0.0;
  --iq_;
  // Givens rotations restore R's upper triangle (columns qq.. now have one subdiagonal entry each).
  for (int j = qq; j < iq_; ++j) {
    double cc = R_(j, j), ss = R_(j + 1, j);
    const double h = std::hypot(cc, ss);
    if (h == 0.0) continue;
    cc /= h;
    ss /= h;
    R_(j + 1, j) = 0.0;
    if (cc < 0.0) {
      R_(j, j) = -h;
      cc = -cc;
      ss = -ss;
    } else {
      R_(j, j) = h;
    }
    const double xny = ss / (1.0 + cc);
    for (int k = j + 1; k < iq_; ++k) {
      const double t1 = R_(j, k), t2 = R_(j + 1, k);
      R_(j, k) = t1 * cc + t2 * ss;
      R_(j + 1, k) = xny * (t1 + R_(j, k)) - t2;
    }
    for (int k = 0; k < n_; ++k) {
      const double t1 = J_(k, j), t2 = J_(k, j + 1);
      J_(k, j) = t1 * cc + t2 * ss;
      J_(k, j + 1) = xny * (J_(k, j) + t1) - t2;
    }
  }
}

void DenseQp::Restart() {
  iq_ = 0;
  r_norm_ = 1.0;
  mult_(0) = 0.0;
  if (!factor_dirty_) return;  // nothing was added since the last reset (the common, inactive case)
  J_ = J0_;
  R_.setZero();
  mult_.setZero();
  std::fill(in_set_.begin(), in_set_.end(), 0);
  factor_dirty_ = false;
}

QpResult DenseQp::Solve(const Eigen::Ref<const Eigen::VectorXd>& g, const Eigen::Ref<const Eigen::MatrixXd>& A,
                        const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Ref<Eigen::VectorXd> u) {
  return Solve(g, A, b, no_eq_, no_beq_, u);
}

QpResult DenseQp::Solve(const Eigen::Ref<const Eigen::VectorXd>& g, const Eigen::Ref<const Eigen::MatrixXd>& A,
                        const Eigen::Ref<const Eigen::VectorXd>& b, const Eigen::Ref<const Eigen::MatrixXd>& Aeq,
                        const Eigen::Ref<const Eigen::VectorXd>& beq, Eigen::Ref<Eigen::VectorXd> u) {
  const int m = static_cast<int>(A.rows());
  me_ = static_cast<int>(Aeq.rows());
  FORMSIM_ASSERT(n_ > 0 && g.size() == n_ && u.size() == n_ && A.cols() == n_ && b.size() == m && m <= max_ineq_ &&
                     Aeq.cols() == n_ && beq.size() == me_ && me_ <= max_eq_,
                 "DenseQp::Solve: sizes do not match the setup");
  bool any_excluded = false;
  const int warm_n = warm_count_;
  int warm_pos = 0;
  int iterations = 0;
  QpStatus status = QpStatus::kSolved;

restart:
  Restart();
  x_ = g;  // x = -G^{-1} g, the unconstrained minimizer (the same operations as eq. 16's closed form)
  llt_.solveInPlace(x_);
  x_ = -x_;
  for (int k = 0; k < me_; ++k) {  // equalities: full steps onto each, in order
    for (int j = 0; j < n_; ++j) np_(j) = Aeq(k, j);
    Direction(np_);
    const double d2 = d_.tail(n_ - iq_).squaredNorm();
    if (!(d2 > kDependentTol * d_.squaredNorm())) {  // dependent on earlier equalities
      status = QpStatus::kInfeasible;
      goto done;
    }
    const double t = (beq(k) - np_.dot(x_)) / z_.dot(np_);
    x_ += t * z_;
    for (int i = 0; i < iq_; ++i) mult_(i) -= t * r_(i);
    mult_(iq_) = t;
    active_[static_cast<std::size_t>(iq_)] = -1 - k;
    ++iterations;
    if (!AddConstraint()) {
      status = QpStatus::kInfeasible;
      goto done;
    }
  }

  for (;;) {
    // Slacks, and the next row to add: first the previous solve's active rows (warm start), then the most
    // violated one.
    for (int i = 0; i < m; ++i) s_(i) = b(i) - A.row(i).dot(x_);
    int ip = -1;
    while (ip < 0 && warm_pos < warm_n) {
      const int c = warm_[static_cast<std::size_t>(warm_pos++)];
      if (c < m && !in_set_[static_cast<std::size_t>(c)] &&
          !(any_excluded && excluded_[static_cast<std::size_t>(c)]) && s_(c) < -Tol(kViolationTol, b(c)))
        ip = c;
    }
    if (ip < 0) {
      double worst = 0.0;
      for (int i = 0; i < m; ++i) {
        if (in_set_[static_cast<std::size_t>(i)] || (any_excluded && excluded_[static_cast<std::size_t>(i)])) continue;
        if (s_(i) < -Tol(kViolationTol, b(i)) && s_(i) < worst) {
          worst = s_(i);
          ip = i;
        }
      }
    }
    if (ip < 0) break;  // primal feasible: optimal
    for (int j = 0; j < n_; ++j) np_(j) = -A(ip, j);
    mult_(iq_) = 0.0;
    active_[static_cast<std::size_t>(iq_)] = ip;
    for (;;) {  // steps until row ip is active (full step) or shown infeasible
      if (++iterations > max_iter_) {
        status = QpStatus::kMaxIterations;
        goto done;
      }
      Direction(np_);
      double t1 = kInf;  // dual step length: the first active inequality whose multiplier reaches 0
      int drop = -1;
      for (int k = me_; k < iq_; ++k) {
        if (r_(k) > 0.0 && mult_(k) / r_(k) < t1) {
          t1 = mult_(k) / r_(k);
          drop = active_[static_cast<std::size_t>(k)];
        }
      }
      const double d2 = d_.tail(n_ - iq_).squaredNorm();
      const bool dependent = !(d2 > kDependentTol * d_.squaredNorm());
      const double t2 = dependent ? kInf : -s_(ip) / z_.dot(np_);  // primal (full) step length
      const double t = std::min(t1, t2);
      if (t == kInf) {  // no step in either space: row ip cannot hold together with the active rows
        status = QpStatus::kInfeasible;
        goto done;
      }
      for (int i = 0; i < iq_; ++i) mult_(i) -= t * r_(i);
      mult_(iq_) += t;
      if (t2 == kInf) {  // dual step only
        DeleteConstraint(drop);
        continue;
      }
      x_ += t * z_;
      if (t == t2) {  // full step: row ip becomes active
        if (!AddConstraint()) {  // numerically dependent after all: leave it out and start again
          if (!any_excluded) std::fill(excluded_.begin(), excluded_.end(), 0);
          any_excluded = true;
          excluded_[static_cast<std::size_t>(ip)] = 1;
          warm_pos = warm_n;
          goto restart;
        }
        in_set_[static_cast<std::size_t>(ip)] = 1;
        break;
      }
      DeleteConstraint(drop);  // partial step: drop the blocking row, keep going towards row ip
      s_(ip) = b(ip) - A.row(ip).dot(x_);
    }
  }
  // Rows left out after a degenerate add must hold to kFinalTol (the others were checked above).
  for (int i = 0; any_excluded && i < m; ++i)
    if (b(i) - A.row(i).dot(x_) < -Tol(kFinalTol, b(i))) status = QpStatus::kInfeasible;

done:
  u = x_;
  warm_count_ = 0;
  for (int i = me_; i < iq_; ++i) warm_[static_cast<std::size_t>(warm_count_++)] = active_[static_cast<std::size_t>(i)];
  QpResult res;
  res.status = status;
  res.iterations = iterations;
  res.active_count = iq_ - me_;
  double obj = 0.0;
  for (int i = 0; i < n_; ++i) obj += x_(i) * (0.5 * G_.col(i).dot(x_) + g(i));
  res.objective = obj;
  return res;
}

}  // namespace formsim::control
