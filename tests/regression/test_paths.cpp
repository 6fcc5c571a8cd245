// Formations along paths other than the paper's circles (docs/paths.md): an open lane brings the formation to
// rest at its end, robots keep to their offsets from the base path, the kinematic twins follow their paths to
// rounding on straight stretches, and every shipped controller converges on a path whose curvature changes sign.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "formsim/core/atomic_file.hpp"
#include "formsim/runner/formation_geometry.hpp"
#include "formsim/runner/runner.hpp"
#include "formsim_test/scratch_dir.hpp"

namespace formsim::runner {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
const fs::path kSource = FORMSIM_SOURCE_DIR;

// At rest: the robots' speeds over the last second of lane_wedge below this [m/s] (measured 5.4e-4 m/s: what
// the controllers answer the EKF's noise with; 0.01 m/s is under a twentieth of a wheel turn per second).
constexpr double kRestSpeedMps = 0.01;
// The wedge's front robot comes to rest within this of the lane's end [m] (measured 0.063 m past it on seed 1:
// the robots start ahead of their places, and the reference stops with the formation's mean place; 0.3 m
// leaves 4x that).
constexpr double kRestAtEndM = 0.3;
// Robots on their own paths, the parallels at their offsets: |lateral distance| over the last 10 s of the
// Bullet worlds below this [m] (measured 3.4 mm at most, corner_column, over the five path worlds, seed 1: 3x).
constexpr double kOnOwnPathM = 0.010;
// The kinematic twins of the worlds without clothoid-only corners converge to rounding: formation error and
// cross-track error at the end below this [m] (measured 1e-9 m and less).
constexpr double kTwinExactM = 1e-6;
// Every controller on figure_eight converges: formation RMS over the last 10 s below this [m] (measured at most
// 2.4 mm over 5 seeds and the four controllers, sweeps/path_controllers.yaml).
constexpr double kControllersRmsM = 0.006;

struct Row {
  double t, x, y, v;
  int robot;
};

std::vector<Row> ReadTrace(const fs::path& dir) {
  std::ifstream in(dir / "trace.csv");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> cols;
  for (std::stringstream h(line); std::getline(h, line, ',');) cols.push_back(line);
  auto col = [&](const char* name) { return static_cast<std::size_t>(std::find(cols.begin(), cols.end(), name) - cols.begin()); };
  const std::size_t ct = col("t"), cr = col("robot"), cx = col("x"), cy = col("y"), cv = col("v");
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    for (std::stringstream s(line); std::getline(s, line, ',');) cells.push_back(line);
    rows.push_back({std::stod(cells[ct]), std::stod(cells[cx]), std::stod(cells[cy]), std::stod(cells[cv]), std::stoi(cells[cr])});
  }
  return rows;
}

Json Summary(const fs::path& dir) { return Json::parse(ReadFile((dir / "summary.json").string())); }

TEST(Paths, AnOpenLaneBringsTheFormationToRestAtItsEnd) {
  const test_support::ScratchDir tmp;
  const PreparedWorld w = Prepare((kSource / "worlds" / "lane_wedge.yaml").string());
  const RunResult r = runner::Run(w, {(tmp.path() / "lane").string()});
  ASSERT_EQ(r.summary.status, "complete");
  const FormationGeometry g = MakeFormationGeometry(w.scenario);
  const double stop = g.reference.StopTime();
  EXPECT_LT(stop, w.scenario.duration - 10.0);  // the last 10 s are at rest
  const auto rows = ReadTrace(tmp.path() / "lane");
  const double end = rows.back().t;
  double front = -1e9, fastest = 0.0;
  for (const Row& q : rows) {
    if (q.t < end - 1.0) continue;
    EXPECT_LT(std::abs(q.v), kRestSpeedMps) << "robot " << q.robot << " at t = " << q.t;
    fastest = std::max(fastest, std::abs(q.v));
    if (q.robot == 0) front = std::max(front, q.x);  // the lane runs along +x from the origin
  }
  std::printf("[measured] lane_wedge at rest: front robot at x = %.4f m (lane end %.1f m), speeds <= %.2e m/s\n", front,
              w.scenario.formation.base->length(), fastest);
  EXPECT_NEAR(front, w.scenario.formation.base->length(), kRestAtEndM);
  const Json s = Summary(tmp.path() / "lane");
  EXPECT_EQ(s["verdict"]["status"], "converged");  // in formation, at rest
}

TEST(Paths, RobotsKeepToTheirOffsetsFromTheBasePath) {
  const test_support::ScratchDir tmp;
  for (const char* name : {"lane_wedge", "corner_column", "lane_change", "track_loop", "figure_eight"}) {
    SCOPED_TRACE(name);
    const PreparedWorld w = Prepare((kSource / "worlds" / (std::string(name) + ".yaml")).string());
    const fs::path dir = tmp.path() / name;
    ASSERT_EQ(runner::Run(w, {dir.string()}).summary.status, "complete");
    const FormationGeometry g = MakeFormationGeometry(w.scenario);
    std::vector<double> hint(g.paths.size(), std::nan(""));
    double worst = 0.0;
    const auto rows = ReadTrace(dir);
    for (const Row& q : rows) {
      const auto i = static_cast<std::size_t>(q.robot);
      const path::Foot f = g.paths[i].Project({q.x, q.y}, hint[i]);
      hint[i] = f.param;
      if (q.t >= rows.back().t - 10.0) worst = std::max(worst, std::abs(f.lateral));
    }
    std::printf("[measured] %s: robots at most %.4f m from their own paths over the last 10 s\n", name, worst);
    EXPECT_LT(worst, kOnOwnPathM);
  }
}

TEST(Paths, KinematicTwinsFollowStraightAndSingleCornerPathsToRounding) {
  const test_support::ScratchDir tmp;
  for (const char* name : {"lane_wedge_kinematic", "corner_column_kinematic", "lane_change_kinematic"}) {
    SCOPED_TRACE(name);
    const RunResult r = runner::Run(Prepare((kSource / "worlds" / (std::string(name) + ".yaml")).string()), {(tmp.path() / name).string()});
    ASSERT_EQ(r.summary.status, "complete");
    const Json s = Summary(tmp.path() / name);
    for (const auto& e : s["edges"]) EXPECT_LT(std::abs(e["formation_error_m"]["final"].get<double>()), kTwinExactM);
    for (const auto& q : s["robots"]) EXPECT_LT(std::abs(q["y_e_m"]["final"].get<double>()), kTwinExactM);
  }
}

TEST(Paths, EveryShippedControllerConvergesWhereTheCurvatureChangesSign) {
  const test_support::ScratchDir tmp;
  for (const char* type : {"nash_dmpc", "centralized_mpc", "consensus", "leader_follower"}) {
    SCOPED_TRACE(type);
    const PreparedWorld w = Prepare((kSource / "worlds" / "figure_eight.yaml").string(), {scenario::ParseOverride(std::string("controller.type=") + type, {})});
    const fs::path dir = tmp.path() / type;
    ASSERT_EQ(runner::Run(w, {dir.string()}).summary.status, "complete");
    const Json s = Summary(dir);
    EXPECT_EQ(s["verdict"]["status"], "converged");
    for (const auto& e : s["edges"]) EXPECT_LT(e["formation_error_m"]["rms_last_10s"].get<double>(), kControllersRmsM);
  }
}

}  // namespace
}  // namespace formsim::runner
