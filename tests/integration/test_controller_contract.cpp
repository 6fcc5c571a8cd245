// The contract every shipped controller keeps, run per controller on the paper's world (Bullet, EKF):
// it acts only on the belief (a bias injected into one robot's estimate moves that robot's true circle by
// the opposite amount), it is deterministic (two runs, identical trace bytes), every controller writes the
// same summary schema, and when a neighbour's messages stop arriving (every message lost) the run still
// completes with the losses counted; every robot travels forwards along its circle. The example plug-in
// (examples/controllers/, built in this test suite as test_plugin_follower) goes through the same checks on
// the same world, loaded as a world names it.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "formsim/core/atomic_file.hpp"
#include "formsim/runner/runner.hpp"
#include "formsim_test/scratch_dir.hpp"

namespace formsim::runner {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
const fs::path kSource = FORMSIM_SOURCE_DIR;

// A +0.10 m bias in robot r2's believed x must move its true circle's centre by -0.10 m in x (the
// controller steers its belief onto the circle). Measured on the Nash DMPC: -0.1000 +- 0.001 m
// (tests/regression); 0.02 m allows the baselines' looser tracking.
constexpr double kBiasM = 0.10;
constexpr double kBiasShiftTolM = 0.02;
constexpr double kFitWindowS = 10.0;  // the circle is fitted over the last 10 s of a 45 s run

struct Case {
  const char* world;
  bool exchanges_messages;
  const char* name = nullptr;  // the test's name when it is not the world's
  bool plugin = false;         // the world's controller replaced by the example plug-in
};
void PrintTo(const Case& c, std::ostream* os) { *os << (c.name ? c.name : c.world); }

// `s` with its controller section replaced by {type: plugin, library: the example plug-in} (default params),
// as tests/integration/plugin_world.sh writes it.
void UsePlugin(std::string& s) {
  const auto c = s.find("\ncontroller:\n");
  std::size_t end = c + 13;
  while (end < s.size() && (s[end] == ' ' || s[end] == '#')) end = s.find('\n', end) + 1;  // the indented block
  s.replace(c + 1, end - c - 1, std::string("controller:\n  type: plugin\n  period: 0.15\n  library: ") +
                                    FORMSIM_TEST_PLUGIN + "\n");
}

// The world's text with absolute model paths (so it can live in a scratch folder) and `edit` applied.
std::string WorldText(const Case& k, const std::function<void(std::string&)>& edit) {
  std::string s = ReadFile((kSource / "worlds" / (std::string(k.world) + ".yaml")).string());
  const std::string from = "urdf: ../models/", to = "urdf: " + (kSource / "models").string() + "/";
  for (std::size_t p; (p = s.find(from)) != std::string::npos;) s.replace(p, from.size(), to);
  const auto e = s.find("\nexpect:");  // thresholds belong to the unmodified world
  if (e != std::string::npos) s.resize(e + 1);
  if (k.plugin) UsePlugin(s);
  edit(s);
  return s;
}

fs::path RunText(const std::string& text, const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path world = dir / "world.in.yaml";
  std::ofstream(world) << text;
  Run(Prepare(world.string()), {(dir / "run").string()});
  return dir / "run";
}

// Centre x of an algebraic (Kasa) circle fit to robot `robot`'s true positions over the last window.
double CircleCentreX(const fs::path& run, int robot) {
  std::istringstream in(ReadFile((run / "trace.csv").string()));
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  for (std::istringstream h(line); std::getline(h, line, ',');) header.push_back(line);
  auto col = [&](const char* name) { return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin()); };
  const std::size_t ct = col("t"), cr = col("robot"), cx = col("x"), cy = col("y");
  std::vector<std::array<double, 3>> pts;  // t, x, y
  for (std::string row; std::getline(in, row);) {
    std::vector<std::string> c;
    for (std::istringstream r(row); std::getline(r, line, ',');) c.push_back(line);
    if (std::stoi(c[cr]) == robot) pts.push_back({std::stod(c[ct]), std::stod(c[cx]), std::stod(c[cy])});
  }
  Eigen::MatrixXd A(0, 3);
  Eigen::VectorXd b(0);
  const double t_end = pts.back()[0];
  for (const auto& p : pts) {
    if (p[0] < t_end - kFitWindowS) continue;
    A.conservativeResize(A.rows() + 1, 3);
    b.conservativeResize(b.size() + 1);
    A.row(A.rows() - 1) << 2 * p[1], 2 * p[2], 1.0;
    b(b.size() - 1) = p[1] * p[1] + p[2] * p[2];
  }
  return A.colPivHouseholderQr().solve(b)(0);
}

