// formsim dmpc-solve on the committed problem file (the paper's first control step) and on bad inputs.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>
#include <cstdio>
#include <fstream>
#include <string>

#include "formsim/control/nash.hpp"
#include "formsim_test/scratch_dir.hpp"

namespace formsim::control {
namespace {

// Printed with 17 significant digits, so a value read back equals the library's to the last bit.
constexpr double kRoundTripTol = 0.0;
// Nash (eps = 1e-6 in the file) vs the exact fixed point, per component [u units]; rho ~ 0.075.
constexpr double kNashVsFixedPointTol = 1e-6;

struct CliRun {
  int exit_code;
  std::string out;
  std::string err;
};

// Runs formsim with `args`, its stderr captured through a file in the test's own scratch dir.
CliRun RunFormsim(const std::string& args) {
  const test_support::ScratchDir tmp("stderr");
  const std::string err_path = tmp / "stderr.txt";
  const std::string cmd = std::string(FORMSIM_EXE) + " " + args + " 2>" + err_path;
  CliRun r;
  FILE* f = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), f)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(f);
  r.exit_code = WEXITSTATUS(status);
  std::ifstream e(err_path);
  r.err.assign(std::istreambuf_iterator<char>(e), {});
  return r;
}

const std::string kProblem = std::string(FORMSIM_SOURCE_DIR) + "/tests/unit/control/data/paper_step0.json";

TEST(DmpcSolveCli, PaperStepZero) {
  const CliRun r = RunFormsim("dmpc-solve " + kProblem);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto out = nlohmann::json::parse(r.out);
  const auto in = nlohmann::json::parse(std::ifstream(kProblem));
  for (const char* key : {"A", "B", "spectral_radius", "u_nash", "iterations", "converged", "u_fixed_point",
                          "u_centralized", "v_omega", "cost_local", "cost_total_nash", "cost_total_centralized"})
    EXPECT_TRUE(out.contains(key)) << key;
  EXPECT_TRUE(out["converged"].get<bool>());
  EXPECT_LE(out["cost_total_centralized"].get<double>(), out["cost_total_nash"].get<double>());
  ASSERT_EQ(out["u_nash"].size(), 3u);
  ASSERT_EQ(out["u_nash"][0].size(), 2u);
  // The same problem through the library gives the same numbers.
  DmpcParams p;
  p.N = 3;
  p.radii = in["params"]["radii"].get<std::vector<double>>();
  p.omega_r = in["params"]["omega_r"];
  p.T = in["params"]["T"];
  p.P = in["params"]["P"];
  p.M = in["params"]["M"];
  p.eps = in["params"]["eps"];
  p.Q.assign(3, 100.0 * Eigen::Matrix3d::Identity());
  p.S.assign(3, Eigen::Matrix2d::Identity());
  p.couplings = ChainCouplings(3, 100.0, in["params"]["sR"][0][1].get<double>());
  const DmpcProblem pb(p);
  EXPECT_NEAR(out["spectral_radius"].get<double>(), pb.convergence().spectral_radius, kRoundTripTol);
  std::vector<Eigen::Vector3d> x;
  std::vector<double> s = in["inputs"]["s"].get<std::vector<double>>();
  for (const auto& row : in["inputs"]["x"]) x.emplace_back(row[0].get<double>(), row[1].get<double>(), row[2].get<double>());
  const Eigen::VectorXd Ufp = FixedPointSolver(pb).Solve(x, pb.ProgressFromArcs(s));  // the file gives arcs
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 2; ++k) {
      EXPECT_NEAR(out["u_fixed_point"][i][k].get<double>(), Ufp(2 * i + k), kRoundTripTol);
      EXPECT_NEAR(out["u_nash"][i][k].get<double>(), Ufp(2 * i + k), kNashVsFixedPointTol);
    }
  EXPECT_NE(r.out.find("0.15000000000000002"), std::string::npos) << "17 significant digits";
}

TEST(DmpcSolveCli, MalformedJsonGivesLineAndColumn) {
  const test_support::ScratchDir tmp;
  const std::string path = tmp / "bad_syntax.json";
  std::ofstream(path) << "{\n  \"params\": {\n    \"N\": 3,,\n  }\n}\n";  // second comma: line 3, column 12
  const CliRun r = RunFormsim("dmpc-solve " + path);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(path + ":3:12: error: invalid JSON"), std::string::npos) << r.err;
}

