// Estimator interface: what a robot believes about its own planar pose. The controller sees only this.
//
// Inputs (plain structs, no sim types; SI units):
//   OdometrySample  per odometry tick: forward wheel rotation of each side since the previous sample [rad],
//                   the gyro's mean yaw rate over that interval [rad/s], the interval [s], the sample tick.
//   PoseFix         an absolute pose measurement of the pose at `tick` (x, y [m], yaw [rad]) with its
//                   covariance; it may arrive later than `tick` (latency).
//   truth           (GroundTruthEstimator only) the true pose, for ablations.
// Output:
//   PoseEstimate    pose (x, y [m], yaw [rad], continuous/unwrapped like RobotState::pose.yaw) at `tick`,
//                   its 3 x 3 covariance [m^2, m^2 rad, rad^2], and the gyro bias estimate [rad/s].
#pragma once
#include <Eigen/Core>

#include "formsim/core/clock.hpp"
#include "formsim/core/types.hpp"

namespace formsim::estimation {

// Encoders + gyro over the interval (tick - dt/dt_phys, tick].
struct OdometrySample {
  Tick tick = 0;           // sample tick (increasing)
  double dt = 0.0;         // interval since the previous sample [s], > 0
  double d_left = 0.0;     // forward rotation of the left wheel(s) over the interval [rad]
  double d_right = 0.0;    // forward rotation of the right wheel(s) [rad]
  bool has_gyro = false;   // false: heading change from the encoders alone
  double gyro_rate = 0.0;  // measured mean yaw rate over the interval [rad/s] (true + bias + noise)
};

// An absolute pose fix of the pose at `tick`.
struct PoseFix {
  Tick tick = 0;                                          // tick of the measured pose (not the arrival tick)
  Pose2 pose;                                             // [m, m, rad]; yaw any branch (innovation is wrapped)
  bool has_heading = true;                                // false: x, y only (UWB, GNSS)
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  // of (x, y, yaw) [m^2 .. rad^2]; yaw row unused if !has_heading
};

// A diagonal fix covariance from per-axis position std [m] and heading std [rad].
inline Eigen::Matrix3d FixCovariance(double pos_std, double yaw_std) {
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  c(0, 0) = c(1, 1) = pos_std * pos_std;
  c(2, 2) = yaw_std * yaw_std;
  return c;
}

struct PoseEstimate {
  Tick tick = 0;                                           // the time the estimate refers to
  Pose2 pose;                                              // [m, m, rad]
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();    // of (x, y, yaw)
  double gyro_bias = 0.0;                                  // [rad/s]
  double gyro_bias_var = 0.0;                              // [(rad/s)^2]
};

enum class FixOutcome {
  kApplied,         // applied at the latest state (fix tick == estimate tick)
  kAppliedDelayed,  // applied at its (older) state in the history and the odometry re-applied since
  kRejectedGate,    // Mahalanobis gate exceeded (only when a gate is configured)
  kReinitialized,   // the second gated fix in a row: applied with the pose covariance inflated by its innovation
  kRejectedTooOld,  // older than the history window
  kRejectedFull,    // the history entry already holds the maximum number of fixes
  kIgnored,         // estimator does not use fixes (ground truth)
};
const char* ToString(FixOutcome o);

struct FixResult {
  FixOutcome outcome = FixOutcome::kIgnored;
  double nis = 0.0;        // normalized innovation squared nu^T S^-1 nu (2 or 3 dof) at the fix's state
  int replayed_steps = 0;  // odometry steps re-applied after a delayed fix
};

struct EstimatorCounters {
  long long predictions = 0;
  long long fixes_applied = 0;   // including delayed
  long long fixes_delayed = 0;
  long long fixes_rejected = 0;  // gate, too old, full
  long long replayed_steps = 0;
  long long slip_detections = 0;    // fixes whose position innovation re-predicted the steps before them as sliding
  long long reinitializations = 0;  // FixOutcome::kReinitialized
};

class Estimator {
 public:
  virtual ~Estimator() = default;
  // Advances the estimate to sample.tick with one odometry sample. Allocation-free.
  virtual void Predict(const OdometrySample& sample) = 0;
  // Fuses an absolute fix (possibly delayed). Call after Predict of the same tick. Allocation-free.
  virtual FixResult Update(const PoseFix& fix) = 0;
  // The true pose at `tick`. Only the ground-truth estimator uses it; the EKF ignores it.
  virtual void ObserveTruth(Tick tick, const Pose2& truth) {}
  virtual PoseEstimate Estimate() const = 0;
  virtual const EstimatorCounters& counters() const = 0;
};

// Ablation: the estimate is the true pose handed in by ObserveTruth (zero covariance).
class GroundTruthEstimator final : public Estimator {
 public:
  explicit GroundTruthEstimator(Tick tick = 0, const Pose2& initial = {});
  void Predict(const OdometrySample& sample) override;
  FixResult Update(const PoseFix& fix) override;
  void ObserveTruth(Tick tick, const Pose2& truth) override;
  PoseEstimate Estimate() const override { return estimate_; }
  const EstimatorCounters& counters() const override { return counters_; }

 private:
  PoseEstimate estimate_;
  EstimatorCounters counters_;
};

}  // namespace formsim::estimation
