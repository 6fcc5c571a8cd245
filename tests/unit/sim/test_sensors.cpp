// Sensor models: encoder quantization, slip, gyro noise and bias statistics, fix timing, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "formsim/core/diagnostics.hpp"
#include "formsim/sim/sensors.hpp"

namespace formsim::sim {
namespace {

constexpr double kDt = 1.0 / 240.0;       // physics step [s]
constexpr double kWheelRadiusM = 0.033;   // TurtleBot3-like
constexpr double kTwoPi = 2.0 * std::numbers::pi;

DriveModel TwoWheels(double right_axis_sign = 1.0) {
  DriveModel d;
  Wheel l, r;
  l.side = WheelSide::kLeft;
  l.axis_sign = 1.0;
  r.side = WheelSide::kRight;
  r.axis_sign = right_axis_sign;
  d.wheels = {l, r};
  d.wheel_radius = kWheelRadiusM;
  d.track = 0.16;
  return d;
}

SensorDef Quiet() {
  SensorDef d;
  d.gyro.enabled = false;
  d.fix.enabled = false;
  return d;
}

TEST(Encoders, CountIsFloorOfTrueAngleAndIncrementsAreExact) {
  const SensorDef def = Quiet();
  const DriveModel drive = TwoWheels(-1.0);  // right joint turns negative when driving forward
  RobotSensors s(def, drive, 1, "robot0", kDt);
  const double q = kTwoPi / 4096.0;
  std::int64_t prev_l = 0, prev_r = 0;
  double sum_l = 0.0, sum_r = 0.0;
  double angle = -0.37;  // starts negative: floor, not truncation
  for (Tick k = 0; k < 2000; ++k) {
    angle += 0.0123 + 0.001 * std::sin(0.01 * static_cast<double>(k));
    const std::vector<double> wa = {angle, -angle};
    s.Sample(k, Pose2{}, wa);
    const std::int64_t cl = static_cast<std::int64_t>(std::floor(angle / q));
    const std::int64_t cr = static_cast<std::int64_t>(std::floor(-angle / q));
    if (k == 0) {
      EXPECT_FALSE(s.has_odometry());
    } else {
      ASSERT_TRUE(s.has_odometry());
      const auto& o = s.odometry();
      ASSERT_EQ(o.counts[0], cl);
      ASSERT_EQ(o.counts[1], cr);
      EXPECT_EQ(o.d_left, static_cast<double>(cl - prev_l) * q);
      EXPECT_EQ(o.d_right, -static_cast<double>(cr - prev_r) * q);  // axis sign applied: forward positive
      sum_l += o.d_left;
      sum_r += o.d_right;
    }
    prev_l = cl;
    prev_r = cr;
  }
  // Quantization does not accumulate: the summed increments are within one count of the true rotation.
  const double true_rot = angle - (-0.37 + 0.0123 + 0.001 * std::sin(0.0));
  EXPECT_LE(std::abs(sum_l - true_rot), q);
  EXPECT_LE(std::abs(sum_r - true_rot), q);
}

TEST(Encoders, WheelSlipCorruptsOdometry) {
  // The ground moves 1 m but the wheels spin 10 % more (slip): the encoders report the wheel, not the ground.
  constexpr double kSlip = 0.10;
  constexpr double kDistanceM = 1.0;
  const SensorDef def = Quiet();
  const DriveModel drive = TwoWheels();
  RobotSensors s(def, drive, 1, "robot0", kDt);
  const int n = 1000;
  double odo_m = 0.0;
  for (int k = 0; k <= n; ++k) {
    const double ground = kDistanceM * k / n;
    const double wheel = ground * (1.0 + kSlip) / kWheelRadiusM;
    const std::vector<double> wa = {wheel, wheel};
    s.Sample(k, Pose2{ground, 0.0, 0.0}, wa);
    if (s.has_odometry()) odo_m += 0.5 * kWheelRadiusM * (s.odometry().d_left + s.odometry().d_right);
  }
  constexpr double kQuantM = kWheelRadiusM * kTwoPi / 4096.0;  // one count of ground distance [m]
  EXPECT_NEAR(odo_m, kDistanceM * (1.0 + kSlip), kQuantM);
  EXPECT_GT(odo_m - kDistanceM, 0.09);  // the 10 cm error is there
}

TEST(Encoders, ReadNoiseDoesNotAccumulate) {
  SensorDef def = Quiet();
  def.encoder.noise_ticks = 0.7;
  const DriveModel drive = TwoWheels();
  RobotSensors s(def, drive, 3, "robot0", kDt);
  const double q = kTwoPi / 4096.0;
  double sum = 0.0, angle = 0.0;
  int differing = 0;
  for (Tick k = 0; k < 24000; ++k) {
    angle = 0.01 * static_cast<double>(k);
    const std::vector<double> wa = {angle, angle};
    s.Sample(k, Pose2{}, wa);
    if (s.has_odometry()) {
      sum += s.odometry().d_left;
      differing += s.odometry().counts[0] != RobotSensors::CountAt(angle, 4096) ? 1 : 0;
    }
  }
  EXPECT_GT(differing, 1000);  // the noise is really there
  // Sum of increments = last count - first count: within (1 + 2 * 6 sigma) counts of the truth.
  EXPECT_LE(std::abs(sum - angle), (1.0 + 12.0 * 0.7) * q);
}

TEST(Gyro, WhiteNoiseMeanAndVarianceAsConfigured) {
  SensorDef def = Quiet();
  def.gyro.enabled = true;
  def.gyro.noise_density = 3e-4;
  def.gyro.bias_rw_density = 0.0;
  def.gyro.initial_bias = 0.01;
  def.gyro.initial_bias_std = 0.0;
  const DriveModel drive = TwoWheels();
  RobotSensors s(def, drive, 7, "robot0", kDt);
  constexpr double kYawRate = 0.3;  // [rad/s] true rotation
  const int n = 48000;
  double sum = 0.0, sum2 = 0.0;
  const std::vector<double> wa = {0.0, 0.0};
  for (Tick k = 0; k <= n; ++k) {
    s.Sample(k, Pose2{0, 0, kYawRate * kDt * static_cast<double>(k)}, wa);
    if (!s.has_odometry()) continue;
    const double e = s.odometry().gyro_rate - kYawRate;
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / n;
  const double var = sum2 / n - mean * mean;
  const double sigma = 3e-4 / std::sqrt(kDt);  // per-sample std [rad/s]
  // Bounds: 5 standard errors of the mean (sigma / sqrt(n)) and of the variance (sigma^2 sqrt(2 / n)).
  EXPECT_NEAR(mean, 0.01, 5.0 * sigma / std::sqrt(n));
  EXPECT_NEAR(var, sigma * sigma, 5.0 * sigma * sigma * std::sqrt(2.0 / n));
}

TEST(Gyro, BiasRandomWalkGrowsAsConfigured) {
  SensorDef def = Quiet();
  def.gyro.enabled = true;
  def.gyro.noise_density = 0.0;  // see the bias alone
  def.gyro.bias_rw_density = 2e-5;
  def.gyro.initial_bias_std = 0.0;
  const DriveModel drive = TwoWheels();
  RobotSensors s(def, drive, 11, "robot0", kDt);
  const std::vector<double> wa = {0.0, 0.0};
  const int per_window = 240;  // 1 s windows
  const int windows = 3600;
  double prev = 0.0, sum2 = 0.0;
  for (Tick k = 0; k <= static_cast<Tick>(per_window) * windows; ++k) {
    s.Sample(k, Pose2{}, wa);
    if (k > 0 && k % per_window == 0) {
      const double b = s.odometry().gyro_rate;  // stationary, no white noise: the sample is the bias
      EXPECT_EQ(b, s.gyro_bias());
      sum2 += (b - prev) * (b - prev);
      prev = b;
    }
  }
  const double var_1s = sum2 / windows;  // should be bias_rw^2 * 1 s
  const double expect = 2e-5 * 2e-5;
  EXPECT_NEAR(var_1s, expect, 5.0 * expect * std::sqrt(2.0 / windows));  // 5 standard errors (11.8 %)
}

TEST(Gyro, InitialBiasSpreadAsConfigured) {
  SensorDef def = Quiet();
  def.gyro.enabled = true;
  def.gyro.initial_bias = 0.001;
  def.gyro.initial_bias_std = 0.002;
  const DriveModel drive = TwoWheels();
  const int n = 2000;
  double sum = 0.0, sum2 = 0.0;
  for (int seed = 0; seed < n; ++seed) {
    RobotSensors s(def, drive, static_cast<std::uint64_t>(seed), "robot0", kDt);
    sum += s.gyro_bias();
    sum2 += s.gyro_bias() * s.gyro_bias();
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.001, 5.0 * 0.002 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(var), 0.002, 5.0 * 0.002 / std::sqrt(2.0 * n));
}

TEST(Fixes, RateLatencyAndOutagesOnTheTick) {
  SensorDef def = Quiet();
  def.fix.enabled = true;
  def.fix.rate_hz = 10.0;      // 24 ticks
  def.fix.latency = 0.025;     // 6 ticks
  def.fix.outages = {{1.0, 1.5}};
  const DriveModel drive = TwoWheels();
  RobotSensors s(def, drive, 5, "robot0", kDt);
  EXPECT_EQ(s.fix_period_ticks(), 24);
  EXPECT_EQ(s.fix_latency_ticks(), 6);
  const std::vector<double> wa = {0.0, 0.0};
  std::vector<Tick> arrivals;
  for (Tick k = 0; k < 720; ++k) {  // 3 s
    s.Sample(k, Pose2{0.01 * static_cast<double>(k), 0, 0}, wa);
    for (const auto& f : s.arrived_fixes()) {
      EXPECT_EQ(f.tick_arrival, k);
      EXPECT_EQ(f.tick_measured, k - 6);
      EXPECT_EQ(f.t_measured, static_cast<double>(k - 6) * kDt);
      EXPECT_NEAR(f.pose.x, 0.01 * static_cast<double>(k - 6), 6.0 * def.fix.pos_std);  // the pose at t, not at arrival
      arrivals.push_back(k);
    }
  }
  // Measured at ticks 0, 24, ..., 696 (30 fix ticks), minus the outage [1.0, 1.5) s = ticks 240..359 (5 fixes).
  EXPECT_EQ(s.counters().fixes_skipped_outage, 5);
  ASSERT_EQ(arrivals.size(), 25u);
  EXPECT_EQ(arrivals.front(), 6);
  for (Tick a : arrivals) {
    EXPECT_EQ((a - 6) % 24, 0);
    const double tm = static_cast<double>(a - 6) * kDt;
    EXPECT_FALSE(tm >= 1.0 && tm < 1.5) << tm;
  }
  EXPECT_EQ(arrivals[10], 360 + 6);  // first fix after the outage: measured at exactly t = 1.5 s
}

TEST(Fixes, ZeroLatencyArrivesOnTheSameTickAndLatencyRoundsUp) {
  SensorDef def = Quiet();
  def.fix.enabled = true;
  def.fix.latency = 0.0;
  const DriveModel drive = TwoWheels();
  RobotSensors s(def, drive, 5, "robot0", kDt);
  const std::vector<double> wa = {0.0, 0.0};
  s.Sample(0, Pose2{}, wa);
  ASSERT_EQ(s.arrived_fixes().size(), 1u);
  EXPECT_EQ(s.arrived_fixes()[0].tick_measured, 0);
  def.fix.latency = 0.01;  // 2.4 ticks -> 3
  RobotSensors s2(def, drive, 5, "robot0", kDt);
  EXPECT_EQ(s2.fix_latency_ticks(), 3);
}

TEST(Fixes, NoiseAsConfiguredAndHeadingWrapped) {
  SensorDef def = Quiet();
  def.fix.enabled = true;
  def.fix.latency = 0.0;
  def.fix.rate_hz = 240.0;
  def.fix.pos_std = 0.05;
  def.fix.yaw_std = 0.02;
  const DriveModel drive = TwoWheels();
  RobotSensors s(def, drive, 9, "robot0", kDt);
  const std::vector<double> wa = {0.0, 0.0};
  const int n = 20000;
  double sx = 0, sx2 = 0, sy2 = 0;
  const double true_yaw = 7.0;  // unwrapped truth; the fix is wrapped to (-pi, pi]
  for (Tick k = 0; k < n; ++k) {
    s.Sample(k, Pose2{1.0, 2.0, true_yaw}, wa);
    ASSERT_EQ(s.arrived_fixes().size(), 1u);
    const auto& f = s.arrived_fixes()[0];
    ASSERT_GT(f.pose.yaw, -std::numbers::pi);
    ASSERT_LE(f.pose.yaw, std::numbers::pi);
    sx += f.pose.x - 1.0;
    sx2 += (f.pose.x - 1.0) * (f.pose.x - 1.0);
    const double ey = WrapAngle(f.pose.yaw - true_yaw);
    sy2 += ey * ey;
  }
  EXPECT_NEAR(sx / n, 0.0, 5.0 * 0.05 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sx2 / n), 0.05, 5.0 * 0.05 / std::sqrt(2.0 * n));
  EXPECT_NEAR(std::sqrt(sy2 / n), 0.02, 5.0 * 0.02 / std::sqrt(2.0 * n));
}

TEST(Sensors, OdometryRateRoundedToTicksAndFixesAlignedWithIt) {
  SensorDef def;
  def.odometry_rate_hz = 100.0;  // 2.4 ticks -> 2 (120 Hz effective)
  def.fix.rate_hz = 9.0;         // 26.7 ticks -> 27 -> nearest multiple of 2: 28
  const DriveModel drive = TwoWheels();
  RobotSensors s(def, drive, 1, "robot0", kDt);
  EXPECT_EQ(s.odometry_period_ticks(), 2);
  EXPECT_EQ(s.fix_period_ticks() % s.odometry_period_ticks(), 0);
  const std::vector<double> wa = {0.0, 0.0};
  int n_odo = 0;
  for (Tick k = 0; k < 100; ++k) {
    s.Sample(k, Pose2{}, wa);
    if (s.has_odometry()) {
      ++n_odo;
      EXPECT_EQ(s.odometry().tick % 2, 0);
      EXPECT_DOUBLE_EQ(s.odometry().dt, 2.0 * kDt);
    }
  }
  EXPECT_EQ(n_odo, 49);
}

struct Trace {
  std::vector<double> gyro, dl, fx, fyaw;
};
Trace Record(const SensorDef& def, std::uint64_t seed, const char* prefix) {
  const DriveModel drive = TwoWheels();
  RobotSensors s(def, drive, seed, prefix, kDt);
  Trace t;
  for (Tick k = 0; k < 2400; ++k) {
    const double a = 0.02 * static_cast<double>(k);
    const std::vector<double> wa = {a, 1.1 * a};
    s.Sample(k, Pose2{0.001 * static_cast<double>(k), 0.0, 0.0005 * static_cast<double>(k)}, wa);
    if (s.has_odometry()) {
      t.gyro.push_back(s.odometry().gyro_rate);
      t.dl.push_back(s.odometry().d_left);
    }
    for (const auto& f : s.arrived_fixes()) {
      t.fx.push_back(f.pose.x);
      t.fyaw.push_back(f.pose.yaw);
    }
  }
  return t;
}

TEST(Sensors, DeterministicPerSeedAndStreamsIndependent) {
  SensorDef def;
  def.encoder.noise_ticks = 0.5;
  const Trace a = Record(def, 42, "robot0"), b = Record(def, 42, "robot0");
  EXPECT_EQ(a.gyro, b.gyro);
  EXPECT_EQ(a.dl, b.dl);
  EXPECT_EQ(a.fx, b.fx);
  EXPECT_EQ(a.fyaw, b.fyaw);
  const Trace c = Record(def, 43, "robot0"), d = Record(def, 42, "robot1");
  EXPECT_NE(a.gyro, c.gyro);
  EXPECT_NE(a.fx, c.fx);
  EXPECT_NE(a.gyro, d.gyro);
  // Changing one source leaves the others' numbers alone.
  SensorDef def2 = def;
  def2.fix.pos_std = 0.05;
  def2.encoder.noise_ticks = 0.0;
  const Trace e = Record(def2, 42, "robot0");
  EXPECT_EQ(a.gyro, e.gyro);
  EXPECT_EQ(a.fyaw, e.fyaw);
  EXPECT_NE(a.fx, e.fx);
  EXPECT_NE(a.dl, e.dl);
}

TEST(Sensors, InvalidDefinitionListsEveryProblem) {
  SensorDef def;
  def.encoder.ticks_per_rev = 0;
  def.fix.pos_std = 0.0;
  def.fix.outages = {{2.0, 1.0}};
  try {
    ValidateSensorDef(def, kDt);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.diagnostics().size(), 3u) << e.what();
  }
}

}  // namespace
}  // namespace formsim::sim
