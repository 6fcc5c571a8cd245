#include "formsim/control/params.hpp"

#include "formsim/control/local_problem.hpp"
#include "formsim/control/model.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <utility>

namespace formsim::control {
namespace {

// Relative tolerance for "symmetric": |A - A^T|_max <= kSymmetryRelTol * max(1, |A|_max).
constexpr double kSymmetryRelTol = 1e-12;
// Relative tolerance for "antisymmetric" s^R: |sR_ij + sR_ji| <= kAntisymmetryTolM * max(1, |sR_ij|) [m].
constexpr double kAntisymmetryTolM = 1e-12;

std::string Num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

template <int n>
void CheckSpd(const Eigen::Matrix<double, n, n>& A, const std::string& key, const std::string& file,
              Diagnostics& d) {
  if (!A.allFinite()) {
    d.Error({file, 0, 0, key}, key + " has a non-finite entry");
    return;
  }
  const double scale = std::max(1.0, A.cwiseAbs().maxCoeff());
  if ((A - A.transpose()).cwiseAbs().maxCoeff() > kSymmetryRelTol * scale) {
    d.Error({file, 0, 0, key}, key + " is not symmetric (the paper requires symmetric positive definite weights)");
    return;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, n, n>> es(A, Eigen::EigenvaluesOnly);
  const double lmin = es.eigenvalues().minCoeff();
  if (!(lmin > 0.0)) {
    d.Error({file, 0, 0, key}, key + " is not positive definite (smallest eigenvalue " + Num(lmin) +
                                   "; the paper requires symmetric positive definite weights)");
  }
}

// A figure for a message, to 3 significant digits.
std::string Short(double v) {
  std::ostringstream os;
  os.precision(3);
  os << v;
  return os.str();
}

std::string EigenRange(const Eigen::MatrixXd& A) {
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A, Eigen::EigenvaluesOnly).eigenvalues();
  return Short(ev.minCoeff()) + " to " + Short(ev.maxCoeff());
}

// Each robot's local Hessian G_i must be numerically positive definite: Q_i and S_i are SPD (checked above),
// so G_i is in exact arithmetic, but weights or a period that span too many orders of magnitude make it
// singular in double precision, and every solve with it meaningless (or a failed factorization).
void CheckHessians(const DmpcParams& p, const std::string& file, Diagnostics& d) {
  const CouplingsByRobot own(p);
  for (RobotId i = 0; i < p.N; ++i) {
    const LocalProblem lp(p, i, own.of(i));
    if (lp.usable()) continue;
    const std::string k = std::to_string(i);
    d.Error({file, 0, 0, "Q[" + k + "]"},
            "robot " + k + "'s local Hessian G_" + k + " = B~^T Q~ B~ + S~ + sum_j w_" + k +
                "j Psi^T Psi is numerically singular (reciprocal condition number " + Short(lp.hessian_rcond()) +
                ", below " + Short(kMinHessianRcond) + "): Q[" + k + "] (eigenvalues " + EigenRange(p.Q[static_cast<std::size_t>(i)]) +
                "), S[" + k + "] (" + EigenRange(p.S[static_cast<std::size_t>(i)]) + "), its couplings W[" + k +
                "][*] and T = " + Short(p.T) + " s span too many orders of magnitude for double precision");
    return;  // one robot says it; the others have the same cause
  }
}

void CheckConstraints(const InputConstraints& c, const std::string& key, Diagnostics& d, const std::string& file) {
  auto err = [&](const std::string& k, const std::string& msg) { d.Error({file, 0, 0, k.empty() ? key : key + "." + k}, msg);
  };
  const double vals[] = {c.v_min, c.v_max, c.omega_min, c.omega_max, c.wheel_speed_max, c.accel_v, c.accel_omega};
  for (double v : vals)
    if (std::isnan(v)) {
      err("", key + ": a limit is NaN");
      return;
    }
  if (!(c.v_min <= c.v_max) || c.v_min == InputConstraints::kNone || c.v_max == -InputConstraints::kNone)
    err("v", key + ": v_min " + Num(c.v_min) + " must be at most v_max " + Num(c.v_max) + " m/s");
  if (!(c.omega_min <= c.omega_max) || c.omega_min == InputConstraints::kNone ||
      c.omega_max == -InputConstraints::kNone)
    err("omega", key + ": omega_min " + Num(c.omega_min) + " must be at most omega_max " + Num(c.omega_max) + " rad/s");
  if (!(c.accel_v > 0.0)) err("accel_v", key + ": the acceleration limit on v must be positive (got " + Num(c.accel_v) + " m/s^2)");
  if (!(c.accel_omega > 0.0))
    err("accel_omega", key + ": the acceleration limit on omega must be positive (got " + Num(c.accel_omega) + " rad/s^2)");
  if (std::isfinite(c.wheel_speed_max)) {
    if (!(c.wheel_speed_max > 0.0)) err("wheel_speed_max", key + ": the wheel speed limit must be positive (got " + Num(c.wheel_speed_max) + " rad/s)");
    if (!(c.wheel_radius > 0.0) || !std::isfinite(c.wheel_radius))
      err("wheel_radius", key + ": wheel limits need a positive wheel radius (got " + Num(c.wheel_radius) + " m)");
    if (!(c.track > 0.0) || !std::isfinite(c.track))
      err("track", key + ": wheel limits need a positive track (got " + Num(c.track) + " m)");
  } else if (c.wheel_speed_max != InputConstraints::kNone) {
    err("wheel_speed_max", key + ": the wheel speed limit must be positive (got " + Num(c.wheel_speed_max) + " rad/s)");
  }
  if (d.HasErrors()) return;
  // Some (v, omega) must meet every per-step limit: the smallest |v| + |omega| track/2 over the box must fit
  // within the wheel limit.
  if (std::isfinite(c.wheel_speed_max)) {
    const double v_abs = c.v_min > 0.0 ? c.v_min : (c.v_max < 0.0 ? -c.v_max : 0.0);
    const double w_abs = c.omega_min > 0.0 ? c.omega_min : (c.omega_max < 0.0 ? -c.omega_max : 0.0);
    if (v_abs + w_abs * c.track / 2.0 > c.wheel_radius * c.wheel_speed_max)
      err("wheel_speed_max", key + ": no command meets the limits: the v and omega bounds need wheel speeds above " +
                                 Num(c.wheel_speed_max) + " rad/s");
  }
}

}  // namespace

StepReference NominalStep(const DmpcParams& p, RobotId i) {
  const auto ui = static_cast<std::size_t>(i);
  if (!p.nominal.empty()) return p.nominal[ui].step;
  return {ReferenceSpeed(p.radii[ui], p.omega_r), p.omega_r};
}

ProgressGains NominalGains(const DmpcParams& p, RobotId i) {
  const auto ui = static_cast<std::size_t>(i);
  if (!p.nominal.empty()) return p.nominal[ui].gains;
  return {p.R_base / p.radii[ui], p.omega_r >= 0.0 ? p.R_base : -p.R_base};
}

bool InputConstraints::Any() const {
  return std::isfinite(v_min) || std::isfinite(v_max) || std::isfinite(omega_min) || std::isfinite(omega_max) ||
         std::isfinite(wheel_speed_max) || std::isfinite(accel_v) || std::isfinite(accel_omega);
}

std::vector<Coupling> CouplingsFromDense(const Eigen::MatrixXd& W, const Eigen::MatrixXd& sR) {
  std::vector<Coupling> out;
  for (Eigen::Index i = 0; i < W.rows(); ++i) {
    for (Eigen::Index j = 0; j < W.cols(); ++j) {
      const double w = W(i, j);
      if (w > 0.0 || w < 0.0 || std::isnan(w)) {
        const double s = (i < sR.rows() && j < sR.cols()) ? sR(i, j) : 0.0;
        out.push_back({static_cast<RobotId>(i), static_cast<RobotId>(j), w, s});
      }
    }
  }
  return out;
}

std::vector<Coupling> ChainCouplings(int N, double w, double s_ref) {
  std::vector<Coupling> out;
  for (int i = 0; i + 1 < N; ++i) {
    out.push_back({i, i + 1, w, s_ref});
    out.push_back({i + 1, i, w, -s_ref});
  }
  return out;
}

Diagnostics ValidateParams(const DmpcParams& p, const std::string& file) {
  Diagnostics d;
  auto err = [&](const std::string& key, const std::string& msg) { d.Error({file, 0, 0, key}, msg); };
  if (p.N < 1) err("N", "N must be at least 1 (got " + std::to_string(p.N) + ")");
  if (p.M < 1) err("M", "control horizon M must be at least 1 (got " + std::to_string(p.M) + ")");
  if (p.P < p.M)
    err("P", "prediction horizon P must be at least the control horizon M (got P = " + std::to_string(p.P) +
                 ", M = " + std::to_string(p.M) + ")");
  if (p.P > kMaxHorizonSteps)
    err("P", "prediction horizon P must be at most " + std::to_string(kMaxHorizonSteps) + " steps (got " +
                 std::to_string(p.P) + ")");
  if (static_cast<long long>(p.N) * 2 * std::clamp(p.M, 0, kMaxHorizonSteps) > std::numeric_limits<int>::max())
    err("N", "N * 2M (the stacked plan size) must fit in an int (got N = " + std::to_string(p.N) + ")");
  if (!(p.T > 0.0) || !std::isfinite(p.T)) err("T", "sampling period T must be positive and finite (got " + Num(p.T) + " s)");
  const bool circles = p.nominal.empty();
  if (circles && (!(p.R_base > 0.0) || !std::isfinite(p.R_base)))
    err("R_base", "base path radius R_base must be positive and finite (got " + Num(p.R_base) + " m)");
  if (circles && (!(p.omega_r != 0.0) || !std::isfinite(p.omega_r)))
    err("omega_r", "omega_r must be nonzero and finite; its sign gives the direction of travel (got " +
                       Num(p.omega_r) + " rad/s)");
  if (!(p.eps > 0.0) || !std::isfinite(p.eps)) err("eps", "eps must be positive and finite (got " + Num(p.eps) + ")");
  if (p.max_iter < 1) err("max_iter", "max_iter must be at least 1 (got " + std::to_string(p.max_iter) + ")");

  const auto n = static_cast<std::size_t>(std::max(p.N, 0));
  if (circles && p.radii.size() != n)
    err("radii", "radii has " + std::to_string(p.radii.size()) + " entries, N = " + std::to_string(p.N));
  if (!circles && p.nominal.size() != n)
    err("nominal", "nominal has " + std::to_string(p.nominal.size()) + " entries, N = " + std::to_string(p.N));
  for (std::size_t i = 0; !circles && i < p.nominal.size(); ++i) {
    const NominalReference& r = p.nominal[i];
    const std::string k = "nominal[" + std::to_string(i) + "]";
    if (!(r.step.v >= 0.0) || !std::isfinite(r.step.v) || !std::isfinite(r.step.omega))
      err(k, k + ": the reference speed must be non-negative and finite and its yaw rate finite (got " + Num(r.step.v) +
                 " m/s, " + Num(r.step.omega) + " rad/s)");
    if (!(r.gains.speed > 0.0) || !std::isfinite(r.gains.speed) || !std::isfinite(r.gains.yaw))
      err(k, k + ": progress gains must be finite, the speed gain positive (got " + Num(r.gains.speed) + ", " +
                 Num(r.gains.yaw) + ")");
    if (p.arc_progress == ArcProgress::kOmega && r.gains.yaw == 0.0)
      err("arc_progress", "arc_progress omega (progress from the yaw rate, eq. 12) needs a path of constant nonzero "
                          "curvature; robot " + std::to_string(i) + "'s path is straight where it starts: use arc_progress speed");
  }
  for (std::size_t i = 0; circles && i < p.radii.size(); ++i) {
    if (!(p.radii[i] > 0.0) || !std::isfinite(p.radii[i]))
      err("radii[" + std::to_string(i) + "]", "radius R_" + std::to_string(i) +
                                                  " must be positive and finite (got " + Num(p.radii[i]) + " m)");
  }
  if (p.Q.size() != n) err("Q", "Q has " + std::to_string(p.Q.size()) + " matrices, N = " + std::to_string(p.N));
  for (std::size_t i = 0; i < p.Q.size(); ++i) CheckSpd<3>(p.Q[i], "Q[" + std::to_string(i) + "]", file, d);
  if (p.S.size() != n) err("S", "S has " + std::to_string(p.S.size()) + " matrices, N = " + std::to_string(p.N));
  for (std::size_t i = 0; i < p.S.size(); ++i) CheckSpd<2>(p.S[i], "S[" + std::to_string(i) + "]", file, d);

  if (!p.constraints.empty() && p.constraints.size() != n)
    err("constraints", "constraints has " + std::to_string(p.constraints.size()) + " entries, N = " + std::to_string(p.N));
  for (std::size_t i = 0; i < p.constraints.size(); ++i) {
    Diagnostics ci;
    CheckConstraints(p.constraints[i], "constraints[" + std::to_string(i) + "]", ci, file);
    d.Append(ci);
  }

  if (const KeepOutParams& k = p.keep_out; k.enabled) {
    if (!(k.margin >= 0.0) || !std::isfinite(k.margin)) err("keep_out.margin", "keep_out.margin must be >= 0 and finite (got " + Num(k.margin) + " m)");
    if (!(k.range > 0.0) || !std::isfinite(k.range)) err("keep_out.range", "keep_out.range must be positive and finite (got " + Num(k.range) + " m)");
    if (k.max_per_step < 1 || k.max_per_step > kMaxKeepOutPerStep)
      err("keep_out.max_per_step", "keep_out.max_per_step must be in [1, " + std::to_string(kMaxKeepOutPerStep) + "] (got " +
                                       std::to_string(k.max_per_step) + ")");
    if (!(k.slack_weight > 0.0) || !std::isfinite(k.slack_weight))
      err("keep_out.slack_weight", "keep_out.slack_weight must be positive and finite (got " + Num(k.slack_weight) + ")");
  }

  std::map<std::pair<RobotId, RobotId>, double> s_ref;
  for (const Coupling& c : p.couplings) {
    const std::string key = "W[" + std::to_string(c.i) + "][" + std::to_string(c.j) + "]";
    const bool in_range = c.i >= 0 && c.i < p.N && c.j >= 0 && c.j < p.N;
    if (!in_range) {
      err(key, "neighbour index out of range: coupling " + std::to_string(c.i) + " -> " + std::to_string(c.j) +
                   " with N = " + std::to_string(p.N));
      continue;
    }
    if (c.i == c.j) err(key, "robot " + std::to_string(c.i) + " cannot be its own neighbour");
    if (!(c.w >= 0.0) || !std::isfinite(c.w)) err(key, "coupling weight must be non-negative and finite (got " + Num(c.w) + ")");
    if (!std::isfinite(c.s_ref))
      err("sR[" + std::to_string(c.i) + "][" + std::to_string(c.j) + "]", "desired separation must be finite");
    if (!s_ref.emplace(std::make_pair(c.i, c.j), c.s_ref).second) err(key, "coupling given twice");
  }
  for (const auto& [ij, s] : s_ref) {
    const auto back = s_ref.find({ij.second, ij.first});
    if (back == s_ref.end() || ij.first > ij.second) continue;
    if (std::abs(s + back->second) > kAntisymmetryTolM * std::max(1.0, std::abs(s)))
      err("sR[" + std::to_string(ij.first) + "][" + std::to_string(ij.second) + "]",
          "s^R is not antisymmetric: sR[" + std::to_string(ij.first) + "][" + std::to_string(ij.second) +
              "] = " + Num(s) + " but sR[" + std::to_string(ij.second) + "][" + std::to_string(ij.first) +
              "] = " + Num(back->second) + " (must be its negative)");
  }
  if (!d.HasErrors()) CheckHessians(p, file, d);
  return d;
}

void ValidateParamsOrThrow(const DmpcParams& p, const std::string& file) { ValidateParams(p, file).ThrowIfErrors(); }

bool ParseTail(const std::string& name, Tail* out) {
  if (name == "hold") { *out = Tail::kHold; return true; }
  if (name == "zero") { *out = Tail::kZero; return true; }
  return false;
}
bool ParseArcProgress(const std::string& name, ArcProgress* out) {
  if (name == "omega") { *out = ArcProgress::kOmega; return true; }
  if (name == "speed") { *out = ArcProgress::kSpeed; return true; }
  return false;
}
const char* ToString(Tail t) { return t == Tail::kHold ? "hold" : "zero"; }
const char* ToString(ArcProgress a) { return a == ArcProgress::kOmega ? "omega" : "speed"; }

}  // namespace formsim::control