class ControllerContract : public testing::TestWithParam<Case> {};

TEST_P(ControllerContract, ActsOnlyOnItsBelief) {
  test_support::ScratchDir tmp;
  const std::string w = GetParam().world;
  const fs::path plain = RunText(WorldText(GetParam(), [](std::string&) {}), tmp.path() / "plain");
  const fs::path biased = RunText(WorldText(GetParam(), [](std::string& s) {
    const std::string r2 = "  - name: r2\n";
    s.insert(s.find(r2) + r2.size(), "    estimate_bias: {x: 0.10, y: 0.0, yaw: 0.0}\n");
  }), tmp.path() / "biased");
  const double shift = CircleCentreX(biased, 1) - CircleCentreX(plain, 1);
  EXPECT_NEAR(shift, -kBiasM, kBiasShiftTolM) << w;
}

TEST_P(ControllerContract, TwoRunsGiveIdenticalTraceBytes) {
  test_support::ScratchDir tmp;
  const std::string text = WorldText(GetParam(), [](std::string&) {});
  const fs::path a = RunText(text, tmp.path() / "a"), b = RunText(text, tmp.path() / "b");
  const std::string ta = ReadFile((a / "trace.csv").string());
  ASSERT_GT(ta.size(), 100000u);
  EXPECT_TRUE(ta == ReadFile((b / "trace.csv").string()));
}

TEST_P(ControllerContract, WritesTheCommonSummarySchema) {
  test_support::ScratchDir tmp;
  const fs::path run = RunText(WorldText(GetParam(), [](std::string&) {}), tmp.path() / "s");
  const Json s = Json::parse(ReadFile((run / "summary.json").string()));
  for (const char* k : {"status", "edges", "robots", "controller", "verdict", "estimator"}) EXPECT_TRUE(s.contains(k)) << k;
  const Json& c = s["controller"];
  for (const char* k : {"type", "centralized", "steps", "iterations_mean", "iterations_max", "not_converged_steps",
                        "messages_sent", "time_per_step_us", "time_per_step_mean_us"})
    EXPECT_TRUE(c.contains(k)) << k;
  EXPECT_GT(c["time_per_step_us"].get<double>(), 0.0);
  // Messages: one per neighbour edge per send. A controller that exchanges messages sends at least one per
  // control step (the leader-follower's leader alone: 2 edges x 300 steps), a centralized one none.
  if (GetParam().exchanges_messages) EXPECT_GE(c["messages_sent"].get<long long>(), 300);
  else EXPECT_EQ(c["messages_sent"].get<long long>(), 0);
  EXPECT_TRUE(c.contains(c["type"].get<std::string>())) << "its own section";
  EXPECT_EQ(c["steps"].get<long long>(), 300);  // control ticks 0, 36, ..., 10764 of the 45 s run (none on the last tick)
  for (const Json& r : s["robots"])
    for (const char* k : {"x_e_m", "y_e_m", "alpha_e_rad", "estimation_error_rms_m", "pose_fixes", "saturated_ticks"})
      EXPECT_TRUE(r.contains(k)) << k;
  for (const Json& e : s["edges"]) EXPECT_TRUE(e.contains("verdict"));
}

