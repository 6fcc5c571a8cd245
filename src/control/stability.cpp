// Pre-run checks of a formation problem: separations consistent around cycles, and the spectral radius of
// the linearized closed loop of the unconstrained DMPC (docs/controller.md, "Closed-loop stability check").
#include "formsim/control/stability.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <Spectra/GenEigsRealShiftSolver.h>
#include <Spectra/GenEigsSolver.h>
#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <cmath>
#include <deque>

#include "formsim/control/local_problem.hpp"

namespace formsim::control {
namespace {

struct Forest {
  std::vector<int> parent;        // -1 at a root
  std::vector<int> parent_edge;   // edge to the parent, -1 at a root
  std::vector<int> depth;
  std::vector<double> potential;  // phi with s^R_ij = phi_i - phi_j along the tree
  std::vector<bool> tree_edge;    // per edge
};

// A spanning forest whose tree edges are chosen in list order (an edge joining two robots that are already
// connected closes a cycle, so the edge written last in a ring is the closing one), then walked breadth-first
// from the lowest id of each tree for parents, depths and potentials.
Forest SpanningForest(int n, std::span<const SeparationEdge> edges) {
  Forest f{std::vector<int>(n, -1), std::vector<int>(n, -1), std::vector<int>(n, -1), std::vector<double>(n, 0.0),
           std::vector<bool>(edges.size(), false)};
  std::vector<int> set(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) set[static_cast<std::size_t>(i)] = i;
  auto find = [&](int a) {
    while (set[static_cast<std::size_t>(a)] != a) a = set[static_cast<std::size_t>(a)] = set[static_cast<std::size_t>(set[static_cast<std::size_t>(a)])];
    return a;
  };
  std::vector<std::vector<int>> adj(static_cast<std::size_t>(n));
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const int a = find(edges[k].i), b = find(edges[k].j);
    if (a == b) continue;
    set[static_cast<std::size_t>(a)] = b;
    f.tree_edge[k] = true;
    adj[static_cast<std::size_t>(edges[k].i)].push_back(static_cast<int>(k));
    adj[static_cast<std::size_t>(edges[k].j)].push_back(static_cast<int>(k));
  }
  for (int root = 0; root < n; ++root) {
    if (f.depth[root] >= 0) continue;
    f.depth[root] = 0;
    std::deque<int> queue{root};
    while (!queue.empty()) {
      const int a = queue.front();
      queue.pop_front();
      for (int k : adj[static_cast<std::size_t>(a)]) {
        const SeparationEdge& e = edges[static_cast<std::size_t>(k)];
        const int b = e.i == a ? e.j : e.i;
        if (f.depth[b] >= 0) continue;
        f.depth[b] = f.depth[a] + 1;
        f.parent[b] = a;
        f.parent_edge[b] = k;
        // s^R_ab = phi_a - phi_b, with s^R_ab = e.separation if a == e.i, else -e.separation.
        f.potential[b] = f.potential[a] - (e.i == a ? e.separation : -e.separation);
        queue.push_back(b);
      }
    }
  }
  return f;
}

// The tree path from a to b (both in one tree), as robot ids from a to b.
std::vector<int> TreePath(const Forest& f, int a, int b) {
  std::vector<int> up_a{a}, up_b{b};
  while (f.depth[up_a.back()] > f.depth[up_b.back()]) up_a.push_back(f.parent[up_a.back()]);
  while (f.depth[up_b.back()] > f.depth[up_a.back()]) up_b.push_back(f.parent[up_b.back()]);
  while (up_a.back() != up_b.back()) {
    up_a.push_back(f.parent[up_a.back()]);
    up_b.push_back(f.parent[up_b.back()]);
  }
  up_b.pop_back();  // the common ancestor is in up_a already
  up_a.insert(up_a.end(), up_b.rbegin(), up_b.rend());
  return up_a;
}

}  // namespace

