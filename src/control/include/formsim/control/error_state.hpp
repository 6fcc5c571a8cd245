// Error state of a robot with respect to its virtual vehicle on a circle (eq. 3) and the command mapping
// (definition of u under eq. 8). Inputs: a world pose, the circle, and the previous unwrapped polar angle
// (the unwrapping state is the caller's, explicitly). Outputs: x = (x_e, y_e, alpha_e), the arc position
// s_i and the new unwrapped polar angle.
#pragma once
#include <Eigen/Core>

#include "formsim/core/types.hpp"

namespace formsim::control {

// Robot i's reference circle Gamma_i: centre [m], radius R_i [m]; travelled at omega_r [rad/s]
// (counter-clockwise when omega_r > 0, clockwise when omega_r < 0).
struct CirclePath {
  double cx = 0.0;
  double cy = 0.0;
  double radius = 1.0;
  double omega_r = 1.5;
};

// Result of the error-state computation.
struct ErrorState {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();  // (x_e [m], y_e [m], alpha_e [rad]); alpha_e in (-pi, pi]
  double s = 0.0;                                // arc position s_i = R_i * unwrapped polar angle [m]
  double polar_angle = 0.0;                      // unwrapped polar angle of the robot about the centre [rad]
};

// Polar angle [rad] of `pose` about the circle's centre in (-pi, pi] (the first unwrapping reference).
double PolarAngle(const Pose2& pose, const CirclePath& path);

// Pose of the virtual vehicle at polar angle `angle` [rad] on the circle: position on the circle, heading
// the tangent in the direction of travel (angle + pi/2 for omega_r > 0, angle - pi/2 for omega_r < 0).
Pose2 PointOnCircle(const CirclePath& path, double angle);

// Eq. 3 with the rotation by the robot's yaw: (x_e, y_e) = R(-yaw) (p - q), alpha_e = wrap(yaw_p - yaw_q).
Eigen::Vector3d ErrorFromPoses(const Pose2& robot, const Pose2& virtual_vehicle);

// `path_following`: the virtual vehicle is the orthogonal projection of the robot on the circle with the
// tangent heading; s_i = R_i * the robot's polar angle unwrapped next to `prev_polar_angle` [rad].
// At the centre itself the projection is undefined; the previous polar angle is used there.
ErrorState PathFollowingError(const Pose2& robot, const CirclePath& path, double prev_polar_angle);

// `trajectory`: the virtual vehicle is at polar angle phase0 + omega_r t [rad] at time t [s]; s_i is the
// robot's arc position as in PathFollowingError (the formation can be built into the phases).
ErrorState TrajectoryError(const Pose2& robot, const CirclePath& path, double t, double phase0,
                           double prev_polar_angle);

// Command from the first input of the plan: v = v_r cos(alpha_e) - u1 [m/s], omega = omega_r - u2 [rad/s],
// v_r = |omega_r| R_i.
Twist2 CommandFromInput(const Eigen::Vector2d& u, double alpha_e, const CirclePath& path);

// Pose from a start given as (polar angle [rad], distance from the centre [m], alpha_e [rad]), heading =
// tangent direction - alpha_e (the start-pose convention).
Pose2 PoseFromPolarStart(const CirclePath& path, double polar_angle, double distance, double alpha_e);

}  // namespace formsim::control
