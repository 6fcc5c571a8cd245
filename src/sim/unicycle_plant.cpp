#include "formsim/sim/unicycle_plant.hpp"

#include <cmath>
#include <stdexcept>

#include "formsim/core/diagnostics.hpp"

namespace formsim::sim {
namespace {
Pose2 Axpy(const Pose2& q, double h, const Pose2& k) { return {q.x + h * k.x, q.y + h * k.y, q.yaw + h * k.yaw}; }
// Below this |omega| [rad/s] the exact arc uses the straight-line limit.
constexpr double kStraightOmegaRadPerS = 1e-12;
}  // namespace

Pose2 UnicycleRate(const Pose2& q, const Twist2& u) { return {u.v * std::cos(q.yaw), u.v * std::sin(q.yaw), u.omega}; }

Pose2 StepUnicycle(const Pose2& q0, const Twist2& u, double duration, int substeps) {
  FORMSIM_ASSERT(substeps >= 1, "StepUnicycle: substeps must be >= 1");
  const double h = duration / substeps;
  Pose2 q = q0;
  for (int k = 0; k < substeps; ++k) {
    const Pose2 k1 = UnicycleRate(q, u);
    const Pose2 k2 = UnicycleRate(Axpy(q, 0.5 * h, k1), u);
    const Pose2 k3 = UnicycleRate(Axpy(q, 0.5 * h, k2), u);
    const Pose2 k4 = UnicycleRate(Axpy(q, h, k3), u);
    q.x += h / 6.0 * (k1.x + 2.0 * k2.x + 2.0 * k3.x + k4.x);
    q.y += h / 6.0 * (k1.y + 2.0 * k2.y + 2.0 * k3.y + k4.y);
    q.yaw += h / 6.0 * (k1.yaw + 2.0 * k2.yaw + 2.0 * k3.yaw + k4.yaw);
  }
  return q;
}

Pose2 ExactUnicycle(const Pose2& q, const Twist2& u, double t) {
  if (std::abs(u.omega) < kStraightOmegaRadPerS)
    return {q.x + u.v * t * std::cos(q.yaw), q.y + u.v * t * std::sin(q.yaw), q.yaw};
  const double yaw1 = q.yaw + u.omega * t;
  const double r = u.v / u.omega;
  return {q.x + r * (std::sin(yaw1) - std::sin(q.yaw)), q.y - r * (std::cos(yaw1) - std::cos(q.yaw)), yaw1};
}

UnicyclePlant::UnicyclePlant(std::vector<Pose2> initial, int substeps) : poses_(std::move(initial)), substeps_(substeps) {
  if (substeps < 1) throw std::invalid_argument("UnicyclePlant: substeps must be >= 1");
}

void UnicyclePlant::Step(std::span<const Twist2> commands, double duration) {
  FORMSIM_ASSERT(commands.size() == poses_.size(), "UnicyclePlant::Step: one command per robot");
  for (std::size_t i = 0; i < poses_.size(); ++i) poses_[i] = StepUnicycle(poses_[i], commands[i], duration, substeps_);
}

}  // namespace formsim::sim