std::vector<CycleInconsistency> FindInconsistentCycles(int n, std::span<const SeparationEdge> edges, double tolerance) {
  std::vector<CycleInconsistency> out;
  const Forest f = SpanningForest(n, edges);
  for (std::size_t k = 0; k < edges.size(); ++k) {
    if (f.tree_edge[k]) continue;
    const SeparationEdge& e = edges[k];
    const double implied = f.potential[e.i] - f.potential[e.j];  // what the tree says s^R_ij is
    const double sum = e.separation - implied;                   // around i -> j -> (tree) -> i
    if (!(std::abs(sum) > tolerance)) continue;
    CycleInconsistency c;
    c.closing_edge = static_cast<int>(k);
    c.robots.push_back(e.i);
    for (int r : TreePath(f, e.j, e.i)) c.robots.push_back(r);
    c.sum = sum;
    c.consistent_value = implied;
    out.push_back(std::move(c));
  }
  return out;
}

PlantLinearization TruePlantModel(double radius, double omega_r, double T, ErrorDefinition definition) {
  Eigen::Matrix3d ac;
  Matrix32 bc;
  if (definition == ErrorDefinition::kTrajectory) {
    const ContinuousModel m = ErrorModel(radius, omega_r);
    ac = m.Ap;
    bc = m.Bp;
  } else {
    // s~ is the arc along the robot's circle in the direction of travel (the mirror image of the
    // counter-clockwise case when omega_r < 0).
    const double v_r = ReferenceSpeed(radius, omega_r), w = std::abs(omega_r);
    const double sigma = omega_r >= 0.0 ? 1.0 : -1.0;
    ac << 0.0, v_r, 0.0,      //
        -w / radius, 0.0, 0.0,  //
        -sigma * w, 0.0, 0.0;
    bc << 0.0, 0.0,           //
        -sigma / radius, 1.0,  //
        -1.0, 0.0;
  }
  Eigen::Matrix<double, 5, 5> aug = Eigen::Matrix<double, 5, 5>::Zero();
  aug.topLeftCorner<3, 3>() = ac * T;
  aug.topRightCorner<3, 2>() = bc * T;
  const Eigen::Matrix<double, 5, 5> e = aug.exp();
  return {e.topLeftCorner<3, 3>(), e.topRightCorner<3, 2>()};
}

PlantLinearization TruePlantModelAt(double v_r, double curvature, double T, ErrorDefinition definition) {
  Eigen::Matrix3d ac;
  Matrix32 bc;
  if (definition == ErrorDefinition::kTrajectory) {
    const ContinuousModel m = ErrorModelAt(v_r, curvature * v_r);
    ac = m.Ap;
    bc = m.Bp;
  } else {
    const double k = curvature;
    ac << 0.0, v_r, 0.0,       //
        -k * k * v_r, 0.0, 0.0,  //
        -k * v_r, 0.0, 0.0;
    bc << 0.0, 0.0,  //
        -k, 1.0,     //
        -1.0, 0.0;
  }
  Eigen::Matrix<double, 5, 5> aug = Eigen::Matrix<double, 5, 5>::Zero();
  aug.topLeftCorner<3, 3>() = ac * T;
  aug.topRightCorner<3, 2>() = bc * T;
  const Eigen::Matrix<double, 5, 5> e = aug.exp();
  return {e.topLeftCorner<3, 3>(), e.topRightCorner<3, 2>()};
}

namespace {
// Robot i's plant: the paper's circle, or about its nominal reference (curvature = yaw rate / speed).
PlantLinearization RobotPlant(const DmpcParams& p, RobotId i, ErrorDefinition definition) {
  if (p.nominal.empty()) return TruePlantModel(p.radii[static_cast<std::size_t>(i)], p.omega_r, p.T, definition);
  const StepReference r = NominalStep(p, i);
  return TruePlantModelAt(r.v, r.v > 0.0 ? r.omega / r.v : 0.0, p.T, definition);
}
}  // namespace

