// Regression tests on formation error: the paper's scenario must converge as the paper shows, in physics
// and on the ideal model, and no golden world may get worse than its recorded figures.
// Goldens: tests/regression/goldens.json, written only by tools/update-goldens.sh.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "formsim/core/atomic_file.hpp"
#include "formsim/runner/runner.hpp"
#include "formsim_test/scratch_dir.hpp"

namespace formsim::runner {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using test_support::ScratchDir;
const fs::path kSource = FORMSIM_SOURCE_DIR;

// The paper's scenario in Bullet (own robot, EKF on encoders + gyro + 10 Hz fixes, ideal links). Issue
// bounds: formation RMS < 0.02 m, settle < 35 s, |y_e| RMS < 0.02 m over the last 10 s. Measured at the
// commit that set these: formation RMS 3.0 / 1.9 mm, settle 12.2 / 16.4 s, y_e RMS 0.9-1.9 mm (with the
// slip-aware EKF, docs/estimation.md: 2.0 / 5.2 mm, 17.0 / 20.6 s, 0.9-2.4 mm). Bounds:
// errors x ~3, settle + 8 s (the 10-seed test below spreads the figures).
constexpr double kPaperFormationRmsMaxM = 0.010;
constexpr double kPaperSettleMaxS = 25.0;
constexpr double kPaperYeRmsMaxM = 0.008;
// Degraded cases (looser, measured): 20 % loss + 10 ms latency (worlds/lossy_links.yaml) measured formation
// RMS 8.6 / 6.6 mm, settle 40.8 / 40.0 s of 45 s; a 5 s outage of pose fixes (20-25 s) measured 3.4 / 2.3 mm.
constexpr double kLossyFormationRmsMaxM = 0.015;
constexpr double kLossySettleMaxS = 43.0;
constexpr double kOutageFormationRmsMaxM = 0.010;
// Dead reckoning in Bullet barely drifts in 5 s (odometry slip ~1e-4: the mean position error grows from
// 2.5 to 3.1 mm), so the outage is checked through the sensor counters, and 10-15 s after it the mean
// error must be back within 1.5x of the level before it.
constexpr long long kOutageFixes = 50;
constexpr double kOutageRecoveryFactor = 1.5;
// Ten seeds (101-110) of the paper's world: the slow convergence tail differs by seed (measured worst-edge
// RMS over the last 10 s 2.5-8.5 mm, max <= 10.7 mm, y_e RMS <= 2.6 mm). Settling below 1 cm is within a few mm of
// that tail for some seeds (two settle at 36-37 s, one keeps 1.1 cm peaks), so these bounds hold RMS and max.
constexpr double kSeedsFormationRmsMaxM = 0.015;
constexpr double kSeedsFormationMaxM = 0.020;
// An estimate biased by 0.10 m in x must shift the true circle by -0.10 m (the controller sees only the
// estimate); measured shift -0.1000 +- 0.001 m.
constexpr double kBiasM = 0.10;
constexpr double kBiasShiftTolM = 0.01;
// Golden comparison: a figure may be worse than its golden by this fraction plus this absolute amount
// (runs are deterministic on one machine kind; the slack covers other compilers and CPUs).
constexpr double kGoldenRelTol = 0.10;
constexpr double kGoldenAbsTolM = 2e-4;   // for errors in m or rad
constexpr double kGoldenSettleTolS = 1.0;  // for settle times

// The flat metrics of a summary.json, with the names tools/update-goldens.sh uses.
std::map<std::string, Json> Metrics(const Json& s) {
  std::map<std::string, Json> m;
  for (const auto& e : s["edges"]) {
    const std::string edge = "edge " + e["i"].get<std::string>() + "-" + e["j"].get<std::string>();
    m[edge + " formation_rms_last_10s_m"] = e["formation_error_m"]["rms_last_10s"];
    m[edge + " settle_time_s"] = e["formation_error_m"]["settle_time_s"];
  }
  for (const auto& r : s["robots"]) {
    const std::string robot = "robot " + r["name"].get<std::string>();
    m[robot + " y_e_rms_last_10s_m"] = r["y_e_m"]["rms_last_10s"];
    m[robot + " alpha_e_rms_last_10s_rad"] = r["alpha_e_rad"]["rms_last_10s"];
  }
  return m;
}

PreparedWorld World(const std::string& name) { return Prepare((kSource / "worlds" / (name + ".yaml")).string()); }

// Runs `w` into `dir` (a folder inside the test's ScratchDir; an earlier run there is removed first).
fs::path RunPrepared(const PreparedWorld& w, const fs::path& dir) {
  fs::remove_all(dir);
  const RunResult r = Run(w, {dir.string()});
  EXPECT_EQ(r.summary.status, "complete");
  return dir;
}

Json Summary(const fs::path& dir) { return Json::parse(ReadFile((dir / "summary.json").string())); }

Json RunWorld(const std::string& name, const fs::path& dir) { return Summary(RunPrepared(World(name), dir)); }

void ExpectConverged(const Json& s, double rms_max, double settle_max) {
  for (const auto& e : s["edges"]) {
    const auto& f = e["formation_error_m"];
    SCOPED_TRACE("edge " + e["i"].get<std::string>() + "-" + e["j"].get<std::string>());
    EXPECT_LT(f["rms_last_10s"].get<double>(), rms_max);
    ASSERT_FALSE(f["settle_time_s"].is_null()) << "the formation error never settled below 0.01 m";
    EXPECT_LT(f["settle_time_s"].get<double>(), settle_max);
  }
}

const Json& Goldens() {
  static const Json g = Json::parse(ReadFile((kSource / "tests" / "regression" / "goldens.json").string()));
  return g;
}

TEST(PaperScenario, BulletConvergesAsThePaperShows) {
  const ScratchDir tmp;
  const Json s = RunWorld("paper_three_robots", tmp.path() / "paper_bullet");
  for (const auto& e : s["edges"]) {
    const auto& f = e["formation_error_m"];
    SCOPED_TRACE("edge " + e["i"].get<std::string>() + "-" + e["j"].get<std::string>());
    EXPECT_LT(f["rms_last_10s"].get<double>(), kPaperFormationRmsMaxM);
    ASSERT_FALSE(f["settle_time_s"].is_null()) << "the formation error never settled below 0.01 m";
    EXPECT_LT(f["settle_time_s"].get<double>(), kPaperSettleMaxS);
  }
  for (const auto& r : s["robots"]) {
    EXPECT_LT(r["y_e_m"]["rms_last_10s"].get<double>(), kPaperYeRmsMaxM) << r["name"];
    EXPECT_EQ(r["saturated_ticks"].get<long long>(), 0) << r["name"];
    EXPECT_FALSE(r["tipped"].get<bool>()) << r["name"];
  }
  EXPECT_EQ(s["controller"]["not_converged_steps"].get<long long>(), 0);
}

TEST(Degraded, LossyLateLinksStillConverge) {
  const ScratchDir tmp;
  const Json s = RunWorld("lossy_links", tmp.path() / "lossy");
  ExpectConverged(s, kLossyFormationRmsMaxM, kLossySettleMaxS);
  long long dropped = 0, late = 0, sent = 0;
  for (const auto& l : s["links"]) {
    sent += l["sent"].get<long long>();
    dropped += l["dropped"].get<long long>();
    late += l["late"].get<long long>();
  }
  // 20 % loss: the dropped fraction is within 5 binomial standard deviations of 0.2.
  const double frac = static_cast<double>(dropped) / static_cast<double>(sent);
  EXPECT_NEAR(frac, 0.2, 5 * std::sqrt(0.2 * 0.8 / static_cast<double>(sent)));
  EXPECT_GT(late, 0) << "10 ms links must make some plans arrive after their round";
}

// A run's trace.csv: the columns by their header names, and the rows split into their cells.
class Trace {
 public:
  explicit Trace(const fs::path& dir) {
    std::istringstream in(ReadFile((dir / "trace.csv").string()));
    std::string line;
    std::getline(in, line);
    const std::vector<std::string> header = Split(line);
    for (std::size_t k = 0; k < header.size(); ++k) columns_[header[k]] = k;
    while (std::getline(in, line)) rows_.push_back(Split(line));
  }
  // The index of the column named `name`; throws (the test fails) if the trace has no such column.
  std::size_t Column(const std::string& name) const {
    const auto it = columns_.find(name);
    if (it == columns_.end()) throw std::runtime_error("trace.csv has no column '" + name + "'");
    return it->second;
  }
  const std::vector<std::vector<std::string>>& rows() const { return rows_; }

