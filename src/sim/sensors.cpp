#include "formsim/sim/sensors.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "formsim/core/diagnostics.hpp"

namespace formsim::sim {

namespace {

Tick PeriodTicks(double rate_hz, double dt) {
  if (rate_hz <= 0.0) return 1;
  const Tick p = static_cast<Tick>(std::llround(1.0 / (rate_hz * dt)));
  return p < 1 ? 1 : p;
}

}  // namespace

void ValidateSensorDef(const SensorDef& d, double dt, const std::string& kp) {
  Diagnostics diag;
  auto err = [&](const std::string& key, const std::string& msg) {
    diag.Error(SourceLocation{"", 0, 0, kp + "." + key}, msg);
  };
  if (!(dt > 0.0)) err("dt", "physics step must be > 0");
  if (!(d.odometry_rate_hz >= 0.0) || !std::isfinite(d.odometry_rate_hz))
    err("odometry_rate_hz", "must be >= 0 (0 = every physics tick)");
  if (d.encoder.ticks_per_rev < 1) err("encoder.ticks_per_rev", "must be >= 1");
  if (!(d.encoder.noise_ticks >= 0.0)) err("encoder.noise_ticks", "must be >= 0");
  if (!(d.gyro.noise_density >= 0.0)) err("gyro.noise_density", "must be >= 0");
  if (!(d.gyro.bias_rw_density >= 0.0)) err("gyro.bias_rw_density", "must be >= 0");
  if (!std::isfinite(d.gyro.initial_bias)) err("gyro.initial_bias", "must be finite");
  if (!(d.gyro.initial_bias_std >= 0.0)) err("gyro.initial_bias_std", "must be >= 0");
  if (d.fix.enabled) {
    if (!(d.fix.rate_hz > 0.0) || !std::isfinite(d.fix.rate_hz)) err("fix.rate_hz", "must be > 0");
    if (!(d.fix.pos_std > 0.0)) err("fix.pos_std", "must be > 0 (the estimator divides by it)");
    if (d.fix.has_heading && !(d.fix.yaw_std > 0.0)) err("fix.yaw_std", "must be > 0 when has_heading");
    if (!(d.fix.latency >= 0.0) || !std::isfinite(d.fix.latency)) err("fix.latency", "must be >= 0");
    for (std::size_t i = 0; i < d.fix.outages.size(); ++i)
      if (!(d.fix.outages[i].end >= d.fix.outages[i].start))
        err("fix.outages[" + std::to_string(i) + "]", "end must be >= start");
  }
  diag.ThrowIfErrors();
}

std::int64_t RobotSensors::CountAt(double angle, int ticks_per_rev, double noise_counts) {
  const double c = angle * static_cast<double>(ticks_per_rev) / (2.0 * std::numbers::pi) + noise_counts;
  return static_cast<std::int64_t>(std::floor(c));
}

RobotSensors::RobotSensors(const SensorDef& def, const DriveModel& drive, std::uint64_t master_seed,
                           std::string_view prefix, double dt)
    : def_(def),
      drive_(&drive),
      clock_{dt},
      gyro_noise_rng_(master_seed, std::string(prefix) + "/gyro/noise"),
      gyro_bias_rng_(master_seed, std::string(prefix) + "/gyro/bias"),
      fix_pos_rng_(master_seed, std::string(prefix) + "/fix/position"),
      fix_yaw_rng_(master_seed, std::string(prefix) + "/fix/heading") {
  ValidateSensorDef(def, dt);
  FORMSIM_ASSERT(!drive.wheels.empty(), "RobotSensors needs at least one drive wheel");
  odo_period_ = PeriodTicks(def.odometry_rate_hz, dt);
  if (def.fix.enabled) {
    const Tick raw = PeriodTicks(def.fix.rate_hz, dt);
    fix_period_ = std::max<Tick>(odo_period_, static_cast<Tick>(std::llround(static_cast<double>(raw) /
                                                                            static_cast<double>(odo_period_))) *
                                                  odo_period_);
    fix_latency_ = static_cast<Tick>(std::ceil(def.fix.latency / dt - 1e-9));
    if (fix_latency_ < 0) fix_latency_ = 0;
  }
  for (std::size_t w = 0; w < drive.wheels.size(); ++w) {
    encoder_rng_.emplace_back(master_seed, std::string(prefix) + "/encoder/" + std::to_string(w));
    if (drive.wheels[w].side == WheelSide::kLeft) ++n_left_; else ++n_right_;
  }
  FORMSIM_ASSERT(n_left_ > 0 && n_right_ > 0, "RobotSensors needs a left and a right drive wheel");
  bias_ = def.gyro.initial_bias;
  if (def.gyro.initial_bias_std > 0.0) bias_ += gyro_bias_rng_.Gaussian(0.0, def.gyro.initial_bias_std);
  last_counts_.assign(drive.wheels.size(), 0);
  odometry_.counts.assign(drive.wheels.size(), 0);
  in_flight_.resize(static_cast<std::size_t>(fix_latency_ / fix_period_ + 2));
  arrived_.reserve(in_flight_.size());
}

void RobotSensors::SetEncodersOn(bool on) {
  if (on && !encoders_on_) relatch_ = true;
  encoders_on_ = on;
}

bool RobotSensors::InOutage(double t) const {
  for (const auto& o : def_.fix.outages)
    if (t >= o.start && t < o.end) return true;
  return false;
}

void RobotSensors::Sample(Tick tick, const Pose2& pose, std::span<const double> wheel_angles) {
  FORMSIM_ASSERT(wheel_angles.size() == drive_->wheels.size(), "one wheel angle per drive wheel");
  FORMSIM_ASSERT(!started_ || tick > last_tick_, "Sample ticks must increase");
  last_tick_ = tick;
  has_odometry_ = false;
  arrived_.clear();
  const int tpr = def_.encoder.ticks_per_rev;

  // Encoders: read every wheel (the read noise stream is drawn only when configured).
  auto read_counts = [&](std::vector<std::int64_t>& out) {
    for (std::size_t w = 0; w < wheel_angles.size(); ++w) {
      const double n = def_.encoder.noise_ticks > 0.0 ? encoder_rng_[w].Gaussian(0.0, def_.encoder.noise_ticks) : 0.0;
      out[w] = CountAt(wheel_angles[w], tpr, n);
    }
  };

  if (!started_) {
    started_ = true;
    read_counts(last_counts_);
    last_odo_tick_ = tick;
    last_odo_yaw_ = pose.yaw;
  } else if (tick % odo_period_ == 0 && tick > last_odo_tick_) {
    read_counts(odometry_.counts);
    if (!encoders_on_) {
      odometry_.counts = last_counts_;  // a dead encoder: no increment
    } else if (relatch_) {
      last_counts_ = odometry_.counts;  // back on: counting starts again from here
      relatch_ = false;
    }
    const double dt_s = static_cast<double>(tick - last_odo_tick_) * clock_.dt;
    const double rad_per_count = 2.0 * std::numbers::pi / static_cast<double>(tpr);
    double sum_l = 0.0, sum_r = 0.0;
    for (std::size_t w = 0; w < wheel_angles.size(); ++w) {
      const auto& wh = drive_->wheels[w];
      const double d = wh.axis_sign * static_cast<double>(odometry_.counts[w] - last_counts_[w]) * rad_per_count;
      (wh.side == WheelSide::kLeft ? sum_l : sum_r) += d;
      last_counts_[w] = odometry_.counts[w];
    }
    odometry_.tick = tick;
    odometry_.t = clock_.TimeAt(tick);
    odometry_.dt = dt_s;
    odometry_.d_left = sum_l / n_left_;
    odometry_.d_right = sum_r / n_right_;
    odometry_.has_gyro = def_.gyro.enabled && gyro_on_;
    if (def_.gyro.enabled) {
      // The bias walks over the interval first; the sample then sees the new bias (the EKF models the same).
      if (def_.gyro.bias_rw_density > 0.0) bias_ += gyro_bias_rng_.Gaussian(0.0, def_.gyro.bias_rw_density * std::sqrt(dt_s));
      const double noise =
          def_.gyro.noise_density > 0.0 ? gyro_noise_rng_.Gaussian(0.0, def_.gyro.noise_density / std::sqrt(dt_s)) : 0.0;
      odometry_.gyro_rate = gyro_on_ ? (pose.yaw - last_odo_yaw_) / dt_s + bias_ + noise : 0.0;
    } else {
      odometry_.gyro_rate = 0.0;
    }
    last_odo_yaw_ = pose.yaw;
    last_odo_tick_ = tick;
    has_odometry_ = true;
    ++counters_.odometry_samples;
  }

  // Fixes: measure on fix ticks (outside outages), queue, deliver those due.
  if (def_.fix.enabled && tick % fix_period_ == 0) {
    const double t = clock_.TimeAt(tick);
    if (!fixes_on_ || InOutage(t)) {
      ++counters_.fixes_skipped_outage;
    } else {
      PoseFixReading f;
      f.tick_measured = tick;
      f.tick_arrival = tick + fix_latency_;
      f.t_measured = t;
      f.pose.x = pose.x + fix_pos_rng_.Gaussian(0.0, def_.fix.pos_std);
      f.pose.y = pose.y + fix_pos_rng_.Gaussian(0.0, def_.fix.pos_std);
      f.has_heading = def_.fix.has_heading;
      f.pos_std = def_.fix.pos_std;
      f.yaw_std = def_.fix.has_heading ? def_.fix.yaw_std : 0.0;
      f.pose.yaw = def_.fix.has_heading ? WrapAngle(pose.yaw + fix_yaw_rng_.Gaussian(0.0, def_.fix.yaw_std)) : 0.0;
      FORMSIM_ASSERT(in_flight_count_ < in_flight_.size(), "fix queue sized from latency / period");
      in_flight_[(in_flight_head_ + in_flight_count_) % in_flight_.size()] = f;
      ++in_flight_count_;
      ++counters_.fixes_measured;
    }
  }
  while (in_flight_count_ > 0 && in_flight_[in_flight_head_].tick_arrival <= tick) {
    arrived_.push_back(in_flight_[in_flight_head_]);
    in_flight_head_ = (in_flight_head_ + 1) % in_flight_.size();
    --in_flight_count_;
    ++counters_.fixes_delivered;
  }
}

}  // namespace formsim::sim
