// A sweep file's expect: (statistics over each cell's runs): reading it with every problem's place, the
// statistics against numpy's values, and the judgement of a prepared sweep folder from its runs' files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "formsim/core/atomic_file.hpp"
#include "formsim/core/hash.hpp"
#include "formsim/study/sweep.hpp"
#include "formsim/study/sweep_dir.hpp"
#include "formsim/study/sweep_expect.hpp"
#include "formsim_test/scratch_dir.hpp"

namespace formsim::study {
namespace {
namespace fs = std::filesystem;

const std::string kPaper = std::string(FORMSIM_SOURCE_DIR) + "/worlds/paper_three_robots.yaml";
constexpr double kInf = std::numeric_limits<double>::infinity();

SweepSpec Parse(const std::string& body) {
  return ParseSweep("base: " + kPaper + "\naxes:\n  comms.loss: [0, 0.3]\n  seed: [1, 2, 3]\n" + body, "s.yaml");
}

std::string ErrorOf(const std::string& body) {
  try {
    Parse(body);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SweepExpect, MappingAndListWithWhere) {
  const SweepSpec s = Parse("expect:\n  formation_rms_max: {median: 0.004, q90: 0.008}\n  converged_fraction: 0.9\n");
  ASSERT_EQ(s.expect.size(), 3u);
  EXPECT_EQ(s.expect[0].metric, "formation_rms_max");
  EXPECT_EQ(s.expect[0].statistic, "median");
  EXPECT_EQ(s.expect[0].limit, 0.004);
  EXPECT_EQ(s.expect[1].statistic, "q90");
  EXPECT_EQ(s.expect[1].location.line, 6);
  EXPECT_EQ(s.expect[1].location.column, 43);
  EXPECT_EQ(s.expect[2].metric, kConvergedFraction);
  EXPECT_EQ(s.expect[2].statistic, "");
  EXPECT_TRUE(s.expect[0].where.empty());

  const SweepSpec l = Parse("expect:\n  - {settle_time_max: {max: 30}}\n  - where: {comms.loss: 0.3}\n    settle_time_max: {max: 60}\n");
  ASSERT_EQ(l.expect.size(), 2u);
  EXPECT_TRUE(l.expect[0].where.empty());
  ASSERT_EQ(l.expect[1].where.size(), 1u);
  EXPECT_EQ(l.expect[1].where[0].key, "comms.loss");
  EXPECT_EQ(l.expect[1].where[0].value.text, "0.3");
}

TEST(SweepExpect, BadEntriesNameTheirPlace) {
  EXPECT_NE(ErrorOf("expect:\n  formation_rms: {median: 1}\n").find("s.yaml:6:3: error: unknown metric 'formation_rms' (known: formation_rms_max"),
            std::string::npos);
  EXPECT_NE(ErrorOf("expect:\n  formation_rms_max: {q100: 1}\n").find("s.yaml:6:23: error: unknown statistic 'q100'"), std::string::npos);
  EXPECT_NE(ErrorOf("expect:\n  formation_rms_max: {q0: 1}\n").find("unknown statistic 'q0'"), std::string::npos);
  EXPECT_NE(ErrorOf("expect:\n  formation_rms_max: {max: -1}\n").find("s.yaml:6:28: error: the limit of formation_rms_max max must be a finite number >= 0"),
            std::string::npos);
  EXPECT_NE(ErrorOf("expect:\n  formation_rms_max: 0.1\n").find("s.yaml:6:22: error: 'formation_rms_max' takes a mapping of statistic: limit"),
            std::string::npos);
  EXPECT_NE(ErrorOf("expect:\n  passed_fraction: 1.5\n").find("s.yaml:6:20: error: 'passed_fraction' takes a fraction in [0, 1]"),
            std::string::npos);
  EXPECT_NE(ErrorOf("expect:\n  - where: {seed: 1}\n    passed_fraction: 1\n").find("s.yaml:6:13: error: a cell holds every seed"),
            std::string::npos);
  EXPECT_NE(ErrorOf("expect:\n  - where: {comms.latency: 0}\n    passed_fraction: 1\n").find("'comms.latency' is not an axis of this sweep"),
            std::string::npos);
  EXPECT_NE(ErrorOf("expect:\n  verdict: {max: 1}\n").find("unknown metric 'verdict'"), std::string::npos);
  EXPECT_NE(ErrorOf("expect: 3\n").find("s.yaml:5:9: error: expected a mapping of metric: {statistic: limit}"), std::string::npos);
  // Every problem at once.
  const std::string all = ErrorOf("expect:\n  a: {max: 1}\n  b: {max: 1}\n");
  EXPECT_NE(all.find("'a'"), std::string::npos);
  EXPECT_NE(all.find("'b'"), std::string::npos);
}

// Expected values: numpy.quantile / numpy.mean (linear interpolation between order statistics).
TEST(SweepExpect, StatisticsAsNumpyGivesThem) {
  const std::vector<double> v = {4.0, 1.0, 3.0, 2.0};
  EXPECT_DOUBLE_EQ(Statistic("median", v), 2.5);
  EXPECT_DOUBLE_EQ(Statistic("mean", v), 2.5);
  EXPECT_DOUBLE_EQ(Statistic("min", v), 1.0);
  EXPECT_DOUBLE_EQ(Statistic("max", v), 4.0);
  EXPECT_DOUBLE_EQ(Statistic("q25", v), 1.75);
  EXPECT_DOUBLE_EQ(Statistic("q90", v), 3.7);
  EXPECT_DOUBLE_EQ(Statistic("q50", {7.0}), 7.0);
  // A run that never settles: the max is never; a median below it is not.
  const std::vector<double> w = {1.0, 2.0, kInf};
  EXPECT_EQ(Statistic("max", w), kInf);
  EXPECT_DOUBLE_EQ(Statistic("median", w), 2.0);
  EXPECT_EQ(Statistic("q90", w), kInf);
  EXPECT_EQ(Statistic("mean", w), kInf);
}

ResolvedWorld Accept(const std::string& path) { return {7, Fnv1a64Hex(ReadFile(path))}; }

// Writes run `r` as complete, its settle time `settle` (inf: never), its verdict converged when it settled.
void WriteRun(const SweepDir& sd, const RunRecord& r, double settle, bool world_expect_passed) {
  const fs::path d = sd.dir / r.out;
  fs::create_directories(d);
  WriteFileAtomically((d / "trace.csv").string(), "tick,t,robot,x,y,yaw\n");  // what CheckRun asks of a complete run
  WriteFileAtomically((d / "run.json").string(),
                      std::string("{\"format_version\": 1, \"status\": \"complete\", \"world_hash_fnv1a64\": \"") + r.world_hash +
                          "\", \"expectations\": [{\"metric\": \"settle_time_max\", \"passed\": " +
                          (world_expect_passed ? "true" : "false") + "}]}\n");
  const std::string value = std::isfinite(settle) ? std::to_string(settle) : "\"never\"";
  WriteFileAtomically((d / "summary.json").string(),
                      "{\"status\": \"complete\", \"robots\": [], \"edges\": [], \"verdict\": {\"status\": \"" + std::string(std::isfinite(settle) ? "converged" : "not_converged") +
                          "\"}, \"metrics\": {\"settle_time_max\": {\"value\": " + value +
                          ", \"whose\": \"edge r1-r2\"}, \"estimation_error_rms_max\": null}}\n");
}

TEST(SweepExpect, JudgesEachCellFromItsRunsFiles) {
  const test_support::ScratchDir dir;
  const SweepSpec s = Parse(
      "expect:\n"
      "  - settle_time_max: {median: 10}\n"
      "    converged_fraction: 1\n"
      "  - where: {comms.loss: 0.3}\n"
      "    passed_fraction: 0.6\n"
      "  - estimation_error_rms_max: {max: 1}\n");
  const SweepDir sd = PrepareSweepDir(s, Expand(s), dir.path(), Accept);
  ASSERT_EQ(sd.runs.size(), 6u);
  // Loss 0: settles at 5, 6, 7 s. Loss 0.3: 8 s, 12 s and never; only the first meets the world's expect:.
  const double settle[6] = {5, 6, 7, 8, 12, kInf};
  for (std::size_t i = 0; i < 6; ++i) WriteRun(sd, sd.runs[i], settle[i], i < 4);
  const SweepDir back = ReadSweepDir(dir.path());
  ASSERT_EQ(back.expect.size(), 4u);  // sweep.json keeps them for formsim report
  const StudyJudgement j = JudgeStudy(back.expect, back);
  ASSERT_EQ(j.results.size(), 2u + 2u + 1u + 2u);
  auto find = [&](const std::string& metric, const std::string& label) -> const CellResult& {
    for (const CellResult& r : j.results)
      if (r.expectation->metric == metric && r.label == label) return r;
    ADD_FAILURE() << metric << " " << label;
    return j.results.front();
  };
  EXPECT_TRUE(find("settle_time_max", "comms.loss=0").passed);
  EXPECT_DOUBLE_EQ(*find("settle_time_max", "comms.loss=0").measured, 6.0);
  const CellResult& lossy = find("settle_time_max", "comms.loss=0.3");
  EXPECT_FALSE(lossy.passed);
  EXPECT_DOUBLE_EQ(*lossy.measured, 12.0);
  EXPECT_NE(lossy.message.find("s.yaml:6:31: expect: settle_time_max median <= 10 s: cell comms.loss=0.3: measured 12 s over 3 runs"),
            std::string::npos)
      << lossy.message;
  EXPECT_TRUE(find(kConvergedFraction, "comms.loss=0").passed);
  EXPECT_NEAR(*find(kConvergedFraction, "comms.loss=0.3").measured, 2.0 / 3.0, 1e-12);
  const CellResult& passed = find(kPassedFraction, "comms.loss=0.3");  // only on its where: cell
  EXPECT_NEAR(*passed.measured, 1.0 / 3.0, 1e-12);
  EXPECT_FALSE(passed.passed);
  // A metric with nothing to measure it on (null) cannot be judged: it fails, saying so.
  const CellResult& est = find("estimation_error_rms_max", "comms.loss=0");
  EXPECT_FALSE(est.passed);
  EXPECT_FALSE(est.measured.has_value());
  EXPECT_NE(est.message.find("3 of 3 runs have nothing to measure it on"), std::string::npos) << est.message;
  EXPECT_FALSE(j.Passed());
  EXPECT_EQ(j.Failures().size(), 5u);

  // A run that is not complete fails every expectation on its cell, naming how many.
  fs::remove(dir.path() / sd.runs[0].out / "run.json");
  const StudyJudgement k = JudgeStudy(back.expect, back);
  for (const CellResult& r : k.results)
    if (r.label == "comms.loss=0") {
      EXPECT_FALSE(r.passed);
      EXPECT_NE(r.message.find("1 of 3 runs are not complete"), std::string::npos) << r.message;
    }
  const std::string json = ToJson(k);
  EXPECT_NE(json.find("\"passed\": false"), std::string::npos);
  EXPECT_NE(json.find("\"measured\": 12.0"), std::string::npos) << json;
}


// min_separation_m is a lower bound, in a sweep as in a world: its statistics must reach the limit.
TEST(SweepExpect, LowerBoundMetricsMustReachTheirLimit) {
  const test_support::ScratchDir dir;
  const SweepSpec s = Parse("expect:\n  min_separation_m: {min: 0.05, median: 0.1}\n");
  ASSERT_EQ(s.expect.size(), 2u);
  EXPECT_EQ(ErrorOf("expect:\n  min_separation_m: {min: -0.01}\n"), "");  // overlapping footprints are negative
  const SweepDir sd = PrepareSweepDir(s, Expand(s), dir.path(), Accept);
  const double sep[6] = {0.2, 0.15, 0.12, 0.3, 0.04, 0.2};  // loss 0.3: one run comes within 4 cm
  for (std::size_t i = 0; i < 6; ++i) {
    WriteRun(sd, sd.runs[i], 5.0, true);
    const fs::path f = dir.path() / sd.runs[i].out / "summary.json";
    std::string text = ReadFile(f.string());
    text.replace(text.find("\"estimation_error_rms_max\": null"), 32,
                 "\"min_separation_m\": {\"value\": " + std::to_string(sep[i]) + ", \"whose\": \"robot r1\"}");
    WriteFileAtomically(f.string(), text);
  }
  const StudyJudgement j = JudgeStudy(s.expect, ReadSweepDir(dir.path()));
  ASSERT_EQ(j.results.size(), 4u);
  EXPECT_TRUE(j.results[0].passed);   // min, loss 0: 0.12 >= 0.05
  EXPECT_FALSE(j.results[1].passed);  // min, loss 0.3: 0.04
  EXPECT_NE(j.results[1].message.find("expect: min_separation_m min >= 0.05 m: cell comms.loss=0.3: measured 0.04 m"), std::string::npos)
      << j.results[1].message;
  EXPECT_TRUE(j.results[2].passed);   // median, loss 0: 0.15 >= 0.1
  EXPECT_TRUE(j.results[3].passed);   // median, loss 0.3: 0.2
  EXPECT_NE(ToJson(j).find("\"bound\": \"at least\""), std::string::npos);
}

}  // namespace
}  // namespace formsim::study
