// Job files for external engines. Each task runs one `formsim run` on its expanded world through the sweep
// folder's run_task.sh (logs/<id>.txt, exits/<id>.json, exit code 3 = "complete, an expectation missed" counted
// as done); no formsim daemon, no state shared but the sweep folder.
//   GNU parallel: parallel/jobs.txt (one command a line) and parallel/run.sh (parallel with --joblog,
//                 --resume-failed; extra arguments such as --sshloginfile FILE are passed through).
//   Slurm:        slurm/ids.txt (array index -> run id) and slurm/sweep.sbatch (a job array, % throttle,
//                 one output file per task, the task's exit code is formsim's).
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "formsim/study/sweep_dir.hpp"

namespace formsim::study {

// run_task.sh RUN_ID [ENGINE]: runs one manifest entry with `formsim_bin` (an absolute path, or a name on
// PATH for machines where formsim lives elsewhere).
std::filesystem::path WriteTaskScript(const SweepDir& sd, const std::string& formsim_bin);

struct ParallelEmit {
  int jobs = 0;  // -j for parallel; 0 = one per core of each machine ("100%")
};
// Writes parallel/jobs.txt for `ids` and parallel/run.sh; returns run.sh's path.
std::filesystem::path EmitParallel(const SweepDir& sd, const std::vector<std::string>& ids, const ParallelEmit& opt);

struct SlurmEmit {
  int throttle = 0;           // at most this many tasks at a time (`%N`), 0 = no limit
  std::string time_limit;     // --time (e.g. "00:10:00"); empty = the partition's default
  std::string partition;      // --partition; empty = the default
  int cpus_per_task = 1;
  std::string mem;            // --mem; empty = the default
};
// Writes slurm/ids.txt for `ids` and slurm/sweep.sbatch; returns the sbatch script's path.
std::filesystem::path EmitSlurm(const SweepDir& sd, const std::vector<std::string>& ids, const SlurmEmit& opt,
                                const std::string& sweep_name);

// Single-quoted for a POSIX shell.
std::string ShellQuote(const std::string& s);

}  // namespace formsim::study
