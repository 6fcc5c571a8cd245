// The runner: `formsim run` as a library call. Prepare() validates a world and loads its robots; Run()
// steps a Simulation (simulation.hpp: the stages of a tick, in order) to the end with the run directory
// writer (run_writer.hpp) attached and returns the outcome. A program that wants to step a world itself
// uses Simulation directly.
#pragma once
#include <atomic>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "formsim/runner/controllers.hpp"
#include "formsim/runner/run_summary.hpp"
#include "formsim/runner/simulation.hpp"
#include "formsim/runner/world.hpp"

namespace formsim::runner {

struct RunOptions {
  std::string out_dir;                              // created if missing
  const std::atomic<bool>* stop = nullptr;          // set (e.g. by SIGINT) to end the run early
  std::function<void(double fraction)> progress;    // called about every 1 % of the run
  std::function<void(const RecordedTick&)> on_record;  // called on every record tick, in order
  int threads = 1;                                  // per-robot stages (Simulation::SetThreads); 0 = the cores
  double prepare_time = 0.0;  // [s] the caller's Prepare (world, URDFs, checks): part of run.json's setup_time_s
};

// The outcome of a run: everything run.json and summary.json report, as plain fields, and the world's
// expectations judged over them (run_summary.hpp). The files are printed from these two.
struct RunResult {
  RunSummary summary;      // status, error, steps, times; edges, verdict, robots, controller, links
  RunJudgement judgement;  // the verdict and each expectation: Failures() is what `formsim run` exits 3 for
};

// Runs the world and writes the run directory (docs/run-directory.md). Files appear atomically.
// A physics health failure (sim/health.hpp) ends the run with status "failed" and its message as
// RunResult::summary.error.
RunResult Run(const PreparedWorld& world, const RunOptions& options);
// The same for a simulation built by the caller (e.g. with its own controllers: the Python package), which
// must not have stepped yet. The run directory is written by a RunWriter attached here.
RunResult Run(Simulation& sim, const RunOptions& options);

// Sets run.json in `out_dir` to "status": "failed" with "error" (keeping what it holds; writing a new one
// if there is none). For runtime failures that end a run by an exception. False if it cannot be written.
bool MarkRunFailed(const std::string& out_dir, const std::string& error);

}  // namespace formsim::runner