TEST(DmpcSolveCli, BadParametersAreKeyNamed) {
  auto in = nlohmann::json::parse(std::ifstream(kProblem));
  in["params"]["M"] = 4;                  // P < M
  in["params"]["Q"][1][0][1] = 5.0;       // Q[1] not symmetric
  in["params"]["sR"][1][0] = 0.3;         // not antisymmetric
  in["params"]["W"][0][2] = -1.0;         // negative weight
  in["params"].erase("T");                // missing key
  const test_support::ScratchDir tmp;
  const std::string path = tmp / "bad_params.json";
  std::ofstream(path) << in.dump(2);
  const CliRun r = RunFormsim("dmpc-solve " + path);
  EXPECT_EQ(r.exit_code, 2);
  for (const char* part : {"missing key 'params.T'", "[params.P]", "[params.Q[1]]", "not antisymmetric",
                           "[params.W[0][2]]"})
    EXPECT_NE(r.err.find(part), std::string::npos) << part << "\n" << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST(DmpcSolveCli, MissingFileIsBadInput) {
  const CliRun r = RunFormsim("dmpc-solve /nonexistent/problem.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/nonexistent/problem.json"), std::string::npos) << r.err;
}

// Input limits (issue 11): the paper's first step with wheel and rate limits. Robot 0 would need 71 rad/s
// on its right wheel and robot 2 would slow by 0.7 m/s in one step; both end on their limits, robot 1 is
// free. The commands hold every limit; the report names the active rows.
constexpr double kCmdLimitTol = 1e-9;  // [m/s, rad/s]: the QP's feasibility check (1e-9 (1 + |b|)) allows ~3e-9

TEST(DmpcSolveCli, ConstrainedStepReportsActiveRows) {
  const std::string path = std::string(FORMSIM_SOURCE_DIR) + "/tests/unit/control/data/paper_step0_constrained.json";
  const CliRun r = RunFormsim("dmpc-solve " + path);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto out = nlohmann::json::parse(r.out);
  const auto in = nlohmann::json::parse(std::ifstream(path));
  ASSERT_EQ(out["qp"].size(), 3u);
  EXPECT_EQ(out["status"], "converged");
  EXPECT_EQ(out["qp_not_solved"], 0);
  EXPECT_EQ(out["active_robots"], 2);
  const auto& lim = in["params"]["constraints"];
  const double W = lim["wheel_radius"].get<double>() * lim["wheel_speed_max"].get<double>();
  const double h = lim["track"].get<double>() / 2.0, T = in["params"]["T"].get<double>();
  for (int i = 0; i < 3; ++i) {
    const double v = out["v_omega"][i][0], w = out["v_omega"][i][1];
    const double pv = in["inputs"]["previous"][i][0], pw = in["inputs"]["previous"][i][1];
    EXPECT_LE(std::abs(v) + h * std::abs(w), W + kCmdLimitTol) << i;
    EXPECT_LE(std::abs(v - pv), lim["accel_v"].get<double>() * T + kCmdLimitTol) << i;
    EXPECT_LE(std::abs(w - pw), lim["accel_omega"].get<double>() * T + kCmdLimitTol) << i;
    EXPECT_EQ(out["qp"][i]["status"], "solved");
    EXPECT_TRUE(out["qp"][i]["constrained"].get<bool>());
  }
  const auto names = [&](int i) { return out["qp"][i]["active_set"].get<std::vector<std::string>>(); };
  const auto r0 = names(0), r2 = names(2);
  EXPECT_NE(std::find(r0.begin(), r0.end(), "right_wheel_max[0]"), r0.end());
  EXPECT_NE(std::find(r2.begin(), r2.end(), "accel_v_down[0]"), r2.end());
  EXPECT_TRUE(names(1).empty());
  // Robot 0's outer wheel is exactly at its limit.
  EXPECT_NEAR(out["v_omega"][0][0].get<double>() + h * out["v_omega"][0][1].get<double>(), W, kCmdLimitTol);
  // Without limits the output has no qp fields (unchanged format).
  const CliRun free = RunFormsim("dmpc-solve " + kProblem);
  EXPECT_FALSE(nlohmann::json::parse(free.out).contains("qp"));
}

TEST(DmpcSolveCli, BadConstraintsAreKeyNamed) {
  auto in = nlohmann::json::parse(std::ifstream(std::string(FORMSIM_SOURCE_DIR) +
                                                "/tests/unit/control/data/paper_step0_constrained.json"));
  in["params"]["constraints"]["colour"] = "blue";
  in["params"]["constraints"]["v_min"] = 5.0;  // above v_max
  const test_support::ScratchDir tmp;
  const std::string path = tmp / "bad_constraints.json";
  std::ofstream(path) << in.dump(2);
  const CliRun r = RunFormsim("dmpc-solve " + path);
  EXPECT_EQ(r.exit_code, 2);
  for (const char* part : {"[params.constraints.colour]", "[params.constraints[0].v]"})
    EXPECT_NE(r.err.find(part), std::string::npos) << part << "\n" << r.err;
}

}  // namespace
}  // namespace formsim::control
