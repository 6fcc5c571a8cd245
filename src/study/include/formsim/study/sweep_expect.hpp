// A study as a regression test: a sweep file's `expect:` bounds statistics over each cell's runs (the runs
// that differ only in the seed) - the median, mean, a quantile, the worst or the best of a metric, the
// fraction of runs that converged or met their world's own expect: - and `formsim sweep` and `formsim
// report` judge them alike (JudgeStudy) and exit 3 when one fails. sweeps/README.md, "expect".
#pragma once
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "formsim/core/diagnostics.hpp"
#include "formsim/scenario/yaml_reader.hpp"
#include "formsim/study/sweep.hpp"

namespace formsim::study {

struct SweepDir;

// Reads `expect:` of a sweep file (a mapping, or a list of mappings each with an optional `where:`) into
// `out`, every problem into `diags` with its place. `axes` are the sweep's axis keys (a `where:` key must be one).
void ReadSweepExpectations(scenario::YamlMap& top, const std::vector<std::string>& axes, std::vector<SweepExpectation>& out,
                           Diagnostics& diags);

// The statistic of `values` (+inf for a settle time that never came): quantiles interpolate linearly between
// order statistics (numpy's default), the median is q50, min q0, max q100. `values` non-empty.
double Statistic(const std::string& statistic, std::vector<double> values);

// One expectation judged on one cell.
struct CellResult {
  std::string cell;        // the cell's id
  std::string label;       // its axis values but the seed: "world=../worlds/x.yaml, comms.loss=0.2"
  std::size_t runs = 0;    // the cell's runs in the manifest
  std::size_t judged = 0;  // complete runs with something to measure
  const SweepExpectation* expectation = nullptr;
  std::optional<double> measured;  // the statistic (or the fraction); nullopt: could not be judged
  bool passed = false;
  std::string message;     // "sweeps/x.yaml:9:24: expect: formation_rms_max median <= 0.004 m: cell ...: measured ..."
};

struct StudyJudgement {
  std::vector<CellResult> results;  // expectation by expectation, cell by cell (manifest order)
  bool Passed() const;
  std::vector<std::string> Failures() const;
};

// Judges `expect` on the runs of `dir` from each run's files (summary.json's metrics and verdict, run.json's
// expectations): a cell with a run that is not complete fails every expectation on it, naming how many are.
StudyJudgement JudgeStudy(const std::vector<SweepExpectation>& expect, const SweepDir& dir);

// expectations.json of the sweep folder.
std::string ToJson(const StudyJudgement& j);

}  // namespace formsim::study
