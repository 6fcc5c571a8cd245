#include "formsim/estimation/ekf.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <numbers>
#include <string>

#include "formsim/core/diagnostics.hpp"

namespace formsim::estimation {

const char* ToString(FixOutcome o) {
  switch (o) {
    case FixOutcome::kApplied: return "applied";
    case FixOutcome::kAppliedDelayed: return "applied_delayed";
    case FixOutcome::kRejectedGate: return "rejected_gate";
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
  d.ThrowIfErrors();
}

Ekf::Ekf(const EkfConfig& config, Tick tick, const Pose2& initial, const Eigen::Matrix3d& p0) : config_(config) {
  ValidateEkfConfig(config);
  history_.resize(static_cast<std::size_t>(config.history_length));
  Step& s = history_[0];
  s.tick = tick;
  s.x_prior << initial.x, initial.y, initial.yaw, 0.0;
  s.p_prior.setZero();
  s.p_prior.topLeftCorner<3, 3>() = 0.5 * (p0 + p0.transpose());
  if (config.use_gyro && config.estimate_bias) s.p_prior(3, 3) = config.initial_bias_std * config.initial_bias_std;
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

const Ekf::Vec4& Ekf::state() const { return At(0).x_post; }
const Ekf::Mat4& Ekf::covariance() const { return At(0).p_post; }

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

void Ekf::Propagate(const Vec4& x, const Mat4& p, double rate_in, const OdometrySample& u, Vec4& x_out,
                    Mat4& p_out) const {
  if (rate_in < 0.0) rate_in = NextWheelRate(rate_in, u);
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  const double r = config_.wheel_radius, b = config_.track;
  // Both wheels get one variance, from a low-passed mean wheel speed of the PAST steps (rate_in), not from
  // this step's own readings: a variance computed from the measured increment correlates the noise model with
  // the noise (a wheel that slipped forward reads larger and gets the larger variance, which through the gyro
  // fusion biased ds by -slip_var_per_m / 2 per step: 0.36 m along-track over 30 s at 240 Hz), and a step whose
  // wheels both read zero while the robot skids would claim an exact heading change and throw the bias off.
  const double v_wheel = WheelIncrementVariance(rate_in * u.dt);
  const double vl = v_wheel, vr = v_wheel;
  // Augmented Y = [x y yaw bias ds dth], odometry inputs independent of the state.
  Vec6 y;
  y.head<4>() = x;
  y(4) = 0.5 * r * (u.d_left + u.d_right);
  y(5) = r * (u.d_right - u.d_left) / b;
  Mat6 py = Mat6::Zero();
  py.topLeftCorner<4, 4>() = p;
  const bool bias = config_.use_gyro && config_.estimate_bias;
  if (bias) py(3, 3) += config_.gyro_bias_rw_density * config_.gyro_bias_rw_density * u.dt;  // b_k = b_{k-1} + w
  py(4, 4) = 0.25 * r * r * (vl + vr);
  py(5, 5) = r * r * (vl + vr) / (b * b);
  py(4, 5) = py(5, 4) = 0.5 * r * r * (vr - vl) / b;
  if (config_.use_gyro && u.has_gyro) {
    // z = gyro_rate dt = dth + b dt + v,  var(v) = nd^2 dt.
    Eigen::Matrix<double, 1, 6> h = Eigen::Matrix<double, 1, 6>::Zero();
    h(5) = 1.0;
    if (bias) h(3) = u.dt;
    const double rg = config_.gyro_noise_density * config_.gyro_noise_density * u.dt;
    const double innov = u.gyro_rate * u.dt - (h * y)(0);
    const Vec6 pht = py * h.transpose();
    const double s = (h * pht)(0) + rg;
    const Vec6 k = pht / s;
    y += k * innov;
    const Mat6 ikh = Mat6::Identity() - k * h;
    py = ikh * py * ikh.transpose() + (k * rg) * k.transpose();
  }
  const double ds = y(4), dth = y(5);
  const double m = y(2) + 0.5 * dth;
  const double c = std::cos(m), sn = std::sin(m);
  x_out(0) = y(0) + ds * c;
  x_out(1) = y(1) + ds * sn;
  x_out(2) = y(2) + dth;
  x_out(3) = y(3);
  Eigen::Matrix<double, 4, 6> f = Eigen::Matrix<double, 4, 6>::Zero();
  f(0, 0) = 1.0; f(0, 2) = -ds * sn; f(0, 4) = c; f(0, 5) = -0.5 * ds * sn;
  f(1, 1) = 1.0; f(1, 2) = ds * c;   f(1, 4) = sn; f(1, 5) = 0.5 * ds * c;
  f(2, 2) = 1.0; f(2, 5) = 1.0;
  f(3, 3) = 1.0;
  p_out = f * py * f.transpose();
  p_out = 0.5 * (p_out + p_out.transpose());
}

bool Ekf::ApplyFix(const PoseFix& fix, Vec4& x, Mat4& p, double& nis) const {
  const int m = fix.has_heading ? 3 : 2;
  Eigen::Vector3d nu(fix.pose.x - x(0), fix.pose.y - x(1), fix.has_heading ? WrapAngle(fix.pose.yaw - x(2)) : 0.0);
  Eigen::Matrix3d s = p.topLeftCorner<3, 3>() + fix.covariance;
  Eigen::Matrix<double, 4, 3> pht = p.leftCols<3>();
  if (m == 2) {
    // Position only: a 2 x 2 problem embedded in the 3 x 3 one (yaw row/column decoupled).
    s.row(2).setZero();
    s.col(2).setZero();
    s(2, 2) = 1.0;
    nu(2) = 0.0;
    pht.col(2).setZero();
  }
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(s);
  nis = nu.dot(ldlt.solve(nu));
  if (config_.gate_nis > 0.0 && nis > config_.gate_nis) return false;
  const Eigen::Matrix<double, 4, 3> k = ldlt.solve(pht.transpose()).transpose();  // P H^T S^-1
  x += k * nu;
  Eigen::Matrix<double, 3, 4> h = Eigen::Matrix<double, 3, 4>::Zero();
  h(0, 0) = h(1, 1) = 1.0;
  if (m == 3) h(2, 2) = 1.0;
  Eigen::Matrix3d r = fix.covariance;
  if (m == 2) { r.row(2).setZero(); r.col(2).setZero(); }
  const Mat4 ikh = Mat4::Identity() - k * h;
  p = ikh * p * ikh.transpose() + k * r * k.transpose();
  p = 0.5 * (p + p.transpose());
  return true;
}

void Ekf::ApplyStoredFixes(Step& s) const {
  s.x_post = s.x_prior;
  s.p_post = s.p_prior;
  double nis = 0.0;
  for (int i = 0; i < s.n_fixes; ++i) ApplyFix(s.fixes[static_cast<std::size_t>(i)], s.x_post, s.p_post, nis);
}

void Ekf::Predict(const OdometrySample& u) {
  FORMSIM_ASSERT(u.tick > At(0).tick, "odometry ticks must increase");
  FORMSIM_ASSERT(u.dt > 0.0, "odometry interval must be > 0");
  const Step& prev = At(0);
  const int n = static_cast<int>(history_.size());
  newest_ = (newest_ + 1) % n;
  if (count_ < n) ++count_;
  Step& s = history_[static_cast<std::size_t>(newest_)];
  s.tick = u.tick;
  s.input = u;
  s.n_fixes = 0;
  // prev may alias s only when n == 1 (no history): copy first.
  const Vec4 xp = prev.x_post;
  const Mat4 pp = prev.p_post;
  const double rate_in = prev.wheel_rate;
  Propagate(xp, pp, rate_in, u, s.x_prior, s.p_prior);
  s.wheel_rate = NextWheelRate(rate_in, u);
  s.x_post = s.x_prior;
  s.p_post = s.p_prior;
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
  Step& s = At(age);
  if (s.n_fixes >= kMaxFixesPerStep) {
    res.outcome = FixOutcome::kRejectedFull;
    ++counters_.fixes_rejected;
    return res;
  }
  if (!ApplyFix(fix, s.x_post, s.p_post, res.nis)) {
    res.outcome = FixOutcome::kRejectedGate;
    ++counters_.fixes_rejected;
    return res;
  }
  s.fixes[static_cast<std::size_t>(s.n_fixes++)] = fix;
  // Re-apply the later odometry (and the fixes already held there) from the corrected state.
  for (int a = age - 1; a >= 0; --a) {
    const Step& before = At(a + 1);
    Step& after = At(a);
    Propagate(before.x_post, before.p_post, before.wheel_rate, after.input, after.x_prior, after.p_prior);
    ApplyStoredFixes(after);
  }
  res.replayed_steps = age;
  res.outcome = age == 0 ? FixOutcome::kApplied : FixOutcome::kAppliedDelayed;
  ++counters_.fixes_applied;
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
  e.gyro_bias = s.x_post(3);
  e.gyro_bias_var = s.p_post(3, 3);
  return e;
}

}  // namespace formsim::estimation