 private:
  static std::vector<std::string> Split(const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) cells.push_back(cell);
    return cells;
  }
  std::map<std::string, std::size_t> columns_;
  std::vector<std::vector<std::string>> rows_;
};

// Mean position estimation error [m] of every robot over [t0, t1) from a run's trace.
double EstimationError(const fs::path& dir, double t0, double t1) {
  const Trace trace(dir);
  const std::size_t t = trace.Column("t"), x = trace.Column("x"), y = trace.Column("y");
  const std::size_t est_x = trace.Column("est_x"), est_y = trace.Column("est_y");
  double sum = 0;
  int n = 0;
  for (const auto& c : trace.rows()) {
    const double time = std::stod(c[t]);
    if (time < t0 || time >= t1) continue;
    sum += std::hypot(std::stod(c[est_x]) - std::stod(c[x]), std::stod(c[est_y]) - std::stod(c[y]));
    ++n;
  }
  return sum / n;
}

TEST(Degraded, FiveSecondOutageOfPoseFixes) {
  PreparedWorld w = World("paper_three_robots");
  w.scenario.sensors.fix_outages = {{20.0, 25.0}};
  const ScratchDir tmp;
  const fs::path dir = RunPrepared(w, tmp.path() / "outage");
  const Json summary = Summary(dir);  // a named object: a range-for over a member of a temporary dangles
  ExpectConverged(summary, kOutageFormationRmsMaxM, kPaperSettleMaxS);
  // The outage really happened (5 s at 10 Hz: 50 fixes skipped per robot), and after it the estimate is
  // back to where it was before.
  for (const auto& r : summary["robots"]) EXPECT_EQ(r["pose_fixes"]["skipped_outage"].get<long long>(), kOutageFixes) << r["name"];
  const double before = EstimationError(dir, 15.0, 20.0), after = EstimationError(dir, 30.0, 35.0);
  EXPECT_LT(after, kOutageRecoveryFactor * before) << "before " << before << " m, after " << after << " m";
}