Eigen::MatrixXd ClosedLoopMatrix(const DmpcParams& p, ErrorDefinition definition) {
  const int n = p.N, nu = 2 * p.M;
  const bool traj = definition == ErrorDefinition::kTrajectory;
  std::vector<LocalProblem> locals;
  locals.reserve(static_cast<std::size_t>(n));
  const CouplingsByRobot own(p);
  for (RobotId i = 0; i < n; ++i) locals.emplace_back(p, i, own.of(i));
  // (G + T) U = -(L z): G + T of eq. 19 and L, the linear map from the stacked plant states to H x + Pi.
  Eigen::MatrixXd gt = Eigen::MatrixXd::Zero(n * nu, n * nu);
  Eigen::MatrixXd l = Eigen::MatrixXd::Zero(n * nu, 3 * n);
  // The column of z that carries s~_i (path_following: its own state; trajectory: -x_e), and its factor; the
  // progress on the base path is (R / R_i) s~_i (the robot's speed gain).
  const int s_col = traj ? 0 : 2;
  const double s_factor = traj ? -1.0 : 1.0;
  for (RobotId i = 0; i < n; ++i) {
    const LocalProblem& lp = locals[static_cast<std::size_t>(i)];
    gt.block(i * nu, i * nu, nu, nu) += lp.G();
    if (traj) l.block(i * nu, 3 * i, nu, 3) = lp.H();
    else l.block(i * nu, 3 * i, nu, 2) = lp.H().rightCols(2);  // x = (0, y_e, alpha_e)
    for (const LocalProblem::Term& t : lp.terms()) {
      gt.block(i * nu, t.j * nu, nu, nu) += -t.w * lp.psi() * t.psi_j.transpose();
      l.col(3 * i + s_col).segment(i * nu, nu) += t.w * lp.gains().speed * s_factor * lp.psi();
      l.col(3 * t.j + s_col).segment(i * nu, nu) += -t.w * t.gains_j.speed * s_factor * lp.psi();
    }
  }
  const Eigen::MatrixXd feedback = -gt.partialPivLu().solve(l);  // U = feedback z
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(3 * n, 3 * n);
  for (RobotId i = 0; i < n; ++i) {
    const PlantLinearization pl = RobotPlant(p, i, definition);
    a.block<3, 3>(3 * i, 3 * i) += pl.A;
    a.middleRows(3 * i, 3) += pl.B * feedback.middleRows(i * nu, 2);  // the first input of robot i's plan
  }
  return a;
}

