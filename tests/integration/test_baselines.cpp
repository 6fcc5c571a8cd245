// The non-MPC baselines end to end on the paper's world in Bullet on EKF estimates (runner::Prepare +
// runner::Run, summary.json): each converges within bounds set from its measured behaviour, and on 20 %
// lossy links its failure-mode counter shows the lost messages; without dead reckoning the loss shows in
// the formation error as well.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

#include "formsim/core/atomic_file.hpp"
#include "formsim/runner/runner.hpp"
#include "formsim_test/scratch_dir.hpp"

namespace formsim::runner {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string World(const std::string& name) { return std::string(FORMSIM_SOURCE_DIR) + "/worlds/" + name + ".yaml"; }

json RunSummary(const PreparedWorld& w, const std::string& tag) {
  const test_support::ScratchDir scratch(tag);
  const fs::path dir = scratch.path() / "run";
  const RunResult r = runner::Run(w, {dir.string()});
  EXPECT_EQ(r.summary.status, "complete");
  return json::parse(ReadFile((dir / "summary.json").string()));
}

// Bounds on a converged run of the paper's world (settle tolerance 0.01 m; figures over the last 10 s).
struct Bounds {
  double settle_s;        // every edge settled by then [s]
  double rms_m;           // formation error RMS per edge [m]
  double max_m;           // formation error max per edge [m]
  double max_y_e_m;       // max |y_e| per robot [m]
};

void ExpectConverged(const json& s, const Bounds& b) {
  for (const auto& e : s["edges"]) {
    SCOPED_TRACE(e["i"].get<std::string>() + "-" + e["j"].get<std::string>());
    const auto& f = e["formation_error_m"];
    ASSERT_TRUE(f["settle_time_s"].is_number()) << "never settled";
    EXPECT_LT(f["settle_time_s"].get<double>(), b.settle_s);
    EXPECT_LT(f["rms_last_10s"].get<double>(), b.rms_m);
    EXPECT_LT(f["max_last_10s"].get<double>(), b.max_m);
  }
  for (const auto& r : s["robots"]) {
    SCOPED_TRACE(r["name"].get<std::string>());
    EXPECT_LT(r["y_e_m"]["max_last_10s"].get<double>(), b.max_y_e_m);
    EXPECT_EQ(r["saturated_ticks"].get<long long>(), 0) << "measured: no wheel saturation on this world";
    EXPECT_FALSE(r["tipped"].get<bool>());
  }
}

// consensus on paper_consensus.yaml, measured (seed 1): settle 8.33 / 4.17 s, RMS 1.74 / 1.52 mm, max 4.6 /
// 4.1 mm, max |y_e| 3.6 mm; with 20 % loss (paper_consensus_lossy.yaml): 8.35 / 5.58 s, 1.72 / 1.55 mm,
// 4.8 / 4.1 mm, 3.7 mm. Margins: settle +4 s, errors about x2.
constexpr Bounds kConsensus{12.5, 0.0035, 0.0095, 0.0075};
// leader_follower on paper_leader_follower.yaml: settle 5.58 / 5.82 s, RMS 1.64 / 1.21 mm, max 3.7 / 3.0 mm,
// max |y_e| 3.3 mm; lossy: 5.55 / 5.80 s, 1.58 / 1.27 mm, 3.7 / 3.3 mm, 3.3 mm. Same margins.
constexpr Bounds kLeaderFollower{9.8, 0.0035, 0.0080, 0.0070};

TEST(Baselines, ConsensusConvergesOnThePaperWorld) {
  const json s = RunSummary(Prepare(World("paper_consensus")), "consensus");
  EXPECT_EQ(s["controller"]["type"], "consensus");
  EXPECT_EQ(s["controller"]["iterations_max"], 1) << "one exchange round per step";
  ExpectConverged(s, kConsensus);
  const json& c = s["controller"]["consensus"];
  EXPECT_EQ(c["steps_with_stale_neighbour"].get<double>(), 0.0) << "in process nothing is lost";
  EXPECT_EQ(c["steps_with_unheard_neighbour"].get<double>(), 0.0);
}

TEST(Baselines, LeaderFollowerConvergesOnThePaperWorld) {
  const json s = RunSummary(Prepare(World("paper_leader_follower")), "leader_follower");
  EXPECT_EQ(s["controller"]["type"], "leader_follower");
  ExpectConverged(s, kLeaderFollower);
  EXPECT_EQ(s["controller"]["leader_follower"]["steps_without_fresh_leader_message"].get<double>(), 0.0);
}

// 20 % loss on each directed link, 300 control steps: consensus has 4 directed links (r1-r2, r2-r3 both
// ways): 240 lost messages expected (measured 215); leader_follower 2 (r1 -> r2, r1 -> r3): 120 expected
// (measured 121). Binomial standard deviations 14 and 10: bounds at about 5 sigma.
constexpr double kConsensusLostMin = 170, kConsensusLostMax = 310;
constexpr double kLeaderLostMin = 70, kLeaderLostMax = 170;

TEST(Baselines, ConsensusOnLossyLinksCountsStaleNeighboursAndStillConverges) {
  const json s = RunSummary(Prepare(World("paper_consensus_lossy")), "consensus_lossy");
  const json& c = s["controller"]["consensus"];
  EXPECT_GT(c["steps_with_stale_neighbour"].get<double>(), 0.0);
  EXPECT_GT(c["stale_neighbour_messages"].get<double>(), kConsensusLostMin);
  EXPECT_LT(c["stale_neighbour_messages"].get<double>(), kConsensusLostMax);
  ExpectConverged(s, kConsensus);  // dead reckoning at the reference rate covers the gaps
}

TEST(Baselines, LeaderFollowerOnLossyLinksCountsStepsWithoutTheLeader) {
  const json s = RunSummary(Prepare(World("paper_leader_follower_lossy")), "leader_follower_lossy");
  const double lost = s["controller"]["leader_follower"]["steps_without_fresh_leader_message"].get<double>();
  EXPECT_GT(lost, kLeaderLostMin);
  EXPECT_LT(lost, kLeaderLostMax);
  EXPECT_EQ(s["controller"]["leader_follower"]["steps_leader_never_heard"].get<double>(), 0.0);
  ExpectConverged(s, kLeaderFollower);
}

// Without dead reckoning (extrapolate: 0) a lost message leaves an arc one period old (0.225 m of base arc
// at omega_r R = 1.5 m/s): measured formation RMS over the last 10 s 48 / 46 mm (consensus) and 63 / 50 mm
// (leader_follower), at least one edge never settled. The failure shows: RMS above 20 mm on some edge.
constexpr double kHoldRmsMin = 0.020;

double WorstRms(const json& s) {
  double worst = 0.0;
  for (const auto& e : s["edges"]) worst = std::max(worst, e["formation_error_m"]["rms_last_10s"].get<double>());
  return worst;
}

TEST(Baselines, HoldingLostMessagesShowsInTheFormationError) {
  for (const std::string name : {"paper_consensus_lossy", "paper_leader_follower_lossy"}) {
    SCOPED_TRACE(name);
    PreparedWorld w = Prepare(World(name));
    w.scenario.controller.params["extrapolate"] = 0.0;
    const json s = RunSummary(w, name + "_hold");
    EXPECT_GT(WorstRms(s), kHoldRmsMin);
  }
}

}  // namespace
}  // namespace formsim::runner
