// The run directory (docs/run-directory.md) as an observer of a Simulation: run.json says "running" from
// the start, world.yaml and scene.json are written before the first step, trace.csv and formation.csv
// grow on record ticks (as *.partial until the run completes), summary.json and the final run.json are
// written at the end. Every file appears atomically.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "formsim/core/atomic_file.hpp"
#include "formsim/runner/run_summary.hpp"
#include "formsim/runner/simulation.hpp"

namespace formsim::runner {

class RunWriter final : public Observer {
 public:
  // Creates `dir`, locks it (FolderLock: a folder another run is writing is an InputError), removes an
  // earlier run's outputs there and writes run.json ("running"), world.yaml and scene.json for `sim`'s world.
  RunWriter(const Simulation& sim, std::string dir);
  ~RunWriter() override;

  void OnRecord(const Simulation& sim) override;
  void OnFinish(const Simulation& sim, bool complete) override;
  // After OnFinish: summary.json (with the verdict) and the final run.json (with the expectations checked)
  // of `summary` and `judgement` (run_summary.hpp).
  void Write(const RunSummary& summary, const RunJudgement& judgement);
  // The same in one call: Summarize(sim, status, timing, warnings), Judge() against the world's `expect:`,
  // Write(). `status`: "complete", "interrupted" or "failed" (then with sim.failure() as run.json's error).
  RunJudgement WriteSummary(const Simulation& sim, const std::string& status, const RunTiming& timing,
                            const std::vector<std::string>& warnings);

 private:
  std::string dir_;
  std::unique_ptr<FolderLock> lock_;  // held while the run writes (released last)
  std::unique_ptr<AtomicFile> trace_, formation_;
  std::size_t max_wheels_ = 0;
  std::string line_;
};

}  // namespace formsim::runner
