// Issue 10's estimator targets on physics runs, measured on every physics tick once fixes are arriving
// (t >= 1 s): on worlds/low_grip.yaml (mu = 0.3 at the paper's speeds: the wheels spin and the robots slide)
// and worlds/paper_three_robots.yaml, heading error always < 0.05 rad, position error < 0.10 m 95 % of the
// time and never above 0.30 m, and the NEES of (x, y, yaw) inside its 95 % band. The [measured] lines are the
// figures of docs/estimation.md ("Wheel slip"):
//   build/tests/integration/test_estimation_targets | grep measured
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "formsim/core/types.hpp"
#include "formsim/estimation/ekf.hpp"
#include "formsim/runner/simulation.hpp"
#include "formsim/runner/world.hpp"
#include "formsim/sim/physics_world.hpp"

namespace formsim::runner {
namespace {

namespace fs = std::filesystem;

// The targets.
constexpr double kFixesFromS = 1.0;      // "whenever fixes are arriving (after the first second)" [s]
constexpr double kHeadingMaxRad = 0.05;  // heading error always below [rad]
constexpr double kPositionP95M = 0.10;   // position error below this 95 % of the time [m]
constexpr double kPositionMaxM = 0.30;   // and never above [m]
// chi2(3) two-sided 95 % band of one NEES sample of (x, y, yaw).
constexpr double kNeesLo = 0.2158, kNeesHi = 9.348;

struct RobotFigures {
  double heading_max = 0.0, position_p95 = 0.0, position_max = 0.0;
  double nees_mean = 0.0, nees_inside = 0.0, nees_above = 0.0;  // mean, fraction inside the band, above it
};

double Percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

std::vector<RobotFigures> Measure(const std::string& world) {
  const PreparedWorld w = Prepare((fs::path(FORMSIM_SOURCE_DIR) / "worlds" / world).string());
  Simulation sim(w);
  const std::size_t n = sim.state().robots.size();
  std::vector<std::vector<double>> pos(n), head(n), nees(n);
  // FORMSIM_EST_DUMP=<dir>: per-tick rows for a closer look (body-frame true velocity, encoder speed, errors).
  const char* dump_dir = std::getenv("FORMSIM_EST_DUMP");
  std::FILE* dump = dump_dir ? std::fopen((fs::path(dump_dir) / (world + ".csv")).string().c_str(), "w") : nullptr;
  if (dump) std::fprintf(dump, "t,robot,v_fwd,v_lat,omega,v_enc,ex,ey,eyaw,e_along,e_across,sx,sy,syaw,nees\n");
  std::vector<double> first_slip(n, -1.0), last_slip(n, -1.0);
  std::vector<long> slip_ticks(n, 0);
  while (!sim.Done()) {
    sim.Step();
    for (std::size_t i = 0; i < n; ++i) {
      const auto* ekf = dynamic_cast<const estimation::Ekf*>(sim.estimator(i));
      if (ekf && ekf->slip_level() > 0.0) {
        if (first_slip[i] < 0.0) first_slip[i] = sim.time();
        last_slip[i] = sim.time();
        ++slip_ticks[i];
      }
    }
    if (sim.time() < kFixesFromS) continue;
    for (std::size_t i = 0; i < n; ++i) {
      const RobotSimState& r = sim.state().robots[i];
      const Pose2& p = r.truth.pose;
      const Eigen::Vector3d e(r.belief.x - p.x, r.belief.y - p.y, WrapAngle(r.belief.yaw - p.yaw));
      pos[i].push_back(std::hypot(e(0), e(1)));
      head[i].push_back(std::abs(e(2)));
      nees[i].push_back(e.dot(r.covariance.ldlt().solve(e)));
      if (dump && r.truth.wheels) {
        const sim::RobotState& ws = *r.truth.wheels;
        const double c = std::cos(p.yaw), s = std::sin(p.yaw);
        double wsum = 0.0;
        for (double v : ws.wheel_speed) wsum += v;
        const double v_enc = w.models[i].drive.wheel_radius * wsum / static_cast<double>(ws.wheel_speed.size());
        std::fprintf(dump, "%.5f,%zu,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.3f\n", sim.time(), i,
                     c * ws.velocity.x() + s * ws.velocity.y(), -s * ws.velocity.x() + c * ws.velocity.y(),
                     r.truth.twist.omega, v_enc, e(0), e(1), e(2), c * e(0) + s * e(1), -s * e(0) + c * e(1),
                     std::sqrt(r.covariance(0, 0)), std::sqrt(r.covariance(1, 1)), std::sqrt(r.covariance(2, 2)),
                     nees[i].back());
      }
    }
  }
  if (dump) std::fclose(dump);
  std::vector<RobotFigures> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    RobotFigures& f = out[i];
    f.position_p95 = Percentile(pos[i], 0.95);
    f.position_max = *std::max_element(pos[i].begin(), pos[i].end());
    f.heading_max = *std::max_element(head[i].begin(), head[i].end());
    double sum = 0.0;
    long inside = 0, above = 0;
    for (double v : nees[i]) {
      sum += v;
      inside += v >= kNeesLo && v <= kNeesHi;
      above += v > kNeesHi;
    }
    const double m = static_cast<double>(nees[i].size());
    f.nees_mean = sum / m;
    f.nees_inside = static_cast<double>(inside) / m;
    f.nees_above = static_cast<double>(above) / m;
    std::printf("[measured] %s robot %zu: heading max %.4f rad, position p95 %.4f m, max %.4f m, NEES mean %.2f "
                "p50 %.2f, inside the 95 %% band %.1f %%, above %.1f %%\n", world.c_str(), i, f.heading_max,
                f.position_p95, f.position_max, f.nees_mean, Percentile(nees[i], 0.5), 100.0 * f.nees_inside,
                100.0 * f.nees_above);
    const auto* ekf = dynamic_cast<const estimation::Ekf*>(sim.estimator(i));
    if (ekf)
      std::printf("[measured] %s robot %zu: slip level > 0 on %ld ticks (first %.3f s, last %.3f s), %lld slip detections "
                  "by fixes, %lld fixes rejected, %lld re-initializations\n", world.c_str(), i, slip_ticks[i], first_slip[i],
                  last_slip[i], ekf->counters().slip_detections, ekf->counters().fixes_rejected,
                  ekf->counters().reinitializations);
  }
  sim.Finish();
  return out;
}

// "NEES within its 95 % band over the run": at most 5 % of the samples above the band's upper edge (the
// filter is not overconfident more often than chance allows), and the run's mean NEES not far from 3.
constexpr double kNeesAboveMax = 0.05;
constexpr double kNeesMeanMin = 1.0, kNeesMeanMax = 4.0;

void ExpectTargets(const std::vector<RobotFigures>& figures) {
  for (const RobotFigures& f : figures) {
    EXPECT_LT(f.heading_max, kHeadingMaxRad);
    EXPECT_LT(f.position_p95, kPositionP95M);
    EXPECT_LT(f.position_max, kPositionMaxM);
    EXPECT_LT(f.nees_above, kNeesAboveMax);
    EXPECT_GT(f.nees_mean, kNeesMeanMin);
    EXPECT_LT(f.nees_mean, kNeesMeanMax);
  }
}

// Measured (worst robot): heading 0.0042 rad (12x margin), position p95 4.9 mm (20x), max 26 mm (11x), NEES
// mean 2.7-3.4 with 0.9-4.4 % of samples above the band. Before the slip terms: NEES mean 19-91, 84-100 %
// above (a 3 mrad heading bias from tyre sideslip, claimed 0.5 mrad); docs/estimation.md.
TEST(EstimationTargets, PaperWorld) { ExpectTargets(Measure("paper_three_robots.yaml")); }

// Measured (worst robot): heading 0.0031 rad (16x margin), position p95 0.056 m (1.8x), max 0.142 m (2.1x),
// NEES mean 1.1-1.6 (conservative) with at most 1.3 % above the band. Before: heading 0.85 rad, position p95
// 0.69 m, max 1.47 m, NEES mean 2e5-5e5.
TEST(EstimationTargets, LowGripWorld) { ExpectTargets(Measure("low_grip.yaml")); }

}  // namespace
}  // namespace formsim::runner
