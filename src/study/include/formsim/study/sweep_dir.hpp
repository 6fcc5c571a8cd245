// The sweep directory: one expanded world per run (worlds/<id>.yaml, in the `extends:`/`set:` form of
// worlds/README.md), the manifest jobs.jsonl, sweep.json, per run runs/<id>/ (what `formsim run` writes),
// logs/<id>.txt (its output) and exits/<id>.json (its exit code and message, from whoever ran it). Every expanded world is validated before the manifest is
// written; a world the schema refuses is an InputError naming the sweep file's line:col, axis and run id.
#pragma once
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "formsim/study/sweep.hpp"

namespace formsim::study {

inline constexpr const char* kManifestFile = "jobs.jsonl";
inline constexpr const char* kSweepInfoFile = "sweep.json";
inline constexpr const char* kLogsDir = "logs";    // logs/<id>.txt: the run's stdout and stderr
inline constexpr const char* kExitsDir = "exits";  // exits/<id>.json: its exit code and message
inline constexpr const char* kTaskScript = "run_task.sh";  // runs one manifest entry (GNU parallel, Slurm)

// What loading an expanded world tells: its seed and the hash `formsim run` records for it in run.json
// (world_hash_fnv1a64), which is how a later resume knows a run's world is unchanged.
struct ResolvedWorld {
  std::uint64_t seed = 0;
  std::string world_hash;
};
// Loads and validates the expanded world at `path`; throws InputError for a world the schema refuses.
using Validator = std::function<ResolvedWorld(const std::string& path)>;
// The validator `formsim sweep` uses: scenario::LoadScenario, the same as `formsim run` does.
ResolvedWorld LoadAndHashWorld(const std::string& path);

// One manifest line.
struct RunRecord {
  std::size_t index = 0;
  std::string id, cell;
  std::string world;  // expanded world, relative to the sweep directory ("worlds/<id>.yaml")
  std::string out;    // run folder, relative to the sweep directory ("runs/<id>")
  std::vector<Assignment> axes, overrides;
  std::uint64_t seed = 0;
  std::string world_hash;
};

struct SweepDir {
  std::filesystem::path dir;
  std::vector<RunRecord> runs;
  std::vector<std::string> axis_keys;  // in dimension order
  std::vector<SweepExpectation> expect;  // the sweep file's expect: (kept in sweep.json)
};

// The expanded world of `run`, to be written into `worlds_dir` (its `extends:` is relative to that folder).
// `base_text` is the base world's bytes: their hash is written into a comment, so that editing the base
// world changes every expanded world's hash.
std::string ExpandedWorldText(const SweepSpec& spec, const RunSpec& run, const std::filesystem::path& worlds_dir,
                              const std::string& base_text);

// Writes the expanded worlds (only those whose text changed), validates every one with `validate`, then
// writes jobs.jsonl, sweep.json and a copy of the sweep file (sweep.yaml). Throws InputError (all
// refused runs at once, each naming sweep file:line:col, the axis and the run id) before writing the
// manifest.
SweepDir PrepareSweepDir(const SweepSpec& spec, const std::vector<RunSpec>& runs, const std::filesystem::path& dir,
                         const Validator& validate = LoadAndHashWorld);

// Reads jobs.jsonl and sweep.json of a prepared sweep directory (throws InputError naming the file).
SweepDir ReadSweepDir(const std::filesystem::path& dir);

enum class RunState { kMissing, kRunning, kInterrupted, kFailed, kStale, kComplete, kDamaged };
const char* ToString(RunState s);

// exits/<id>.json, written atomically by whoever ran the run.
struct ExitRecord {
  int exit_code = 0;
  std::string message;  // the last error line of the run's log, empty on success
  double wall_time_s = 0;
  std::string engine;   // "local", "parallel", "slurm"
  std::string state;    // what the engine made of it: "complete", "failed" or "interrupted" (empty: from the code)
};

// A run's state by the one rule `formsim sweep` (what it keeps, its tally) and `formsim report`
// (tools/sweep_report.py, the same rule) use (sweeps/README.md, "Run states"):
//   - with an exit record: exit 0 or 3 is complete if the run's files check (else damaged; stale if its world
//     changed since), 130 / 143 (or the engine's "interrupted": the sweep was stopped) interrupted, any other
//     code failed with that code and message - also when run.json was left "running" by a crash;
//   - without one (a run still going, or run by hand): run.json's status, and complete only if its files check.
// The files check (CheckRunFiles): run.json and summary.json parse as objects with the expected sections and
// a complete status, run.json's format_version is 1 and trace.csv has its header.
struct RunCheck {
  RunState state = RunState::kMissing;
  std::optional<int> exit_code;  // from exits/<id>.json
  std::string message;           // why it failed, or what is damaged
};
RunCheck CheckRun(const std::filesystem::path& sweep_dir, const RunRecord& run);
// What is wrong with a complete run's files in `run_dir`, or nullopt.
std::optional<std::string> CheckRunFiles(const std::filesystem::path& run_dir);
// The state from runs/<id>/run.json alone (no exit record), by the same rule.
RunState ReadRunState(const std::filesystem::path& run_dir, const std::string& world_hash);

void WriteExitRecord(const std::filesystem::path& sweep_dir, const std::string& id, const ExitRecord& r);

}  // namespace formsim::study
