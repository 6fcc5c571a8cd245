// Sweep files and their expansion: the product with zip groups, stable ids, errors with file:line:col,
// the sweep folder (expanded worlds, manifest, run states), the job files and the local process pool.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <thread>

#include "formsim/core/atomic_file.hpp"
#include "formsim/core/hash.hpp"
#include "formsim/study/emit.hpp"
#include "formsim/study/pool.hpp"
#include "formsim/study/sweep.hpp"
#include "formsim/study/sweep_dir.hpp"
#include "formsim_test/scratch_dir.hpp"

#include <signal.h>
#include <cerrno>

namespace formsim::study {
namespace {
namespace fs = std::filesystem;

const std::string kPaper = std::string(FORMSIM_SOURCE_DIR) + "/worlds/paper_three_robots.yaml";
const std::string kRing = std::string(FORMSIM_SOURCE_DIR) + "/worlds/six_robots_ring.yaml";

SweepSpec Parse(const std::string& body, const std::string& file = "/tmp/s.yaml") {
  return ParseSweep("base: " + kPaper + "\n" + body, file);
}

// The text of the InputError `f` throws ("" if it throws none).
template <class F>
std::string ErrorOf(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string Value(const RunSpec& r, const std::string& key) {
  for (const Assignment& a : r.axes)
    if (a.key == key) return a.value.text;
  return "<none>";
}

TEST(Sweep, ProductOfAxesLastVariesFastest) {
  const SweepSpec s = Parse("axes:\n  comms.loss: [0, 0.1, 0.3]\n  seed: {range: [1, 4]}\n");
  const std::vector<RunSpec> runs = Expand(s);
  ASSERT_EQ(runs.size(), 12u);
  EXPECT_EQ(Value(runs[0], "comms.loss"), "0");
  EXPECT_EQ(Value(runs[0], "seed"), "1");
  EXPECT_EQ(Value(runs[1], "seed"), "2");
  EXPECT_EQ(Value(runs[4], "comms.loss"), "0.1");
  EXPECT_EQ(Value(runs[11], "comms.loss"), "0.3");
  EXPECT_EQ(Value(runs[11], "seed"), "4");
  for (std::size_t i = 0; i < runs.size(); ++i) EXPECT_EQ(runs[i].index, i);
}

TEST(Sweep, ZipGroupsVaryTogether) {
  const SweepSpec s = Parse(
      "zip:\n  - {comms.enabled: [false, true], comms.loss: [0, 0.2]}\n"
      "axes:\n  seed: {range: [1, 3]}\n");
  const std::vector<RunSpec> runs = Expand(s);
  ASSERT_EQ(runs.size(), 6u);  // 2 zipped pairs x 3 seeds, not 2 x 2 x 3
  for (const RunSpec& r : runs)
    EXPECT_EQ(Value(r, "comms.enabled") == "true", Value(r, "comms.loss") == "0.2") << r.id;
}

// A zip group's key may repeat a value across rows (pairs of world and controller, leaving out a pair that
// cannot run); only a repeated row - the same runs twice - is an error.
TEST(Sweep, ZipRowsMayRepeatAKeysValueButNotARow) {
  const SweepSpec s = Parse(
      "zip:\n  - {controller.type: [nash_dmpc, consensus, nash_dmpc], comms.loss: [0, 0, 0.2]}\n"
      "axes:\n  seed: [1, 2]\n");
  const std::vector<RunSpec> runs = Expand(s);
  ASSERT_EQ(runs.size(), 6u);
  std::set<std::string> ids, cells;
  for (const RunSpec& r : runs) {
    ids.insert(r.id);
    cells.insert(r.cell);
  }
  EXPECT_EQ(ids.size(), 6u);
  EXPECT_EQ(cells.size(), 3u);
  EXPECT_EQ(Value(runs[4], "controller.type"), "nash_dmpc");
  EXPECT_EQ(Value(runs[4], "comms.loss"), "0.2");
  EXPECT_NE(ErrorOf([] { Parse("zip:\n  - {a.b: [1, 2, 1], c.d: [3, 4, 3]}\n", "s.yaml"); })
                .find("s.yaml:3:18: error: zip group 0: row 3 repeats row 1"),
            std::string::npos);
}

TEST(Sweep, RangeWithStepAndListsOfAnyYaml) {
  const SweepSpec s = Parse(
      "axes:\n  seed: {range: [2, 10], step: 4}\n  robots[1].start: [{angle: 0.1, distance: 0.6}, {angle: 0.2, distance: 0.6}]\n"
      "  name: [\"a b\", plain]\n");
  const std::vector<RunSpec> runs = Expand(s);
  ASSERT_EQ(runs.size(), 12u);
  std::set<std::string> seeds, starts, names;
  for (const RunSpec& r : runs) {
    seeds.insert(Value(r, "seed"));
    starts.insert(Value(r, "robots[1].start"));
    names.insert(Value(r, "name"));
  }
  EXPECT_EQ(seeds, (std::set<std::string>{"2", "6", "10"}));
  EXPECT_EQ(starts, (std::set<std::string>{"{angle: 0.1, distance: 0.6}", "{angle: 0.2, distance: 0.6}"}));
  EXPECT_EQ(names, (std::set<std::string>{"\"a b\"", "plain"}));  // a quoted string stays a string
}

TEST(Sweep, IdsAreStableAndDependOnlyOnTheOverrides) {
  const std::vector<RunSpec> a = Expand(Parse("axes:\n  comms.loss: [0, 0.1]\n  seed: [1, 2]\n"));
  const std::vector<RunSpec> again = Expand(Parse("axes:\n  comms.loss: [0, 0.1]\n  seed: [1, 2]\n"));
  const std::vector<RunSpec> reordered = Expand(Parse("axes:\n  seed: [1, 2]\n  comms.loss: [0.1, 0]\n"));
  const std::vector<RunSpec> grown = Expand(Parse("axes:\n  comms.loss: [0, 0.1, 0.2]\n  seed: [1, 2]\n"));
  std::set<std::string> ids, ids_reordered, ids_grown;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].id, again[i].id);
    EXPECT_EQ(a[i].id.size(), 12u);
    ids.insert(a[i].id);
  }
  for (const RunSpec& r : reordered) ids_reordered.insert(r.id);
  for (const RunSpec& r : grown) ids_grown.insert(r.id);
  EXPECT_EQ(ids.size(), 4u);
  EXPECT_EQ(ids, ids_reordered);  // the order of axes and values does not change a run's id
  EXPECT_TRUE(std::includes(ids_grown.begin(), ids_grown.end(), ids.begin(), ids.end()));  // a new value keeps the old runs
  // The cell ignores the seed: runs 0 and 1 differ only in it.
  EXPECT_EQ(a[0].cell, a[1].cell);
  EXPECT_NE(a[0].cell, a[2].cell);
  EXPECT_NE(a[0].id, a[1].id);
}

