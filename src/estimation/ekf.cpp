#include "formsim/estimation/ekf.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "formsim/core/diagnostics.hpp"

namespace formsim::estimation {

namespace {
// Below this the slip level is 0 (a decayed level, 1 -> 0.01 in 4.6 slip_memory, no longer matters).
constexpr double kSlipLevelFloor = 0.01;
}  // namespace

const char* ToString(FixOutcome o) {
  switch (o) {
    case FixOutcome::kApplied: return "applied";
    case FixOutcome::kAppliedDelayed: return "applied_delayed";
    case FixOutcome::kRejectedGate: return "rejected_gate";
    case FixOutcome::kReinitialized: return "reinitialized";
    case FixOutcome::kRejectedTooOld: return "rejected_too_old";
    case FixOutcome::kRejectedFull: return "rejected_full";
    case FixOutcome::kIgnored: return "ignored";
  }
  return "?";
}

void ValidateEkfConfig(const EkfConfig& c) {
  Diagnostics d;
  auto err = [&](const char* key, const std::string& msg) { d.Error(SourceLocation{"", 0, 0, std::string("ekf.") + key}, msg); };
  if (!(c.wheel_radius > 0.0)) err("wheel_radius", "must be > 0 [m]");
  if (!(c.track > 0.0)) err("track", "must be > 0 [m]");
  if (c.encoder_ticks_per_rev < 0) err("encoder_ticks_per_rev", "must be >= 0 (0 = no quantization term)");
  if (!(c.encoder_noise_ticks >= 0.0)) err("encoder_noise_ticks", "must be >= 0");
  if (!(c.wheel_slip_var_per_m >= 0.0)) err("wheel_slip_var_per_m", "must be >= 0");
  if (!(c.gyro_noise_density > 0.0) && c.use_gyro) err("gyro_noise_density", "must be > 0 when use_gyro");
  if (!(c.gyro_bias_rw_density >= 0.0)) err("gyro_bias_rw_density", "must be >= 0");
  if (!(c.initial_bias_std >= 0.0)) err("initial_bias_std", "must be >= 0");
  if (!(c.gate_nis >= 0.0)) err("gate_nis", "must be >= 0 (0 = no gate)");
  if (c.history_length < 1) err("history_length", "must be >= 1");
  if (!(c.wheel_rate_filter_tau >= 0.0)) err("wheel_rate_filter_tau", "must be >= 0 [s]");
  if (c.slip_model) {
    if (!(c.creep_speed_std >= 0.0)) err("creep_speed_std", "must be >= 0 [m/s]");
    if (!(c.creep_tau > 0.0)) err("creep_tau", "must be > 0 [s]");
    if (!(c.slide_accel_density >= 0.0)) err("slide_accel_density", "must be >= 0 [m^2/s^3]");
    if (!(c.slip_memory > 0.0)) err("slip_memory", "must be > 0 [s]");
    if (!(c.slip_yaw_rate_sigma > 0.0)) err("slip_yaw_rate_sigma", "must be > 0");
    if (!(c.slip_wheel_accel > 0.0)) err("slip_wheel_accel", "must be > 0 [m/s^2]");
    if (!(c.slip_yaw_rate_std >= 0.0)) err("slip_yaw_rate_std", "must be >= 0 [rad/s]");
    if (!(c.slip_nis > 0.0)) err("slip_nis", "must be > 0");
    if (!(c.traction_tau >= 0.0)) err("traction_tau", "must be >= 0 [s] (0 = off)");
  }
  if (!(c.heading_offset_fixes >= 0.0)) err("heading_offset_fixes", "must be >= 0 (0 = off)");
  else if (c.heading_offset_fixes > 0.0 && c.heading_offset_fixes < 1.0) err("heading_offset_fixes", "must be >= 1 fix");
  d.ThrowIfErrors();
}

Ekf::Ekf(const EkfConfig& config, Tick tick, const Pose2& initial, const Eigen::Matrix3d& p0) : config_(config) {
  ValidateEkfConfig(config);
  history_.resize(static_cast<std::size_t>(config.history_length));
  Step& s = history_[0];
  s.tick = tick;
  s.x_prior.setZero();
  s.x_prior.head<3>() << initial.x, initial.y, initial.yaw;
  s.p_prior.setZero();
  s.p_prior.topLeftCorner<3, 3>() = 0.5 * (p0 + p0.transpose());
  if (config.use_gyro && config.estimate_bias) s.p_prior(3, 3) = config.initial_bias_std * config.initial_bias_std;
  if (config.slip_model) s.p_prior(4, 4) = s.p_prior(5, 5) = config.creep_speed_std * config.creep_speed_std;
  s.x_post = s.x_prior;
  s.p_post = s.p_prior;
  newest_ = 0;
  count_ = 1;
}

Ekf::Step& Ekf::At(int age) {
  const int n = static_cast<int>(history_.size());
  return history_[static_cast<std::size_t>(((newest_ - age) % n + n) % n)];
}
const Ekf::Step& Ekf::At(int age) const { return const_cast<Ekf*>(this)->At(age); }

const Ekf::Vec6& Ekf::state() const { return At(0).x_post; }
const Ekf::Mat6& Ekf::covariance() const { return At(0).p_post; }
double Ekf::slip_level() const { return At(0).slip_level; }

double Ekf::WheelIncrementVariance(double dphi) const {
  const double a = std::abs(dphi);
  double v = config_.wheel_slip_var_per_m * a / config_.wheel_radius;  // var of ground distance / r^2
  if (config_.encoder_ticks_per_rev > 0) {
    const double q = 2.0 * std::numbers::pi / static_cast<double>(config_.encoder_ticks_per_rev);
    if (a > 0.0) v += q * q / 6.0;  // difference of two independent uniform quantization errors
    v += 2.0 * config_.encoder_noise_ticks * config_.encoder_noise_ticks * q * q;
  }
  return v;
}

double Ekf::NextWheelRate(double rate_in, const OdometrySample& u) const {
  const double rate = 0.5 * (std::abs(u.d_left) + std::abs(u.d_right)) / u.dt;
  if (rate_in < 0.0) return rate;  // first step: no past yet
  const double a = u.dt / (config_.wheel_rate_filter_tau + u.dt);
  return rate_in + a * (rate - rate_in);
}

// The slip level of `after`: the past level decayed, raised to 1 by this step's evidence — the gyro against the
// encoders' yaw rate (beyond slip_yaw_rate_sigma of its no-slip noise), the encoders' speed changing faster
// than slip_wheel_accel, or a later fix's mark. The gyro test uses the bias estimate of `before`.
double Ekf::SlipLevel(const Step& before, const Step& after, double v_wheel) const {
  if (!config_.slip_model) return 0.0;
  if (after.slide_mark) return 1.0;
  const OdometrySample& u = after.input;
  const double r = config_.wheel_radius, b = config_.track;
  double level = before.slip_level * std::exp(-u.dt / config_.slip_memory);
  if (level < kSlipLevelFloor) level = 0.0;  // gripping again: the exact no-slip filter
  const double enc_speed = 0.5 * r * (u.d_left + u.d_right) / u.dt;
  // The encoders' speed against its reference rate-limited to slip_wheel_accel (a speed a gripping robot could
  // have followed): the level stays 1 until the reference has caught up with a jump of the wheels' speed, and
  // while a wheel spins up or locks faster than that.
  if (before.has_enc_speed && enc_speed != after.enc_ref) level = 1.0;
  if (config_.use_gyro && u.has_gyro) {
    const double d = (u.gyro_rate - before.x_post(3)) * u.dt - r * (u.d_right - u.d_left) / b;  // [rad]
    const double var = config_.gyro_noise_density * config_.gyro_noise_density * u.dt +
                       2.0 * r * r * v_wheel / (b * b) + before.p_post(3, 3) * u.dt * u.dt;
    if (d * d > config_.slip_yaw_rate_sigma * config_.slip_yaw_rate_sigma * var) level = 1.0;
  }
  return level;
}

void Ekf::Propagate(const Step& before, Step& after) const {
  const OdometrySample& u = after.input;
  const double rate_in = before.wheel_rate < 0.0 ? NextWheelRate(before.wheel_rate, u) : before.wheel_rate;
  constexpr int kY = kStates + 2;  // augmented: x y yaw b eu ew ds dth
  constexpr int kDs = kStates, kDth = kStates + 1;
  using VecY = Eigen::Matrix<double, kY, 1>;
  using MatY = Eigen::Matrix<double, kY, kY>;
  const double r = config_.wheel_radius, b = config_.track, dt = u.dt;
  // Both wheels get one variance, from a low-passed mean wheel speed of the PAST steps (rate_in), not from
  // this step's own readings: a variance computed from the measured increment correlates the noise model with
  // the noise (a wheel that slipped forward reads larger and gets the larger variance, which through the gyro
  // fusion biased ds by -slip_var_per_m / 2 per step: 0.36 m along-track over 30 s at 240 Hz), and a step whose
  // wheels both read zero while the robot skids would claim an exact heading change and throw the bias off.
  const double v_wheel = WheelIncrementVariance(rate_in * dt);
  const double enc_speed = 0.5 * r * (u.d_left + u.d_right) / dt, max_step = config_.slip_wheel_accel * dt;
  // Within reach the reference IS this speed (not ref + (v - ref), which can miss v by an ulp and re-trigger).
  const double ref_gap = enc_speed - before.enc_ref;
  after.enc_ref = !before.has_enc_speed || std::abs(ref_gap) <= max_step ? enc_speed
                                                                          : before.enc_ref + std::copysign(max_step, ref_gap);
  const double level = SlipLevel(before, after, v_wheel);
  VecY y;
  y.head<kStates>() = before.x_post;
  y(kDs) = 0.5 * r * (u.d_left + u.d_right);
  y(kDth) = r * (u.d_right - u.d_left) / b;
  MatY py = MatY::Zero();
  py.topLeftCorner<kStates, kStates>() = before.p_post;
  const bool bias = config_.use_gyro && config_.estimate_bias;
  if (bias) py(3, 3) += config_.gyro_bias_rw_density * config_.gyro_bias_rw_density * dt;  // b_k = b_{k-1} + w
  py(kDs, kDs) = 0.5 * r * r * v_wheel;
  py(kDth, kDth) = 2.0 * r * r * v_wheel / (b * b);
  // Slipping: the encoders' yaw rate is off by up to the slip itself; the gyro carries the heading.
  py(kDth, kDth) += level * (config_.slip_yaw_rate_std * dt) * (config_.slip_yaw_rate_std * dt);
  if (config_.use_gyro && u.has_gyro) {
    // z = gyro_rate dt = dth + b dt + v,  var(v) = nd^2 dt.
    Eigen::Matrix<double, 1, kY> h = Eigen::Matrix<double, 1, kY>::Zero();
    h(kDth) = 1.0;
    if (bias) h(3) = dt;
    const double rg = config_.gyro_noise_density * config_.gyro_noise_density * dt;
    const double innov = u.gyro_rate * dt - (h * y)(0);
    const VecY pht = py * h.transpose();
    const double s = (h * pht)(0) + rg;
    const VecY k = pht / s;
    y += k * innov;
    const MatY ikh = MatY::Identity() - k * h;
    py = ikh * py * ikh.transpose() + (k * rg) * k.transpose();
  }
  if (config_.slip_model) {
    // Velocity errors: gripping, slow creep e' = rho e; sliding (weight = level), the true body velocity
    // [v_enc,prev + eu, ew] rotated by -dth (the world velocity carried over) minus this step's [v_enc, 0].
    const double w = level, rho = std::exp(-dt / config_.creep_tau);
    const double c = std::cos(y(kDth)), sn = std::sin(y(kDth));
    const double v_prev = before.has_enc_speed ? before.enc_speed : y(kDs) / dt;
    const double eu = y(4), ew = y(5);
    MatY a = MatY::Identity();
    // Traction: the forward slide (true minus encoders' speed) relaxes with traction_tau (g = 1: off).
    const double g = config_.traction_tau > 0.0 ? std::max(0.0, 1.0 - dt / config_.traction_tau) : 1.0;
    a(4, 4) = (1.0 - w) * rho + w * g * c;  a(4, 5) = w * g * sn;  a(4, kDs) = -w * g / dt;
    a(5, 4) = -w * sn;                      a(5, 5) = (1.0 - w) * rho + w * c;
    y(4) = (1.0 - w) * rho * eu + w * g * (c * (v_prev + eu) + sn * ew - y(kDs) / dt);
    y(5) = (1.0 - w) * rho * ew + w * (-sn * (v_prev + eu) + c * ew);
    py = a * py * a.transpose();
    const double q = (1.0 - w) * config_.creep_speed_std * config_.creep_speed_std * (1.0 - rho * rho) +
                     w * config_.slide_accel_density * dt;
    py(4, 4) += q;
    py(5, 5) += q;
  }
  const double ds = y(kDs), dth = y(kDth);
  const double fwd = ds + y(4) * dt, lat = y(5) * dt;
  const double m = y(2) + 0.5 * dth;
  const double c = std::cos(m), sn = std::sin(m);
  Vec6& x_out = after.x_prior;
  x_out(0) = y(0) + fwd * c - lat * sn;
  x_out(1) = y(1) + fwd * sn + lat * c;
  x_out(2) = y(2) + dth;
  x_out.tail<3>() = y.segment<3>(3);
  Eigen::Matrix<double, kStates, kY> f = Eigen::Matrix<double, kStates, kY>::Zero();
  const double dx_dm = -fwd * sn - lat * c, dy_dm = fwd * c - lat * sn;
  f(0, 0) = 1.0; f(0, 2) = dx_dm; f(0, 4) = dt * c;  f(0, 5) = -dt * sn; f(0, kDs) = c;  f(0, kDth) = 0.5 * dx_dm;
  f(1, 1) = 1.0; f(1, 2) = dy_dm; f(1, 4) = dt * sn; f(1, 5) = dt * c;   f(1, kDs) = sn; f(1, kDth) = 0.5 * dy_dm;
  f(2, 2) = 1.0; f(2, kDth) = 1.0;
  f(3, 3) = 1.0; f(4, 4) = 1.0; f(5, 5) = 1.0;
  after.p_prior = f * py * f.transpose();
  after.p_prior = 0.5 * (after.p_prior + after.p_prior.transpose());
  after.wheel_rate = NextWheelRate(before.wheel_rate, u);
  after.enc_speed = enc_speed;
  after.has_enc_speed = true;
  after.slip_level = level;
  after.heading_offset_prior = before.heading_offset;
}

// Innovation of `fix` against (x, p): nu, S (position only: yaw row/column decoupled) and H^T columns.
namespace {
struct Innovation {
  Eigen::Vector3d nu;
  Eigen::Matrix3d s;
  Eigen::Matrix<double, Ekf::kStates, 3> pht;
  Eigen::Matrix3d r;
};
Innovation MakeInnovation(const PoseFix& fix, const Ekf::Vec6& x, const Ekf::Mat6& p, bool position_only) {
  Innovation in;
  const bool heading = fix.has_heading && !position_only;
  in.nu = Eigen::Vector3d(fix.pose.x - x(0), fix.pose.y - x(1), heading ? WrapAngle(fix.pose.yaw - x(2)) : 0.0);
  in.s = p.topLeftCorner<3, 3>() + fix.covariance;
  in.pht = p.leftCols<3>();
  in.r = fix.covariance;
  if (!heading) {
    // Position only: a 2 x 2 problem embedded in the 3 x 3 one (yaw row/column decoupled).
    in.s.row(2).setZero();
    in.s.col(2).setZero();
    in.s(2, 2) = 1.0;
    in.pht.col(2).setZero();
    in.r.row(2).setZero();
    in.r.col(2).setZero();
  }
  return in;
}
}  // namespace

double Ekf::Nis(const PoseFix& fix, const Vec6& x, const Mat6& p, bool position_only) const {
  const Innovation in = MakeInnovation(fix, x, p, position_only);
  return in.nu.dot(in.s.ldlt().solve(in.nu));
}

bool Ekf::ApplyFix(const PoseFix& fix, bool reinit, Vec6& x, Mat6& p, double& nis) const {
  Innovation in = MakeInnovation(fix, x, p, false);
  if (reinit) {
    // Re-initialization: the pose covariance grows by the innovation's outer product, so the pose becomes
    // (nearly) the fix's and the filter's claimed uncertainty covers the error it had.
    const Eigen::Matrix3d grow = in.nu * in.nu.transpose();
    p.topLeftCorner<3, 3>() += grow;
    in = MakeInnovation(fix, x, p, false);
  }
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(in.s);
  nis = in.nu.dot(ldlt.solve(in.nu));
  if (!reinit && config_.gate_nis > 0.0 && nis > config_.gate_nis) return false;
  const Eigen::Matrix<double, kStates, 3> k = ldlt.solve(in.pht.transpose()).transpose();  // P H^T S^-1
  x += k * in.nu;
  Eigen::Matrix<double, 3, kStates> h = Eigen::Matrix<double, 3, kStates>::Zero();
  h(0, 0) = h(1, 1) = 1.0;
  if (fix.has_heading) h(2, 2) = 1.0;
  const Mat6 ikh = Mat6::Identity() - k * h;
  p = ikh * p * ikh.transpose() + k * in.r * k.transpose();
  p = 0.5 * (p + p.transpose());
  return true;
}

// The persistent part of the heading innovations: a running mean of nu over heading_offset_fixes fixes.
void Ekf::NextHeadingOffset(Step& s, const PoseFix& fix) const {
  if (!config_.slip_model || !fix.has_heading || config_.heading_offset_fixes <= 0.0) return;
  const double nu = WrapAngle(fix.pose.yaw - s.x_post(2));
  s.heading_offset += (nu - s.heading_offset) / config_.heading_offset_fixes;
}

// The reported variance of the heading's model error: the mean's square (the bias it estimates plus that
// estimate's own noise, var(nu) / (2 N - 1), which belongs to the error budget too).
double Ekf::HeadingModelVariance(const Step& s) const { return s.heading_offset * s.heading_offset; }

void Ekf::ApplyStoredFixes(Step& s) const {
  s.x_post = s.x_prior;
  s.p_post = s.p_prior;
  s.heading_offset = s.heading_offset_prior;
  double nis = 0.0;
  for (int i = 0; i < s.n_fixes; ++i) {
    const auto j = static_cast<std::size_t>(i);
    NextHeadingOffset(s, s.fixes[j]);
    ApplyFix(s.fixes[j], s.reinit[j], s.x_post, s.p_post, nis);
  }
}

void Ekf::Repredict(int from_age, int to_age) {
  for (int a = from_age; a >= to_age; --a) {
    Propagate(At(a + 1), At(a));
    ApplyStoredFixes(At(a));
  }
}

bool Ekf::MarkSlide(int age) {
  // The steps since the previous fix (exclusive), back to `age`, inclusive; never the oldest entry (it has no
  // predecessor to re-predict from).
  int top = age;
  while (top + 1 < count_ - 1 && At(top + 1).n_fixes == 0 && !At(top + 1).slide_mark) ++top;
  if (At(age).slide_mark || age + 1 >= count_) return false;
  for (int a = top; a >= age; --a) At(a).slide_mark = true;
  Repredict(top, age);
  return true;
}

void Ekf::Predict(const OdometrySample& u) {
  FORMSIM_ASSERT(u.tick > At(0).tick, "odometry ticks must increase");
  FORMSIM_ASSERT(u.dt > 0.0, "odometry interval must be > 0");
  const int n = static_cast<int>(history_.size());
  // prev may alias s only when n == 1 (no history): copy first.
  const Step prev = At(0);
  newest_ = (newest_ + 1) % n;
  if (count_ < n) ++count_;
  Step& s = history_[static_cast<std::size_t>(newest_)];
  s.tick = u.tick;
  s.input = u;
  s.n_fixes = 0;
  s.slide_mark = false;
  Propagate(prev, s);
  s.x_post = s.x_prior;
  s.p_post = s.p_prior;
  s.heading_offset = s.heading_offset_prior;
  ++counters_.predictions;
}

FixResult Ekf::Update(const PoseFix& fix) {
  FixResult res;
  // Find the newest step with tick <= fix.tick.
  int age = 0;
  while (age < count_ && At(age).tick > fix.tick) ++age;
  if (age == count_) {
    res.outcome = FixOutcome::kRejectedTooOld;
    ++counters_.fixes_rejected;
    return res;
  }
  if (At(age).n_fixes >= kMaxFixesPerStep) {
    res.outcome = FixOutcome::kRejectedFull;
    ++counters_.fixes_rejected;
    return res;
  }
  // A position innovation the odometry cannot explain: the robot slid since the previous fix. Re-predict those
  // steps as sliding (their covariance then holds the slide) before applying the fix.
  if (config_.slip_model && At(age).n_fixes == 0 &&
      Nis(fix, At(age).x_post, At(age).p_post, true) > config_.slip_nis && MarkSlide(age))
    ++counters_.slip_detections;
  Step& s = At(age);
  const bool gated = config_.gate_nis > 0.0 && Nis(fix, s.x_post, s.p_post, false) > config_.gate_nis;
  const bool reinit = gated && gated_in_row_ >= 1;
  if (gated && !reinit) {
    ++gated_in_row_;
    res.nis = Nis(fix, s.x_post, s.p_post, false);
    res.outcome = FixOutcome::kRejectedGate;
    ++counters_.fixes_rejected;
    return res;
  }
  gated_in_row_ = 0;
  NextHeadingOffset(s, fix);
  ApplyFix(fix, reinit, s.x_post, s.p_post, res.nis);
  const auto j = static_cast<std::size_t>(s.n_fixes++);
  s.fixes[j] = fix;
  s.reinit[j] = reinit;
  // Re-apply the later odometry (and the fixes already held there) from the corrected state.
  Repredict(age - 1, 0);
  res.replayed_steps = age;
  res.outcome = reinit ? FixOutcome::kReinitialized : age == 0 ? FixOutcome::kApplied : FixOutcome::kAppliedDelayed;
  ++counters_.fixes_applied;
  if (reinit) ++counters_.reinitializations;
  if (age > 0) ++counters_.fixes_delayed;
  counters_.replayed_steps += age;
  return res;
}

PoseEstimate Ekf::Estimate() const {
  const Step& s = At(0);
  PoseEstimate e;
  e.tick = s.tick;
  e.pose = {s.x_post(0), s.x_post(1), s.x_post(2)};
  e.covariance = s.p_post.topLeftCorner<3, 3>();
  // Model error the filter cannot remove without a sideslip state (docs/estimation.md "Wheel slip"): the
  // persistent heading-fix innovation widens the reported heading variance; the estimate itself is unchanged.
  e.covariance(2, 2) += HeadingModelVariance(s);
  e.gyro_bias = s.x_post(3);
  e.gyro_bias_var = s.p_post(3, 3);
  return e;
}

}  // namespace formsim::estimation