namespace {

// Up to this many robots the closed loop is a dense 3N x 3N eigenvalue problem (shipped worlds: their figures
// bit for bit); above it the iterative solves below (equal to 1e-9, tested).
constexpr int kMaxRobotsForDenseClosedLoop = 64;
// Arnoldi: relative residual of the Ritz pair, restarts, Krylov subspace size.
constexpr double kClosedLoopTol = 1e-12;
constexpr int kClosedLoopMaxRestarts = 20000;
constexpr int kClosedLoopSubspace = 60;
// The largest-modulus Arnoldi only has to find isolated dominant eigenvalues (a cluster of them just below 1 is
// resolved by the shift-invert about 1): restart budget and subspace. Measured: the unstable outliers of the
// random test teams (|lambda| 1.8-1.9) converge within a few restarts; the 1000-robot chain, whose dominant
// modes are a cluster, spends the whole budget in 0.06 s (it took 85 s to 20000 restarts at 60).
constexpr int kLargestMagnitudeMaxRestarts = 50;
constexpr int kLargestMagnitudeSubspace = 20;
// Shift-invert about 1: eigenvalues nearest 1 and the subspace (measured: one restart, 21 solves, for chains
// of 100 to 3000 robots, whose nearest eigenvalues are 1 - 7e-8, 1 - 3e-7, ... at N = 1000).
constexpr int kNearOneEigenvalues = 4;
constexpr int kNearOneSubspace = 20;

// Per connected component of the coupling graph, its root (the lowest id) for every robot, and the roots.
std::vector<int> ComponentRoots(const DmpcParams& p, std::vector<int>& roots) {
  const int n = p.N;
  std::vector<SeparationEdge> edges;
  for (const Coupling& c : p.couplings) edges.push_back({c.i, c.j, 0.0});
  const Forest f = SpanningForest(n, edges);
  std::vector<int> root(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    int r = i;
    while (f.parent[r] >= 0) r = f.parent[r];
    root[static_cast<std::size_t>(i)] = r;
    if (r == i) roots.push_back(i);
  }
  return root;
}

// Neutral modes: per connected component, every robot advanced by the same angle (s~_i = R_i c); column c
// of the 3N x (components) matrix has R_i at row 3 i + 2 of the component's robots.
Eigen::MatrixXd NeutralModes(const DmpcParams& p) {
  std::vector<int> roots;
  const std::vector<int> root = ComponentRoots(p, roots);
  const int n = p.N;
  Eigen::MatrixXd v = Eigen::MatrixXd::Zero(3 * n, static_cast<Eigen::Index>(roots.size()));
  for (int i = 0; i < n; ++i) {
    const auto c = std::find(roots.begin(), roots.end(), root[static_cast<std::size_t>(i)]) - roots.begin();
    // Every robot advanced by the same progress: its own arc by 1 / (its speed gain), R_i / R on a circle.
    v(3 * i + 2, c) = p.nominal.empty() ? p.radii[static_cast<std::size_t>(i)] : 1.0 / NominalGains(p, i).speed;
  }
  return v;
}

double DenseClosedLoopRho(const DmpcParams& p, ErrorDefinition definition, int& states) {
  const Eigen::MatrixXd a = ClosedLoopMatrix(p, definition);
  const int n = p.N;
  Eigen::MatrixXd reduced = a;
  if (definition == ErrorDefinition::kPathFollowing) {
    const Eigen::MatrixXd v = NeutralModes(p);
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(v);
    const Eigen::MatrixXd q = qr.householderQ();
    const Eigen::MatrixXd w = q.rightCols(3 * n - v.cols());  // orthonormal complement of the neutral modes
    reduced = w.transpose() * a * w;  // A keeps span(v) invariant, so these are the other eigenvalues
  }
  states = static_cast<int>(reduced.rows());
  if (states == 0) return 0.0;
  const Eigen::EigenSolver<Eigen::MatrixXd> es(reduced, /*computeEigenvectors=*/false);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

// The sparse pieces of the closed loop A z = diag(A_i) z + B~ U, (G + T) U = -L z (B~: B_i on the first input
// of robot i's plan), and V, the neutral modes with orthonormal columns (empty for the trajectory definition).
struct ClosedLoopPieces {
  int n = 0, nu = 0;
  std::vector<Eigen::Matrix3d> a;
  std::vector<Matrix32> b;
  Eigen::SparseMatrix<double> gt, l, v;
};

void AddBlock(std::vector<Eigen::Triplet<double>>& t, int r0, int c0, const Eigen::MatrixXd& b) {
  for (Eigen::Index r = 0; r < b.rows(); ++r)
    for (Eigen::Index c = 0; c < b.cols(); ++c)
      if (b(r, c) != 0.0) t.emplace_back(r0 + static_cast<int>(r), c0 + static_cast<int>(c), b(r, c));
}

ClosedLoopPieces BuildPieces(const DmpcParams& p, ErrorDefinition definition) {
  ClosedLoopPieces k;
  k.n = p.N;
  k.nu = 2 * p.M;
  const int n = k.n, nu = k.nu;
  const bool traj = definition == ErrorDefinition::kTrajectory;
  const int s_col = traj ? 0 : 2;
  const double s_factor = traj ? -1.0 : 1.0;
  std::vector<Eigen::Triplet<double>> gt, l;
  const CouplingsByRobot own(p);
  for (RobotId i = 0; i < n; ++i) {
    const LocalProblem lp(p, i, own.of(i));
    AddBlock(gt, i * nu, i * nu, lp.G());
    AddBlock(l, i * nu, 3 * i, traj ? Eigen::MatrixXd(lp.H()) : Eigen::MatrixXd(lp.H().rightCols(2)));
    for (const LocalProblem::Term& t : lp.terms()) {
      AddBlock(gt, i * nu, t.j * nu, -t.w * lp.psi() * t.psi_j.transpose());
      AddBlock(l, i * nu, 3 * i + s_col, t.w * lp.gains().speed * s_factor * lp.psi());
      AddBlock(l, i * nu, 3 * t.j + s_col, -t.w * t.gains_j.speed * s_factor * lp.psi());
    }
    const PlantLinearization pl = RobotPlant(p, i, definition);
    k.a.push_back(pl.A);
    k.b.push_back(pl.B);
  }
  k.gt.resize(n * nu, n * nu);
  k.gt.setFromTriplets(gt.begin(), gt.end());
  k.gt.makeCompressed();
  k.l.resize(n * nu, 3 * n);
  k.l.setFromTriplets(l.begin(), l.end());
  if (!traj) {
    k.v = NeutralModes(p).sparseView();
    for (Eigen::Index c = 0; c < k.v.cols(); ++c) k.v.col(c) /= k.v.col(c).norm();
  }
  return k;
}

using SparseLu = Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>>;
using BandLu = Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::NaturalOrdering<int>>;

// z -> P A P z without forming A (3N x 3N, dense because (G + T)^-1 is): U = -(G + T)^-1 L z by one sparse LU
// solve, and P = I - V V^T removes the neutral modes (V orthonormal: the components' columns have disjoint
// support). P A P has the eigenvalues of the reduced matrix W^T A W of the dense check and zeros for the
// neutral modes.
class ClosedLoopOperator {
 public:
  using Scalar = double;
  explicit ClosedLoopOperator(const ClosedLoopPieces& k) : k_(k) {
    lu_.compute(k_.gt);
    FORMSIM_ASSERT(lu_.info() == Eigen::Success, "closed-loop check: G + T is singular");
  }
  Eigen::Index rows() const { return 3 * k_.n; }
  Eigen::Index cols() const { return 3 * k_.n; }
  void perform_op(const double* x_in, double* y_out) const {
    Eigen::VectorXd z = Eigen::Map<const Eigen::VectorXd>(x_in, 3 * k_.n);
    Project(z);
    const Eigen::VectorXd u = -lu_.solve(k_.l * z);
    Eigen::Map<Eigen::VectorXd> y(y_out, 3 * k_.n);
    for (int i = 0; i < k_.n; ++i)
      y.segment<3>(3 * i) = k_.a[static_cast<std::size_t>(i)] * z.segment<3>(3 * i) +
                            k_.b[static_cast<std::size_t>(i)] * u.segment<2>(static_cast<Eigen::Index>(i) * k_.nu);
    Eigen::VectorXd out = y;
    Project(out);
    y = out;
  }

 private:
  void Project(Eigen::VectorXd& z) const {
    if (k_.v.cols() > 0) z -= k_.v * (k_.v.transpose() * z);
  }
  const ClosedLoopPieces& k_;
  mutable SparseLu lu_;
};

// Shift-invert about sigma for Spectra::GenEigsRealShiftSolver: x -> P M^-1 x with M = A - sigma I + V E^T,
// E^T picking each neutral mode's first robot entry (E^T V invertible). In the basis (V, W) A = [R X; 0 Y]
// (span V is invariant, R = I) and M = [R - sigma I + E^T V, *; 0, Y - sigma I] (V E^T maps into span V),
// so P M^-1 P = W (Y - sigma I)^-1 W^T: the eigenvalues 1 / (lambda - sigma) for the eigenvalues lambda of the
// reduced matrix Y = W^T A W, and 0 for the neutral modes (so sigma = 1 is allowed although 1 is theirs). M x = b
// is one sparse LU solve of the bordered system, with U the plan and c = E^T x (E sparse: a V^T row instead
// would be a dense row that the LU's pivoting picks, and the fill grew as N^2):
//   [ diag(A_i) - sigma I   B~     V  ] [x]   [b]
//   [ L                     G + T  0  ] [U] = [0]
//   [ E^T                   0     -I  ] [c]   [0]
class ClosedLoopShiftSolve {
 public:
  using Scalar = double;
  explicit ClosedLoopShiftSolve(const ClosedLoopPieces& k) : k_(k) {}
  Eigen::Index rows() const { return 3 * k_.n; }
  Eigen::Index cols() const { return 3 * k_.n; }
  bool ok() const { return ok_; }
  void set_shift(double sigma) {
    const int n = k_.n, nu = k_.nu, nv = static_cast<int>(k_.v.cols());
    std::vector<Eigen::Triplet<double>> t;
    // Unknowns ordered robot by robot (z_i, then U_i), the neutral-mode border last: for a chain the matrix is
    // then banded and the LU's fill linear in N.
    auto zi = [nu](int r) { return (r / 3) * (3 + nu) + r % 3; };
    auto ui = [nu](int q) { return (q / nu) * (3 + nu) + 3 + q % nu; };
    auto ci = [n, nu](int c) { return n * (3 + nu) + c; };
    for (int i = 0; i < n; ++i) {
      const Eigen::Matrix3d d = k_.a[static_cast<std::size_t>(i)] - sigma * Eigen::Matrix3d::Identity();
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c)
          if (d(r, c) != 0.0) t.emplace_back(zi(3 * i + r), zi(3 * i + c), d(r, c));
        for (int c = 0; c < 2; ++c)
          if (k_.b[static_cast<std::size_t>(i)](r, c) != 0.0)
            t.emplace_back(zi(3 * i + r), ui(i * nu + c), k_.b[static_cast<std::size_t>(i)](r, c));
      }
    }
    auto add_sparse = [&t](const Eigen::SparseMatrix<double>& m, auto row, auto col) {
      for (int c = 0; c < m.outerSize(); ++c)
        for (Eigen::SparseMatrix<double>::InnerIterator it(m, c); it; ++it)
          t.emplace_back(row(static_cast<int>(it.row())), col(static_cast<int>(it.col())), it.value());
    };
    add_sparse(k_.l, ui, zi);
    add_sparse(k_.gt, ui, ui);
    add_sparse(k_.v, zi, ci);
    for (int c = 0; c < k_.v.outerSize(); ++c) {  // e^T: the first robot's entry of each neutral mode
      Eigen::SparseMatrix<double>::InnerIterator it(k_.v, c);
      t.emplace_back(ci(c), zi(static_cast<int>(it.row())), 1.0);
    }
    for (int c = 0; c < nv; ++c) t.emplace_back(ci(c), ci(c), -1.0);
    Eigen::SparseMatrix<double> m(n * (3 + nu) + nv, n * (3 + nu) + nv);
    m.setFromTriplets(t.begin(), t.end());
    m.makeCompressed();
    lu_.compute(m);
    ok_ = lu_.info() == Eigen::Success;
    rhs_ = Eigen::VectorXd::Zero(m.rows());
    z_rows_.resize(3 * n);
    for (int r = 0; r < 3 * n; ++r) z_rows_[static_cast<std::size_t>(r)] = zi(r);
  }
  void perform_op(const double* x_in, double* y_out) const {
    const Eigen::Index nx = 3 * k_.n;
    for (Eigen::Index r = 0; r < nx; ++r) rhs_(z_rows_[static_cast<std::size_t>(r)]) = x_in[r];
    const Eigen::VectorXd sol = lu_.solve(rhs_);
    Eigen::VectorXd x(nx);
    for (Eigen::Index r = 0; r < nx; ++r) x(r) = sol(z_rows_[static_cast<std::size_t>(r)]);
    if (k_.v.cols() > 0) x -= k_.v * (k_.v.transpose() * x);
    Eigen::Map<Eigen::VectorXd>(y_out, nx) = x;
  }

