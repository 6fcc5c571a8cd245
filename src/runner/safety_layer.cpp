#include "formsim/runner/safety_layer.hpp"

#include <algorithm>
#include <cmath>

#include "formsim/core/diagnostics.hpp"

namespace formsim::runner {
namespace {
// Stale positions are inflated by this many beacon periods by default (safety.max_age).
constexpr double kDefaultMaxAgePeriods = 3.0;
// max_age in whole ticks: an age of k ticks is stale when k > max_age / dt (+ this, for a max_age that is a
// whole number of ticks computed in floating point) [ticks].
constexpr double kTickRoundOff = 1e-6;
}  // namespace

SafetyLayer::SafetyLayer(const scenario::SafetySpec& spec, std::vector<double> radii, const std::vector<control::DriveLimits>& drives,
                         std::vector<geom::Convex2> obstacles, double dt, Tick control_ticks, std::span<const Pose2> starts,
                         std::optional<BeaconRadio> radio)
    : spec_(spec), n_(radii.size()), dt_(dt), radii_(std::move(radii)), drives_(drives), obstacles_(std::move(obstacles)) {
  FORMSIM_ASSERT(drives_.size() == n_ && starts.size() == n_ && dt > 0 && control_ticks >= 1,
                 "SafetyLayer: one drive and start per robot, dt > 0, a control period");
  const control::SafetyParams p{spec.min_distance, spec.gamma, spec.offset, spec.horizon};
  const int max_rows = static_cast<int>(std::min<std::size_t>(n_ + obstacles_.size(), 64));
  filters_.reserve(n_);
  for (std::size_t i = 0; i < n_; ++i) filters_.emplace_back(p, radii_[i], drives_[i], std::max(max_rows, 1));
  for (const control::DriveLimits& d : drives_) {
    top_speed_.push_back(d.wheel_radius * d.max_wheel_speed);
    FORMSIM_ASSERT(spec.stale != scenario::StalePosition::kInflate || std::isfinite(top_speed_.back()),
                   "SafetyLayer: inflating a stale position needs every robot's top speed");
  }
  beacon_ticks_ = spec.beacon_period ? std::max<Tick>(1, std::llround(*spec.beacon_period / dt)) : control_ticks;
  max_age_ = spec.max_age ? *spec.max_age : kDefaultMaxAgePeriods * static_cast<double>(beacon_ticks_) * dt;
  if (radio) net_.emplace(static_cast<int>(n_), radio->link, radio->seed, radio->dt, "beacon");
  from_.resize(n_);
  others_.reserve(n_);
  heard_.resize(n_ * n_);
  for (std::size_t i = 0; i < n_; ++i)
    for (std::size_t j = 0; j < n_; ++j) heard_[i * n_ + j] = {false, starts[j].x, starts[j].y, 0};
  scratch_.resize(n_);
  for (auto& s : scratch_) s.reserve(n_);
  robots_.resize(n_);
}

void SafetyLayer::Beacons(Tick tick, std::span<const Pose2> beliefs, std::span<const Pose2> truth) {
  const bool send = tick % beacon_ticks_ == 0;
  if (!net_) {  // the perfect broadcast: everyone hears every beacon on the tick it is sent
    if (!send) return;
    perfect_sent_ += static_cast<long long>(n_ * (n_ - 1));
    for (std::size_t i = 0; i < n_; ++i)
      for (std::size_t j = 0; j < n_; ++j)
        if (i != j) heard_[i * n_ + j] = {true, beliefs[j].x, beliefs[j].y, tick};
    return;
  }
  if (send) {
    for (std::size_t i = 0; i < n_; ++i) {
      comms::PlanMessage m;
      m.sender = static_cast<RobotId>(i);
      m.plan[0] = beliefs[i].x;
      m.plan[1] = beliefs[i].y;
      m.plan_size = 2;
      m.step = tick / beacon_ticks_;
      others_.clear();
      for (std::size_t j = 0; j < n_; ++j)
        if (j != i) others_.push_back(static_cast<RobotId>(j));
      net_->Broadcast(tick, others_, m, truth);
    }
  }
  net_->Deliver(tick);
  for (std::size_t i = 0; i < n_; ++i) {
    for (const comms::PlanMessage& m : net_->Inbox(static_cast<RobotId>(i))) {
      Heard& h = heard_[i * n_ + static_cast<std::size_t>(m.sender)];
      if (h.heard && m.sent_tick < h.sent) continue;  // links are FIFO; kept for clarity
      h = {true, m.plan[0], m.plan[1], m.sent_tick};
    }
    net_->ClearInbox(static_cast<RobotId>(i));
  }
}

void SafetyLayer::SetLinks(RobotId a, RobotId b, bool up) {
  if (net_) net_->SetLinksUp(a, b, up);
}

void SafetyLayer::ChangeLinks(std::optional<double> loss, std::optional<double> latency) {
  if (!net_) return;
  if (loss) net_->SetLoss(*loss);
  if (latency) net_->SetLatency(*latency);
}

comms::LinkCounters SafetyLayer::BeaconTotals() const {
  if (net_) return net_->Totals();
  comms::LinkCounters c;
  c.sent = c.delivered = perfect_sent_;
  return c;
}

control::Command SafetyLayer::Filter(std::size_t i, Tick tick, const Pose2& pose, const control::Command& nominal) {
  const control::DriveLimits& d = drives_[i];
  Twist2 tw = nominal.twist;
  if (nominal.kind == control::Command::Kind::kWheelSpeeds)
    tw = {0.5 * d.wheel_radius * (nominal.left + nominal.right), d.wheel_radius * (nominal.right - nominal.left) / d.track};
  RobotSafety& r = robots_[i];
  std::vector<control::SafetyNeighbour>& nb = scratch_[i];
  nb.clear();
  const double stale_after = max_age_ / dt_ + kTickRoundOff;  // [ticks]
  bool stale = false, unheard = false;
  for (std::size_t j = 0; j < n_; ++j) {
    if (j == i) continue;
    const Heard& h = heard_[i * n_ + j];
    unheard = unheard || !h.heard;
    const Tick age_ticks = tick - h.sent;
    const double age = static_cast<double>(age_ticks) * dt_;
    double radius = radii_[j];
    if (static_cast<double>(age_ticks) > stale_after) {
      stale = true;
      if (spec_.stale == scenario::StalePosition::kDrop) continue;
      if (spec_.stale == scenario::StalePosition::kInflate) radius += top_speed_[j] * age;
    }
    ++r.positions_used;
    r.age_sum += age;
    r.age_max = std::max(r.age_max, age);
    nb.push_back({h.x, h.y, radius});
  }
  if (stale) ++r.stale_ticks;
  if (unheard) ++r.unheard_ticks;
  const control::SafetyOutcome o = filters_[i].Filter(pose, tw, nb, obstacles_);
  ++r.ticks;
  if (o.infeasible) ++r.infeasible_ticks;
  if (!o.active) return nominal;
  ++r.active_ticks;
  r.change_sum += o.change;
  r.change_max = std::max(r.change_max, o.change);
  control::Command out;
  out.kind = control::Command::Kind::kTwist;
  out.twist = o.command;
  return out;
}

}  // namespace formsim::runner
