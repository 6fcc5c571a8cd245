#include "formsim/control/safety_filter.hpp"

#include <algorithm>
#include <cmath>

#include "formsim/core/diagnostics.hpp"

namespace formsim::control {
namespace {
constexpr int kDriveRows = 4;  // |v +- omega track / 2| <= wheel_radius max_wheel_speed
}  // namespace

SafetyFilter::SafetyFilter(const SafetyParams& params, double radius, const DriveLimits& drive, int max_rows)
    : params_(params), radius_(radius + params.offset), drive_(drive), max_rows_(max_rows) {
  FORMSIM_ASSERT(params.offset > 0.0 && max_rows > 0, "SafetyFilter: offset must be > 0 and max_rows > 0");
  qp_.Setup(2.0 * Eigen::Matrix2d::Identity(), max_rows_ + kDriveRows);
  A_.resize(max_rows_ + kDriveRows, 2);
  b_.resize(max_rows_ + kDriveRows);
  h_.resize(max_rows_);
  g_.resize(2);
  u_.resize(2);
}

SafetyOutcome SafetyFilter::Filter(const Pose2& pose, const Twist2& nominal, std::span<const SafetyNeighbour> neighbours,
                                   std::span<const geom::Convex2> obstacles) {
  const double l = params_.offset, c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const Eigen::Vector2d p(pose.x + l * c, pose.y + l * s);
  const Eigen::Vector2d heading(c, s), normal(-s, c);
  // u = v heading + l omega normal
  const Eigen::Vector2d u_nom = nominal.v * heading + l * nominal.omega * normal;
  int rows = 0;
  // Adds a row a^T u <= b with barrier value h [m]; when full, it replaces the row of the largest h (the
  // least urgent) if it is more urgent.
  auto add = [&](const Eigen::Vector2d& a, double b, double h) {
    int k = rows;
    if (rows == max_rows_) {
      k = 0;
      for (int q = 1; q < rows; ++q)
        if (h_(q) > h_(k)) k = q;
      if (h >= h_(k)) return;
    } else {
      ++rows;
    }
    A_.row(k) = a.transpose();
    b_(k) = b;
    h_(k) = h;
  };
  const double gamma = params_.gamma, dmin = params_.min_distance;
  for (const SafetyNeighbour& nb : neighbours) {
    const Eigen::Vector2d d = p - Eigen::Vector2d(nb.x, nb.y);
    const double reach = dmin + radius_ + nb.radius;
    const double dist = d.norm();
    if (dist - reach > params_.horizon) continue;
    const double h = d.squaredNorm() - reach * reach;
    add(-2.0 * d, 0.5 * gamma * h, dist - reach);
  }
  for (const geom::Convex2& o : obstacles) {
    const geom::Closest cl = geom::ClosestToPoint(o, {p.x(), p.y()});
    const double h = cl.distance - (dmin + radius_);
    if (h > params_.horizon) continue;
    add(-Eigen::Vector2d(cl.normal.x, cl.normal.y), gamma * h, h);
  }
  const int barrier_rows = rows;
  if (std::isfinite(drive_.max_wheel_speed) && drive_.wheel_radius > 0) {
    const double vmax = drive_.wheel_radius * drive_.max_wheel_speed, k = 0.5 * drive_.track / l;
    for (const double sign : {1.0, -1.0}) {  // v + sign omega track/2, in u: (heading + sign k normal)^T u
      const Eigen::Vector2d a = heading + sign * k * normal;
      // Never tighter than the nominal command's own wheel speed: the filter does not saturate a command
      // for its own sake (that is the drive's), it only keeps the barrier's change within the limits.
      const double bound = std::max(vmax, std::abs(a.dot(u_nom)));
      A_.row(rows) = a.transpose();
      b_(rows++) = bound;
      A_.row(rows) = -a.transpose();
      b_(rows++) = bound;
    }
  }
  SafetyOutcome out;
  out.rows = barrier_rows;
  if (barrier_rows == 0) {  // nothing near: the nominal command (the drive limits are the controller's)
    out.command = nominal;
    return out;
  }
  g_ = -2.0 * u_nom;
  const QpResult r = qp_.Solve(g_, A_.topRows(rows), b_.head(rows), u_);
  if (r.status != QpStatus::kSolved) {
    out.infeasible = true;
    out.active = true;
    out.command = {0.0, 0.0};
    out.change = u_nom.norm();
    return out;
  }
  out.change = (u_ - u_nom).norm();
  out.active = out.change > kSafetyActiveTol;
  out.command = out.active ? Twist2{heading.dot(u_), normal.dot(u_) / l} : nominal;
  return out;
}

}  // namespace formsim::control
