// Extended Kalman filter of one differential-drive robot on (x, y, yaw, gyro bias b).
//
// Inputs:  OdometrySample per odometry tick (wheel rotations [rad], gyro mean rate [rad/s], interval [s]);
//          PoseFix absolute fixes of (x, y [m], yaw [rad]) with covariance, possibly delayed.
// Outputs: PoseEstimate: (x, y, yaw) at the last odometry tick, its 3 x 3 covariance, the bias estimate.
//
// Prediction (per odometry sample, the equations are in docs/estimation.md):
//   wheel increments -> ds = r (dl + dr) / 2, dth_enc = r (dr - dl) / track with a per-wheel noise
//   var(dphi) = slip_var_per_m |dphi| / r + quantization (q^2 / 6 when the wheel turned, q = 2 pi / ticks_per_rev),
//   with |dphi| from a 0.1 s low-pass of the past mean wheel speed (not this step's reading, see ekf.cpp);
//   the gyro's z = g dt = dth + b dt + v (var gyro_noise_density^2 dt) is fused with dth_enc exactly, as a
//   linear measurement of the augmented vector [x y yaw b ds dth]; then x += ds cos(yaw + dth/2), ...,
//   yaw += dth; the bias walks with var gyro_bias_rw_density^2 dt.
// Update: z = (x, y[, yaw]) with R from the fix; yaw innovation wrapped to (-pi, pi]; Joseph form.
// Latency: every odometry step keeps its input, prior and fixes in a ring history (history_length steps);
//   a fix of an older tick is applied at the latest history state with tick <= fix tick, then the later
//   odometry (and fixes already applied there) are re-applied. Exact when the fix tick is an odometry tick
//   (RobotSensors guarantees it). Fixes older than the window are rejected (counted).
// The yaw is continuous (never wrapped), like the physics' unwrapped yaw.
#pragma once
#include <Eigen/Core>
#include <array>
#include <vector>

#include "formsim/estimation/estimator.hpp"

namespace formsim::estimation {

struct EkfConfig {
  // Robot geometry (from DriveModel)
  double wheel_radius = 0.0;  // [m], > 0
  double track = 0.0;         // [m], > 0
  // Odometry noise model
  int encoder_ticks_per_rev = 4096;   // for the quantization term; 0 = no quantization term
  double encoder_noise_ticks = 0.0;   // encoder read noise std [counts] (adds 2 sigma^2 q^2 per increment)
  double wheel_slip_var_per_m = 1.0e-4;  // ground-distance variance per metre rolled, per wheel [m^2/m]:
                                         // 1 cm std after 1 m (about 1 % slip noise), a hard lab floor
  double wheel_rate_filter_tau = 0.1;    // [s] low-pass of the wheel speed the slip variance is computed from
  // Gyro noise model (match GyroDef)
  bool use_gyro = true;
  double gyro_noise_density = 3.0e-4;    // [rad/s/sqrt(Hz)]
  bool estimate_bias = true;             // false: b is held at 0 (3-state filter)
  double gyro_bias_rw_density = 2.0e-5;  // [rad/s/sqrt(s)]
  double initial_bias_std = 2.0e-3;      // prior std of b [rad/s]
  // Fixes
  double gate_nis = 0.0;  // reject a fix whose NIS exceeds this (e.g. 16.3 = chi2(3) 99.9 %); 0 = no gate
  // Latency
  int history_length = 512;  // odometry steps kept for delayed fixes (512 = 2.1 s at 240 Hz)
};

// Throws InputError for an invalid configuration (every problem at once).
void ValidateEkfConfig(const EkfConfig& c);

class Ekf final : public Estimator {
 public:
  static constexpr int kMaxFixesPerStep = 4;
  using Vec4 = Eigen::Matrix<double, 4, 1>;
  using Mat4 = Eigen::Matrix<double, 4, 4>;

  // Validates `config` (InputError). Starts at `tick` with `initial` pose and its covariance (3 x 3).
  // Allocates the history.
  Ekf(const EkfConfig& config, Tick tick, const Pose2& initial, const Eigen::Matrix3d& initial_covariance);

  void Predict(const OdometrySample& sample) override;
  FixResult Update(const PoseFix& fix) override;
  PoseEstimate Estimate() const override;
  const EstimatorCounters& counters() const override { return counters_; }

  // Full state (x, y, yaw, b) and 4 x 4 covariance of the latest step.
  const Vec4& state() const;
  const Mat4& covariance() const;
  const EkfConfig& config() const { return config_; }
  // Per-wheel increment variance [rad^2] the filter assumes for a rotation `dphi` [rad].
  double WheelIncrementVariance(double dphi) const;

 private:
  struct Step {
    Tick tick = 0;
    OdometrySample input;   // unused for the first entry
    Vec4 x_prior = Vec4::Zero();
    Mat4 p_prior = Mat4::Zero();
    std::array<PoseFix, kMaxFixesPerStep> fixes{};
    int n_fixes = 0;
    Vec4 x_post = Vec4::Zero();
    Mat4 p_post = Mat4::Zero();
    double wheel_rate = -1.0;  // low-passed mean |wheel speed| after this step [rad/s]; < 0 = none yet
  };
  void Propagate(const Vec4& x, const Mat4& p, double rate_in, const OdometrySample& u, Vec4& x_out, Mat4& p_out) const;
  double NextWheelRate(double rate_in, const OdometrySample& u) const;
  // Applies `fix` to (x, p) in place; returns false (and leaves them) when gated out.
  bool ApplyFix(const PoseFix& fix, Vec4& x, Mat4& p, double& nis) const;
  void ApplyStoredFixes(Step& s) const;
  Step& At(int age);  // age 0 = newest
  const Step& At(int age) const;

  EkfConfig config_;
  std::vector<Step> history_;  // ring
  int newest_ = 0;             // index of the newest step
  int count_ = 0;              // steps held
  EstimatorCounters counters_;
};

}  // namespace formsim::estimation
