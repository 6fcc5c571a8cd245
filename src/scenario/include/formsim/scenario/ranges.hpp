// Ranges that keep the physics meaningful (worlds/README.md, 'Ranges'): where single-precision Bullet is
// accurate, and the bounds that keep times and rates convertible to whole physics ticks.
//
// The position limits are measured (tools/measure_precision.py: a formsim_diffbot on a scripted 1 m
// circle, fitted radius against the run at the origin): 0.001 % up to 100 m, 0.01 % at 300 m to 1 km,
// 0.16 % at 3 km, 0.6 % at 5 km, 2.6 % at 20 km, and no circle at all at 100 km (a float's step there is
// 8 mm, about one physics step's travel).
#pragma once
#include <yaml-cpp/yaml.h>

#include "formsim/core/diagnostics.hpp"
#include "formsim/scenario/scenario.hpp"

namespace formsim::scenario {

// Beyond this distance from the origin [m] a warning (radius error > 0.01 %).
inline constexpr double kAccurateCoordinateM = 1000.0;
// Beyond this distance from the origin [m] an input error (radius error 0.3 % and growing fast).
inline constexpr double kMaxCoordinateM = 10000.0;
// Gravity magnitude [m/s^2]: warning above 10 g, error above 100 g.
inline constexpr double kAccurateGravityMps2 = 98.1;
inline constexpr double kMaxGravityMps2 = 981.0;
// Wheel radius and track overrides [m].
inline constexpr double kMinLengthM = 1e-3, kMaxLengthM = 10.0;
// Motor torque override [N*m].
inline constexpr double kMaxTorqueNm = 1e5;
// The coarsest physics step [s] the physics-rate study supports (docs/physics-rate.md, sweeps/physics_rate.yaml,
// 2026-12-22): a Bullet world with a coarser physics.dt is warned, naming the figure below. Scripted circles
// come out within 0.13 mm of v / omega at every step from 1/60 to 1/1000 s, so the radius sets no limit; the
// closed loop does: the paper's world (EKF, Nash DMPC) gives a formation error RMS (worst edge, last 10 s,
// mean of 3 seeds) of 4.7 mm at 1/240 s, 6.1 mm at 1/120 s (every seed settles), 8.1 mm at 1/80 s (1 of 3
// settles) and 24 mm at 1/60 s (none). The limit is 1/120 s: the margin is one step of the study, a factor
// 1.5 in dt, below the coarsest step measured to degrade (1/80 s).
inline constexpr double kCoarsestAccurateDtS = 1.0 / 120.0;
// The study's figures the warning quotes [mm]: the paper world's formation error RMS at 1/80 s, the first
// studied step coarser than the limit, and at the default 1/240 s.
inline constexpr double kFormationRmsBeyondDtLimitMm = 8.1;
inline constexpr double kFormationRmsAtDefaultDtMm = 4.7;
inline constexpr double kFirstDegradedDtS = 1.0 / 80.0;
// Longest time [s] and slowest rate [Hz] any key may give: a day, so that every tick count fits.
inline constexpr double kMaxTimeS = 86400.0;
inline constexpr double kMinRateHz = 1.0 / kMaxTimeS;

// Records errors and warnings for values outside the ranges. `root` is the parsed file (for locations).
void CheckRanges(const YAML::Node& root, const Scenario& sc, Diagnostics& diags);

}  // namespace formsim::scenario
