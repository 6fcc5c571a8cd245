#include "formsim/control/keep_out.hpp"

#include <algorithm>
#include <cmath>

namespace formsim::control {

geom::Vec2 PositionFromError(const Pose2& vv, const Eigen::Vector3d& x) {
  // Eq. 3: (x_e, y_e) = R(-yaw_B) (p_T - q) with yaw_B = yaw_T - alpha_e, so q = p_T - R(yaw_B) (x_e, y_e).
  const double yaw = vv.yaw - x(2);
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {vv.x - (c * x(0) - s * x(1)), vv.y - (s * x(0) + c * x(1))};
}

Eigen::Matrix<double, 2, 3> PositionJacobian(const Pose2& vv, const Eigen::Vector3d& x) {
  const double yaw = vv.yaw - x(2);
  const double c = std::cos(yaw), s = std::sin(yaw);
  Eigen::Matrix<double, 2, 3> J;
  // d q / d (x_e, y_e) = -R(yaw_B); d q / d alpha_e = R(yaw_B) S (x_e, y_e), S the rotation by +pi/2.
  J << -c, s, -s * x(0) - c * x(1),  //
      -s, -c, c * x(0) - s * x(1);
  return J;
}

void BuildKeepOutRows(const KeepOutParams& p, const Eigen::Ref<const Eigen::VectorXd>& xbar, std::span<const Pose2> vv,
                      std::span<const geom::Convex2> obstacles, double radius, std::vector<KeepOutRow>& out) {
  out.clear();
  const auto P = static_cast<int>(vv.size());
  for (int k = 0; k < P; ++k) {
    const Eigen::Vector3d xk = xbar.segment<3>(3 * k);
    const geom::Vec2 q = PositionFromError(vv[static_cast<std::size_t>(k)], xk);
    const std::size_t first = out.size();
    for (std::size_t o = 0; o < obstacles.size(); ++o) {
      const geom::Closest cl = geom::ClosestToPoint(obstacles[o], q);
      if (!(cl.distance - radius < p.range)) continue;
      // n^T (q(x) - on_a) >= radius + margin, to first order about x-bar_k: n^T J x >= radius + margin -
      // distance + n^T J x-bar_k (n^T (q(x-bar) - on_a) is the signed distance, also inside).
      const Eigen::Vector2d n(cl.normal.x, cl.normal.y);
      const Eigen::Vector3d c = PositionJacobian(vv[static_cast<std::size_t>(k)], xk).transpose() * n;
      out.push_back({k + 1, c, radius + p.margin - cl.distance + c.dot(xk), static_cast<int>(o), cl.distance});
    }
    // Keep the max_per_step nearest (ties in obstacle order: deterministic).
    const auto begin = out.begin() + static_cast<std::ptrdiff_t>(first);
    std::sort(begin, out.end(), [](const KeepOutRow& a, const KeepOutRow& b) {
      return a.distance < b.distance || (a.distance == b.distance && a.obstacle < b.obstacle);
    });
    if (out.size() - first > static_cast<std::size_t>(p.max_per_step)) out.resize(first + static_cast<std::size_t>(p.max_per_step));
  }
}

}  // namespace formsim::control