 private:
  const ClosedLoopPieces& k_;
  BandLu lu_;
  mutable Eigen::VectorXd rhs_;
  std::vector<int> z_rows_;
  bool ok_ = false;
};

// The largest |lambda| among the eigenvalues of the reduced closed loop nearest to 1, by shift-invert about 1
// (long chains: the slowest modes cluster just below 1, where Arnoldi on A converges slowly or stops on a
// better separated eigenvalue of smaller modulus; their 1 / (lambda - 1) are far apart). Negative if the solve
// failed or did not converge.
double NearOneRho(const ClosedLoopPieces& k, int states) {
  ClosedLoopShiftSolve op(k);
  const Eigen::Index nev = std::min<Eigen::Index>(kNearOneEigenvalues, states - 2);
  if (nev < 1) return -1.0;
  const Eigen::Index ncv = std::min<Eigen::Index>(op.rows(), std::max<Eigen::Index>(kNearOneSubspace, 2 * nev + 1));
  Spectra::GenEigsRealShiftSolver<ClosedLoopShiftSolve> eigs(op, nev, ncv, 1.0);
  if (!op.ok()) return -1.0;
  eigs.init();
  eigs.compute(Spectra::SortRule::LargestMagn, kClosedLoopMaxRestarts, kClosedLoopTol);
  if (eigs.info() != Spectra::CompInfo::Successful) return -1.0;
  return eigs.eigenvalues().cwiseAbs().maxCoeff();
}