TEST(Sweep, WorldAxisPicksTheBaseWorld) {
  const SweepSpec s = ParseSweep("axes:\n  world: [" + kPaper + ", " + kRing + "]\n  seed: [1, 2]\n", "/tmp/s.yaml");
  const std::vector<RunSpec> runs = Expand(s);
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_EQ(runs[0].world, kPaper);
  EXPECT_EQ(runs[3].world, kRing);
  EXPECT_EQ(runs[0].overrides.size(), 1u);  // `world` is not passed to the world as an override
  EXPECT_NE(runs[0].cell, runs[2].cell);
}

TEST(Sweep, BadSweepFilesNameFileLineAndColumn) {
  EXPECT_NE(ErrorOf([] { Parse("axes:\n  comms..loss: [0]\n", "s.yaml"); }).find("s.yaml:3:3: error: 'comms..loss' is not a dotted"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { Parse("zip:\n  - {a.b: [1, 2], c.d: [1]}\n", "s.yaml"); }).find("s.yaml:3:19: error: zip group 0: 'c.d' has 1 values"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { Parse("axes:\n  comms.loss: [0, 0.1, 0]\n", "s.yaml"); }).find("s.yaml:3:24: error: the value 0 is listed twice"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { Parse("axes:\n  seed: {range: [5, 1]}\n", "s.yaml"); }).find("s.yaml:3:17: error: the range must run upwards"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { Parse("axes:\n  seed: {range: [1, 2.5]}\n", "s.yaml"); }).find("two integers"), std::string::npos);
  EXPECT_NE(ErrorOf([] { Parse("set: {seed: 1}\naxes:\n  seed: [1, 2]\n", "s.yaml"); }).find("s.yaml:4:3: error: 'seed' is set twice"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { Parse("axes:\n  seed: 3\n", "s.yaml"); }).find("non-empty list"), std::string::npos);
  EXPECT_NE(ErrorOf([] { Parse("axis:\n  seed: [1]\n", "s.yaml"); }).find("axis"), std::string::npos);  // typo: unknown key
  EXPECT_NE(ErrorOf([] { ParseSweep("axes: {seed: [1]}\n", "s.yaml"); }).find("no base world"), std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseSweep("base: nowhere.yaml\naxes: {seed: [1]}\n", "s.yaml"); }).find("s.yaml:1:7: error: the base world"),
            std::string::npos);
  EXPECT_EQ(ErrorOf([] { Parse("axes:\n  robots[1].start.yaw: [0.1]\n"); }), "");
}

