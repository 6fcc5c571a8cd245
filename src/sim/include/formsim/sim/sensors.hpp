// Sensor models of one robot: wheel encoders, a yaw-rate gyro and absolute pose fixes (motion capture,
// UWB or GNSS), sampled on the integer physics tick from ground truth. Plain inputs only (no Bullet).
//
// Inputs (per physics tick k, t = k * dt, the state at the START of tick k, i.e. after the previous step):
//   true pose (x, y [m], yaw [rad], yaw unwrapped/continuous as RobotState::pose.yaw) and the drive wheels'
//   joint angles [rad] (RobotState::wheel_angle, one per DriveModel::wheels entry).
// Outputs available after Sample(k):
//   odometry()     on odometry ticks (k % odometry_period_ticks == 0): per-side forward wheel rotation since
//                  the previous odometry sample [rad], from quantized cumulative encoder counts, and the gyro's
//                  mean yaw rate over the same interval [rad/s];
//   arrived_fixes() the pose fixes whose arrival tick is k (measured at k - latency_ticks).
//
// Noise sources, each drawn from its own RngStream(master_seed, "<prefix>/<source>"):
//   "<prefix>/encoder/<w>"    read noise of encoder w (only drawn when noise_ticks > 0)
//   "<prefix>/gyro/noise"     gyro white noise
//   "<prefix>/gyro/bias"      initial bias draw and the bias random walk
//   "<prefix>/fix/position"   fix position noise (x then y)
//   "<prefix>/fix/heading"    fix heading noise
// So changing one source's parameters never changes another source's numbers.
//
// Rates are handled on the integer tick: a period is round(1 / (rate * dt)) ticks (at least 1); the effective
// rate is 1 / (period * dt). The fix period is rounded to a multiple of the odometry period so every fix is
// measured on an odometry tick (the estimator then applies it at exactly the state of its measurement time).
#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "formsim/core/clock.hpp"
#include "formsim/core/rng.hpp"
#include "formsim/core/types.hpp"
#include "formsim/sim/robot_model.hpp"

namespace formsim::sim {

// Wheel encoders (defaults: a 4096-count/rev magnetic or optical encoder on the wheel shaft, as the
// Dynamixel XL430 of a TurtleBot3 reports 4096 positions per turn).
struct EncoderDef {
  int ticks_per_rev = 4096;  // counts per wheel revolution [-]; the count is floor(angle * ticks_per_rev / 2 pi)
  double noise_ticks = 0.0;  // std of a read noise added to the fractional count before quantization [counts];
                             // it does not accumulate (each read sees the true cumulative angle)
};

// Yaw-rate gyro (defaults: a MEMS IMU such as the ICM-20648 of a TurtleBot3 OpenCR board: datasheet rate
// noise 0.015 deg/s/sqrt(Hz) = 2.6e-4 rad/s/sqrt(Hz), rounded up to 3e-4 for vibration; bias instability of a
// few deg/h modelled as a rate random walk; a residual turn-on bias of ~0.1 deg/s after a startup calibration).
struct GyroDef {
  bool enabled = true;
  double noise_density = 3.0e-4;     // white rate noise [rad/s/sqrt(Hz)]; a sample over dt_s has std nd / sqrt(dt_s)
  double bias_rw_density = 2.0e-5;   // bias random walk [rad/s/sqrt(s)]: bias std grows as bias_rw * sqrt(t)
  double initial_bias = 0.0;         // fixed turn-on bias [rad/s]
  double initial_bias_std = 2.0e-3;  // std of a random turn-on bias added to initial_bias [rad/s] (~0.1 deg/s)
};

// A [start, end) interval of simulation time [s].
struct TimeInterval {
  double start = 0.0;
  double end = 0.0;
};

// Absolute pose fixes (defaults: a motion-capture system (OptiTrack/Vicon class) whose poses reach the robot
// over Wi-Fi, throttled to 10 Hz: mm-level position noise, ~0.3 deg heading noise, 25 ms end-to-end latency.
// For UWB use pos_std ~0.05 m, has_heading = false; for RTK GNSS pos_std ~0.02 m at 5-10 Hz, latency ~0.1 s).
struct PoseFixDef {
  bool enabled = true;
  double rate_hz = 10.0;       // fixes per second [Hz]
  double pos_std = 0.003;      // per-axis position noise std [m]
  bool has_heading = true;     // false: position-only fixes (UWB, GNSS)
  double yaw_std = 0.005;      // heading noise std [rad] (when has_heading)
  double latency = 0.025;      // a fix of the pose at t arrives at t + latency [s] (rounded up to whole ticks)
  std::vector<TimeInterval> outages;  // no fix is measured at a time inside any [start, end) [s]
};

struct SensorDef {
  double odometry_rate_hz = 0.0;  // encoder + gyro sample rate [Hz]; 0 = every physics tick
  EncoderDef encoder;
  GyroDef gyro;
  PoseFixDef fix;
};

// One odometry sample: encoders and gyro over the interval (tick - interval_ticks, tick].
struct OdometryReading {
  Tick tick = 0;             // sample tick
  double t = 0.0;            // sample time [s]
  double dt = 0.0;           // interval since the previous odometry sample [s]
  double d_left = 0.0;       // mean forward rotation of the left wheels over the interval [rad] (axis sign applied)
  double d_right = 0.0;      // same for the right wheels [rad]
  bool has_gyro = false;
  double gyro_rate = 0.0;    // measured mean yaw rate over the interval [rad/s] (true + bias + noise)
  std::vector<std::int64_t> counts;  // cumulative raw count per wheel of DriveModel::wheels (joint sense)
};

// One absolute pose fix.
struct PoseFixReading {
  Tick tick_measured = 0;    // tick whose true pose it measures
  Tick tick_arrival = 0;     // tick it becomes available (tick_measured + latency ticks)
  double t_measured = 0.0;   // [s]
  Pose2 pose;                // measured x, y [m]; yaw [rad] wrapped to (-pi, pi] (0 when !has_heading)
  bool has_heading = true;
  double pos_std = 0.0;      // the configured noise std [m] (for the estimator's R)
  double yaw_std = 0.0;      // [rad]
};

// Sensor figures for reporting.
struct SensorCounters {
  long long odometry_samples = 0;
  long long fixes_measured = 0;
  long long fixes_delivered = 0;
  long long fixes_skipped_outage = 0;  // fix ticks that fell inside an outage (or while fixes were switched off)
};

// Throws InputError (with key paths under `key_prefix`) for invalid definitions; all problems at once.
void ValidateSensorDef(const SensorDef& def, double dt, const std::string& key_prefix = "sensors");

class RobotSensors {
 public:
  // `drive` supplies the wheels' sides and axis signs (it must outlive this object); `prefix` names the
  // robot's streams (e.g. "robot0"); dt is the physics step [s]. Validates def (InputError). Allocates.
  RobotSensors(const SensorDef& def, const DriveModel& drive, std::uint64_t master_seed, std::string_view prefix,
               double dt);

