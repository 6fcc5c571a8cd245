// The paper's example (section 5) closed with the kinematic unicycle plant (eq. 1, RK4, ZOH over T):
// robots 0 and 2 on R = 2 m, robot 1 on the base path R = 1 m, omega_r = 1.5 rad/s, T = 0.15 s, P = 3,
// M = 1, Q = 100 I, S = I, w = 100, chain 0-1-2, s^R = pi/6, 45 s, the start poses.
// Thresholds come from the measured figures (printed by each test) with the stated margins.
#include <gtest/gtest.h>

#include <cstdio>

#include "paper_scenario.hpp"

namespace formsim::control {
namespace {

using testing::RunPaperScenario;
using testing::ScenarioOptions;
using testing::ScenarioResult;

void Print(const char* name, const ScenarioResult& r) {
  std::printf(
      "[measured] %s: rho %.4g, settle %.2f s, final |y_e| %.3g m, |alpha_e| %.3g rad, |x_e| %.3g m, formation RMS "
      "%.3g m (max over last 5 s %.3g m), Nash iterations <= %d, not converged %d\n",
      name, r.rho, r.settle_time, r.final_cross_max, r.final_heading_max, r.final_along_max, r.final_formation_rms,
      r.peak_formation_late, r.max_nash_iterations, r.nash_not_converged);
}

// --- The paper's scenario as printed (arc_progress: omega, tail: hold, path_following). ---
constexpr double kPaperSettleMaxS = 24.0;                // measured 18.90 s, margin +5 s (~1.25x)
constexpr double kPaperFinalCrossTolM = 5e-4;            // measured 1.75e-4 m, margin ~3x
constexpr double kPaperFinalHeadingTolRad = 2e-5;        // measured 5.98e-6 rad, margin ~3x
constexpr double kPaperFinalFormationRmsTolM = 1.5e-3;   // measured 6.72e-4 m, margin ~2x
constexpr int kPaperMaxNashIterations = 20;              // measured 9 (eps = 1e-9), margin ~2x

TEST(PaperScenario, OmegaModelConvergesWithTheKinematicPlant) {
  const ScenarioResult r = RunPaperScenario(ScenarioOptions{});
  Print("paper omega/hold/path_following w=100", r);
  EXPECT_TRUE(r.finite);
  EXPECT_LT(r.rho, 1.0);
  EXPECT_LE(r.settle_time, kPaperSettleMaxS);
  EXPECT_LE(r.final_cross_max, kPaperFinalCrossTolM);
  EXPECT_LE(r.final_heading_max, kPaperFinalHeadingTolRad);
  EXPECT_LE(r.final_formation_rms, kPaperFinalFormationRmsTolM);
  EXPECT_LE(r.max_nash_iterations, kPaperMaxNashIterations);
  EXPECT_EQ(r.nash_not_converged, 0);
  // The separations approach pi/6 from the start (0.15 m and 1.0 m).
  EXPECT_NEAR(r.s01.front(), 0.15, testing::kSettleBandFormationM);
  EXPECT_NEAR(r.s12.front(), 1.0, testing::kSettleBandFormationM);
}

// --- The same with the speed progress model. ---
constexpr double kSpeedSettleMaxS = 27.0;               // measured 22.05 s, margin +5 s
constexpr double kSpeedFinalFormationRmsTolM = 2e-3;    // measured 1.01e-3 m, margin 2x
constexpr double kSpeedFinalCrossTolM = 2.5e-4;         // measured 8.46e-5 m, margin ~3x

TEST(PaperScenario, SpeedModelConvergesWithTheKinematicPlant) {
  ScenarioOptions o;
  o.arc_progress = ArcProgress::kSpeed;
  const ScenarioResult r = RunPaperScenario(o);
  Print("paper speed/hold/path_following w=100", r);
  EXPECT_LE(r.settle_time, kSpeedSettleMaxS);
  EXPECT_LE(r.final_formation_rms, kSpeedFinalFormationRmsTolM);
  EXPECT_LE(r.final_cross_max, kSpeedFinalCrossTolM);
  EXPECT_EQ(r.nash_not_converged, 0);
}

// --- trajectory virtual vehicles (formation in the phases). ---
constexpr double kTrajectorySettleMaxS = 4.0;           // measured 2.40 s, margin +1.6 s
constexpr double kTrajectoryFinalErrorTolM = 1e-9;      // measured < 1e-11 m (x_e, y_e, formation), margin 100x

TEST(PaperScenario, TrajectoryDefinitionConverges) {
  ScenarioOptions o;
  o.definition = ErrorDefinition::kTrajectory;
  const ScenarioResult r = RunPaperScenario(o);
  Print("paper omega/hold/trajectory w=100", r);
  EXPECT_LE(r.settle_time, kTrajectorySettleMaxS);
  EXPECT_LE(r.final_formation_rms, kTrajectoryFinalErrorTolM);
  EXPECT_LE(r.final_along_max, kTrajectoryFinalErrorTolM);
  EXPECT_LE(r.final_cross_max, kTrajectoryFinalErrorTolM);
}

// --- Where the paper's progress model fails and the speed model does not. ---
constexpr double kDivergedFormationM = 0.1;            // "failed": formation RMS (or |y_e|) at 45 s above this [m]
constexpr double kStrongCouplingSettleMaxS = 15.0;     // speed, w = 1000: measured 11.85 s
constexpr double kStrongCouplingFormationTolM = 1e-6;  // speed, w = 1000: measured 2.73e-8 m, margin ~40x
constexpr double kLargeErrorSettleMaxS = 23.0;         // speed, w = 300, theta_3(0) = -2.5: measured 18.00 s
constexpr double kLargeErrorFormationTolM = 5e-5;      // speed, w = 300, theta_3(0) = -2.5: measured 1.14e-5 m

TEST(ProgressModel, PaperModelFailsForStrongCouplingSpeedModelDoesNot) {
  ScenarioOptions o;
  o.w = 1000.0;
  const ScenarioResult omega = RunPaperScenario(o);
  o.arc_progress = ArcProgress::kSpeed;
  const ScenarioResult speed = RunPaperScenario(o);
  Print("w=1000 omega", omega);
  Print("w=1000 speed", speed);
  EXPECT_GT(omega.final_formation_rms, kDivergedFormationM);  // measured 1.16 m, robots spinning
  EXPECT_EQ(omega.settle_time, INFINITY);
  EXPECT_LE(speed.settle_time, kStrongCouplingSettleMaxS);
  EXPECT_LE(speed.final_formation_rms, kStrongCouplingFormationTolM);
}

TEST(ProgressModel, PaperModelFailsForLargeFormationErrorSpeedModelDoesNot) {
  ScenarioOptions o;
  o.w = 300.0;
  o.start[2][0] = -2.5;  // robot 3 starts 2.5 rad behind robot 2 (s_23(0) = 2.5 m, target 0.52 m)
  const ScenarioResult omega = RunPaperScenario(o);
  o.arc_progress = ArcProgress::kSpeed;
  const ScenarioResult speed = RunPaperScenario(o);
  Print("w=300 theta3=-2.5 omega", omega);
  Print("w=300 theta3=-2.5 speed", speed);
  EXPECT_GT(omega.final_formation_rms, kDivergedFormationM);  // measured 19.1 m
  EXPECT_LE(speed.settle_time, kLargeErrorSettleMaxS);
  EXPECT_LE(speed.final_formation_rms, kLargeErrorFormationTolM);
}

}  // namespace
}  // namespace formsim::control

