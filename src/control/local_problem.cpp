#include "formsim/control/local_problem.hpp"

#include <cmath>

namespace formsim::control {

// Arc progress models (docs/controller.md, "arc_progress: speed"). Both are s_i(k+1) = s_i(k) + T R_i omega_r
// - T R_i F_i u_i(k), so in R s_i(k+1)/R_i the input enters through Psi_i = -R T F-tilde_i.
//  * omega (eq. 12-13): s advances with the yaw rate, F_i = [0 1].
//  * speed: with the projection definition s_i = R_i phi_i, and phi_dot = sigma v cos(alpha_e) / r for a robot
//    at distance r from the centre (sigma = sign(omega_r)). With v = v_r cos(alpha_e) - u1 and r = R_i + O(y_e),
//    to first order in (x, u): s_dot = R_i omega_r - sigma u1 - |omega_r| y_e. The y_e term is a known state
//    term of robot i that would need y_e,j in every neighbour message; it is dropped (it vanishes at the
//    equilibrium). Hence F_i = [sigma/R_i 0].
Eigen::VectorXd CouplingRow(const DmpcParams& p, RobotId i) {
  Eigen::VectorXd psi = Eigen::VectorXd::Zero(2 * p.M);
  const double rt = p.R_base * p.T;
  if (p.arc_progress == ArcProgress::kOmega) {
    psi(1) = -rt;  // F = [0 1]
  } else {
    const double sigma = p.omega_r >= 0.0 ? 1.0 : -1.0;
    psi(0) = -rt * sigma / p.radii[static_cast<std::size_t>(i)];  // F = [sign(omega_r)/R_i 0]
  }
  return psi;
}

LocalProblem::LocalProblem(const DmpcParams& p, RobotId i) : id_(i), nu_(2 * p.M) {
  const auto ui = static_cast<std::size_t>(i);
  model_ = Discretize(ErrorModel(p.radii[ui], p.omega_r), p.T);
  pred_ = BuildPrediction(model_, p.P, p.M, p.tail);
  Qt_ = Eigen::MatrixXd::Zero(3 * p.P, 3 * p.P);
  for (int k = 0; k < p.P; ++k) Qt_.block<3, 3>(3 * k, 3 * k) = p.Q[ui];
  St_ = Eigen::MatrixXd::Zero(nu_, nu_);
  for (int k = 0; k < p.M; ++k) St_.block<2, 2>(2 * k, 2 * k) = p.S[ui];
  psi_ = CouplingRow(p, i);
  scale_ = p.R_base / p.radii[ui];
  double wsum = 0.0;
  for (const Coupling& c : p.couplings) {
    if (c.i != i) continue;
    terms_.push_back({c.j, c.w, c.s_ref, p.R_base / p.radii[static_cast<std::size_t>(c.j)], CouplingRow(p, c.j)});
    nbr_ids_.push_back(c.j);
    wsum += c.w;
  }
  G0_ = pred_.B_tilde.transpose() * Qt_ * pred_.B_tilde + St_;
  G_ = G0_ + wsum * psi_ * psi_.transpose();
  H_ = pred_.B_tilde.transpose() * Qt_ * pred_.A_tilde;
  llt_.compute(G_);
  FORMSIM_ASSERT(llt_.info() == Eigen::Success, "G_i is not positive definite (S_i must be SPD)");
}

void LocalProblem::Solve(const Eigen::Vector3d& x, double s, std::span<const NeighbourPlan> nbrs,
                         Eigen::Ref<Eigen::VectorXd> u_out) const {
  FORMSIM_ASSERT(nbrs.size() == terms_.size(), "LocalProblem::Solve: one plan per neighbour is required");
  FORMSIM_ASSERT(u_out.size() == nu_, "LocalProblem::Solve: u_out must have 2M entries");
  double sum = 0.0;  // sum_j w_ij Phi_ij
  for (std::size_t k = 0; k < terms_.size(); ++k) {
    const Term& t = terms_[k];
    const NeighbourPlan& n = nbrs[k];
    FORMSIM_ASSERT(n.id == t.j && n.u.size() == static_cast<std::size_t>(nu_),
                   "LocalProblem::Solve: plan does not match neighbours() (id or size)");
    const Eigen::Map<const Eigen::VectorXd> uj(n.u.data(), nu_);
    const double phi = scale_ * s - t.scale_j * n.s - t.psi_j.dot(uj) - t.s_ref;
    sum += t.w * phi;
  }
  u_out.noalias() = H_ * x;
  u_out += sum * psi_;
  llt_.solveInPlace(u_out);
  u_out = -u_out;
}

double LocalProblem::CouplingResidual(int k, double s, const NeighbourPlan& n, const Eigen::VectorXd& u) const {
  const Term& t = terms_[static_cast<std::size_t>(k)];
  const Eigen::Map<const Eigen::VectorXd> uj(n.u.data(), nu_);
  return psi_.dot(u) + scale_ * s - t.scale_j * n.s - t.psi_j.dot(uj) - t.s_ref;
}

double LocalProblem::Cost(const Eigen::Vector3d& x, double s, std::span<const NeighbourPlan> nbrs,
                          const Eigen::VectorXd& u) const {
  const Eigen::VectorXd xt = pred_.A_tilde * x + pred_.B_tilde * u;
  double j = xt.dot(Qt_ * xt) + u.dot(St_ * u);
  for (std::size_t k = 0; k < terms_.size(); ++k) {
    const double e = CouplingResidual(static_cast<int>(k), s, nbrs[k], u);
    j += terms_[k].w * e * e;
  }
  return j;
}

}  // namespace formsim::control
