// Extended Kalman filter of one differential-drive robot on (x, y, yaw, gyro bias b, velocity errors eu, ew).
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
//   linear measurement of the augmented vector [x y yaw b eu ew ds dth]; then x += (ds + eu dt) cos(yaw + dth/2)
//   - ew dt sin(.), ..., yaw += dth; the bias walks with var gyro_bias_rw_density^2 dt.
// Wheel slip (slip_model): eu, ew are the body-frame errors of the encoders' velocity (forward, sideways).
//   While the tyres grip they are slow creep (Gauss-Markov, creep_speed_std, creep_tau); with slip level
//   L in [0, 1] the robot's true velocity is continuous instead (the world velocity carried over, the
//   encoders' speed jumps subtracted, white acceleration slide_accel_density) and the encoders' yaw rate
//   no longer counts against the gyro's. L is raised by the gyro disagreeing with the encoders' yaw rate, by
//   the encoders' speed changing faster than a gripping robot can, and by a fix whose position innovation
//   is beyond slip_nis: then the steps since the previous fix are re-predicted as sliding before the fix is
//   applied. L decays with slip_memory. Gate (gate_nis): a fix beyond it is rejected, a second in a row
//   re-initializes (applied with the pose covariance inflated by its innovation).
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
  // Wheel slip (issue 10, docs/estimation.md "Wheel slip"); false = the 4-state filter (eu = ew = 0).
  bool slip_model = true;
  double creep_speed_std = 0.0;      // [m/s] stationary std of eu, ew while gripping (tyre creep, sideslip);
                                     // 0.03 makes the paper world's heading unbiased but moves its formation
                                     // (the DMPC then sees the sideslip): off, see docs/estimation.md
  double creep_tau = 2.0;            // [s] their correlation time
  double slide_accel_density = 1.0;  // [m^2/s^3] white acceleration of the true velocity while sliding
  double slip_memory = 0.3;          // [s] time constant of the slip level's decay
  double slip_yaw_rate_sigma = 5.0;  // gyro - encoder yaw rate beyond this many of its no-slip std = slip
  double slip_wheel_accel = 20.0;    // [m/s^2] encoder speed departing from its reference rate-limited to this
                                     // = a wheel spins or locks (slipping until the reference has caught up)
  double traction_tau = 0.5;         // [s] while sliding, the forward slide relaxes with this (the tyres pull the
                                     // body to the wheels' speed); 0 = off. Without it the estimate's speed is a
                                     // random walk that follows the fixes (six_robots_ring + consensus: 96 mm)
  double slip_yaw_rate_std = 1.0;    // [rad/s] encoder yaw-rate error assumed while slipping (gyro carries yaw)
  double slip_nis = 18.42;           // position NIS (chi2(2) 99.99 %) above which a fix reveals a slide
  // Reported heading variance += (running mean of the heading-fix innovations over this many fixes)^2: the bias a gripping robot's sideslip leaves in the heading (creep_speed_std = 0),
  // which the internal covariance does not hold. The estimate is unchanged. 0 = off (also when !slip_model).
  double heading_offset_fixes = 20.0;
  // Fixes
  double gate_nis = 16.27;  // reject a fix whose NIS exceeds this (chi2(3) 99.9 %; checked after a detected
                            // slide is re-predicted), a second one in a row re-initializes; 0 = no gate
  // Latency
  int history_length = 512;  // odometry steps kept for delayed fixes (512 = 2.1 s at 240 Hz)
};

// Throws InputError for an invalid configuration (every problem at once).
void ValidateEkfConfig(const EkfConfig& c);

class Ekf final : public Estimator {
 public:
  static constexpr int kMaxFixesPerStep = 4;
  static constexpr int kStates = 6;  // x, y, yaw, b, eu, ew
  using Vec6 = Eigen::Matrix<double, kStates, 1>;
  using Mat6 = Eigen::Matrix<double, kStates, kStates>;

  // Validates `config` (InputError). Starts at `tick` with `initial` pose and its covariance (3 x 3).
  // Allocates the history.
  Ekf(const EkfConfig& config, Tick tick, const Pose2& initial, const Eigen::Matrix3d& initial_covariance);

  void Predict(const OdometrySample& sample) override;
  FixResult Update(const PoseFix& fix) override;
  PoseEstimate Estimate() const override;
  const EstimatorCounters& counters() const override { return counters_; }

  // Full state (x, y, yaw, b, eu, ew) and 6 x 6 covariance of the latest step.
  const Vec6& state() const;
  const Mat6& covariance() const;
  // Slip level in [0, 1] of the latest step (0 = gripping).
  double slip_level() const;
  const EkfConfig& config() const { return config_; }
  // Per-wheel increment variance [rad^2] the filter assumes for a rotation `dphi` [rad].
  double WheelIncrementVariance(double dphi) const;

 private:
  struct Step {
    Tick tick = 0;
    OdometrySample input;   // unused for the first entry
    Vec6 x_prior = Vec6::Zero();
    Mat6 p_prior = Mat6::Zero();
    std::array<PoseFix, kMaxFixesPerStep> fixes{};
    std::array<bool, kMaxFixesPerStep> reinit{};  // applied as a re-initialization
    int n_fixes = 0;
    Vec6 x_post = Vec6::Zero();
    Mat6 p_post = Mat6::Zero();
    double wheel_rate = -1.0;  // low-passed mean |wheel speed| after this step [rad/s]; < 0 = none yet
    double enc_speed = 0.0;    // the encoders' forward speed over this step [m/s]
    bool has_enc_speed = false;
    double enc_ref = 0.0;      // the encoders' speed rate-limited to slip_wheel_accel [m/s]
    double slip_level = 0.0;   // in [0, 1], after this step
    bool slide_mark = false;   // a later fix showed this step slid: predicted with slip level 1
    double heading_offset_prior = 0.0, heading_offset = 0.0;  // running mean heading innovation [rad]
  };
  // Predicts `after` (its input, slide_mark) from `before`'s posterior: x_prior, p_prior and the per-step values.
  void Propagate(const Step& before, Step& after) const;
  double NextWheelRate(double rate_in, const OdometrySample& u) const;
  double SlipLevel(const Step& before, const Step& after, double v_wheel) const;
  // Applies `fix` to (x, p) in place; returns false (and leaves them) when gated out.
  bool ApplyFix(const PoseFix& fix, bool reinit, Vec6& x, Mat6& p, double& nis) const;
  double Nis(const PoseFix& fix, const Vec6& x, const Mat6& p, bool position_only) const;
  void NextHeadingOffset(Step& s, const PoseFix& fix) const;  // before `fix` is applied to s
  double HeadingModelVariance(const Step& s) const;
  void ApplyStoredFixes(Step& s) const;
  void Repredict(int from_age, int to_age);  // re-predicts steps from_age..to_age (older to newer), with their fixes
  bool MarkSlide(int age);  // marks the steps since the previous fix as sliding; false if none could be
  Step& At(int age);  // age 0 = newest
  const Step& At(int age) const;

  EkfConfig config_;
  std::vector<Step> history_;  // ring
  int newest_ = 0;             // index of the newest step
  int count_ = 0;              // steps held
  int gated_in_row_ = 0;       // consecutive fixes rejected by the gate
  EstimatorCounters counters_;
};

}  // namespace formsim::estimation