TEST(Sweep, DottedKeys) {
  for (const char* k : {"seed", "comms.loss", "robots[1].start.yaw", "controller.params.k_1", "a[0][1]"}) EXPECT_TRUE(IsDottedKey(k)) << k;
  for (const char* k : {"", ".a", "a.", "a..b", "a[x]", "a[1", "a b", "a-b", "[1]"}) EXPECT_FALSE(IsDottedKey(k)) << k;
}

TEST(SweepDir, ExpandedWorldExtendsTheBaseRelativeToItsFolder) {
  const test_support::ScratchDir dir;
  const SweepSpec s = Parse("set: {comms.enabled: true}\naxes:\n  comms.loss: [0.2]\n  seed: [3]\n");
  const RunSpec r = Expand(s).front();
  // A sweep folder in the same tree as the base world: a relative path (the two move together) ...
  const fs::path near = fs::path(FORMSIM_SOURCE_DIR) / "studies" / "x" / "worlds";
  const std::string text = ExpandedWorldText(s, r, near, "base bytes");
  EXPECT_NE(text.find("\nextends: ../../../worlds/paper_three_robots.yaml\n"), std::string::npos) << text;
  // ... elsewhere (a relative path would climb to the root): the absolute path.
  const std::string far = ExpandedWorldText(s, r, fs::path(dir.path()) / "worlds", "base bytes");
  if (fs::path(kPaper).begin()->string() == "/" && *std::next(fs::path(kPaper).begin()) != *std::next(dir.path().begin())) {
    EXPECT_NE(far.find("\nextends: " + kPaper + "\n"), std::string::npos) << far;
  }
  EXPECT_NE(text.find("\nset:\n  comms.enabled: true\n  comms.loss: 0.2\n  seed: 3\n"), std::string::npos) << text;
  EXPECT_NE(text.find(Fnv1a64Hex("base bytes")), std::string::npos);
}


// A validator standing in for the world schema: refuses comms.loss 0.9 (as "loss must be in [0, 1)"
// would), on the expanded world's line that sets it.
ResolvedWorld FakeValidator(const std::string& path) {
  const std::string text = ReadFile(path);
  const std::size_t at = text.find("comms.loss: 0.9");
  if (at != std::string::npos) {
    const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
    throw InputError(SourceLocation{path, line, 15, "comms.loss"}, "expected a number in [0, 0.9)");
  }
  return {7, Fnv1a64Hex(text)};
}