TEST_P(ControllerContract, NeighboursThatFallSilentAreCountedNotFatal) {
  if (!GetParam().exchanges_messages) GTEST_SKIP() << "a centralized controller exchanges no messages";
  test_support::ScratchDir tmp;
  const fs::path run = RunText(WorldText(GetParam(), [](std::string& s) {
    const auto c = s.find("\ncomms:");
    const std::string comms = "\ncomms:\n  latency: 0.0\n  loss: 1.0\n";
    if (c == std::string::npos) s += comms.substr(1);
    else s.replace(c, s.find("\noutput:") - c, comms.substr(0, comms.size() - 1));
  }), tmp.path() / "silent");
  const Json s = Json::parse(ReadFile((run / "summary.json").string()));
  EXPECT_EQ(s["status"], "complete");
  ASSERT_TRUE(s.contains("links"));
  long long sent = 0, dropped = 0;
  for (const Json& l : s["links"]) {
    sent += l["sent"].get<long long>();
    dropped += l["dropped"].get<long long>();
  }
  EXPECT_GT(sent, 0);
  EXPECT_EQ(dropped, sent);  // every message lost, every one counted
  EXPECT_EQ(s["controller"]["messages_sent"].get<long long>(), sent);  // the controller's count is the links'
}

// Every robot travels forwards along its circle, heading on the tangent: after kForwardFromS its true speed
// is > 0 and over the last 10 s |alpha_e| < kAlphaMaxRad. The example plug-in broke this until its feedback
// signs were fixed (it drove backwards round the circle, alpha_e = pi, v = -3 m/s). Measured with the fix:
// speed >= 1.43 m/s after 2 s, |alpha_e| <= 0.0096 rad over the last 10 s (the plug-in, slip-aware EKF).
constexpr double kForwardFromS = 5.0;
constexpr double kAlphaMaxRad = 0.05;

TEST_P(ControllerContract, TravelsForwardsAlongItsCircle) {
  test_support::ScratchDir tmp;
  const fs::path run = RunText(WorldText(GetParam(), [](std::string&) {}), tmp.path() / "forwards");
  std::istringstream in(ReadFile((run / "trace.csv").string()));
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  for (std::istringstream h(line); std::getline(h, line, ',');) header.push_back(line);
  auto col = [&](const char* name) { return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin()); };
  const std::size_t ct = col("t"), cv = col("v"), ca = col("alpha_e");
  ASSERT_LT(ca, header.size());
  double min_v = 1e9, max_alpha_last = 0.0;
  std::vector<std::array<double, 3>> rows;  // t, v, alpha_e
  for (std::string row; std::getline(in, row);) {
    std::vector<std::string> c;
    for (std::istringstream r(row); std::getline(r, line, ',');) c.push_back(line);
    rows.push_back({std::stod(c[ct]), std::stod(c[cv]), std::stod(c[ca])});
  }
  ASSERT_FALSE(rows.empty());
  const double t_end = rows.back()[0];
  for (const auto& r : rows) {
    if (r[0] > kForwardFromS) min_v = std::min(min_v, r[1]);
    if (r[0] > t_end - kFitWindowS) max_alpha_last = std::max(max_alpha_last, std::abs(r[2]));
  }
  EXPECT_GT(min_v, 0.0);
  EXPECT_LT(max_alpha_last, kAlphaMaxRad);
}

INSTANTIATE_TEST_SUITE_P(Shipped, ControllerContract,
                         testing::Values(Case{"paper_three_robots", true}, Case{"paper_centralized_mpc", false},
                                         Case{"paper_consensus", true}, Case{"paper_leader_follower", true},
                                         Case{"paper_three_robots", true, "example_plugin", true}),
                         [](const testing::TestParamInfo<Case>& i) {
                           return std::string(i.param.name ? i.param.name : i.param.world);
                         });

}  // namespace
}  // namespace formsim::runner
