// Keep-out constraints of the Nash DMPC's local problem (docs/controller.md, "Keep-out"): linearized
// half-planes along the prediction horizon that keep the robot's predicted positions off the static obstacles
// of its map. Inputs: the error states predicted by the previous plan (x-bar_k, k = 1..P), the virtual
// vehicle's pose at each step (the error state is relative to it, eq. 3), the obstacles' footprints (world
// frame) and the robot's radius. Output: one row per (step, nearby obstacle), c^T x_k >= d on the predicted
// error state x_k, which LocalProblem turns into a row on u-tilde (x~ = A~ x + B~ u~) with a slack.
//
// The robot's position is q = p_T - R(alpha_T - alpha_e) (x_e, y_e) (eq. 3 solved for q). About x-bar_k the
// constraint n^T (q(x_k) - c) >= r + margin (c the obstacle's point nearest q(x-bar_k), n the unit normal from
// c towards q(x-bar_k)) is linearized to first order in x_k: the tangent half-plane at the nearest point,
// moved out by the robot's radius and the margin.
#pragma once
#include <Eigen/Core>

#include <span>
#include <vector>

#include "formsim/core/types.hpp"
#include "formsim/geom/convex.hpp"

namespace formsim::control {

// Most obstacles one horizon step may get rows for (keeps the local QP small: P * max_per_step rows).
inline constexpr int kMaxKeepOutPerStep = 16;

// The settings (world file: controller.keep_out). Disabled: nothing changes anywhere.
struct KeepOutParams {
  bool enabled = false;
  double margin = 0.1;           // kept between the robot's disc and an obstacle [m], >= 0
  double range = 1.0;            // obstacles farther than this from a predicted disc are left out [m], > 0
  int max_per_step = 4;          // the nearest obstacles per horizon step that get a row, >= 1
  double slack_weight = 1e6;     // penalty on the largest violation t [m] of any row: w (t + t^2 / 2), > 0
};

// One half-plane on the predicted error state of horizon step `step` (1..P): c . x_step >= d.
struct KeepOutRow {
  int step = 1;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double d = 0.0;
  int obstacle = -1;      // index into the obstacle list
  double distance = 0.0;  // from the predicted position x-bar_step to the obstacle [m] (negative inside)
};

// The robot's position [m] for error state x = (x_e, y_e, alpha_e) about virtual-vehicle pose `vv`, and its
// Jacobian d q / d x (2 x 3).
geom::Vec2 PositionFromError(const Pose2& vv, const Eigen::Vector3d& x);
Eigen::Matrix<double, 2, 3> PositionJacobian(const Pose2& vv, const Eigen::Vector3d& x);

// The rows for the predicted error states `xbar` (3P: x-bar_1 .. x-bar_P) and virtual-vehicle poses `vv` (P,
// of steps 1..P), obstacles `obstacles` and a robot disc of `radius` [m]: for each step, the (at most
// max_per_step) nearest obstacles whose distance from the predicted position minus `radius` is below
// `range`. `out` is cleared first (reuses its storage).
void BuildKeepOutRows(const KeepOutParams& p, const Eigen::Ref<const Eigen::VectorXd>& xbar, std::span<const Pose2> vv,
                      std::span<const geom::Convex2> obstacles, double radius, std::vector<KeepOutRow>& out);

}  // namespace formsim::control