TEST(SweepDir, WritesWorldsAndManifestAndRereadsThem) {
  const test_support::ScratchDir dir;
  const SweepSpec s = Parse("axes:\n  comms.loss: [0, 0.1]\n  seed: [1, 2]\n");
  const std::vector<RunSpec> runs = Expand(s);
  const SweepDir sd = PrepareSweepDir(s, runs, dir.path(), FakeValidator);
  ASSERT_EQ(sd.runs.size(), 4u);
  for (const RunRecord& r : sd.runs) {
    EXPECT_TRUE(fs::is_regular_file(dir.path() / r.world)) << r.world;
    EXPECT_EQ(r.world, "worlds/" + r.id + ".yaml");
    EXPECT_EQ(r.out, "runs/" + r.id);
    EXPECT_EQ(r.world_hash, Fnv1a64Hex(ReadFile((dir.path() / r.world).string())));
  }
  const SweepDir back = ReadSweepDir(dir.path());
  ASSERT_EQ(back.runs.size(), 4u);
  EXPECT_EQ(back.axis_keys, (std::vector<std::string>{"comms.loss", "seed"}));
  EXPECT_EQ(back.runs[3].id, sd.runs[3].id);
  EXPECT_EQ(back.runs[3].seed, 7u);
  EXPECT_EQ(back.runs[3].overrides.size(), 2u);
  EXPECT_EQ(back.runs[3].overrides[0].value.text, "0.1");
  // Preparing again with the same sweep leaves every file's bytes as they were.
  const std::string manifest = ReadFile(dir / kManifestFile);
  PrepareSweepDir(s, runs, dir.path(), FakeValidator);
  EXPECT_EQ(ReadFile(dir / kManifestFile), manifest);
}

TEST(SweepDir, RefusedWorldNamesSweepFileAxisAndRun) {
  const test_support::ScratchDir dir;
  const std::string file = dir / "study.yaml";
  const SweepSpec s = ParseSweep("base: " + kPaper + "\naxes:\n  comms.loss: [0, 0.9]\n  seed: [1, 2]\n", file);
  const std::vector<RunSpec> runs = Expand(s);
  const std::string err = ErrorOf([&] { PrepareSweepDir(s, runs, dir.path() / "out", FakeValidator); });
  // Both runs with loss 0.9 are named, at the value's place in the sweep file.
  EXPECT_NE(err.find(file + ":3:19: error: run " + runs[2].id + " (index 2), comms.loss = 0.9: expected a number"), std::string::npos) << err;
  EXPECT_NE(err.find("run " + runs[3].id + " (index 3)"), std::string::npos) << err;
  EXPECT_EQ(err.find(runs[0].id), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir.path() / "out" / kManifestFile));  // nothing to run from
}

void WriteRunJson(const fs::path& run_dir, const std::string& status, const std::string& hash) {
  fs::create_directories(run_dir);
  WriteFileAtomically((run_dir / "run.json").string(), "{\"format_version\": 1, \"status\": \"" + status +
                                                           "\", \"world_hash_fnv1a64\": \"" + hash + "\"}\n");
}

// A complete run's files as `formsim run` leaves them (the parts CheckRunFiles reads).
void WriteCompleteRun(const fs::path& run_dir, const std::string& hash) {
  WriteRunJson(run_dir, "complete", hash);
  WriteFileAtomically((run_dir / "summary.json").string(),
                      "{\"format_version\": 1, \"status\": \"complete\", \"edges\": [], \"robots\": [], \"controller\": {}}\n");
  WriteFileAtomically((run_dir / "trace.csv").string(), "tick,t,robot,x\n0,0,0,0\n");
}

