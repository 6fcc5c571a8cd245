#include "formsim/runner/safety_layer.hpp"

#include <algorithm>
#include <cmath>

namespace formsim::runner {

SafetyLayer::SafetyLayer(const scenario::SafetySpec& spec, std::vector<double> radii, const std::vector<control::DriveLimits>& drives,
                         std::vector<geom::Convex2> obstacles)
    : spec_(spec), radii_(std::move(radii)), drives_(drives), obstacles_(std::move(obstacles)) {
  const std::size_t n = radii_.size();
  const control::SafetyParams p{spec.min_distance, spec.gamma, spec.offset, spec.horizon};
  const int max_rows = static_cast<int>(std::min<std::size_t>(n + obstacles_.size(), 64));
  filters_.reserve(n);
  for (std::size_t i = 0; i < n; ++i) filters_.emplace_back(p, radii_[i], drives_[i], std::max(max_rows, 1));
  heard_.resize(n);
  scratch_.resize(n);
  for (auto& s : scratch_) s.reserve(n);
  robots_.resize(n);
}

void SafetyLayer::Broadcast(std::span<const Pose2> beliefs) {
  std::copy(beliefs.begin(), beliefs.end(), heard_.begin());
  heard_any_ = true;
}

control::Command SafetyLayer::Filter(std::size_t i, const Pose2& pose, const control::Command& nominal) {
  const control::DriveLimits& d = drives_[i];
  Twist2 tw = nominal.twist;
  if (nominal.kind == control::Command::Kind::kWheelSpeeds)
    tw = {0.5 * d.wheel_radius * (nominal.left + nominal.right), d.wheel_radius * (nominal.right - nominal.left) / d.track};
  std::vector<control::SafetyNeighbour>& nb = scratch_[i];
  nb.clear();
  if (heard_any_)
    for (std::size_t j = 0; j < heard_.size(); ++j)
      if (j != i) nb.push_back({heard_[j].x, heard_[j].y, radii_[j]});
  const control::SafetyOutcome o = filters_[i].Filter(pose, tw, nb, obstacles_);
  RobotSafety& r = robots_[i];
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