// The eigenvalue of largest modulus by Arnoldi on P A P (isolated dominant eigenvalues anywhere: an unstable
// oscillatory mode, a fast mode near -1). Negative if it did not converge within the restart budget (the
// dominant eigenvalues are then a cluster, which near 1 NearOneRho resolves).
double LargestMagnitudeRho(const ClosedLoopPieces& k) {
  ClosedLoopOperator op(k);
  const Eigen::Index ncv = std::min<Eigen::Index>(op.rows(), kLargestMagnitudeSubspace);
  Spectra::GenEigsSolver<ClosedLoopOperator> eigs(op, 1, ncv);
  eigs.init();
  eigs.compute(Spectra::SortRule::LargestMagn, kLargestMagnitudeMaxRestarts, kClosedLoopTol);
  return eigs.info() == Spectra::CompInfo::Successful ? std::abs(eigs.eigenvalues()(0)) : -1.0;
}

// The larger of the two (both are moduli of eigenvalues of the reduced matrix); negative if neither converged.
// Exact when the dominant eigenvalue is among the four nearest 1 or isolated; a cluster of dominant eigenvalues
// away from 1 would be missed (not seen in the tested chains, rings and random teams).
double IterativeClosedLoopRho(const DmpcParams& p, ErrorDefinition definition, int& states) {
  const ClosedLoopPieces k = BuildPieces(p, definition);
  states = 3 * p.N - static_cast<int>(k.v.cols());
  return std::max(NearOneRho(k, states), LargestMagnitudeRho(k));
}

}  // namespace

ClosedLoopReport CheckClosedLoop(const DmpcParams& p, ErrorDefinition definition, RhoMethod method) {
  ClosedLoopReport r;
  const bool dense = method == RhoMethod::kDense || (method == RhoMethod::kAuto && p.N <= kMaxRobotsForDenseClosedLoop);
  r.spectral_radius = dense ? -1.0 : IterativeClosedLoopRho(p, definition, r.states);
  if (r.spectral_radius < 0.0) r.spectral_radius = DenseClosedLoopRho(p, definition, r.states);
  return r;
}

}  // namespace formsim::control
