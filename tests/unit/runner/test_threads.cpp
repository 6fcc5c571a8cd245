// Issue 14: generated teams (the world key `team`) and the per-robot stages on several threads. The trace
// bytes must not depend on the thread count (1, 2, 3), in process and over the simulated radio.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <string>

#include "formsim/control/stability.hpp"
#include "formsim/core/atomic_file.hpp"
#include "formsim/core/diagnostics.hpp"
#include "formsim/runner/parallel.hpp"
#include "formsim/runner/runner.hpp"
#include "formsim/runner/settings.hpp"
#include "formsim/runner/simulation.hpp"
#include "formsim/sim/physics_world.hpp"
#include "formsim/scenario/scenario.hpp"
#include "formsim_test/scratch_dir.hpp"

namespace formsim::runner {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
const fs::path kModels = fs::path(FORMSIM_SOURCE_DIR) / "models";

// A 24-robot generated team (rings of 12 and 12) in Bullet with EKF and the Nash DMPC, 1.5 s; `extra` is
// appended at the top level (e.g. a comms section).
std::string TeamWorld(const std::string& graph, const std::string& extra = "", int count = 24) {
  return "name: team_test\nseed: 3\nduration: 1.5\nformation: {omega_r: 0.25, base_radius: 2.0}\n"
         "team: {count: " + std::to_string(count) + ", urdf: " + (kModels / "formsim_diffbot.urdf").string() +
         ", graph: " + graph + ", weight: 100, start_offset: {distance: 0.1, arc: 0.1, heading_error: 0.1}}\n"
         "controller: {period: 0.15, Q: 100, S: 1, arc_progress: speed, max_iter: 1000}\noutput: {trace_rate: 30}\n" + extra;
}

PreparedWorld PrepareText(const test_support::ScratchDir& dir, const std::string& text) {
  const std::string path = (dir.path() / "world.yaml").string();
  WriteFileAtomically(path, text);
  return Prepare(path);
}

std::string RunWith(const PreparedWorld& w, const fs::path& out, int threads) {
  RunOptions opt;
  opt.out_dir = out.string();
  opt.threads = threads;
  const RunResult r = Run(w, opt);
  EXPECT_EQ(r.summary.status, "complete");
  const Json run = Json::parse(ReadFile((out / "run.json").string()));
  EXPECT_EQ(run["threads"].get<int>(), threads);
  return ReadFile((out / "trace.csv").string()) + ReadFile((out / "formation.csv").string());
}

TEST(Threads, TraceBytesAreTheSameForOneTwoAndThreeThreads) {
  const test_support::ScratchDir tmp;
  const PreparedWorld w = PrepareText(tmp, TeamWorld("ring_consistent"));
  const std::string one = RunWith(w, tmp.path() / "t1", 1);
  ASSERT_FALSE(one.empty());
  EXPECT_TRUE(one == RunWith(w, tmp.path() / "t2", 2));
  EXPECT_TRUE(one == RunWith(w, tmp.path() / "t3", 3));
}

TEST(Threads, OverTheRadioTheTraceBytesAreTheSameToo) {
  const test_support::ScratchDir tmp;
  const PreparedWorld w = PrepareText(tmp, TeamWorld("chain", "comms: {loss: 0.2, latency: 0.01}\n"));
  const std::string one = RunWith(w, tmp.path() / "r1", 1);
  EXPECT_TRUE(one == RunWith(w, tmp.path() / "r2", 2));
  EXPECT_TRUE(one == RunWith(w, tmp.path() / "r3", 3));
}

// The safety layer's beacons over a radio of their own beside the controllers' (both lossy, with latency):
// the bytes do not move either.
TEST(Threads, WithTheSafetyLayersBeaconsOverTheRadioTheTraceBytesAreTheSame) {
  const test_support::ScratchDir tmp;
  const PreparedWorld w =
      PrepareText(tmp, TeamWorld("chain", "comms: {loss: 0.2, latency: 0.01}\nsafety: {beacon_period: 0.05, max_age: 0.05}\n"));
  const std::string one = RunWith(w, tmp.path() / "s1", 1);
  const Json safety = Json::parse(ReadFile((tmp.path() / "s1" / "summary.json").string()))["safety"];
  EXPECT_TRUE(safety["beacons"]["radio"].get<bool>());
  EXPECT_GT(safety["beacons"]["dropped_loss"].get<long long>(), 0);
  EXPECT_TRUE(one == RunWith(w, tmp.path() / "s2", 2));
  EXPECT_EQ(safety, Json::parse(ReadFile((tmp.path() / "s2" / "summary.json").string()))["safety"]);
}

// 40 robots (rings of 12, 18 and 10) are two physics shards (shard_capacity 32): --threads drives the
// shards too (one arena with the per-robot stages), and the bytes still do not move.
TEST(Threads, PhysicsShardsOnTheThreadsKeepTheTraceBytes) {
  const test_support::ScratchDir tmp;
  const PreparedWorld w = PrepareText(tmp, TeamWorld("chain", "", 40));
  {
    sim::PhysicsWorld layout(ToPhysics(w.scenario.physics), {});
    for (std::size_t i = 0; i < w.models.size(); ++i)
      layout.AddRobot(w.models[i], w.scenario.robots[i].start, ToSurfaces(w.scenario.robots[i]));
    ASSERT_GE(layout.ShardCount(), 2);
  }
  Simulation sim(w);
  for (const int threads : {2, 3, 1}) {
    sim.SetThreads(threads);
    // > 1 thread: 0 = the physics runs in the caller's arena, which Advance makes the Simulation's.
    EXPECT_EQ(sim.plant().physics_world()->settings().threads, threads > 1 ? 0 : 1);
  }
  const std::string one = RunWith(w, tmp.path() / "p1", 1);
  ASSERT_FALSE(one.empty());
  EXPECT_TRUE(one == RunWith(w, tmp.path() / "p2", 2));
  EXPECT_TRUE(one == RunWith(w, tmp.path() / "p3", 3));
}

// summary.json without what the wall clock decides (real-time factor, the controllers' time per step).
Json SummaryFigures(const fs::path& out) {
  Json s = Json::parse(ReadFile((out / "summary.json").string()));
  s.erase("real_time_factor");
  s["controller"].erase("time_per_step_us");
  s["controller"].erase("time_per_step_mean_us");
  return s;
}

// The proximity stage measures the robots on the threads (64 robots: enough work to be split) and merges
// what they found: its figures (contacts, distances, every pair's and robot's smallest distance) are the
// same for 1, 2 and 3 threads, in Bullet with pillars between the rings, and on the unicycle with pillars
// on the inner ring (footprint overlaps are the contacts there).
TEST(Threads, ProximityFiguresAreTheSameForOneTwoAndThreeThreads) {
  std::string pillars_between = "obstacles:\n", pillars_on = "obstacles:\n";
  for (int k = 0; k < 8; ++k) {
    const double a = 0.785398163397448 * k + 0.2;
    pillars_between += "  - {name: p" + std::to_string(k) + ", kind: cylinder, radius: 0.1, position: [" +
                       std::to_string(2.5 * std::cos(a)) + ", " + std::to_string(2.5 * std::sin(a)) + "]}\n";
    // On the inner ring (2 m, 12 robots at polar angles -pi + (j + 1/2) pi / 6): every other gap between two.
    const double g = 1.0471975511965976 * k;
    if (k < 6)
      pillars_on += "  - {name: p" + std::to_string(k) + ", kind: cylinder, radius: 0.1, position: [" +
                    std::to_string(2.0 * std::cos(g)) + ", " + std::to_string(2.0 * std::sin(g)) + "]}\n";
  }
  for (const auto& [name, extra] : {std::pair<std::string, std::string>{"bullet", pillars_between},
                                    std::pair<std::string, std::string>{"unicycle", "plant: unicycle\n" + pillars_on}}) {
    const test_support::ScratchDir tmp;
    const PreparedWorld w = PrepareText(tmp, TeamWorld("chain", extra, 64));
    RunWith(w, tmp.path() / "q1", 1);
    const Json one = SummaryFigures(tmp.path() / "q1");
    // Not vacuous: pairs came within near_pair_m (measured: 32 in Bullet, 12 on the unicycle), and on the
    // unicycle robots overlapped pillars (6 contact events); asserted at half of those.
    ASSERT_GE(one["distances"]["pairs"].size(), name == "bullet" ? 16u : 6u) << name;
    if (name == "unicycle") EXPECT_GE(one["contacts"]["events"].get<int>(), 3);
    for (const int threads : {2, 3}) {
      RunWith(w, tmp.path() / ("q" + std::to_string(threads)), threads);
      EXPECT_EQ(one, SummaryFigures(tmp.path() / ("q" + std::to_string(threads)))) << name << ", " << threads << " threads";
    }
  }
}

TEST(Threads, RunJsonReportsSetupTimeEndToEndRateMemoryPerRobotAndStageTimes) {
  const test_support::ScratchDir tmp;
  const PreparedWorld w = PrepareText(tmp, TeamWorld("chain"));
  RunWith(w, tmp.path() / "m", 2);
  const Json run = Json::parse(ReadFile((tmp.path() / "m" / "run.json").string()));
  EXPECT_GT(run["setup_time_s"].get<double>(), 0.0);
  // End to end includes the set-up, so it is slower than the loop alone.
  EXPECT_LT(run["real_time_factor_end_to_end"].get<double>(), run["real_time_factor"].get<double>());
  EXPECT_GT(run["peak_rss_bytes"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(run["peak_rss_per_robot_bytes"].get<double>(), run["peak_rss_bytes"].get<double>() / 24.0);
  // The loop's time by stage: every stage of Simulation::Step is there, the physics and the controllers took
  // time, and together they are the loop's wall time but for the progress reports between steps.
  const Json& stages = run["stage_wall_time_s"];
  double sum = 0.0;
  for (const char* k : {"control", "actuate", "record", "physics", "health", "errors", "sense"}) {
    ASSERT_TRUE(stages.contains(k)) << k;
    EXPECT_GE(stages[k].get<double>(), 0.0) << k;
    sum += stages[k].get<double>();
  }
  EXPECT_GT(stages["physics"].get<double>(), 0.0);
  EXPECT_GT(stages["control"].get<double>(), 0.0);
  EXPECT_LE(sum, run["wall_time_s"].get<double>());
  EXPECT_GT(sum, 0.5 * run["wall_time_s"].get<double>());
}

TEST(Parallel, ForCoversEveryIndexOnceWhateverTheThreads) {
  for (int threads : {1, 2, 3}) {
    const Parallel par(threads);
    std::vector<int> hits(1000, 0);
    par.For(hits.size(), [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) ++hits[i];
    });
    for (int h : hits) ASSERT_EQ(h, 1);
  }
}

TEST(GeneratedTeam, RingsNamesRadiiAndARingConsistentGraph) {
  const scenario::Scenario sc = scenario::ParseScenario(TeamWorld("ring_consistent"), "team.yaml");
  ASSERT_EQ(sc.robots.size(), 24u);  // ring 0 (2 m) holds floor(4 pi) = 12, ring 1 (3 m) the other 12
  EXPECT_EQ(sc.robots[0].name, "r1");
  EXPECT_EQ(sc.robots[23].name, "r24");
  EXPECT_DOUBLE_EQ(sc.robots[11].path_radius, 2.0);
  EXPECT_DOUBLE_EQ(sc.robots[12].path_radius, 3.0);
  // Two 12-cycles and one link between the rings.
  EXPECT_EQ(sc.formation.edges.size(), 25u);
  std::vector<control::SeparationEdge> edges;
  for (const auto& e : sc.formation.edges) edges.push_back({e.i, e.j, e.separation});
  EXPECT_TRUE(control::FindInconsistentCycles(24, edges).empty());
  // Starts within the offsets: distance 0.1 m from the ring.
  for (const auto& r : sc.robots) EXPECT_LE(std::abs(std::hypot(r.start.x, r.start.y) - r.path_radius), 0.1);
}

TEST(GeneratedTeam, AChainLinksTheRobotsInIdOrder) {
  const scenario::Scenario sc = scenario::ParseScenario(TeamWorld("chain"), "team.yaml");
  ASSERT_EQ(sc.formation.edges.size(), 23u);
  for (std::size_t k = 0; k < 23; ++k) {
    EXPECT_EQ(sc.formation.edges[k].i, static_cast<int>(k));
    EXPECT_EQ(sc.formation.edges[k].j, static_cast<int>(k + 1));
  }
}

void ExpectError(const std::string& text, const std::string& where, const std::string& what) {
  try {
    scenario::ParseScenario(text, "team.yaml");
    ADD_FAILURE() << "no error for " << what;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(where), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
}

TEST(GeneratedTeam, BadKeysAreInputErrorsWithTheirPlace) {
  std::string w = TeamWorld("chain");
  ExpectError(std::string(w).replace(w.find("arc: 0.1"), 8, "arc: 0.6"), "team.yaml:5:", "half of 'arc_spacing'");
  ExpectError(std::string(w).replace(w.find("graph: chain"), 12, "graph: star"), "team.yaml:5:", "star");
  ExpectError(std::string(w).replace(w.find("count: 24"), 9, "count: 0"), "team.yaml:5:", "count");
  ExpectError(w + "robots: [{urdf: x.urdf}]\n", "team.yaml:", "not both");
  ExpectError(std::string(w).replace(w.find("base_radius: 2.0}"), 17, "base_radius: 2.0, edges: []}"), "team.yaml:4:",
              "leave out 'formation.edges'");
}

}  // namespace
}  // namespace formsim::runner