TEST(SweepDir, RunStateFromRunJson) {
  const test_support::ScratchDir dir;
  EXPECT_EQ(ReadRunState(dir.path() / "none", "h"), RunState::kMissing);
  WriteCompleteRun(dir.path() / "a", "h");
  EXPECT_EQ(ReadRunState(dir.path() / "a", "h"), RunState::kComplete);
  EXPECT_EQ(ReadRunState(dir.path() / "a", "other"), RunState::kStale);
  WriteRunJson(dir.path() / "b", "interrupted", "h");
  EXPECT_EQ(ReadRunState(dir.path() / "b", "h"), RunState::kInterrupted);
  WriteRunJson(dir.path() / "c", "failed", "h");
  EXPECT_EQ(ReadRunState(dir.path() / "c", "h"), RunState::kFailed);
  WriteRunJson(dir.path() / "d", "running", "h");
  EXPECT_EQ(ReadRunState(dir.path() / "d", "h"), RunState::kRunning);
}

// Resume and the report re-validate a kept run: a run.json that says complete is not enough (issue 24: a
// garbage summary.json or a deleted trace.csv was kept as complete).
TEST(SweepDir, ACompleteRunWhoseFilesDoNotCheckIsDamaged) {
  const test_support::ScratchDir dir;
  const auto damaged = [&](const std::string& name, const std::function<void(const fs::path&)>& harm, const std::string& why) {
    const fs::path r = dir.path() / name;
    WriteCompleteRun(r, "h");
    harm(r);
    EXPECT_EQ(ReadRunState(r, "h"), RunState::kDamaged) << name;
    EXPECT_NE(CheckRunFiles(r).value_or("").find(why), std::string::npos) << CheckRunFiles(r).value_or("(none)");
  };
  damaged("garbage_summary", [](const fs::path& r) { WriteFileAtomically((r / "summary.json").string(), "{not json"); },
          "summary.json does not parse");
  damaged("no_trace", [](const fs::path& r) { fs::remove(r / "trace.csv"); }, "trace.csv is missing");
  damaged("robots_not_a_list", [](const fs::path& r) {
    WriteFileAtomically((r / "summary.json").string(), "{\"status\": \"complete\", \"edges\": [], \"robots\": 3}");
  }, "'robots' is not a list");
  damaged("summary_says_interrupted", [](const fs::path& r) {
    WriteFileAtomically((r / "summary.json").string(), "{\"status\": \"interrupted\", \"edges\": [], \"robots\": []}");
  }, "summary.json's status");
}

// The exit record decides over a run.json a crash left "running" (issue 24: `formsim sweep` said 6 failed,
// `formsim report` 2 failed and 4 running).
TEST(SweepDir, TheExitRecordDecidesOverARunJsonLeftRunning) {
  const test_support::ScratchDir dir;
  RunRecord r;
  r.id = "abc";
  r.out = "runs/abc";
  r.world_hash = "h";
  WriteRunJson(dir.path() / r.out, "running", "h");
  EXPECT_EQ(CheckRun(dir.path(), r).state, RunState::kRunning);
  WriteExitRecord(dir.path(), r.id, {139, "", 1.0, "local", "failed"});
  const RunCheck c = CheckRun(dir.path(), r);
  EXPECT_EQ(c.state, RunState::kFailed);
  EXPECT_EQ(c.exit_code, 139);
  EXPECT_EQ(c.message, "killed by signal 11");
  WriteExitRecord(dir.path(), r.id, {137, "", 1.0, "local", "interrupted"});  // SIGKILL after the sweep was stopped
  EXPECT_EQ(CheckRun(dir.path(), r).state, RunState::kInterrupted);
  WriteExitRecord(dir.path(), r.id, {0, "", 1.0, "local", "complete"});
  EXPECT_EQ(CheckRun(dir.path(), r).state, RunState::kDamaged);  // exit 0, but run.json says running
  WriteCompleteRun(dir.path() / r.out, "h");
  EXPECT_EQ(CheckRun(dir.path(), r).state, RunState::kComplete);
  // The record run_task.sh writes (GNU parallel, Slurm) has no `state` and may lack `message`: read as such
  // (a const operator[] on the missing key asserted in the asan build and is undefined in release).
  WriteFileAtomically((dir.path() / kExitsDir / (r.id + ".json")).string(), "{\"exit_code\": 3, \"engine\": \"slurm\"}\n");
  EXPECT_EQ(CheckRun(dir.path(), r).state, RunState::kComplete);
  WriteFileAtomically((dir.path() / kExitsDir / (r.id + ".json")).string(), "{\"exit_code\": \"3\"}\n");
  EXPECT_EQ(CheckRun(dir.path(), r).state, RunState::kComplete);  // no usable exit code: run.json decides
}

