// The paper's three-robot example (section 5) closed with the kinematic unicycle plant, for tests and the
// progress-model comparison. Robots 0 and 2 on R = 2 m, robot 1 on the base path R = 1 m, chain 0-1-2.
#pragma once
#include <cmath>
#include <numbers>
#include <vector>

#include "formsim/control/controller.hpp"
#include "formsim/sim/unicycle_plant.hpp"

namespace formsim::control::testing {

// Settling bands: a run has settled at the first time after which every error stays inside them.
inline constexpr double kSettleBandCrossM = 0.01;     // |y_e| [m]
inline constexpr double kSettleBandHeadingRad = 0.01;  // |alpha_e| [rad]
inline constexpr double kSettleBandFormationM = 0.01;  // |s_ij - s^R_ij| [m] on the base path
// Substeps of RK4 per control period for the kinematic plant (T/20 = 7.5 ms).
inline constexpr int kPlantSubsteps = 20;

struct ScenarioOptions {
  ArcProgress arc_progress = ArcProgress::kOmega;
  Tail tail = Tail::kHold;
  ErrorDefinition definition = ErrorDefinition::kPathFollowing;
  double w = 100.0;               // coupling weight on both edges [1/m^2]
  double duration = 45.0;         // [s]
  double s_ref = std::numbers::pi / 6.0;  // s^R_12 = s^R_23 [m] (R = 1)
  // Start poses (polar angle [rad], distance [m], alpha_e [rad]) of the issue.
  double start[3][3] = {{0.15, 2.4, -0.35}, {0.0, 0.6, 0.30}, {-1.0, 1.6, -0.25}};
  int P = 3;
  int M = 1;
};

struct ScenarioResult {
  double settle_time = INFINITY;      // [s], INFINITY if never settled
  double final_cross_max = 0.0;       // max_i |y_e,i| at the end [m]
  double final_heading_max = 0.0;     // max_i |alpha_e,i| at the end [rad]
  double final_along_max = 0.0;       // max_i |x_e,i| at the end [m]
  double final_formation_rms = 0.0;   // RMS over edges of s_ij - s^R_ij at the end [m]
  double final_formation_max = 0.0;   // max over edges [m]
  double peak_formation_late = 0.0;   // max over edges and the last 5 s [m]
  int max_nash_iterations = 0;
  int nash_not_converged = 0;         // control steps that hit max_iter
  double rho = 0.0;
  std::vector<double> t, s01, s12;    // trace: time [s], s_ij of both edges [m]
  bool finite = true;
};

inline DmpcParams PaperParams(const ScenarioOptions& o) {
  DmpcParams p;
  p.N = 3;
  p.radii = {2.0, 1.0, 2.0};
  p.R_base = 1.0;
  p.omega_r = 1.5;
  p.T = 0.15;
  p.P = o.P;
  p.M = o.M;
  p.Q.assign(3, 100.0 * Eigen::Matrix3d::Identity());
  p.S.assign(3, Eigen::Matrix2d::Identity());
  p.couplings = ChainCouplings(3, o.w, o.s_ref);
  p.tail = o.tail;
  p.arc_progress = o.arc_progress;
  p.eps = 1e-9;
  p.max_iter = 1000;
  return p;
}

// A start about the origin at polar angle `angle` [rad] and distance `dist` [m], heading = the tangent of travel
// (counter-clockwise when omega_r > 0) - alpha_e.
inline Pose2 PolarStart(double angle, double dist, double alpha_e, double omega_r) {
  const double dir = omega_r >= 0.0 ? 1.0 : -1.0;
  return {dist * std::cos(angle), dist * std::sin(angle), WrapAngle(angle + dir * 0.5 * std::numbers::pi - alpha_e)};
}

inline ScenarioResult RunPaperScenario(const ScenarioOptions& o) {
  ControllerConfig cfg;
  cfg.params = PaperParams(o);
  cfg.definition = o.definition;
  std::vector<Pose2> poses;
  for (int i = 0; i < 3; ++i) poses.push_back(PolarStart(o.start[i][0], o.start[i][1], o.start[i][2], cfg.params.omega_r));
  // Trajectory mode: phases of the virtual vehicles that realize the formation around robot 1's start.
  cfg.phase0 = {o.start[1][0] + o.s_ref, o.start[1][0], o.start[1][0] - o.s_ref};
  DmpcController ctl(cfg, poses);
  sim::UnicyclePlant plant(poses, kPlantSubsteps);
  ScenarioResult r;
  r.rho = ctl.problem().convergence().spectral_radius;
  const double T = cfg.params.T;
  const auto steps = static_cast<long>(std::llround(o.duration / T));
  std::vector<Twist2> cmd(3);
  double last_outside = 0.0;
  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * T;
    const NashResult nr = ctl.Step(plant.poses(), t, cmd);
    r.max_nash_iterations = std::max(r.max_nash_iterations, nr.iterations);
    if (nr.status != NashStatus::kConverged) ++r.nash_not_converged;
    const auto& e = ctl.errors();
    const double e01 = e[0].arc * 1.0 / 2.0 - e[1].arc - o.s_ref;
    const double e12 = e[1].arc - e[2].arc * 1.0 / 2.0 - o.s_ref;
    double cross = 0.0, head = 0.0, along = 0.0;
    for (const auto& ei : e) {
      cross = std::max(cross, std::abs(ei.x(1)));
      head = std::max(head, std::abs(ei.x(2)));
      along = std::max(along, std::abs(ei.x(0)));
      if (!ei.x.allFinite()) r.finite = false;
    }
    const double form = std::max(std::abs(e01), std::abs(e12));
    const bool inside = cross <= kSettleBandCrossM && head <= kSettleBandHeadingRad && form <= kSettleBandFormationM &&
                        (o.definition == ErrorDefinition::kPathFollowing || along <= kSettleBandCrossM);
    if (!inside) last_outside = t + T;
    r.t.push_back(t);
    r.s01.push_back(e01 + o.s_ref);
    r.s12.push_back(e12 + o.s_ref);
    if (t >= o.duration - 5.0) r.peak_formation_late = std::max(r.peak_formation_late, form);
    if (k == steps) {
      r.final_cross_max = cross;
      r.final_heading_max = head;
      r.final_along_max = along;
      r.final_formation_rms = std::sqrt(0.5 * (e01 * e01 + e12 * e12));
      r.final_formation_max = form;
      r.settle_time = last_outside <= t ? last_outside : INFINITY;
    }
    if (!r.finite) break;
    plant.Step(cmd, T);
  }
  if (!r.finite) r.settle_time = INFINITY;
  return r;
}

}  // namespace formsim::control::testing
