// Regression tests on formation error: the paper's scenario must converge as the paper shows, in physics
// and on the ideal model, and no golden world may get worse than its recorded figures.
// Goldens: tests/regression/goldens.json, written only by tools/update-goldens.sh.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <map>

#include "formsim/core/atomic_file.hpp"
#include "formsim/runner/runner.hpp"

namespace formsim::runner {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
const fs::path kSource = FORMSIM_SOURCE_DIR;

// The paper's scenario in Bullet (own robot, defaults). Issue bounds: formation RMS < 0.02 m, settle < 35 s,
// |y_e| RMS < 0.02 m over the last 10 s. Measured at the commit that set these: formation RMS 2.2 / 5.7 mm,
// settle 19.0 / 27.2 s, y_e RMS 4.1-8.7 mm. Bounds are measured x ~1.7 (errors) and +5 s (settle).
constexpr double kPaperFormationRmsMaxM = 0.010;
constexpr double kPaperSettleMaxS = 32.0;
constexpr double kPaperYeRmsMaxM = 0.015;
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

Json RunWorld(const std::string& name, const std::string& out_name) {
  const PreparedWorld w = Prepare((kSource / "worlds" / (name + ".yaml")).string());
  const fs::path dir = fs::temp_directory_path() / ("formsim_regression_" + out_name);
  fs::remove_all(dir);
  const RunResult r = Run(w, {dir.string()});
  EXPECT_EQ(r.status, "complete");
  return Json::parse(ReadFile((dir / "summary.json").string()));
}

const Json& Goldens() {
  static const Json g = Json::parse(ReadFile((kSource / "tests" / "regression" / "goldens.json").string()));
  return g;
}

TEST(PaperScenario, BulletConvergesAsThePaperShows) {
  const Json s = RunWorld("paper_three_robots", "paper_bullet");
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
  EXPECT_EQ(s["nash"]["not_converged_steps"].get<long long>(), 0);
}

TEST(Goldens, NoGoldenWorldGetsWorse) {
  std::map<std::string, std::map<std::string, Json>> measured;
  for (const auto& [world, golden] : Goldens()["worlds"].items()) {
    const auto m = Metrics(RunWorld(world, "golden_" + world));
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
  const fs::path a = fs::temp_directory_path() / "formsim_det_paper_a", b = fs::temp_directory_path() / "formsim_det_paper_b";
  fs::remove_all(a);
  fs::remove_all(b);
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
