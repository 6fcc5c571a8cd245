// Parameters of the Nash-optimization DMPC controller (Liu et al. 2016, eq. 8-19), validated once.
// Inputs: one circle radius per robot, the base radius R, omega_r, T, horizons, weights and the coupling graph.
// Output of validation: every problem at once, each named by its key (formsim::Diagnostics / InputError).
#pragma once
#include <Eigen/Core>

#include <limits>
#include <string>
#include <vector>

#include "formsim/control/keep_out.hpp"
#include "formsim/control/reference.hpp"
#include "formsim/core/diagnostics.hpp"
#include "formsim/core/types.hpp"

namespace formsim::control {

// Input after step M-1 of the horizon: `kHold` keeps u(k+M-1) (default), `kZero` is the paper's printed
// B-tilde taken literally (zero input after M steps).
enum class Tail { kHold, kZero };

// Arc-progress model of the coupling term, in progress sigma on the base path measured in the direction of
// travel: `kOmega` is the paper's eq. 12-13 (it advances with the yaw rate, sigma(k+1) = sigma + T R (omega_r -
// u2) sign(omega_r) on circles; constant nonzero curvature only); `kSpeed` is first order in the forward speed,
// sigma(k+1) = sigma + T v_r - T (R/R_i) u1 on circles and T u1 / (1 - k d_i) on any path (docs/controller.md).
enum class ArcProgress { kOmega, kSpeed };

// Largest prediction (and so control) horizon accepted [steps]: the world file's range for
// controller.prediction_horizon (src/scenario). It bounds the per-robot matrices (3P x 2M) and keeps the
// stacked plan size N * 2M an int for any N up to a million robots.
inline constexpr int kMaxHorizonSteps = 1000;

// One directed coupling: robot j is a neighbour of robot i (j in eta_i), so J_i holds
// w (R s_i/R_i - R s_j/R_j - s_ref)^2 (eq. 11). w = w_ij [1/m^2], s_ref = s^R_ij [m] on the base path.
struct Coupling {
  RobotId i = 0;
  RobotId j = 0;
  double w = 0.0;
  double s_ref = 0.0;
};

// Limits on robot i's commands (v [m/s], omega [rad/s]) inside its local MPC problem (issue 11), at every
// step of the control horizon (so also on the held tail, which repeats the last step). An infinite bound is
// no bound. Since u = (v_r cos(alpha_e) - v, omega_r - omega) (eq. 8), each limit is a row on u whose
// right-hand side depends on the measured alpha_e (taken for the whole horizon) and, for the acceleration
// rows of step 0, on the previous command.
struct InputConstraints {
  static constexpr double kNone = std::numeric_limits<double>::infinity();
  double v_min = -kNone;           // [m/s]; > 0 is a minimum forward speed
  double v_max = kNone;            // [m/s]
  double omega_min = -kNone;       // [rad/s]
  double omega_max = kNone;        // [rad/s]
  double wheel_speed_max = kNone;  // [rad/s]: |v +- omega track/2| <= wheel_radius * wheel_speed_max
  double wheel_radius = 0.0;       // [m] (needed when wheel_speed_max is finite)
  double track = 0.0;              // [m] distance between the wheels
  double accel_v = kNone;          // [m/s^2]: |v_k - v_{k-1}| <= accel_v T
  double accel_omega = kNone;      // [rad/s^2]: |omega_k - omega_{k-1}| <= accel_omega T
  bool Any() const;                // any finite limit
};

// A robot's reference on a path other than the paper's circles: its virtual vehicle's speed and yaw rate, and
// its progress gains (reference.hpp), where its controller starts.
struct NominalReference {
  StepReference step;
  ProgressGains gains;
};

// Everything the controller needs; arrays are indexed by robot (0-based), sizes must equal N. The robots'
// inputs are their error states x_i (eq. 3) and their progress sigma_i on the base path [m] (on the paper's
// circles (R / R_i) s_i, s_i = R_i phi_i the arc on its own circle).
struct DmpcParams {
  int N = 0;                           // number of robots
  std::vector<double> radii;           // R_i [m], radius of robot i's circle (N)
  double R_base = 1.0;                 // R [m], radius of the base reference path
  double omega_r = 1.5;                // omega_r [rad/s], common reference yaw rate; sign = direction (+ ccw)
  // Paths other than circles (N entries, or empty: the circles of radii, R_base and omega_r): each robot's
  // reference at the start. radii, R_base and omega_r are then unused; the robots' controllers relinearize
  // their local problems along the path every control step (LocalProblem::Relinearize).
  std::vector<NominalReference> nominal;
  double T = 0.15;                     // sampling period [s]
  int P = 3;                           // prediction horizon [steps]
  int M = 1;                           // control horizon [steps], 1 <= M <= P
  std::vector<Eigen::Matrix3d> Q;      // state weights Q_i (3 x 3, SPD), N of them
  std::vector<Eigen::Matrix2d> S;      // input weights S_i (2 x 2, SPD), N of them
  std::vector<Coupling> couplings;     // the neighbour graph with weights and desired separations
  Tail tail = Tail::kHold;
  ArcProgress arc_progress = ArcProgress::kOmega;
  double eps = 1e-6;                   // Nash stopping tolerance on max_i ||u_i^{p+1} - u_i^p||_2
  int max_iter = 1000;                 // Nash round cap (rounds, including the last)
  // Per-robot input limits (N entries), or empty: no limits anywhere (eq. 16 in closed form, as the paper).
  std::vector<InputConstraints> constraints;
  // Keep-out rows for the static obstacles in every robot's local problem (keep_out.hpp; disabled: none, and
  // nothing changes). The rows themselves come per control step from the robot's controller (LocalProblem::SetKeepOut).
  KeepOutParams keep_out;
};

// Robot i's reference at the start and its progress gains: `nominal[i]`, or on the paper's circles
// (|omega_r| R_i, omega_r) and (R / R_i, R sign(omega_r)).
StepReference NominalStep(const DmpcParams& p, RobotId i);
ProgressGains NominalGains(const DmpcParams& p, RobotId i);

// Builds the coupling list from dense N x N matrices: W(i,j) > 0 makes j a neighbour of i with weight
// W(i,j) and separation sR(i,j). Entries with W(i,j) <= 0 are kept only when negative (so that
// validation reports them). Sizes are not checked here (ValidateParams does).
std::vector<Coupling> CouplingsFromDense(const Eigen::MatrixXd& W, const Eigen::MatrixXd& sR);

// A chain 0-1-...-(N-1) with weight w [1/m^2] on every directed edge and s^R_{i,i+1} = s_ref [m].
std::vector<Coupling> ChainCouplings(int N, double w, double s_ref);

// Every problem with `p`, each as an error whose key names the parameter (e.g. "Q[1]"); `file` is put in
// the location of each diagnostic. Empty when valid.
Diagnostics ValidateParams(const DmpcParams& p, const std::string& file = "");

// Throws InputError listing every problem if `p` is not valid.
void ValidateParamsOrThrow(const DmpcParams& p, const std::string& file = "");

// Parses "hold"/"zero" and "omega"/"speed"; returns false for any other name.
bool ParseTail(const std::string& name, Tail* out);
bool ParseArcProgress(const std::string& name, ArcProgress* out);
const char* ToString(Tail t);
const char* ToString(ArcProgress a);

}  // namespace formsim::control
