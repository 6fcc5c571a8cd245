// A safety filter for a unicycle's command (issue 21): a control barrier function QP, as in the Robotarium's
// unicycle barrier certificates (Wang, Ames, Egerstedt 2017). The robot is steered through a point p a
// distance `offset` ahead of its axle, whose velocity u = R(yaw) diag(1, offset) (v, omega) is a single
// integrator's. For a nominal command u_nom the filter solves
//     minimize ||u - u_nom||^2
//     subject to, for every neighbour j (a disc of radius r_j about its position):
//         -2 (p - p_j)^T u <= gamma/2 h_ij,   h_ij = ||p - p_j||^2 - (d_min + r + r_j)^2
//       (each robot of a pair takes half of the barrier: both run the filter, neither knows the other's
//        velocity), and for every obstacle footprint O:
//         -n^T u <= gamma h_O,                h_O = dist(p, O) - (d_min + r)
//       (n the unit normal from O towards p), and the drive's wheel-speed limits (linear in u; never
//       tighter than the nominal command's own wheel speeds),
// with formsim's own QP solver (DenseQp), and maps u back to (v, omega). h >= 0 is then kept invariant for
// the point p; r, the robot's radius about p, covers its footprint. When the QP is infeasible (the limits
// cannot hold every barrier, e.g. boxed in) the filter returns the documented safe command, stop
// (v = omega = 0), and says so: the caller counts it. Units: metres, seconds, radians.
#pragma once
#include <Eigen/Core>

#include <span>

#include "formsim/control/qp.hpp"
#include "formsim/control/robot_controller.hpp"
#include "formsim/core/types.hpp"
#include "formsim/geom/convex.hpp"

namespace formsim::control {

struct SafetyParams {
  double min_distance = 0.1;  // d_min: kept between footprints (robots, obstacles) [m]
  double gamma = 2.0;         // barrier gain [1/s]: how fast h may decay towards 0
  double offset = 0.05;       // the steered point ahead of the axle [m], > 0
  // Neighbours and obstacles farther than this (their barrier h in metres of clearance) are left out [m].
  double horizon = 3.0;
};

// A neighbour as the filter sees it: its position (heard from it) and its footprint's radius about it.
struct SafetyNeighbour {
  double x = 0.0, y = 0.0;  // [m]
  double radius = 0.0;      // [m]
};

struct SafetyOutcome {
  Twist2 command;           // the filtered command (v [m/s], omega [rad/s])
  bool active = false;      // the filter changed the command (by more than kSafetyActiveTol)
  bool infeasible = false;  // no command keeps every barrier within the limits: `command` is stop
  double change = 0.0;      // ||u - u_nom|| of the steered point's velocity [m/s]
  int rows = 0;             // barrier rows in the QP
};

// A change of the steered point's velocity below this is no change [m/s] (QP round-off is ~1e-15).
inline constexpr double kSafetyActiveTol = 1e-9;

class SafetyFilter {
 public:
  // `radius`: the robot's footprint's radius about its axle centre [m]; `drive`: its wheel limits (an
  // infinite max_wheel_speed adds no rows). At most `max_rows` barrier rows per solve.
  SafetyFilter(const SafetyParams& params, double radius, const DriveLimits& drive, int max_rows = 64);

  // The filtered command for a robot at `pose` with nominal twist `nominal`, neighbours `neighbours` and
  // obstacle footprints `obstacles` (world frame). Allocation-free once warm.
  SafetyOutcome Filter(const Pose2& pose, const Twist2& nominal, std::span<const SafetyNeighbour> neighbours,
                       std::span<const geom::Convex2> obstacles);

  const SafetyParams& params() const { return params_; }
  double radius() const { return radius_; }  // about the steered point [m]

 private:
  SafetyParams params_;
  double radius_;  // the footprint's radius about the steered point [m]
  DriveLimits drive_;
  int max_rows_;
  DenseQp qp_;
  Eigen::MatrixXd A_;
  Eigen::VectorXd b_, h_, g_, u_;  // h_: each barrier row's clearance [m]
};

}  // namespace formsim::control