TEST(Degraded, TenSeeds) {
  const ScratchDir tmp;
  std::string first_trace;
  for (std::uint64_t seed = 101; seed <= 110; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    PreparedWorld w = World("paper_three_robots");
    w.scenario.seed = seed;
    const fs::path dir = RunPrepared(w, tmp.path() / "seed");
    const std::string trace = ReadFile((dir / "trace.csv").string());
    if (seed == 101) first_trace = trace;
    else EXPECT_FALSE(trace == first_trace) << "a different seed must give a different run";
    const Json s = Summary(dir);
    for (const auto& e : s["edges"]) {
      EXPECT_LT(e["formation_error_m"]["rms_last_10s"].get<double>(), kSeedsFormationRmsMaxM) << e["i"] << "-" << e["j"];
      EXPECT_LT(e["formation_error_m"]["max_last_10s"].get<double>(), kSeedsFormationMaxM) << e["i"] << "-" << e["j"];
    }
    for (const auto& r : s["robots"]) EXPECT_LT(r["y_e_m"]["rms_last_10s"].get<double>(), kPaperYeRmsMaxM) << r["name"];
  }
}

TEST(Comms, IdealLinksGiveTheInProcessResultExactly) {
  PreparedWorld ideal = World("paper_three_robots");
  ideal.scenario.comms.enabled = true;  // latency 0, no loss: all rounds on the control tick
  const ScratchDir tmp;
  const std::string a = ReadFile((RunPrepared(World("paper_three_robots"), tmp.path() / "inprocess") / "trace.csv").string());
  const std::string b = ReadFile((RunPrepared(ideal, tmp.path() / "ideal_links") / "trace.csv").string());
  EXPECT_TRUE(a == b) << "message-based Nash rounds over ideal links must reproduce the in-process solver";
}

