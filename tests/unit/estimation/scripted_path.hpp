// Test fixture: a scripted unicycle trajectory (exact integration per tick), ground wheel rotations with
// optional injected slip noise, fed through the sim sensor models into an estimator.
#pragma once
#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <vector>

#include "formsim/core/rng.hpp"
#include "formsim/estimation/ekf.hpp"
#include "formsim/sim/sensors.hpp"

namespace formsim::estimation::scripted {

inline constexpr double kDt = 1.0 / 240.0;    // physics step [s]
inline constexpr double kRadiusM = 0.033;     // wheel radius [m] (TurtleBot3 Burger)
inline constexpr double kTrackM = 0.160;      // [m]

inline sim::DriveModel Drive() {
  sim::DriveModel d;
  sim::Wheel l, r;
  l.side = sim::WheelSide::kLeft;
  r.side = sim::WheelSide::kRight;
  d.wheels = {l, r};
  d.wheel_radius = kRadiusM;
  d.track = kTrackM;
  return d;
}

// The EKF configuration that matches a sensor definition (what the lead's runner does).
inline EkfConfig EkfFor(const sim::SensorDef& s, double slip_var_per_m) {
  EkfConfig c;
  c.wheel_radius = kRadiusM;
  c.track = kTrackM;
  c.encoder_ticks_per_rev = s.encoder.ticks_per_rev;
  c.encoder_noise_ticks = s.encoder.noise_ticks;
  c.wheel_slip_var_per_m = slip_var_per_m;
  c.use_gyro = s.gyro.enabled;
  c.gyro_noise_density = s.gyro.noise_density;
  c.gyro_bias_rw_density = s.gyro.bias_rw_density;
  c.initial_bias_std = std::hypot(s.gyro.initial_bias, s.gyro.initial_bias_std);
  // The scripted slip noise is white per 240 Hz step (wheel speeds jumping by ~23 m/s^2, which no robot does),
  // so the slip terms would read it as spinning wheels: the nominal-filter tests use the 4-state filter.
  c.slip_model = false;
  c.gate_nis = 0.0;  // and no gate (their figures are those of the plain EKF)
  return c;
}

// Default scripted twist: forward 0.15..0.25 m/s, yaw rate swinging through +-0.5 rad/s.
inline Twist2 DefaultTwist(double t) { return {0.2 + 0.05 * std::sin(0.3 * t), 0.1 + 0.4 * std::sin(0.15 * t)}; }

struct Scenario {
  std::uint64_t seed = 1;
  double duration = 60.0;                // [s]
  sim::SensorDef sensors;
  double slip_var_per_m = 1e-4;          // injected per-wheel slip noise [m^2/m] (0 = none)
  double ekf_slip_var_per_m = 1e-4;      // what the EKF assumes
  bool estimate_bias = true;
  bool slip_model = false;               // the EKF's slip terms (EkfConfig::slip_model and its gate)
  Eigen::Vector3d init_error = Eigen::Vector3d::Zero();   // fixed initial estimate error (x, y, yaw)
  bool draw_init_error = false;                           // draw it from P0 instead (NEES)
  Eigen::Matrix3d p0 = Eigen::Vector3d(1e-4, 1e-4, 1e-4).asDiagonal();
  Tick eval_every = 24;                                   // evaluate every this many ticks
  std::function<Twist2(double)> twist = DefaultTwist;
  bool fix_tick_as_arrival = false;                       // ablation: pretend fixes have no latency
};

struct Eval {
  double t = 0.0;
  Eigen::Vector3d err = Eigen::Vector3d::Zero();  // estimate - truth (yaw wrapped)
  Eigen::Matrix3d p = Eigen::Matrix3d::Zero();
  double nees = 0.0;                               // err^T P^-1 err
  double bias_err = 0.0;
  double bias_std = 0.0;
  Pose2 truth, estimate;
};

inline std::vector<Eval> RunScenario(const Scenario& sc) {
  const sim::DriveModel drive = Drive();
  sim::RobotSensors sensors(sc.sensors, drive, sc.seed, "robot0", kDt);
  RngStream slip_l(sc.seed, "test/slip/left"), slip_r(sc.seed, "test/slip/right"), init(sc.seed, "test/init");
  Pose2 truth{0.0, 0.0, 0.0};
  Eigen::Vector3d e0 = sc.init_error;
  if (sc.draw_init_error) {
    const Eigen::Matrix3d l = sc.p0.llt().matrixL();
    e0 = l * Eigen::Vector3d(init.Gaussian(0, 1), init.Gaussian(0, 1), init.Gaussian(0, 1));
  }
  EkfConfig cfg = EkfFor(sc.sensors, sc.ekf_slip_var_per_m);
  cfg.estimate_bias = sc.estimate_bias;
  if (sc.slip_model) {
    const EkfConfig defaults;
    cfg.slip_model = true;
    cfg.gate_nis = defaults.gate_nis;
  }
  Ekf ekf(cfg, 0, Pose2{truth.x + e0(0), truth.y + e0(1), truth.yaw + e0(2)}, sc.p0);
  std::vector<double> wheel = {0.0, 0.0};
  std::vector<Eval> out;
  const Tick n = static_cast<Tick>(std::llround(sc.duration / kDt));
  for (Tick k = 0; k <= n; ++k) {
    sensors.Sample(k, truth, wheel);
    if (sensors.has_odometry()) {
      const auto& o = sensors.odometry();
      ekf.Predict(OdometrySample{o.tick, o.dt, o.d_left, o.d_right, o.has_gyro, o.gyro_rate});
    }
    for (const auto& f : sensors.arrived_fixes()) {
      PoseFix pf{sc.fix_tick_as_arrival ? f.tick_arrival : f.tick_measured, f.pose, f.has_heading,
                 FixCovariance(f.pos_std, f.yaw_std)};
      ekf.Update(pf);
    }
    if (k % sc.eval_every == 0) {
      const PoseEstimate e = ekf.Estimate();
      Eval ev;
      ev.t = static_cast<double>(k) * kDt;
      ev.err = Eigen::Vector3d(e.pose.x - truth.x, e.pose.y - truth.y, WrapAngle(e.pose.yaw - truth.yaw));
      ev.p = e.covariance;
      ev.nees = ev.err.dot(ev.p.ldlt().solve(ev.err));
      ev.bias_err = e.gyro_bias - sensors.gyro_bias();
      ev.bias_std = std::sqrt(e.gyro_bias_var);
      ev.truth = truth;
      ev.estimate = e.pose;
      out.push_back(ev);
    }
    // Advance the truth from t_k to t_k+1 with the twist held over the tick (exact unicycle arc).
    const Twist2 tw = sc.twist(static_cast<double>(k) * kDt);
    const double dth = tw.omega * kDt;
    double dx, dy;
    if (std::abs(dth) < 1e-12) {
      dx = tw.v * kDt * std::cos(truth.yaw);
      dy = tw.v * kDt * std::sin(truth.yaw);
    } else {
      const double rr = tw.v / tw.omega;
      dx = rr * (std::sin(truth.yaw + dth) - std::sin(truth.yaw));
      dy = -rr * (std::cos(truth.yaw + dth) - std::cos(truth.yaw));
    }
    truth.x += dx;
    truth.y += dy;
    truth.yaw += dth;
    // Ground rotation of each wheel over the tick, plus slip noise var = slip_var_per_m * |ground distance| / r^2.
    const double gl = (tw.v - 0.5 * tw.omega * kTrackM) * kDt / kRadiusM;
    const double gr = (tw.v + 0.5 * tw.omega * kTrackM) * kDt / kRadiusM;
    double sl = 0.0, sr = 0.0;
    if (sc.slip_var_per_m > 0.0) {
      sl = slip_l.Gaussian(0.0, std::sqrt(sc.slip_var_per_m * std::abs(gl) / kRadiusM));
      sr = slip_r.Gaussian(0.0, std::sqrt(sc.slip_var_per_m * std::abs(gr) / kRadiusM));
    }
    wheel[0] += gl + sl;
    wheel[1] += gr + sr;
  }
  return out;
}

// Chi-square quantile by the Wilson-Hilferty approximation (relative error < 1e-3 for k >= 30).
inline double ChiSquareQuantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  const double c = 1.0 - a + z * std::sqrt(a);
  return k * c * c * c;
}
inline constexpr double kZ975 = 1.959963984540054;  // standard normal 97.5 % quantile

}  // namespace formsim::estimation::scripted