// A manifest line copied or deleted by hand is refused with its place (it gave "9 complete" for 8 runs, or
// dropped a run silently).
TEST(SweepDir, DuplicateAndMissingManifestLinesAreRefused) {
  const test_support::ScratchDir dir;
  const SweepSpec s = Parse("axes:\n  seed: {range: [1, 4]}\n");
  PrepareSweepDir(s, Expand(s), dir.path(), FakeValidator);
  EXPECT_EQ(ReadSweepDir(dir.path()).runs.size(), 4u);
  const std::string manifest = ReadFile(dir / kManifestFile);
  std::vector<std::string> lines;
  std::istringstream in(manifest);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  WriteFileAtomically(dir / kManifestFile, manifest + lines[1] + "\n");
  std::string err = ErrorOf([&] { ReadSweepDir(dir.path()); });
  EXPECT_NE(err.find(std::string(kManifestFile) + ":5:1: error: run id "), std::string::npos) << err;
  EXPECT_NE(err.find("is listed twice (first at line 2)"), std::string::npos) << err;
  WriteFileAtomically(dir / kManifestFile, lines[0] + "\n" + lines[1] + "\n" + lines[3] + "\n");
  err = ErrorOf([&] { ReadSweepDir(dir.path()); });
  EXPECT_NE(err.find("sweep.json says 4 runs; the manifest lists 3 (index 2 missing)"), std::string::npos) << err;
}

TEST(Emit, ParallelAndSlurmFilesListTheGivenRuns) {
  const test_support::ScratchDir dir;
  const SweepSpec s = Parse("axes:\n  seed: {range: [1, 5]}\n");
  const SweepDir sd = PrepareSweepDir(s, Expand(s), dir.path(), FakeValidator);
  WriteTaskScript(sd, "/opt/formsim/bin/formsim");
  const std::vector<std::string> ids = {sd.runs[1].id, sd.runs[4].id};
  EmitParallel(sd, ids, {2});
  const std::string jobs = ReadFile(dir / "parallel/jobs.txt");
  EXPECT_EQ(std::count(jobs.begin(), jobs.end(), '\n'), 2);
  EXPECT_NE(jobs.find("run_task.sh' " + sd.runs[4].id + " parallel\n"), std::string::npos) << jobs;
  EXPECT_NE(ReadFile(dir / "parallel/run.sh").find("--joblog \"$here/joblog\" --resume-failed --halt never -j 2"), std::string::npos);
  SlurmEmit so;
  so.throttle = 3;
  so.time_limit = "00:05:00";
  EmitSlurm(sd, ids, so, "demo");
  const std::string sbatch = ReadFile(dir / "slurm/sweep.sbatch");
  EXPECT_NE(sbatch.find("#SBATCH --array=0-1%3\n"), std::string::npos) << sbatch;
  EXPECT_NE(sbatch.find("#SBATCH --time=00:05:00\n"), std::string::npos);
  EXPECT_NE(sbatch.find("%A_%a.out"), std::string::npos);
  EXPECT_EQ(ReadFile(dir / "slurm/ids.txt"), ids[0] + "\n" + ids[1] + "\n");
  EXPECT_NE(ReadFile(dir / "run_task.sh").find("default_formsim='/opt/formsim/bin/formsim'"), std::string::npos);
  EXPECT_EQ(ShellQuote("it's"), "'it'\\''s'");
}