  // Samples on tick `tick` from ground truth. Call it on every physics tick, in increasing tick order, with the
  // state at t = tick * dt. `wheel_angles` has one joint angle [rad] per DriveModel::wheels entry. The first
  // call only latches the encoders and gyro (no odometry output). Allocation-free after construction.
  void Sample(Tick tick, const Pose2& true_pose, std::span<const double> wheel_angles);

  // World events switch a sensor off and on again from the next Sample on (worlds/README.md "events"). The
  // noise streams are drawn as if it were on, so switching one sensor never moves another's numbers.
  //   encoders off: every read returns the count of the last odometry sample (a dead encoder: the
  //     increments are 0); on again, the counts are latched afresh (the first increment is 0, then real).
  //   gyro off: odometry samples carry no gyro rate (has_gyro false).
  //   fixes off: no fix is measured (counted as skipped, as in an outage); those in flight still arrive.
  void SetEncodersOn(bool on);
  void SetGyroOn(bool on) { gyro_on_ = on; }
  void SetFixesOn(bool on) { fixes_on_ = on; }

  bool has_odometry() const { return has_odometry_; }        // an odometry sample was taken on the last tick
  const OdometryReading& odometry() const { return odometry_; }
  std::span<const PoseFixReading> arrived_fixes() const {     // fixes that arrived on the last tick
    return {arrived_.data(), arrived_.size()};
  }

  Tick odometry_period_ticks() const { return odo_period_; }
  Tick fix_period_ticks() const { return fix_period_; }
  Tick fix_latency_ticks() const { return fix_latency_; }
  double gyro_bias() const { return bias_; }                 // current true gyro bias [rad/s] (for metrics/tests)
  const SensorCounters& counters() const { return counters_; }
  const SensorDef& def() const { return def_; }

  // Count of an encoder of `ticks_per_rev` at joint angle `angle` [rad] (+ read noise `noise_counts`).
  static std::int64_t CountAt(double angle, int ticks_per_rev, double noise_counts = 0.0);

 private:
  bool InOutage(double t) const;

  SensorDef def_;
  const DriveModel* drive_;
  Clock clock_;
  Tick odo_period_ = 1, fix_period_ = 1, fix_latency_ = 0;
  std::vector<RngStream> encoder_rng_;
  RngStream gyro_noise_rng_, gyro_bias_rng_, fix_pos_rng_, fix_yaw_rng_;
  bool started_ = false;
  Tick last_odo_tick_ = 0;
  Tick last_tick_ = 0;
  double last_odo_yaw_ = 0.0;
  double bias_ = 0.0;
  std::vector<std::int64_t> last_counts_;
  bool has_odometry_ = false;
  OdometryReading odometry_;
  std::vector<PoseFixReading> in_flight_;  // ring FIFO (constant latency => arrival order = measurement order)
  std::size_t in_flight_head_ = 0, in_flight_count_ = 0;
  std::vector<PoseFixReading> arrived_;
  SensorCounters counters_;
  int n_left_ = 0, n_right_ = 0;
  bool encoders_on_ = true, relatch_ = false, gyro_on_ = true, fixes_on_ = true;
};

}  // namespace formsim::sim
