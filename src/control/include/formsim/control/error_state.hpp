// Error state of a robot with respect to its virtual vehicle on its path (eq. 3) and the command mapping
// (definition of u under eq. 8). Inputs: a world pose, the robot's path (path::ParallelPath: the parallel of
// the base path at its offset; the paper's concentric circles are one case), and the previous projection's
// hint (the unwrapping state is the caller's, explicitly). Outputs: x = (x_e, y_e, alpha_e), the robot's
// progress sigma on the base path, its arc on its own path, and the hint for the next projection.
#pragma once
#include <Eigen/Core>

#include <limits>

#include "formsim/control/reference.hpp"
#include "formsim/core/types.hpp"
#include "formsim/path/path.hpp"

namespace formsim::control {

// Result of the error-state computation.
struct ErrorState {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();  // (x_e [m], y_e [m], alpha_e [rad]); alpha_e in (-pi, pi]
  double sigma = 0.0;  // progress: the base-path arc coordinate of the robot's projection [m] (unwrapped)
  double arc = 0.0;    // the arc coordinate of its projection along its own path [m] (the paper's s_i)
  // The projection's hint for the next step (path::Foot::param: on a circle the unwrapped polar angle [rad]);
  // NaN: none yet, the projection searches the whole path.
  double hint = std::numeric_limits<double>::quiet_NaN();
};

// Eq. 3 with the rotation by the robot's yaw: (x_e, y_e) = R(-yaw) (p - q), alpha_e = wrap(yaw_p - yaw_q).
Eigen::Vector3d ErrorFromPoses(const Pose2& robot, const Pose2& virtual_vehicle);

// `path_following`: the virtual vehicle is the orthogonal projection of the robot on its path with the tangent
// heading; sigma and arc are those of the projection, found next to `hint` (the previous ErrorState's).
ErrorState PathFollowingError(const Pose2& robot, const path::ParallelPath& path, double hint);

// `trajectory`: the virtual vehicle is the point of the robot's path abeam base progress `sigma_ref` [m] (its
// reference point at this time); sigma, arc and hint are the robot's own projection's, as above.
ErrorState TrajectoryError(const Pose2& robot, const path::ParallelPath& path, double sigma_ref, double hint);

// Command from the first input of the plan: v = v_r cos(alpha_e) - u1 [m/s], omega = omega_r - u2 [rad/s], with
// (v_r, omega_r) the reference of the current step.
Twist2 CommandFromInput(const Eigen::Vector2d& u, double alpha_e, const StepReference& ref);

// The progress of the virtual vehicle of virtual_vehicle: trajectory at time t [s]: its progress at t = 0 [m]
// plus the distance the reference has travelled.
double TrajectoryProgress(const path::ReferenceMotion& ref, double sigma0, double t);

}  // namespace formsim::control