TEST(Pool, RunsEveryJobAndRecordsExitCodes) {
  const test_support::ScratchDir dir;
  std::vector<PoolJob> jobs;
  for (int code : {0, 3, 1, 0, 7})
    jobs.push_back({{"/bin/sh", "-c", "echo job " + std::to_string(code) + "; exit " + std::to_string(code)},
                    dir / ("log" + std::to_string(jobs.size()))});
  jobs.push_back({{"/nonexistent/binary"}, dir / "log_bad"});
  PoolOptions opt;
  opt.jobs = 2;
  int events = 0;
  opt.on_event = [&](int index, const PoolResult&) { events += index >= 0; };
  const std::vector<PoolResult> res = RunPool(jobs, opt);
  ASSERT_EQ(res.size(), jobs.size());
  const int want[] = {0, 3, 1, 0, 7};
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_TRUE(res[i].started);
    EXPECT_EQ(res[i].exit_code, want[i]) << i;  // a failing job does not stop the others
    EXPECT_EQ(ReadFile(jobs[i].log_path), "job " + std::to_string(want[i]) + "\n");
  }
  // posix_spawn reports a missing program either as a spawn error or as the child's exit 127.
  EXPECT_TRUE(!res[5].started || res[5].exit_code == 127);
  EXPECT_EQ(events, 6);
}

TEST(Pool, StopTerminatesRunningChildrenAndStartsNoMore) {
  const test_support::ScratchDir dir;
  std::vector<PoolJob> jobs;
  for (int i = 0; i < 4; ++i) jobs.push_back({{"/bin/sleep", "30"}, dir / ("log" + std::to_string(i))});
  std::atomic<bool> stop{false};
  PoolOptions opt;
  opt.jobs = 2;
  opt.stop = &stop;
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    stop.store(true);
  });
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<PoolResult> res = RunPool(jobs, opt);
  stopper.join();
  // sleep dies of SIGTERM at once; 10 s would mean the pool waited for the kill grace period.
  constexpr double kMaxStopS = 5.0;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), kMaxStopS);
  EXPECT_EQ(res[0].exit_code, 128 + 15);
  EXPECT_EQ(res[1].exit_code, 128 + 15);
  EXPECT_FALSE(res[2].started);
  EXPECT_FALSE(res[3].started);
}

}  // namespace
}  // namespace formsim::study

namespace formsim::study {
namespace {

// A result the caller cannot record (its callback throws: exits/ on a full disk) stops the pool like a stop
// request: the running child is terminated and reaped before the exception leaves RunPool (issue 24: the
// children were left orphaned).
TEST(Pool, ACallbackThatThrowsStopsEveryChildFirst) {
  const test_support::ScratchDir dir;
  const std::string pidfile = dir / "pid";
  std::vector<PoolJob> jobs{{{"/bin/sh", "-c", "sleep 0.2"}, dir / "a.log"},
                            {{"/bin/sh", "-c", "echo $$ > " + pidfile + "; exec sleep 30"}, dir / "b.log"}};
  PoolOptions opt;
  opt.jobs = 2;
  opt.on_event = [](int index, const PoolResult&) {
    if (index == 0) throw std::runtime_error("cannot write exits/a.json: No space left on device");
  };
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THROW(RunPool(jobs, opt), std::runtime_error);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(9)) << "stopped with SIGTERM, not left to run";
  const pid_t pid = static_cast<pid_t>(std::stol(ReadFile(pidfile)));
  EXPECT_EQ(::kill(pid, 0), -1);
  EXPECT_EQ(errno, ESRCH) << "the second child is still there";
}

}  // namespace
}  // namespace formsim::study