namespace formsim::control {
namespace {

using testing::RunPaperScenario;
using testing::ScenarioOptions;
using testing::ScenarioResult;

void Row(const char* label, double value, const ScenarioResult& om, const ScenarioResult& sp) {
  std::printf("[sweep] %-12s %8.3g | omega: settle %6.2f s, formation RMS %9.3g m, |y_e| %9.3g m | speed: settle %6.2f s, "
              "formation RMS %9.3g m, |y_e| %9.3g m, Nash <= %d\n",
              label, value, om.settle_time, om.final_formation_rms, om.final_cross_max, sp.settle_time,
              sp.final_formation_rms, sp.final_cross_max, sp.max_nash_iterations);
}

// The table of docs/controller.md: coupling weight w at the paper's start, then the initial formation error
// (robot 3's polar angle) at w = 300. Each row asserts what was measured: which model settles in 45 s.
TEST(ProgressModel, SweepTable) {
  struct Case {
    double w;
    double theta3;
    bool omega_settles;
    bool speed_settles;
  };
  const Case cases[] = {
      {100, -1.0, true, true},    {300, -1.0, true, true},    {1000, -1.0, false, true}, {1e4, -1.0, false, true},
      {1e5, -1.0, false, true},   {300, -1.5, true, true},    {300, -2.0, false, true},  {300, -2.5, false, true},
      {300, -3.0, false, true},
  };
  for (const Case& c : cases) {
    ScenarioOptions o;
    o.w = c.w;
    o.start[2][0] = c.theta3;
    const ScenarioResult om = RunPaperScenario(o);
    o.arc_progress = ArcProgress::kSpeed;
    const ScenarioResult sp = RunPaperScenario(o);
    Row(c.theta3 == -1.0 ? "w" : "theta3(0)", c.theta3 == -1.0 ? c.w : c.theta3, om, sp);
    EXPECT_EQ(om.settle_time < INFINITY, c.omega_settles) << "omega, w " << c.w << " theta3 " << c.theta3;
    EXPECT_EQ(sp.settle_time < INFINITY, c.speed_settles) << "speed, w " << c.w << " theta3 " << c.theta3;
    if (!c.omega_settles) {  // failed, not merely slow: formation or path lost by more than 0.1 m at 45 s
      EXPECT_GT(std::max(om.final_formation_rms, om.final_cross_max), kDivergedFormationM);
    }
  }
}

// Tails and horizons in the paper's scenario (both progress models): all converge; printed for the docs.
TEST(PaperScenario, TailsAndHorizonsTable) {
  for (ArcProgress ap : {ArcProgress::kOmega, ArcProgress::kSpeed})
    for (Tail tail : {Tail::kHold, Tail::kZero})
      for (auto [P, M] : {std::pair{3, 1}, std::pair{10, 5}}) {
        ScenarioOptions o;
        o.arc_progress = ap;
        o.tail = tail;
        o.P = P;
        o.M = M;
        const ScenarioResult r = RunPaperScenario(o);
        std::printf("[tails] %s tail=%s P=%d M=%d: settle %.2f s, formation RMS %.3g m, |y_e| %.3g m, Nash <= %d\n",
                    ToString(ap), ToString(tail), P, M, r.settle_time, r.final_formation_rms, r.final_cross_max,
                    r.max_nash_iterations);
        EXPECT_LE(r.settle_time, kSpeedSettleMaxS);
        EXPECT_EQ(r.nash_not_converged, 0);
      }
}

}  // namespace
}  // namespace formsim::control