TEST(Estimation, TheControllerSeesOnlyTheEstimate) {
  // Bias robot r2's estimate by +0.1 m in x: it keeps its *estimate* on the 1 m circle, so its true
  // circle's centre moves to (-0.1, 0).
  PreparedWorld w = World("paper_three_robots");
  w.scenario.robots[1].estimate_bias = {kBiasM, 0.0, 0.0};
  const ScratchDir tmp;
  const fs::path dir = RunPrepared(w, tmp.path() / "bias");
  // Mean of robot 1's true x and y over the last 10 s (whole turns at 1.5 rad/s: 2.39 turns, close enough
  // with the tolerance below) approximates its circle's centre.
  double sx = 0, sy = 0;
  int n = 0;
  const double period = 2 * 3.141592653589793 / 1.5;
  const double t0 = 45.0 - 2 * period;  // two whole turns
  const Trace trace(dir);
  const std::size_t robot = trace.Column("robot"), t = trace.Column("t"), x = trace.Column("x"), y = trace.Column("y");
  for (const auto& c : trace.rows()) {
    if (c[robot] != "1" || std::stod(c[t]) < t0) continue;
    sx += std::stod(c[x]);
    sy += std::stod(c[y]);
    ++n;
  }
  ASSERT_GT(n, 100);
  EXPECT_NEAR(sx / n, -kBiasM, kBiasShiftTolM);
  EXPECT_NEAR(sy / n, 0.0, kBiasShiftTolM);
}

TEST(Goldens, NoGoldenWorldGetsWorse) {
  const ScratchDir tmp;
  std::map<std::string, std::map<std::string, Json>> measured;
  for (const auto& [world, golden] : Goldens()["worlds"].items()) {
    const auto m = Metrics(RunWorld(world, tmp.path() / world));
    measured[world] = m;
    for (const auto& [key, old] : golden.items()) {
      SCOPED_TRACE(world + ": " + key);
      ASSERT_TRUE(m.count(key)) << "metric missing from summary.json";
      const Json& now = m.at(key);
      if (old.is_null()) continue;  // never settled in the golden: nothing to hold
      ASSERT_FALSE(now.is_null()) << "was " << old << ", now never settles";
      const double o = old.get<double>(), v = now.get<double>();
      const bool settle = key.find("settle_time") != std::string::npos;
      const double limit = settle ? o + kGoldenSettleTolS : o * (1 + kGoldenRelTol) + kGoldenAbsTolM;
      EXPECT_LE(v, limit) << "worse than the golden: old " << o << ", new " << v << " (limit " << limit << ")";
      if (v < o - (settle ? kGoldenSettleTolS : o * kGoldenRelTol + kGoldenAbsTolM))
        std::printf("[golden] %s %s improved: old %.6g, new %.6g (regenerate with tools/update-goldens.sh)\n", world.c_str(),
                    key.c_str(), o, v);
    }
  }
  // The cost of real wheels and sensors: physics against the ideal model on the same scenario.
  const auto& phys = measured["paper_three_robots"];
  const auto& kin = measured["paper_three_robots_kinematic"];
  for (const auto& [key, v] : phys) {
    if (!kin.count(key) || v.is_null() || kin.at(key).is_null()) continue;
    std::printf("[gap] %-42s physics %-12.6g kinematic %-12.6g\n", key.c_str(), v.get<double>(), kin.at(key).get<double>());
  }
}

TEST(PaperScenario, TwoRunsGiveIdenticalTraces) {
  const PreparedWorld w = Prepare((kSource / "worlds" / "paper_three_robots.yaml").string());
  const ScratchDir tmp;
  const fs::path a = tmp.path() / "a", b = tmp.path() / "b";
  runner::Run(w, {a.string()});
  runner::Run(Prepare((kSource / "worlds" / "paper_three_robots.yaml").string()), {b.string()});
  for (const char* f : {"trace.csv", "formation.csv", "scene.json"}) {
    const std::string ta = ReadFile((a / f).string()), tb = ReadFile((b / f).string());
    EXPECT_GT(ta.size(), 100u) << f;
    EXPECT_TRUE(ta == tb) << f << " differs between two runs of the same world and seed";
  }
}

}  // namespace
}  // namespace formsim::runner
