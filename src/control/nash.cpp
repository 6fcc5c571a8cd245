#include "formsim/control/nash.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Spectra/GenEigsSolver.h>
#include <Spectra/MatOp/SparseGenMatProd.h>
#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymEigsSolver.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "formsim/core/logging.hpp"

namespace formsim::control {
namespace {

// Up to this many robots rho(W D) is a dense N x N eigenvalue problem (O(N^3): 1000 robots ~0.5 s, 3000 ~10 s);
// above it the iterative solve (RhoMethod::kIterative), which agrees with the dense one to 1e-12 (test_nash).
// The shipped worlds (N <= 100) keep their dense figures bit for bit.
constexpr int kMaxRobotsForDenseRho = 200;
// Convergence of the restarted Lanczos / Arnoldi iteration: relative residual of the Ritz pair. The
// eigenvalue error is at most the residual (symmetric case), so 1e-13 keeps rho exact to 1e-12.
constexpr double kIterativeRhoTol = 1e-13;
constexpr int kIterativeRhoMaxRestarts = 10000;
// Krylov subspace size: wide enough for the clustered extreme eigenvalues of long chains (measured: N = 3000
// chain converges in 25 restarts at 40).
constexpr int kIterativeRhoSubspace = 40;

using Triplet = Eigen::Triplet<double>;

void AddBlock(std::vector<Triplet>& t, int r0, int c0, const Eigen::MatrixXd& b) {
  for (Eigen::Index r = 0; r < b.rows(); ++r)
    for (Eigen::Index c = 0; c < b.cols(); ++c)
      if (b(r, c) != 0.0) t.emplace_back(r0 + static_cast<int>(r), c0 + static_cast<int>(c), b(r, c));
}

void PlansFrom(const LocalProblem& lp, std::span<const double> sigma, const Eigen::VectorXd& U, int nu,
               std::vector<NeighbourPlan>& plans) {
  plans.clear();
  for (const auto& t : lp.terms())
    plans.push_back({t.j, sigma[static_cast<std::size_t>(t.j)],
                     std::span<const double>(U.data() + static_cast<std::ptrdiff_t>(t.j) * nu,
                                             static_cast<std::size_t>(nu))});
}

}  // namespace

double JacobiSpectralRadius(const Eigen::MatrixXd& G, const Eigen::MatrixXd& T) {
  const Eigen::MatrixXd K = G.partialPivLu().solve(T);
  Eigen::EigenSolver<Eigen::MatrixXd> es(K, /*computeEigenvectors=*/false);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

namespace {

// W (w_ij summed over duplicate couplings) and whether it is symmetric.
std::map<std::pair<RobotId, RobotId>, double> WeightMap(std::span<const Coupling> couplings, bool& symmetric) {
  std::map<std::pair<RobotId, RobotId>, double> w;
  for (const Coupling& c : couplings) w[{c.i, c.j}] += c.w;
  symmetric = true;
  for (const auto& [ij, v] : w) {
    const auto back = w.find({ij.second, ij.first});
    if (back == w.end() || back->second != v) { symmetric = false; break; }
  }
  return w;
}

double DenseRho(const Eigen::VectorXd& d, const std::map<std::pair<RobotId, RobotId>, double>& w, bool symmetric) {
  const auto n = d.size();
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n);
  if (symmetric) {  // D^{1/2} W D^{1/2}: symmetric, same spectrum as W D
    for (const auto& [ij, v] : w) K(ij.first, ij.second) = std::sqrt(d(ij.first)) * v * std::sqrt(d(ij.second));
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(K, Eigen::EigenvaluesOnly);
    return es.eigenvalues().cwiseAbs().maxCoeff();
  }
  for (const auto& [ij, v] : w) K(ij.first, ij.second) = v * d(ij.second);
  Eigen::EigenSolver<Eigen::MatrixXd> es(K, false);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

// The same by restarted Lanczos (symmetric) or Arnoldi on the sparse matrix: O(N) per iteration.
// Returns a negative value if the iteration did not converge.
double IterativeRho(const Eigen::VectorXd& d, const std::map<std::pair<RobotId, RobotId>, double>& w, bool symmetric) {
  const auto n = d.size();
  if (w.empty()) return 0.0;
  std::vector<Eigen::Triplet<double>> t;
  for (const auto& [ij, v] : w)
    t.emplace_back(ij.first, ij.second, symmetric ? std::sqrt(d(ij.first)) * v * std::sqrt(d(ij.second)) : v * d(ij.second));
  Eigen::SparseMatrix<double> K(n, n);
  K.setFromTriplets(t.begin(), t.end());
  // Couplings that all weigh 0 (team.weight: 0): nothing couples the robots, rho = 0. Lanczos on the zero
  // matrix breaks down at once (Spectra threw "TridiagEigen: eigen decomposition failed" at N >= 300).
  if (std::all_of(t.begin(), t.end(), [](const Eigen::Triplet<double>& x) { return x.value() == 0.0; })) return 0.0;
  const Eigen::Index ncv = std::min<Eigen::Index>(n, kIterativeRhoSubspace);
  try {  // Spectra throws when its factorization breaks down: the caller falls back to the dense problem
    if (symmetric) {
      Spectra::SparseSymMatProd<double> op(K);
      Spectra::SymEigsSolver<Spectra::SparseSymMatProd<double>> eigs(op, 1, ncv);
      eigs.init();
      eigs.compute(Spectra::SortRule::LargestMagn, kIterativeRhoMaxRestarts, kIterativeRhoTol);
      return eigs.info() == Spectra::CompInfo::Successful ? std::abs(eigs.eigenvalues()(0)) : -1.0;
    }
    Spectra::SparseGenMatProd<double> op(K);
    Spectra::GenEigsSolver<Spectra::SparseGenMatProd<double>> eigs(op, 1, std::max<Eigen::Index>(ncv, 3));
    eigs.init();
    eigs.compute(Spectra::SortRule::LargestMagn, kIterativeRhoMaxRestarts, kIterativeRhoTol);
    return eigs.info() == Spectra::CompInfo::Successful ? std::abs(eigs.eigenvalues()(0)) : -1.0;
  } catch (const std::exception&) {
    return -1.0;
  }
}

}  // namespace

double JacobiRho(const Eigen::VectorXd& d, std::span<const Coupling> couplings, RhoMethod method) {
  bool symmetric = true;
  const auto w = WeightMap(couplings, symmetric);
  const bool dense = method == RhoMethod::kDense || (method == RhoMethod::kAuto && d.size() <= kMaxRobotsForDenseRho);
  if (dense) return DenseRho(d, w, symmetric);
  const double rho = IterativeRho(d, w, symmetric);
  if (rho >= 0.0) return rho;
  formsim::Logger()->warn("dmpc: the iterative rho(G^-1 T) did not converge; solving the dense {} x {} problem", d.size(), d.size());
  return DenseRho(d, w, symmetric);
}

ConvergenceReport ReportConvergence(double rho, double bound) {
  ConvergenceReport r;
  r.spectral_radius = rho;
  r.gershgorin_bound = bound;
  r.guaranteed = rho < 1.0;
  if (r.guaranteed) {
    formsim::Logger()->info("dmpc: rho(G^-1 T) = {:.6g} (< 1: the Nash iteration converges; Gershgorin bound {:.6g})", rho, bound);
  } else {
    formsim::Logger()->warn("dmpc: rho(G^-1 T) = {:.6g} >= 1: the Nash iteration is not guaranteed to converge (eq. 19)", rho);
  }
  return r;
}

DmpcProblem::DmpcProblem(DmpcParams p) : params_(std::move(p)) {
  ValidateParamsOrThrow(params_);
  locals_.reserve(static_cast<std::size_t>(params_.N));
  const CouplingsByRobot own(params_);
  for (RobotId i = 0; i < params_.N; ++i) locals_.emplace_back(params_, i, own.of(i));
  ComputeConvergence();
}

void DmpcProblem::ComputeConvergence() {
  // rho(G^{-1} T): T = -Psi^T W Psi with Psi = diag(Psi_i) (N x N 2M), so the nonzero eigenvalues of G^{-1} T
  // are those of -W D, D = diag(d_i), d_i = Psi_i G_i^{-1} Psi_i^T (AB and BA share them).
  const int n = params_.N;
  Eigen::VectorXd d(n);
  Eigen::VectorXd wsum = Eigen::VectorXd::Zero(n);
  for (RobotId i = 0; i < n; ++i) {
    const LocalProblem& lp = local(i);
    d(i) = lp.psi().dot(lp.G().llt().solve(lp.psi()));
    for (const auto& t : lp.terms()) wsum(i) += t.w;
  }
  const double bound = (d.array() * wsum.array()).maxCoeff();
  convergence_ = ReportConvergence(JacobiRho(d, params_.couplings), bound);
}

void DmpcProblem::SetCouplings(RobotId i, std::span<const Coupling> own) {
  FORMSIM_ASSERT(i >= 0 && i < params_.N, "DmpcProblem::SetCouplings: no such robot");
  std::vector<Coupling> kept;
  for (const Coupling& c : params_.couplings)
    if (c.i != i) kept.push_back(c);
  for (const Coupling& c : own) {
    FORMSIM_ASSERT(c.i == i && c.j >= 0 && c.j < params_.N && c.j != i, "DmpcProblem::SetCouplings: robot i's own couplings");
    kept.push_back(c);
  }
  params_.couplings = std::move(kept);
  auto& local = locals_[static_cast<std::size_t>(i)];
  replaced_revisions_ += local.revision() + 1;
  local = LocalProblem(params_, i, own);
  FORMSIM_ASSERT(local.usable(), "DmpcProblem::SetCouplings: the new local Hessian is not positive definite");
}

const ConvergenceReport& DmpcProblem::UpdateConvergence() {
  ComputeConvergence();
  return convergence_;
}

long long DmpcProblem::revision() const {
  long long r = replaced_revisions_;
  for (const LocalProblem& lp : locals_) r += lp.revision();
  return r;
}

std::vector<double> DmpcProblem::ProgressFromArcs(std::span<const double> s) const {
  FORMSIM_ASSERT(params_.nominal.empty() && s.size() == static_cast<std::size_t>(N()),
                 "DmpcProblem::ProgressFromArcs: the paper's circles, one arc per robot");
  std::vector<double> sigma(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) sigma[i] = params_.R_base / params_.radii[i] * s[i];
  return sigma;
}

bool DmpcProblem::constrained() const {
  for (const LocalProblem& lp : locals_)
    if (lp.constrained()) return true;
  return false;
}

Eigen::MatrixXd DmpcProblem::DenseG() const {
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(size(), size());
  for (RobotId i = 0; i < N(); ++i) G.block(i * nu(), i * nu(), nu(), nu()) = local(i).G();
  return G;
}

Eigen::MatrixXd DmpcProblem::DenseT() const {
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(size(), size());
  for (RobotId i = 0; i < N(); ++i)
    for (const auto& t : local(i).terms())
      T.block(i * nu(), t.j * nu(), nu(), nu()) += -t.w * local(i).psi() * t.psi_j.transpose();
  return T;
}

Eigen::VectorXd DmpcProblem::ConstantTerm(std::span<const Eigen::Vector3d> x, std::span<const double> sigma) const {
  Eigen::VectorXd b(size());
  for (RobotId i = 0; i < N(); ++i) {
    const LocalProblem& lp = local(i);
    const auto ui = static_cast<std::size_t>(i);
    double sum = 0.0;
    for (const auto& t : lp.terms())
      sum += t.w * (sigma[ui] - sigma[static_cast<std::size_t>(t.j)] - t.s_ref);
    b.segment(i * nu(), nu()) = lp.H() * x[ui] + sum * lp.psi();
  }
  return b;
}

double DmpcProblem::LocalCost(RobotId i, std::span<const Eigen::Vector3d> x, std::span<const double> sigma,
                              const Eigen::VectorXd& U) const {
  const LocalProblem& lp = local(i);
  thread_local std::vector<NeighbourPlan> plans;  // keeps its storage: no allocation per call
  PlansFrom(lp, sigma, U, nu(), plans);
  const auto ui = static_cast<std::size_t>(i);
  return lp.Cost(x[ui], sigma[ui], plans, U.segment(i * nu(), nu()));
}

double DmpcProblem::TotalCost(std::span<const Eigen::Vector3d> x, std::span<const double> sigma,
                              const Eigen::VectorXd& U) const {
  double j = 0.0;
  for (RobotId i = 0; i < N(); ++i) j += LocalCost(i, x, sigma, U);
  return j;
}

const char* ToString(NashStatus s) { return s == NashStatus::kConverged ? "converged" : "max_iter"; }

NashSolver::NashSolver(const DmpcProblem& problem)
    : problem_(&problem), last_round_(static_cast<std::size_t>(problem.N())), U_prev_(problem.size()) {
  const int nu = problem.nu();
  offsets_.push_back(0);
  for (RobotId i = 0; i < problem.N(); ++i) {
    for (const auto& t : problem.local(i).terms())
      plans_.push_back({t.j, 0.0,
                        std::span<const double>(U_prev_.data() + static_cast<std::ptrdiff_t>(t.j) * nu,
                                                static_cast<std::size_t>(nu))});
    offsets_.push_back(plans_.size());
  }
}

NashResult NashSolver::Solve(std::span<const Eigen::Vector3d> x, std::span<const double> sigma,
                             Eigen::Ref<Eigen::VectorXd> U) {
  const DmpcProblem& pb = *problem_;
  const int nu = pb.nu();
  FORMSIM_ASSERT(U.size() == pb.size() && x.size() == static_cast<std::size_t>(pb.N()) &&
                     sigma.size() == static_cast<std::size_t>(pb.N()),
                 "NashSolver::Solve: sizes must be N (x, sigma) and N 2M (U)");
  for (NeighbourPlan& p : plans_) p.sigma = sigma[static_cast<std::size_t>(p.id)];
  NashResult r;
  for (int round = 1; round <= pb.params().max_iter; ++round) {
    U_prev_ = U;
    double change = 0.0;
    r.active_robots = 0;
    r.active_rows = 0;
    for (RobotId i = 0; i < pb.N(); ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const std::span<const NeighbourPlan> nb(plans_.data() + offsets_[ui], offsets_[ui + 1] - offsets_[ui]);
      auto ui_seg = U.segment(i * nu, nu);
      const LocalSolveInfo info = pb.local(i).Solve(x[ui], sigma[ui], nb, ui_seg);
      last_round_[ui] = info;
      if (info.constrained) {
        ++r.qp_solves;
        r.qp_not_solved += info.status != QpStatus::kSolved;
        r.qp_iterations += info.iterations;
        r.active_robots += info.active > 0;
        r.active_rows += info.active;
      }
      change = std::max(change, (ui_seg - U_prev_.segment(i * nu, nu)).norm());
    }
    r.iterations = round;
    r.last_change = change;
    if (change <= pb.params().eps) {
      r.status = NashStatus::kConverged;
      return r;
    }
  }
  r.status = NashStatus::kMaxIter;
  return r;
}

FixedPointSolver::FixedPointSolver(const DmpcProblem& problem) : problem_(&problem) {
  std::vector<Triplet> t;
  const int nu = problem.nu();
  for (RobotId i = 0; i < problem.N(); ++i) {
    const LocalProblem& lp = problem.local(i);
    AddBlock(t, i * nu, i * nu, lp.G());
    for (const auto& term : lp.terms())
      AddBlock(t, i * nu, term.j * nu, -term.w * lp.psi() * term.psi_j.transpose());
  }
  Eigen::SparseMatrix<double> A(problem.size(), problem.size());
  A.setFromTriplets(t.begin(), t.end());
  A.makeCompressed();
  lu_.compute(A);
  FORMSIM_ASSERT(lu_.info() == Eigen::Success, "G + T is singular");
}

Eigen::VectorXd FixedPointSolver::Solve(std::span<const Eigen::Vector3d> x, std::span<const double> sigma) const {
  const Eigen::VectorXd b = problem_->ConstantTerm(x, sigma);
  return -lu_.solve(b);
}

CentralizedSolver::CentralizedSolver(const DmpcProblem& problem) : problem_(&problem) { Build(); }

bool CentralizedSolver::Refresh() {
  if (problem_->revision() == revision_) return false;
  Build();
  return true;
}

void CentralizedSolver::Build() {
  const DmpcProblem& problem = *problem_;
  revision_ = problem.revision();
  std::vector<Triplet> t;
  const int nu = problem.nu();
  for (RobotId i = 0; i < problem.N(); ++i) {
    const LocalProblem& lp = problem.local(i);
    AddBlock(t, i * nu, i * nu, lp.G0());
    for (const auto& term : lp.terms()) {  // w (Psi_i u_i - Psi_j u_j + c)^2 in J_i
      const Eigen::VectorXd& pi = lp.psi();
      const Eigen::VectorXd& pj = term.psi_j;
      AddBlock(t, i * nu, i * nu, term.w * pi * pi.transpose());
      AddBlock(t, term.j * nu, term.j * nu, term.w * pj * pj.transpose());
      AddBlock(t, i * nu, term.j * nu, -term.w * pi * pj.transpose());
      AddBlock(t, term.j * nu, i * nu, -term.w * pj * pi.transpose());
    }
  }
  hessian_.resize(problem.size(), problem.size());
  hessian_.setFromTriplets(t.begin(), t.end());
  hessian_.makeCompressed();
  ldlt_.compute(hessian_);
  FORMSIM_ASSERT(ldlt_.info() == Eigen::Success, "centralized Hessian is not positive definite");
}

Eigen::VectorXd CentralizedSolver::Solve(std::span<const Eigen::Vector3d> x, std::span<const double> sigma) const {
  return -ldlt_.solve(LinearTerm(x, sigma));
}

Eigen::VectorXd CentralizedSolver::LinearTerm(std::span<const Eigen::Vector3d> x, std::span<const double> sigma) const {
  const DmpcProblem& pb = *problem_;
  const int nu = pb.nu();
  Eigen::VectorXd g(pb.size());
  for (RobotId i = 0; i < pb.N(); ++i) g.segment(i * nu, nu) = pb.local(i).H() * x[static_cast<std::size_t>(i)];
  for (RobotId i = 0; i < pb.N(); ++i) {
    const LocalProblem& lp = pb.local(i);
    const auto ui = static_cast<std::size_t>(i);
    for (const auto& term : lp.terms()) {
      const double c = sigma[ui] - sigma[static_cast<std::size_t>(term.j)] - term.s_ref;
      g.segment(i * nu, nu) += term.w * c * lp.psi();
      g.segment(term.j * nu, nu) -= term.w * c * term.psi_j;
    }
  }
  return g;
}

}  // namespace formsim::control
