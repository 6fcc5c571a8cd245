// The physics-rate warning (ranges.cpp, docs/physics-rate.md): a Bullet world whose physics.dt is coarser
// than the study supports (kCoarsestAccurateDtS) loads with one warning at the key's place naming the step,
// the limit and the study's figure; at the limit, finer, or on the ideal unicycle plant, no warning.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "formsim/scenario/ranges.hpp"
#include "formsim/scenario/scenario.hpp"

namespace formsim::scenario {
namespace {

// A scripted one-robot world whose physics section is `physics` (a flow mapping's text).
std::string World(const std::string& physics, const std::string& plant = "bullet") {
  const std::string urdf = std::string(FORMSIM_SOURCE_DIR) + "/models/formsim_diffbot.urdf";
  return "duration: 1.0\nplant: " + plant + "\nphysics: " + physics + "\nrobots:\n  - name: r1\n    urdf: " + urdf +
         "\n    command: {type: twist, segments: [{until: 1, v: 0.1}]}\noutput: {trace_rate: 10}\n";
}

int DtWarnings(const Scenario& sc) {
  int n = 0;
  for (const auto& w : sc.warnings) n += w.find("physics.dt") != std::string::npos;
  return n;
}

TEST(PhysicsRate, ACoarserStepThanTheStudySupportsIsWarnedAtItsPlaceWithTheFigure) {
  const Scenario sc = ParseScenario(World("{dt: 0.016666666666666666}"), "coarse.yaml");
  ASSERT_EQ(sc.warnings.size(), 1u);
  const std::string& w = sc.warnings[0];
  EXPECT_NE(w.find("coarse.yaml:3:15: warning: physics.dt 1/60 s is coarser than 1/120 s"), std::string::npos) << w;
  EXPECT_NE(w.find("docs/physics-rate.md"), std::string::npos) << w;
  char figure[32];
  std::snprintf(figure, sizeof figure, "%.6g mm", kFormationRmsBeyondDtLimitMm);
  EXPECT_NE(w.find(figure), std::string::npos) << w;
  // A step that is not 1/n of a second is printed as a number.
  const Scenario odd = ParseScenario(World("{dt: 0.03}"), "odd.yaml");
  ASSERT_EQ(DtWarnings(odd), 1);
  EXPECT_NE(odd.warnings[0].find("physics.dt 0.03 s is coarser"), std::string::npos) << odd.warnings[0];
}

TEST(PhysicsRate, TheLimitItselfFinerStepsAndTheUnicyclePlantAreNotWarned) {
  char limit[40];
  std::snprintf(limit, sizeof limit, "{dt: %.17g}", kCoarsestAccurateDtS);
  EXPECT_EQ(DtWarnings(ParseScenario(World(limit), "limit.yaml")), 0);
  EXPECT_EQ(DtWarnings(ParseScenario(World("{dt: 0.008333333333333333}"), "limit.yaml")), 0);  // 1/120 as written
  EXPECT_EQ(DtWarnings(ParseScenario(World("{dt: 0.004166666666666667}"), "default.yaml")), 0);
  EXPECT_EQ(DtWarnings(ParseScenario(World("{}"), "default.yaml")), 0);                          // the default, 1/240
  EXPECT_EQ(DtWarnings(ParseScenario(World("{dt: 0.001}"), "fine.yaml")), 0);
  EXPECT_EQ(DtWarnings(ParseScenario(World("{dt: 0.016666666666666666}", "unicycle"), "ideal.yaml")), 0);
}

TEST(PhysicsRate, TheLimitIsCoarserThanTheDefaultStep) {
  // Every shipped world runs at the default 1/240 s; the warning must not fire on it.
  EXPECT_GT(kCoarsestAccurateDtS, PhysicsSpec{}.dt);
  EXPECT_GT(kFormationRmsBeyondDtLimitMm, kFormationRmsAtDefaultDtMm);
  EXPECT_GT(kFirstDegradedDtS, kCoarsestAccurateDtS);  // the stated margin: the limit is finer than the degraded step
}

}  // namespace
}  // namespace formsim::scenario
