// The reference a robot's prediction model is linearized about along its path (docs/controller.md, "Paths").
//
// A robot's virtual vehicle rides its own path (the parallel of the base path at its offset d) abeam the
// formation's reference, which advances along the base path by ReferenceMotion. Over step k of the horizon
// (t + kT to t + (k+1)T) the reference's progress goes from sigma_k to sigma_{k+1}; the virtual vehicle then
// turns by heading(sigma_{k+1}) - heading(sigma_k) and travels Arc(sigma_{k+1}) - Arc(sigma_k) along its path,
// so its mean yaw rate and speed over the step are those over T. On a stretch of constant curvature k and
// constant reference speed v_r these are exactly v_r (1 - k d) and k v_r (on the paper's circles given by
// omega_r: |omega_r| R_i and omega_r). The progress gains say how the robot's base progress answers its inputs:
// dsigma/ds_i = 1 / (1 - k d) per metre of its own path (arc_progress: speed) and dsigma/dpsi = 1 / k per
// radian turned (arc_progress: omega, the paper's eq. 12; constant nonzero curvature only).
// Pure functions of the path, the reference and (sigma, t).
#pragma once
#include <span>

#include "formsim/path/path.hpp"
#include "formsim/path/reference.hpp"

namespace formsim::control {

// The reference over one step of the horizon: its virtual vehicle's speed [m/s] and yaw rate [rad/s].
struct StepReference {
  double v = 0.0;
  double omega = 0.0;
  bool operator==(const StepReference&) const = default;
};

// Base-path metres per metre of the robot's own path (speed) and per radian it turns (yaw).
struct ProgressGains {
  double speed = 1.0;
  double yaw = 0.0;
  bool operator==(const ProgressGains&) const = default;
};

// The schedule of `out.size()` steps of T [s] from time t [s] for a robot whose virtual vehicle is at base
// progress `sigma` [m] on `path`.
void ReferenceSchedule(const path::ParallelPath& path, const path::ReferenceMotion& ref, double sigma, double t,
                       double T, std::span<StepReference> out);
// The progress gains over the first step (the coupling of eq. 11 uses the progress one step ahead).
ProgressGains Gains(const path::ParallelPath& path, const path::ReferenceMotion& ref, double sigma, double t, double T);

}  // namespace formsim::control
