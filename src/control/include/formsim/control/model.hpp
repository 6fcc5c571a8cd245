// Linear error model of one robot about its virtual vehicle (eq. 8), its exact discretization (eq. 9) and the
// prediction matrices over the horizon (x-tilde = A-tilde x + B-tilde u-tilde, eq. 16), for a reference that is
// constant over the horizon (the paper's circles) or changes from step to step (a path whose curvature
// changes: docs/controller.md, "Paths").
// State x = (x_e [m], y_e [m], alpha_e [rad]); input u = (u1 = v_r cos(alpha_e) - v [m/s], u2 = omega_r - omega [rad/s]),
// with (v_r, omega_r) the virtual vehicle's speed and yaw rate.
#pragma once
#include <Eigen/Core>

#include <span>
#include <vector>

#include "formsim/control/params.hpp"

namespace formsim::control {

using Matrix32 = Eigen::Matrix<double, 3, 2>;

// Continuous error model xdot = Ap x + Bp u (eq. 8).
struct ContinuousModel {
  Eigen::Matrix3d Ap;  // (3 x 3): [0 k_p v_r 0; -k_p v_r 0 v_r; 0 0 0] with k_p v_r = omega_r
  Matrix32 Bp;         // (3 x 2): [1 0; 0 0; 0 1]
};

// Discrete model x(k+1) = A x(k) + B u(k) (eq. 9).
struct DiscreteModel {
  Eigen::Matrix3d A;  // (3 x 3) e^{Ap T}
  Matrix32 B;         // (3 x 2) int_0^T e^{Ap tau} dtau Bp
};

// Reference forward speed v_r = |omega_r| R_i [m/s] of robot i's virtual vehicle (always >= 0: the
// direction of travel is carried by the sign of omega_r, through the signed curvature k_p = sign(omega_r)/R_i).
double ReferenceSpeed(double radius, double omega_r);

// Eq. 8 about a virtual vehicle moving at speed v_r [m/s] with yaw rate omega_r [rad/s] (on a path of
// curvature k, omega_r = k v_r).
ContinuousModel ErrorModelAt(double v_r, double omega_r);
// Eq. 8 for a circle of radius R_i [m] travelled at omega_r [rad/s] (k_p v_r = omega_r, v_r = |omega_r| R_i).
ContinuousModel ErrorModel(double radius, double omega_r);

// Eq. 9, exactly: the exponential of the augmented (5 x 5) matrix [Ap Bp; 0 0] times T [s].
DiscreteModel Discretize(const ContinuousModel& m, double T);

// Stacked prediction over the horizon: x-tilde (3P) = A_tilde (3P x 3) x + B_tilde (3P x 2M) u-tilde (2M).
struct Prediction {
  Eigen::MatrixXd A_tilde;  // (3P x 3): [A; A^2; ...; A^P]
  Eigen::MatrixXd B_tilde;  // (3P x 2M): block (r, c) = A^{r-c} B for r >= c (0-based), tail column per `tail`
};

// Builds A_tilde and B_tilde for horizons P >= M >= 1. With Tail::kHold the input after step M-1 stays at
// u(k+M-1), so the last block column for row r >= M-1 is sum_{l=0}^{r-M+1} A^l B; with Tail::kZero it is the
// paper's printed A^{r-M+1} B (zero input after M steps).
Prediction BuildPrediction(const DiscreteModel& m, int P, int M, Tail tail);

// The same for a model that changes from step to step, x(k+1) = A_k x(k) + B_k u(k) with A_k, B_k = steps[k]
// (P = steps.size()): block (r, c) of B_tilde = A_r ... A_{c+1} B_c, the held tail sums those of its steps.
// Into `out` (resized to 3P x 3 and 3P x 2M; no allocation when it already has those sizes) with `phi` as
// scratch (P matrices). Equal bit for bit to the constant BuildPrediction when every step is the same model.
void BuildPrediction(std::span<const DiscreteModel> steps, int M, Tail tail, Prediction& out,
                     std::vector<Eigen::Matrix3d>& phi);

}  // namespace formsim::control
