// worlds/paper_constrained.yaml (issue 11): the paper's world with 66 rad/s motors and the same wheel limits
// (plus acceleration limits) inside every robot's local MPC. The wheel speeds the controller commands never
// exceed the limit: the trace's w{k}_cmd is the motor target after the drive's scaling, so the test asks
// both that no row is `saturated` (the drive scales exactly when the commanded peak exceeds the limit) -
// hence w{k}_cmd is the controller's command unscaled - and that every w{k}_cmd is within the limit,
// every local QP is solved, and the limits really bind (steps with an active limit). Without the
// `constraints` section the same world saturates at the motor: the check can fail.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "formsim/core/atomic_file.hpp"
#include "formsim/runner/runner.hpp"
#include "formsim_test/scratch_dir.hpp"

namespace formsim::runner {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
const fs::path kSource = FORMSIM_SOURCE_DIR;

// The world's wheel speed limit [rad/s] (robots[].motor.max_speed, taken by `constraints: {wheels: true}`).
constexpr double kWheelLimitRadps = 66.0;
// Margin on it [rad/s]: the QP holds a row to 1e-12 (1 + |b|) m/s (|b| ~ 3.3 m/s, / r = 0.05 m: ~1e-10
// rad/s) and the trace prints 9 significant digits (~1e-7 rad/s at 66). Measured: 66 exactly (the outer
// wheel's row is active in the transient), no saturated row; without the limits 18 of 8103 rows saturate.
constexpr double kWheelLimitMarginRadps = 1e-6;

struct Trace {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::size_t Col(const std::string& name) const {
    for (std::size_t c = 0; c < header.size(); ++c)
      if (header[c] == name) return c;
    return header.size();
  }
};

Trace ReadTrace(const fs::path& file) {
  Trace t;
  std::istringstream in(ReadFile(file.string()));
  std::string line, cell;
  std::getline(in, line);
  for (std::istringstream h(line); std::getline(h, cell, ',');) t.header.push_back(cell);
  while (std::getline(in, line)) {
    std::vector<std::string> r;
    for (std::istringstream s(line); std::getline(s, cell, ',');) r.push_back(cell);
    r.resize(t.header.size());
    t.rows.push_back(std::move(r));
  }
  return t;
}

struct WheelFigures {
  double max_cmd = 0.0;
  long long saturated_rows = 0, rows = 0;
};

WheelFigures Wheels(const Trace& t) {
  WheelFigures f;
  const std::size_t sat = t.Col("saturated");
  EXPECT_LT(sat, t.header.size());
  for (const auto& r : t.rows) {
    ++f.rows;
    for (int k = 0; k < 4; ++k) {
      const std::size_t c = t.Col("w" + std::to_string(k) + "_cmd");
      if (c < t.header.size() && !r[c].empty()) f.max_cmd = std::max(f.max_cmd, std::abs(std::stod(r[c])));
    }
    f.saturated_rows += r[sat] == "1";
  }
  return f;
}

fs::path RunWorld(const std::string& text, const fs::path& dir) {
  fs::create_directories(dir);
  std::ofstream(dir / "world.yaml") << text;
  const RunResult r = Run(Prepare((dir / "world.yaml").string()), {(dir / "run").string()});
  EXPECT_EQ(r.summary.status, "complete");
  return dir / "run";
}

std::string WorldText(bool constraints) {
  std::string s = ReadFile((kSource / "worlds" / "paper_constrained.yaml").string());
  const std::string from = "urdf: ../models/", to = "urdf: " + (kSource / "models").string() + "/";
  for (std::size_t p; (p = s.find(from)) != std::string::npos;) s.replace(p, from.size(), to);
  if (!constraints) {
    const auto c = s.find("  constraints:\n");
    const auto end = s.find("\nrobots:", c);
    s.erase(c, end + 1 - c);
    const auto e = s.find("\nexpect:");  // its thresholds are for the constrained controller
    if (e != std::string::npos) s.resize(e + 1);
  }
  return s;
}

TEST(ConstrainedWorld, CommandedWheelSpeedsNeverExceedTheLimits) {
  test_support::ScratchDir tmp;
  const fs::path run = RunWorld(WorldText(true), tmp.path() / "constrained");
  const WheelFigures f = Wheels(ReadTrace(run / "trace.csv"));
  ASSERT_GT(f.rows, 1000);
  EXPECT_LE(f.max_cmd, kWheelLimitRadps + kWheelLimitMarginRadps);
  EXPECT_EQ(f.saturated_rows, 0);
  const Json s = Json::parse(ReadFile((run / "summary.json").string()));
  const Json& own = s["controller"]["nash_dmpc"];
  EXPECT_EQ(own["qp_not_solved"].get<double>(), 0.0);
  EXPECT_GT(own["constrained_steps_active"].get<double>(), 0.0);  // the limits bind
  for (const Json& r : s["robots"]) EXPECT_EQ(r["saturated_ticks"].get<long long>(), 0) << r["name"];
  std::printf("[measured] constrained: max |w_cmd| = %.9g rad/s (limit %.1f), %g steps with an active limit\n",
              f.max_cmd, kWheelLimitRadps, own["constrained_steps_active"].get<double>());
}

TEST(ConstrainedWorld, WithoutTheConstraintsTheMotorSaturates) {
  test_support::ScratchDir tmp;
  const fs::path run = RunWorld(WorldText(false), tmp.path() / "free");
  const WheelFigures f = Wheels(ReadTrace(run / "trace.csv"));
  EXPECT_GT(f.saturated_rows, 0);  // what the constrained test rules out happens here
  std::printf("[measured] unconstrained: %lld of %lld trace rows saturated, max |w_cmd| = %.9g rad/s\n", f.saturated_rows,
              f.rows, f.max_cmd);
}

}  // namespace
}  // namespace formsim::runner
